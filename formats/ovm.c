/*
 * OpenVolumeMesh ASCII .ovm: Vertices, Edges (vertex pairs), Faces (half-edge cycles), Polyhedra
 * (half-face lists), ids 0-based.  Half-edge 2e runs from the first vertex of edge e to the
 * second, 2e+1 back; half-face 2f has the cycle of face f, 2f+1 the reverse.  A polyhedron of 6
 * quads with hex topology becomes a hex: the first half-face is the bottom, its opposite the
 * top, side faces pair them.  The vertex cycle of a cell's half-face, by the right-hand rule,
 * points into the cell (OpenVolumeMesh's test meshes read right-handed that way), so the first
 * half-face is the bottom quad in Exodus order as it stands.  Other
 * polyhedra are non-hex cells; property sections after Polyhedra are skipped with a warning.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

static int ovm_count(struct hexfmt_lex *l, const char *kw, size_t *n)
{
	char w[64];
	long long v;
	if (hexfmt_word(l, w, sizeof w) || strcmp(w, kw) != 0) {
		if (!l->err->status)
			hexfmt_fail(l, "expected %s", kw);
		return -1;
	}
	if (hexfmt_i64(l, &v, "a count"))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "%s: bad count %lld", kw, v);
	*n = (size_t)v;
	return 0;
}

static int ovm_id(struct hexfmt_lex *l, size_t limit, int32_t *v, const char *what)
{
	long long x;
	if (hexfmt_i64(l, &x, what))
		return -1;
	if (x < 0 || (unsigned long long)x >= limit)
		return hexfmt_fail(l, "%s %lld out of range 0..%zu", what, x, limit ? limit - 1 : 0);
	*v = (int32_t)x;
	return 0;
}

/* Vertex cycle of half-face hf (4 vertices) or -1 when the face is not a quad. */
static int cycle(const int32_t *edges, const int32_t *foff, const int32_t *fhe, int32_t hf, int32_t c[4])
{
	int32_t f = hf / 2;
	int n = foff[f + 1] - foff[f];
	if (n != 4)
		return -1;
	for (int k = 0; k < 4; k++) {
		int32_t he = fhe[foff[f] + k];
		c[k] = edges[2 * (he / 2) + (he & 1)];
	}
	if (hf & 1) {
		int32_t t = c[1];
		c[1] = c[3], c[3] = t;
	}
	return 0;
}

static int in4(const int32_t *c, int32_t v)
{
	for (int k = 0; k < 4; k++)
		if (c[k] == v)
			return 1;
	return 0;
}

/* Build a hex from 6 quads; 0 on success. */
static int make_hex(int32_t q[6][4], int32_t out[8])
{
	int32_t *b = q[0], top[4] = {-1, -1, -1, -1};
	int opp = -1;
	for (int f = 1; f < 6; f++) {
		int shared = 0;
		for (int k = 0; k < 4; k++)
			shared += in4(b, q[f][k]);
		if (shared == 0) {
			if (opp >= 0)
				return -1;
			opp = f;
			continue;
		}
		if (shared != 2)
			return -1;
		for (int k = 0; k < 4; k++) {
			if (!in4(b, q[f][k]))
				continue;
			int32_t nb[2] = {q[f][(k + 1) % 4], q[f][(k + 3) % 4]};
			for (int s = 0; s < 2; s++)
				if (!in4(b, nb[s]))
					for (int i = 0; i < 4; i++)
						if (b[i] == q[f][k]) {
							if (top[i] >= 0 && top[i] != nb[s])
								return -1;
							top[i] = nb[s];
						}
		}
	}
	if (opp < 0)
		return -1;
	for (int i = 0; i < 4; i++) {
		if (top[i] < 0 || !in4(q[opp], top[i]))
			return -1;
		for (int j = 0; j < i; j++)
			if (top[j] == top[i])
				return -1;
	}
	for (int i = 0; i < 4; i++)
		out[i] = b[i], out[4 + i] = top[i];
	return 0;
}

struct hex_mesh *hexfmt_read_ovm(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct hex_mesh *m = hex_mesh_new();
	int32_t *edges = NULL, *foff = NULL, *fhe = NULL;
	size_t nv, ne, nf, np, cap = 0, len = 0;
	char w[64];
	if (!m) {
		hexfmt_nomem(l);
		return NULL;
	}
	if (hexfmt_word(l, w, sizeof w) || strcmp(w, "OVM") || hexfmt_word(l, w, sizeof w) || strcmp(w, "ASCII")) {
		if (!l->err->status)
			hexfmt_fail(l, "not an OVM ASCII file (binary OVM is not supported)");
		goto fail;
	}
	if (ovm_count(l, "Vertices", &nv) || hexfmt_claim(l, nv, 6, "nodes") || hex_mesh_reserve(m, nv, 0)) {
		if (!l->err->status)
			hexfmt_nomem(l);
		goto fail;
	}
	if (hexfmt_vertices(l, m, nv))
		goto fail;
	m->nnodes = nv;
	if (ovm_count(l, "Edges", &ne) || hexfmt_claim(l, ne, 4, "edges") || !(edges = malloc((2 * ne + 1) * sizeof *edges))) {
		if (!l->err->status)
			hexfmt_nomem(l);
		goto fail;
	}
	for (size_t i = 0; i < 2 * ne; i++)
		if (ovm_id(l, nv, &edges[i], "vertex id"))
			goto fail;
	if (ovm_count(l, "Faces", &nf) || hexfmt_claim(l, nf, 8, "faces") || !(foff = malloc((nf + 1) * sizeof *foff))) {
		if (!l->err->status)
			hexfmt_nomem(l);
		goto fail;
	}
	foff[0] = 0;
	for (size_t i = 0; i < nf; i++) {
		long long k;
		if (hexfmt_i64(l, &k, "a half-edge count"))
			goto fail;
		if (k < 3 || k > 1000) {
			hexfmt_fail(l, "face %zu: bad half-edge count %lld", i, k);
			goto fail;
		}
		if (len + (size_t)k > cap) {
			cap = 2 * (len + (size_t)k) + 64;
			int32_t *p = realloc(fhe, cap * sizeof *p);
			if (!p) {
				hexfmt_nomem(l);
				goto fail;
			}
			fhe = p;
		}
		for (long long j = 0; j < k; j++)
			if (ovm_id(l, 2 * ne, &fhe[len++], "half-edge id"))
				goto fail;
		foff[i + 1] = (int32_t)len;
	}
	if (ovm_count(l, "Polyhedra", &np) || hexfmt_claim(l, np, 14, "polyhedra") || hex_mesh_reserve(m, nv, np)) {
		if (!l->err->status)
			hexfmt_nomem(l);
		goto fail;
	}
	for (size_t i = 0; i < np; i++) {
		long long k;
		if (hexfmt_i64(l, &k, "a half-face count"))
			goto fail;
		if (k < 1 || k > 1000) {
			hexfmt_fail(l, "polyhedron %zu: bad half-face count %lld", i, k);
			goto fail;
		}
		int32_t hf[1000], q[6][4], v[8];
		int quads = 1;
		for (long long j = 0; j < k; j++)
			if (ovm_id(l, 2 * nf, &hf[j], "half-face id"))
				goto fail;
		for (int j = 0; j < k && k == 6; j++)
			quads &= cycle(edges, foff, fhe, hf[j], q[j]) == 0;
		if (k != 6 || !quads) {
			hexfmt_nonhex(x, k == 4 ? "tetrahedron" : k == 5 ? "prism or pyramid" : "polyhedron");
			continue;
		}
		if (make_hex(q, v)) {
			hexfmt_fail(l, "polyhedron %zu has 6 quads but not the topology of a hex", i);
			goto fail;
		}
		hex_mesh_add_hex(m, v);
	}
	if (hexfmt_skip(l) >= 0)
		hexfmt_warn(l, "property sections after Polyhedra skipped");
	free(edges), free(foff), free(fhe);
	return m;
fail:
	free(edges), free(foff), free(fhe);
	hex_mesh_free(m);
	return NULL;
}

static int ovm_handled(const struct hex_section *s)
{
	(void)s;
	return 0;
}

int hexfmt_write_ovm(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "OVM", "", 0};
	hexfmt_lose_others(m, &loss, ovm_handled);
	int rc = hexfmt_loss_finish(&loss, err);
	if (rc)
		return rc;
	struct hex_adj a;
	struct hex_topo t;
	if (hex_adj_build(&a, m, err))
		return err->status;
	if (hex_topo_build(&t, m, &a, err)) {
		hex_adj_free(&a);
		return err->status;
	}
	struct hexfmt_out o;
	if (hexfmt_out_init(&o, f)) {
		hex_topo_free(&t), hex_adj_free(&a);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	hexfmt_out_printf(&o, "OVM ASCII\nVertices\n%zu\n", m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		for (int c = 0; c < 3; c++) {
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
			hexfmt_out_char(&o, c == 2 ? '\n' : ' ');
		}
	hexfmt_out_printf(&o, "Edges\n%zu\n", t.nedges);
	for (size_t e = 0; e < t.nedges; e++)
		hexfmt_out_printf(&o, "%ld %ld\n", (long)t.edge[2 * e], (long)t.edge[2 * e + 1]);
	/* Each face's half-edges, from the first hex that has it. */
	int32_t *owner = malloc((t.nfaces + 1) * sizeof *owner);
	if (!owner) {
		hexfmt_out_close(&o, err);
		hex_topo_free(&t), hex_adj_free(&a);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	for (size_t i = 0; i < t.nfaces; i++)
		owner[i] = -1;
	for (size_t h = 0; h < m->nhexes; h++)
		for (int lf = 0; lf < 6; lf++) {
			int32_t fc = t.hex_face[6 * h + (size_t)lf];
			if (owner[fc] < 0)
				owner[fc] = (int32_t)(6 * h + (size_t)lf);
		}
	/* A face's cycle starts at corner 0 of a hex whose bottom it is, so that reading takes
	 * back the same corner numbering. */
	int32_t *start = malloc((t.nfaces + 1) * sizeof *start);
	if (!start) {
		free(owner);
		hexfmt_out_close(&o, err);
		hex_topo_free(&t), hex_adj_free(&a);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	for (size_t i = 0; i < t.nfaces; i++)
		start[i] = -1;
	for (size_t h = 0; h < m->nhexes; h++)
		if (start[t.hex_face[6 * h]] < 0)
			start[t.hex_face[6 * h]] = m->hex[8 * h];
	hexfmt_out_printf(&o, "Faces\n%zu\n", t.nfaces);
	for (size_t fc = 0; fc < t.nfaces; fc++) {
		size_t h = (size_t)owner[fc] / 6;
		int lf = owner[fc] % 6;
		const int32_t *hn = m->hex + 8 * h;
		int first = 0;
		for (int k = 0; k < 4; k++)
			if (hn[hex_face_nodes[lf][k]] == start[fc])
				first = k;
		hexfmt_out_char(&o, '4');
		for (int j = 0; j < 4; j++) {
			int k = (first + j) % 4;
			int32_t u = hn[hex_face_nodes[lf][k]], v = hn[hex_face_nodes[lf][(k + 1) % 4]];
			int le = hex_local_edge(hn, u, v);
			int32_t e = t.hex_edge[12 * h + (size_t)le];
			hexfmt_out_char(&o, ' ');
			hexfmt_out_i64(&o, 2 * (long long)e + (t.edge[2 * e] == u ? 0 : 1));
		}
		hexfmt_out_char(&o, '\n');
	}
	free(start);
	/* A cell's half-face cycles point into it: the owner takes the reverse of its outward
	 * face (odd half-face), the neighbour the face as stored; bottom first. */
	hexfmt_out_printf(&o, "Polyhedra\n%zu\n", m->nhexes);
	static const int order[6] = {0, 1, 2, 3, 4, 5};
	for (size_t h = 0; h < m->nhexes; h++) {
		hexfmt_out_char(&o, '6');
		for (int j = 0; j < 6; j++) {
			int lf = order[j];
			int32_t fc = t.hex_face[6 * h + (size_t)lf];
			int mine = owner[fc] == (int32_t)(6 * h + (size_t)lf);
			hexfmt_out_char(&o, ' ');
			hexfmt_out_i64(&o, 2 * (long long)fc + (mine ? 1 : 0));
		}
		hexfmt_out_char(&o, '\n');
	}
	free(owner);
	hex_topo_free(&t), hex_adj_free(&a);
	return hexfmt_out_close(&o, err);
}
