/*
 * MEDIT / libMeshb ASCII .mesh.  Keywords: MeshVersionFormatted, Dimension (value on the same
 * or the next line), Vertices, Hexahedra, Quadrilaterals (or Quads), Edges, Corners, End;
 * Triangles, Tetrahedra, Prisms, Pyramids count as non-hex cells; Ridges, RequiredVertices,
 * RequiredEdges, Normals, NormalAtVertices, Tangents, TangentAtVertices are skipped with a
 * warning.  Hexahedron references become hex sets "ref<N>" (or the names of "# hexkit-set NAME
 * N" comments, which the writer emits), non-zero vertex references the node section "ref
 * vertex", Quadrilaterals/Edges/Corners the geometry classification (dimension 2/1/0, entity =
 * reference).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

static int count(struct hexfmt_lex *l, size_t *n, const char *kw)
{
	long long v;
	if (hexfmt_i64(l, &v, "a count"))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "%s: bad count %lld", kw, v);
	*n = (size_t)v;
	return 0;
}

/* Read k node ids (1-based) and a reference. */
static int element(struct hexfmt_lex *l, int k, size_t nnodes, int32_t *v, int32_t *ref, const char *kw)
{
	for (int i = 0; i < k; i++) {
		long long id;
		if (hexfmt_i64(l, &id, "a vertex id"))
			return -1;
		if (id < 1 || (unsigned long long)id > nnodes)
			return hexfmt_fail(l, "%s: vertex id %lld out of range 1..%zu", kw, id, nnodes);
		v[i] = (int32_t)(id - 1);
	}
	long long r;
	if (hexfmt_i64(l, &r, "a reference"))
		return -1;
	if (r < INT32_MIN || r > INT32_MAX)
		return hexfmt_fail(l, "%s: reference %lld out of range", kw, r);
	*ref = (int32_t)r;
	return 0;
}

struct hex_mesh *hexfmt_read_medit(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct hex_mesh *m = hex_mesh_new();
	struct hexfmt_names names = {0};
	int32_t *hexref = NULL, *vref = NULL;
	int dim = 3, have_vertices = 0, ended = 0, anyvref = 0;
	char w[256], skipped[300] = "";
	if (!m) {
		hexfmt_nomem(l);
		return NULL;
	}
	while (!ended && hexfmt_word(l, w, sizeof w) == 0) {
		if (w[0] == '#') {
			char *line = hexfmt_line(l, NULL);
			char name[256];
			long ref;
			if (strcmp(w, "#") == 0 && line && sscanf(line, " hexkit-set %255s %ld", name, &ref) == 2 &&
			    hexfmt_names_add(&names, (int32_t)ref, name)) {
				hexfmt_nomem(l);
				goto fail;
			}
			continue;
		}
		if (strcmp(w, "MeshVersionFormatted") == 0) {
			long long v;
			if (hexfmt_i64(l, &v, "a version"))
				goto fail;
		} else if (strcmp(w, "Dimension") == 0) {
			long long v;
			if (hexfmt_i64(l, &v, "a dimension"))
				goto fail;
			if (v != 3) {
				hexfmt_fail(l, "Dimension %lld: only 3-D meshes hold hexahedra", v);
				goto fail;
			}
			dim = (int)v;
		} else if (strcmp(w, "Vertices") == 0) {
			size_t n = 0;
			if (have_vertices) {
				hexfmt_fail(l, "a second Vertices section");
				goto fail;
			}
			if (count(l, &n, w) || hexfmt_claim(l, n, 2 * (size_t)(dim + 1), "nodes") || hex_mesh_reserve(m, n, 0) ||
			    !(vref = calloc(n + 1, sizeof *vref))) {
				if (!l->err->status)
					hexfmt_nomem(l);
				goto fail;
			}
			for (size_t i = 0; i < n; i++) {
				double *p = m->xyz + 3 * i;
				for (int c = 0; c < dim; c++)
					if (hexfmt_f64(l, &p[c], "a coordinate"))
						goto fail;
				if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
					hexfmt_fail(l, "vertex %zu has a non-finite coordinate", i + 1);
					goto fail;
				}
				long long r;
				if (hexfmt_i64(l, &r, "a vertex reference"))
					goto fail;
				vref[i] = (int32_t)r;
				anyvref |= r != 0;
			}
			m->nnodes = n;
			have_vertices = 1;
		} else if (strcmp(w, "Hexahedra") == 0 || strcmp(w, "Quadrilaterals") == 0 || strcmp(w, "Quads") == 0 ||
		           strcmp(w, "Edges") == 0 || strcmp(w, "Corners") == 0 || strcmp(w, "Triangles") == 0 ||
		           strcmp(w, "Tetrahedra") == 0 || strcmp(w, "Prisms") == 0 || strcmp(w, "Pentahedra") == 0 ||
		           strcmp(w, "Pyramids") == 0) {
			size_t n = 0;
			if (!have_vertices) {
				hexfmt_fail(l, "%s before Vertices", w);
				goto fail;
			}
			if (count(l, &n, w) || hexfmt_claim(l, n, 4, "elements"))
				goto fail;
			int hex = w[0] == 'H', k = hex ? 8 : w[0] == 'Q' ? 4 : w[0] == 'E' ? 2 : w[0] == 'C' ? 1
			                               : w[0] == 'T' && w[1] == 'r' ? 3 : w[0] == 'T' ? 4 : w[1] == 'y' ? 5 : 6;
			if (hex) {
				if (m->nhexes) {
					hexfmt_fail(l, "a second Hexahedra section");
					goto fail;
				}
				if (hex_mesh_reserve(m, m->nnodes, n) || !(hexref = malloc((n + 1) * sizeof *hexref))) {
					hexfmt_nomem(l);
					goto fail;
				}
			}
			for (size_t i = 0; i < n; i++) {
				int32_t v[8], ref = 0;
				if (k == 1) { /* Corners: ids only */
					long long id;
					if (hexfmt_i64(l, &id, "a vertex id"))
						goto fail;
					if (id < 1 || (unsigned long long)id > m->nnodes) {
						hexfmt_fail(l, "Corners: vertex id %lld out of range 1..%zu", id, m->nnodes);
						goto fail;
					}
					v[0] = (int32_t)(id - 1);
				} else if (element(l, k, m->nnodes, v, &ref, w))
					goto fail;
				if (hex) {
					memcpy(m->hex + 8 * i, v, sizeof v);
					hexref[i] = ref;
				} else if (k <= 4 && w[0] != 'T') {
					if (hexfmt_low(x, k == 4 ? 2 : k == 2 ? 1 : 0, ref, v, k)) {
						hexfmt_nomem(l);
						goto fail;
					}
				} else
					hexfmt_nonhex(x, k == 3 ? "triangle" : k == 4 ? "tetrahedron" : k == 5 ? "pyramid" : "prism");
			}
			if (hex)
				m->nhexes = n;
		} else if (strcmp(w, "Ridges") == 0 || strcmp(w, "RequiredVertices") == 0 || strcmp(w, "RequiredEdges") == 0 ||
		           strcmp(w, "Normals") == 0 || strcmp(w, "Tangents") == 0 || strcmp(w, "NormalAtVertices") == 0 ||
		           strcmp(w, "TangentAtVertices") == 0) {
			size_t n = 0;
			if (count(l, &n, w))
				goto fail;
			int per = w[0] == 'R' ? 1 : strstr(w, "AtVertices") ? 2 : 3;
			for (size_t i = 0; i < n * (size_t)per; i++) {
				double v;
				if (hexfmt_f64(l, &v, "a value"))
					goto fail;
			}
			size_t len = strlen(skipped);
			snprintf(skipped + len, sizeof skipped - len, "%s%s", len ? ", " : "", w);
		} else if (strcmp(w, "End") == 0) {
			ended = 1;
		} else {
			hexfmt_fail(l, "unknown MEDIT keyword '%.40s'", w);
			goto fail;
		}
	}
	if (l->err->status)
		goto fail;
	if (!have_vertices) {
		hexfmt_fail(l, "no Vertices section");
		goto fail;
	}
	if (skipped[0])
		hexfmt_warn(l, "skipped %s (not carried by hexmesh)", skipped);
	if (anyvref) {
		struct hex_section *s = hex_mesh_add_section(m, "ref", "vertex", HEX_ATTACH_NODE, HEX_I32, 1, m->nnodes);
		if (!s) {
			hexfmt_nomem(l);
			goto fail;
		}
		memcpy(s->i32, vref, m->nnodes * sizeof *vref);
	}
	if (m->nhexes) {
		int nonzero = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			nonzero |= hexref[h] != 0;
		if (nonzero && hexfmt_sets_from_refs(m, hexref, HEX_ATTACH_HEXID, "ref", &names, 1)) {
			hexfmt_nomem(l);
			goto fail;
		}
	}
	free(hexref), free(vref);
	hexfmt_names_free(&names);
	return m;
fail:
	free(hexref), free(vref);
	hexfmt_names_free(&names);
	hex_mesh_free(m);
	return NULL;
}

static int medit_handled(const struct hex_section *s)
{
	return hexfmt_is_set(s, HEX_ATTACH_HEXID) || hexfmt_is_geometry(s) ||
	       (strcmp(s->keyword, "ref") == 0 && strcmp(s->name, "vertex") == 0 && s->attach == HEX_ATTACH_NODE &&
	        s->type == HEX_I32 && s->ncomp == 1);
}

int hexfmt_write_medit(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "MEDIT", "", 0};
	struct hexfmt_names names = {0};
	int32_t *ref = NULL, *quads = NULL, *qref = NULL;
	size_t nq = 0;
	hexfmt_lose_others(m, &loss, medit_handled);
	if (hexfmt_geometry_has_curves(m))
		hexfmt_lose(&loss, "geometry curve and vertex classification (boundary quads keep surfaces)");
	if (hexfmt_hex_refs(m, "ref", &ref, &names, &loss, err))
		return err->status;
	int rc = hexfmt_loss_finish(&loss, err);
	const struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL), *vr = hex_mesh_find(m, "ref", "vertex");
	if (vr && !medit_handled(vr))
		vr = NULL;
	if (!rc && g && hexfmt_is_geometry(g))
		rc = hexfmt_boundary_quads(m, &quads, &qref, &nq, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(ref), free(quads), free(qref);
		hexfmt_names_free(&names);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	hexfmt_out_printf(&o, "MeshVersionFormatted 2\n# written by hexkit %s\nDimension 3\n", HEX_VERSION);
	for (size_t i = 0; i < names.n; i++)
		hexfmt_out_printf(&o, "# hexkit-set %s %ld\n", names.name[i], (long)names.ref[i]);
	hexfmt_out_printf(&o, "Vertices\n%zu\n", m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++) {
		for (int c = 0; c < 3; c++) {
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
			hexfmt_out_char(&o, ' ');
		}
		hexfmt_out_i64(&o, vr && vr->count == m->nnodes ? vr->i32[i] : 0);
		hexfmt_out_char(&o, '\n');
	}
	if (nq) {
		hexfmt_out_printf(&o, "Quadrilaterals\n%zu\n", nq);
		for (size_t q = 0; q < nq; q++) {
			for (int k = 0; k < 4; k++) {
				hexfmt_out_i64(&o, quads[4 * q + (size_t)k] + 1);
				hexfmt_out_char(&o, ' ');
			}
			hexfmt_out_i64(&o, qref[q]);
			hexfmt_out_char(&o, '\n');
		}
	}
	hexfmt_out_printf(&o, "Hexahedra\n%zu\n", m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++) {
		for (int k = 0; k < 8; k++) {
			hexfmt_out_i64(&o, m->hex[8 * h + (size_t)k] + 1);
			hexfmt_out_char(&o, ' ');
		}
		hexfmt_out_i64(&o, ref[h]);
		hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_str(&o, "End\n");
	free(ref), free(quads), free(qref);
	hexfmt_names_free(&names);
	return hexfmt_out_close(&o, err);
}
