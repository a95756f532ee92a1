/* Sheets (dual surfaces) and columns (dual chords), found by local traversal: the cost is
 * proportional to the sheet or column, not to the mesh. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "kmap_impl.h"

static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

int hex_sheet_find(const struct hex_mesh *m, const struct hex_adj *a, int32_t n0, int32_t n1,
                   struct hex_sheet *s, struct hex_err *err)
{
	memset(s, 0, sizeof *s);
	if (n0 < 0 || n1 < 0 || (size_t)n0 >= m->nnodes || (size_t)n1 >= m->nnodes)
		return hex_err_set(err, HEX_EARG, "edge %ld,%ld: node id out of range", (long)n0 + 1, (long)n1 + 1);
	int32_t hs[64];
	if (hex_adj_edge_hexes(a, n0, n1, hs, 64) == 0)
		return hex_err_set(err, HEX_EARG, "nodes %ld and %ld are not joined by a hex edge", (long)n0 + 1,
		                   (long)n1 + 1);
	struct hexi_kmap edges = {0}, hexes = {0}, nodes = {0};
	size_t qcap = 256, qn = 0, hcap = 64;
	int32_t *queue = malloc(qcap * 2 * sizeof *queue);
	s->hexes = malloc(hcap * sizeof *s->hexes);
	int added, rc = HEX_OK;
	if (!queue || !s->hexes || !hexi_kmap_put(&edges, hexi_edge_key(n0, n1), 0, &added))
		goto nomem;
	queue[0] = n0 < n1 ? n0 : n1, queue[1] = n0 < n1 ? n1 : n0, qn = 1;
	for (size_t qi = 0; qi < qn; qi++) {
		int32_t x = queue[2 * qi], y = queue[2 * qi + 1];
		int k = hex_adj_edge_hexes(a, x, y, hs, 64);
		if (k > 64)
			k = 64;
		for (int i = 0; i < k; i++) {
			const int32_t *hn = m->hex + 8 * (size_t)hs[i];
			int cls = hex_edge_class[hex_local_edge(hn, x, y)];
			int32_t *hv = hexi_kmap_put(&hexes, (uint64_t)hs[i], cls, &added);
			if (!hv)
				goto nomem;
			if (!added) {
				if (*hv != cls)
					s->self_intersecting = 1;
				continue;
			}
			if (s->nhexes == hcap) {
				int32_t *p = realloc(s->hexes, 2 * hcap * sizeof *p);
				if (!p)
					goto nomem;
				s->hexes = p, hcap *= 2;
			}
			s->hexes[s->nhexes++] = hs[i];
			for (int e = 0; e < 12; e++) {
				if (hex_edge_class[e] != cls)
					continue;
				int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
				if (!hexi_kmap_put(&edges, hexi_edge_key(u, v), 0, &added))
					goto nomem;
				if (!added)
					continue;
				if (qn == qcap) {
					int32_t *p = realloc(queue, 4 * qcap * sizeof *p);
					if (!p)
						goto nomem;
					queue = p, qcap *= 2;
				}
				queue[2 * qn] = u < v ? u : v, queue[2 * qn + 1] = u < v ? v : u;
				qn++;
			}
		}
	}
	s->edges = queue, queue = NULL;
	s->nedges = qn;
	qsort(s->hexes, s->nhexes, sizeof *s->hexes, cmp_i32);
	s->closed = 1;
	for (size_t i = 0; i < qn; i++) {
		for (int j = 0; j < 2; j++) {
			int32_t *c = hexi_kmap_put(&nodes, (uint64_t)s->edges[2 * i + j], 0, &added);
			if (!c)
				goto nomem;
			if (++*c > 1)
				s->self_touching = 1;
		}
		int bnd;
		hex_edge_valence(a, s->edges[2 * i], s->edges[2 * i + 1], NULL, &bnd);
		if (bnd)
			s->closed = 0;
	}
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory finding a sheet");
	hex_sheet_free(s);
done:
	free(queue);
	hexi_kmap_free(&edges);
	hexi_kmap_free(&hexes);
	hexi_kmap_free(&nodes);
	return rc;
}

void hex_sheet_free(struct hex_sheet *s)
{
	free(s->hexes);
	free(s->edges);
	memset(s, 0, sizeof *s);
}

int hex_opposite_quad(const int32_t *hn, const int32_t q[4], int32_t out[4])
{
	for (int j = 0; j < 4; j++) {
		int l = hex_local_node(hn, q[j]);
		if (l < 0)
			return -1;
		out[j] = -1;
		for (int e = 0; e < 12; e++) {
			int c0 = hex_edge_nodes[e][0], c1 = hex_edge_nodes[e][1];
			if (c0 != l && c1 != l)
				continue;
			int32_t o = hn[c0 == l ? c1 : c0];
			if (o != q[0] && o != q[1] && o != q[2] && o != q[3])
				out[j] = o;
		}
		if (out[j] < 0)
			return -1;
	}
	return 0;
}

int hex_same_quad(const int32_t *p, const int32_t *q)
{
	int hit = 0;
	for (int i = 0; i < 4; i++)
		for (int j = 0; j < 4; j++)
			hit += p[i] == q[j];
	return hit == 4;
}

struct walk {
	int32_t *hex, *quad; /* quad: 4 per section after the start */
	size_t n, cap;
};

static int walk_push(struct walk *w, int32_t h, const int32_t q[4])
{
	if (w->n == w->cap) {
		size_t cap = w->cap ? 2 * w->cap : 32;
		int32_t *a = realloc(w->hex, cap * sizeof *a);
		if (a)
			w->hex = a;
		int32_t *b = realloc(w->quad, 4 * cap * sizeof *b);
		if (b)
			w->quad = b;
		if (!a || !b)
			return -1;
		w->cap = cap;
	}
	w->hex[w->n] = h;
	memcpy(w->quad + 4 * w->n, q, 4 * sizeof *q);
	w->n++;
	return 0;
}

/* Walk from section q through hex h until the boundary or back to start; 1 = ring. */
static int walk_column(const struct hex_adj *a, const int32_t start[4], int32_t h, struct walk *w,
                       struct hexi_kmap *seen, int *selfx)
{
	int32_t cur[4], nxt[4], hs[4];
	memcpy(cur, start, sizeof cur);
	for (;;) {
		int added;
		if (!hexi_kmap_put(seen, (uint64_t)h, 0, &added))
			return -1;
		if (!added) {
			*selfx = 1;
			return 0;
		}
		if (hex_opposite_quad(a->hex + 8 * (size_t)h, cur, nxt))
			return -1;
		if (walk_push(w, h, nxt))
			return -1;
		if (hex_same_quad(nxt, start))
			return 1;
		int k = hex_adj_face_hexes(a, nxt, hs, 4);
		if (k != 2)
			return 0; /* boundary (or non-manifold: the column ends there) */
		h = hs[0] == h ? hs[1] : hs[0];
		memcpy(cur, nxt, sizeof cur);
	}
}

int hex_column_find(const struct hex_mesh *m, const struct hex_adj *a, const int32_t q[4],
                    struct hex_column *c, struct hex_err *err)
{
	memset(c, 0, sizeof *c);
	for (int i = 0; i < 4; i++)
		if (q[i] < 0 || (size_t)q[i] >= m->nnodes)
			return hex_err_set(err, HEX_EARG, "quad node id %ld out of range", (long)q[i] + 1);
	int32_t hs[4];
	int k = hex_adj_face_hexes(a, q, hs, 4);
	if (k == 0)
		return hex_err_set(err, HEX_EARG, "nodes %ld,%ld,%ld,%ld are not a quad of the mesh",
		                   (long)q[0] + 1, (long)q[1] + 1, (long)q[2] + 1, (long)q[3] + 1);
	if (k > 2)
		return hex_err_set(err, HEX_EDATA, "quad %ld,%ld,%ld,%ld is non-manifold (%d hexes)",
		                   (long)q[0] + 1, (long)q[1] + 1, (long)q[2] + 1, (long)q[3] + 1, k);
	/* Accept the quad's nodes in cyclic order only. */
	int32_t hl[4];
	for (int i = 0; i < 4; i++)
		hl[i] = q[i];
	int f = hex_local_face(m->hex + 8 * (size_t)hs[0], hl);
	const int32_t *hn = m->hex + 8 * (size_t)hs[0];
	for (int i = 0; i < 4; i++) {
		int32_t x = q[i], y = q[(i + 1) % 4];
		if (hex_local_edge(hn, x, y) < 0 || f < 0)
			return hex_err_set(err, HEX_EARG, "quad %ld,%ld,%ld,%ld: nodes are not in cyclic order",
			                   (long)q[0] + 1, (long)q[1] + 1, (long)q[2] + 1, (long)q[3] + 1);
	}
	struct walk fw = {0}, bw = {0};
	struct hexi_kmap seen = {0};
	int rc = HEX_OK, selfx = 0;
	int ring = walk_column(a, q, hs[0], &fw, &seen, &selfx);
	if (ring < 0)
		goto nomem;
	if (!ring && k == 2 && !selfx && walk_column(a, q, hs[1], &bw, &seen, &selfx) < 0)
		goto nomem;
	c->ring = ring == 1;
	c->self_intersecting = selfx;
	c->nhexes = fw.n + bw.n;
	c->nsections = c->ring ? c->nhexes : c->nhexes + 1;
	c->hexes = malloc((c->nhexes + 1) * sizeof *c->hexes);
	c->quad = malloc(4 * (c->nsections + 1) * sizeof *c->quad);
	if (!c->hexes || !c->quad)
		goto nomem;
	/* Order: backward sections reversed, the start quad, forward sections. */
	size_t s = 0;
	for (size_t i = bw.n; i-- > 0;) {
		memcpy(c->quad + 4 * s++, bw.quad + 4 * i, 4 * sizeof(int32_t));
		c->hexes[bw.n - 1 - i] = bw.hex[i];
	}
	memcpy(c->quad + 4 * s++, q, 4 * sizeof(int32_t));
	for (size_t i = 0; i < fw.n; i++) {
		c->hexes[bw.n + i] = fw.hex[i];
		if (!(c->ring && i + 1 == fw.n))
			memcpy(c->quad + 4 * s++, fw.quad + 4 * i, 4 * sizeof(int32_t));
	}
	/* Self-touching: a node in two sections. */
	struct hexi_kmap nodes = {0};
	for (size_t i = 0; i < 4 * c->nsections && !c->self_touching; i++) {
		int added;
		if (!hexi_kmap_put(&nodes, (uint64_t)c->quad[i], 0, &added)) {
			hexi_kmap_free(&nodes);
			goto nomem;
		}
		if (!added)
			c->self_touching = 1;
	}
	hexi_kmap_free(&nodes);
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory finding a column");
	hex_column_free(c);
done:
	free(fw.hex);
	free(fw.quad);
	free(bw.hex);
	free(bw.quad);
	hexi_kmap_free(&seen);
	return rc;
}

void hex_column_free(struct hex_column *c)
{
	free(c->hexes);
	free(c->quad);
	memset(c, 0, sizeof *c);
}
