/*
 * MFEM mesh v1.0 (linear meshes: a "vertices" section with coordinates).  Elements of geometry
 * 5 (cube) are hexes, numbered in file order; their attributes become hex sets
 * "attribute<N>".  Boundary elements (squares, segments, points) become the geometry
 * classification with entity = boundary attribute.  Vertex ids are 0-based in MFEM files.
 * Curved meshes (a "nodes" section) are refused: their vertices are not the geometry.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

static int skip_comments(struct hexfmt_lex *l)
{
	int c;
	while ((c = hexfmt_skip(l)) == '#')
		hexfmt_line(l, NULL);
	return c;
}

static int mfem_count(struct hexfmt_lex *l, size_t *n, const char *what)
{
	long long v;
	skip_comments(l);
	if (hexfmt_i64(l, &v, what))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "bad %s %lld", what, v);
	*n = (size_t)v;
	return 0;
}

static const int geom_nodes[8] = {1, 2, 3, 4, 4, 8, 6, 5};
static const char *const geom_names[8] = {"point", "segment", "triangle", "square", "tetrahedron", "cube", "prism", "pyramid"};

struct hex_mesh *hexfmt_read_mfem(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct hex_mesh *m = hex_mesh_new();
	int32_t *attr = NULL, *pending = NULL; /* boundary: dim, attr, 4 ids */
	size_t npending = 0, nelem = 0;
	int64_t *elem = NULL; /* attr, geom, 8 ids per element */
	char w[256];
	if (!m) {
		hexfmt_nomem(l);
		return NULL;
	}
	char *s = hexfmt_line(l, NULL);
	if (!s || (strncmp(s, "MFEM mesh v1.0", 14) != 0)) {
		hexfmt_fail(l, "not an MFEM mesh v1.0 file%s", s && strncmp(s, "MFEM mesh", 9) == 0 ? " (other versions are not supported)" : "");
		goto fail;
	}
	int have_vertices = 0, dimension = 0;
	for (;;) {
		if (skip_comments(l) < 0)
			break;
		if (hexfmt_word(l, w, sizeof w))
			goto fail;
		if (strcmp(w, "dimension") == 0) {
			long long d;
			if (hexfmt_i64(l, &d, "a dimension"))
				goto fail;
			if (d != 3) {
				hexfmt_fail(l, "dimension %lld: only 3-D meshes hold hexahedra", d);
				goto fail;
			}
			dimension = 3;
		} else if (strcmp(w, "elements") == 0 || strcmp(w, "boundary") == 0) {
			int bnd = w[0] == 'b';
			size_t n;
			if (mfem_count(l, &n, "element count") || hexfmt_claim(l, n, 6, bnd ? "boundary elements" : "elements"))
				goto fail;
			if (!bnd) {
				if (!(elem = malloc((n + 1) * 10 * sizeof *elem))) {
					hexfmt_nomem(l);
					goto fail;
				}
				nelem = n;
			} else if (!(pending = malloc((n + 1) * 6 * sizeof *pending))) {
				hexfmt_nomem(l);
				goto fail;
			}
			for (size_t i = 0; i < n; i++) {
				long long a, g, v;
				if (hexfmt_i64(l, &a, "an attribute") || hexfmt_i64(l, &g, "a geometry type"))
					goto fail;
				if (g < 0 || g > 7) {
					hexfmt_fail(l, "unknown MFEM geometry type %lld", g);
					goto fail;
				}
				int64_t ids[8];
				for (int k = 0; k < geom_nodes[g]; k++) {
					if (hexfmt_i64(l, &v, "a vertex id"))
						goto fail;
					if (v < 0 || v > INT32_MAX) {
						hexfmt_fail(l, "vertex id %lld out of range", v);
						goto fail;
					}
					ids[k] = v;
				}
				if (!bnd) {
					int64_t *e = elem + 10 * i;
					e[0] = a, e[1] = g;
					memcpy(e + 2, ids, (size_t)geom_nodes[g] * sizeof *ids);
				} else if (g <= 3) {
					int32_t *p = pending + 6 * npending++;
					p[0] = g == 3 ? 2 : g == 1 ? 1 : g == 0 ? 0 : -1, p[1] = (int32_t)a;
					for (int k = 0; k < 4; k++)
						p[2 + k] = k < geom_nodes[g] ? (int32_t)ids[k] : -1;
					if (g == 2) /* boundary triangles: not a hex boundary */
						hexfmt_nonhex(x, "boundary triangle");
				} else {
					hexfmt_fail(l, "boundary element of geometry %s", geom_names[g]);
					goto fail;
				}
			}
		} else if (strcmp(w, "vertices") == 0) {
			size_t n, sdim = 0;
			if (mfem_count(l, &n, "vertex count"))
				goto fail;
			if (skip_comments(l) == 'n' || skip_comments(l) < 0) {
				hexfmt_fail(l, "curved MFEM meshes (a nodes section) are not supported");
				goto fail;
			}
			if (mfem_count(l, &sdim, "space dimension"))
				goto fail;
			if (sdim != 3) {
				hexfmt_fail(l, "space dimension %zu (want 3)", sdim);
				goto fail;
			}
			if (hexfmt_claim(l, n, 6, "nodes"))
				goto fail;
			if (hex_mesh_reserve(m, n, 0)) {
				hexfmt_nomem(l);
				goto fail;
			}
			if (hexfmt_vertices(l, m, n))
				goto fail;
			m->nnodes = n;
			have_vertices = 1;
		} else if (strcmp(w, "mfem_mesh_end") == 0) {
			break;
		} else if (strcmp(w, "nodes") == 0) {
			hexfmt_fail(l, "curved MFEM meshes (a nodes section) are not supported");
			goto fail;
		} else {
			hexfmt_fail(l, "unexpected '%.40s' (want dimension, elements, boundary or vertices)", w);
			goto fail;
		}
	}
	if (!dimension || !have_vertices || !elem) {
		hexfmt_fail(l, "truncated: missing the %s section", !dimension ? "dimension" : !elem ? "elements" : "vertices");
		goto fail;
	}
	size_t nh = 0;
	for (size_t i = 0; i < nelem; i++)
		nh += elem[10 * i + 1] == 5;
	if (hex_mesh_reserve(m, m->nnodes, nh) || !(attr = malloc((nh + 1) * sizeof *attr))) {
		hexfmt_nomem(l);
		goto fail;
	}
	for (size_t i = 0; i < nelem; i++) {
		const int64_t *e = elem + 10 * i;
		for (int k = 0; k < geom_nodes[e[1]]; k++)
			if ((size_t)e[2 + k] >= m->nnodes) {
				hexfmt_fail(l, "element %zu: vertex id %lld out of range 0..%zu", i + 1, (long long)e[2 + k],
				            m->nnodes ? m->nnodes - 1 : 0);
				goto fail;
			}
		if (e[1] != 5) {
			hexfmt_nonhex(x, geom_names[e[1]]);
			continue;
		}
		int32_t *h = m->hex + 8 * m->nhexes;
		for (int k = 0; k < 8; k++)
			h[k] = (int32_t)e[2 + k];
		attr[m->nhexes++] = (int32_t)e[0];
	}
	for (size_t i = 0; i < npending; i++) {
		const int32_t *p = pending + 6 * i;
		for (int k = 0; k < 4; k++)
			if (p[2 + k] >= 0 && (size_t)p[2 + k] >= m->nnodes) {
				hexfmt_fail(l, "boundary element %zu: vertex id %ld out of range", i + 1, (long)p[2 + k]);
				goto fail;
			}
		if (p[0] >= 0 && hexfmt_low(x, p[0], p[1], p + 2, p[0] == 2 ? 4 : p[0] == 1 ? 2 : 1)) {
			hexfmt_nomem(l);
			goto fail;
		}
	}
	if (hexfmt_sets_from_refs(m, attr, HEX_ATTACH_HEXID, "attribute", NULL, 0)) {
		hexfmt_nomem(l);
		goto fail;
	}
	free(elem), free(pending), free(attr);
	return m;
fail:
	free(elem), free(pending), free(attr);
	hex_mesh_free(m);
	return NULL;
}

static int mfem_handled(const struct hex_section *s) { return hexfmt_is_set(s, HEX_ATTACH_HEXID) || hexfmt_is_geometry(s); }

int hexfmt_write_mfem(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "MFEM", "", 0};
	int32_t *ref = NULL, *quads = NULL, *qref = NULL;
	size_t nq = 0;
	hexfmt_lose_others(m, &loss, mfem_handled);
	if (hexfmt_geometry_has_curves(m))
		hexfmt_lose(&loss, "geometry curve and vertex classification (boundary elements keep surfaces)");
	if (hexfmt_hex_refs(m, "attribute", &ref, NULL, &loss, err))
		return err->status;
	int rc = hexfmt_loss_finish(&loss, err);
	if (!rc)
		rc = hexfmt_boundary_quads(m, &quads, &qref, &nq, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(ref), free(quads), free(qref);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	/* MFEM attributes are positive: hexes in no set take one past the largest. */
	int32_t maxr = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (ref[h] > maxr)
			maxr = ref[h];
	int geometry = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL) != NULL;
	hexfmt_out_printf(&o, "MFEM mesh v1.0\n\n# written by hexkit %s\n\ndimension\n3\n\nelements\n%zu\n", HEX_VERSION, m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++) {
		hexfmt_out_i64(&o, ref[h] ? ref[h] : maxr + 1);
		hexfmt_out_str(&o, " 5");
		for (int k = 0; k < 8; k++) {
			hexfmt_out_char(&o, ' ');
			hexfmt_out_i64(&o, m->hex[8 * h + (size_t)k]);
		}
		hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_printf(&o, "\nboundary\n%zu\n", nq);
	for (size_t q = 0; q < nq; q++) {
		hexfmt_out_i64(&o, geometry && qref[q] > 0 ? qref[q] : 1);
		hexfmt_out_str(&o, " 3");
		for (int k = 0; k < 4; k++) {
			hexfmt_out_char(&o, ' ');
			hexfmt_out_i64(&o, quads[4 * q + (size_t)k]);
		}
		hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_printf(&o, "\nvertices\n%zu\n3\n", m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		for (int c = 0; c < 3; c++) {
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
			hexfmt_out_char(&o, c == 2 ? '\n' : ' ');
		}
	free(ref), free(quads), free(qref);
	return hexfmt_out_close(&o, err);
}
