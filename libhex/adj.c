/* Node-to-hex adjacency (CSR) and the local queries built on it. */
#include <stdlib.h>
#include <string.h>

#include "alloc_impl.h"
#include "hex.h"
#include "core_impl.h"

int hex_adj_build(struct hex_adj *a, const struct hex_mesh *m, struct hex_err *err)
{
	memset(a, 0, sizeof *a);
	a->nnodes = m->nnodes, a->nhexes = m->nhexes, a->hex = m->hex;
	if (m->nhexes > (size_t)INT32_MAX / 8)
		return hex_err_set(err, HEX_EDATA, "mesh too large (%zu hexes)", m->nhexes);
	/* Both from the big allocator: the offsets are filled whole, the list in node order from
	 * hex order (scattered writes, cheaper on huge pages: fewer faults and TLB misses). */
	a->off = hexi_big_calloc_whole(m->nnodes + 1, sizeof *a->off);
	a->list = hexi_big_alloc((8 * m->nhexes + 1) * sizeof *a->list);
	if (!a->off || !a->list) {
		hex_adj_free(a);
		return hex_err_set(err, HEX_ENOMEM, "out of memory building node-to-hex adjacency");
	}
	/* The same arrays by node ranges on threads where that is the faster (ids are in range, as
	 * for the serial sort: the callers checked them; one out of range is an error there). */
	size_t bad = 0;
	int rc = hexi_node_lists(m, 0, a->off, a->list, &bad);
	if (rc > 0) {
		hex_adj_free(a);
		return hex_err_set(err, HEX_EDATA, "hex %zu: node id %ld out of range 1..%zu", bad / 8 + 1,
		                   (long)m->hex[bad] + 1, m->nnodes);
	}
	if (rc == 0)
		return HEX_OK;
	/* Per hex, the corners repeating an earlier corner (0 for a valid hex). */
	uint8_t *rep = hexi_big_alloc(m->nhexes + 1);
	if (!rep) {
		hexi_big_free(rep);
		hex_adj_free(a);
		return hex_err_set(err, HEX_ENOMEM, "out of memory building node-to-hex adjacency");
	}
	/* Counting sort: count into off[n], prefix sum to the end of each node's list, then fill
	 * backwards (hexes in decreasing order), which leaves off[n] at the start of the list and
	 * every list ascending.  A node repeated inside one hex is listed once. */
	const int32_t *hx = m->hex;
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *hn = hx + 8 * h;
		unsigned r = hexi_corner_repeats(hn);
		rep[h] = (uint8_t)r;
		for (int k = 0; k < 8; k++)
			a->off[hn[k]] += !((r >> k) & 1);
	}
	for (size_t n = 1; n < m->nnodes; n++)
		a->off[n] += a->off[n - 1];
	a->off[m->nnodes] = m->nnodes ? a->off[m->nnodes - 1] : 0;
	for (size_t h = m->nhexes; h-- > 0;) {
		const int32_t *hn = hx + 8 * h;
		if (!rep[h]) {
			for (int k = 0; k < 8; k++)
				a->list[--a->off[hn[k]]] = (int32_t)h;
			continue;
		}
		for (int k = 0; k < 8; k++)
			if (!((rep[h] >> k) & 1))
				a->list[--a->off[hn[k]]] = (int32_t)h;
	}
	hexi_big_free(rep);
	return HEX_OK;
}

void hex_adj_free(struct hex_adj *a)
{
	hexi_big_free(a->off);
	hexi_big_free(a->list);
	a->off = a->list = NULL;
}

int hex_adj_edge_hexes(const struct hex_adj *a, int32_t n0, int32_t n1, int32_t *out, int max)
{
	/* Merge-intersect two ascending lists. */
	const int32_t *p = a->list + a->off[n0], *pe = a->list + a->off[n0 + 1];
	const int32_t *q = a->list + a->off[n1], *qe = a->list + a->off[n1 + 1];
	int n = 0;
	while (p < pe && q < qe) {
		if (*p < *q)
			p++;
		else if (*q < *p)
			q++;
		else {
			if (hex_local_edge(a->hex + 8 * (size_t)*p, n0, n1) >= 0) {
				if (n < max)
					out[n] = *p;
				n++;
			}
			p++, q++;
		}
	}
	return n;
}

int hex_adj_face_hexes(const struct hex_adj *a, const int32_t q[4], int32_t *out, int max)
{
	const int32_t *p = a->list + a->off[q[0]], *pe = a->list + a->off[q[0] + 1];
	int n = 0;
	for (; p < pe; p++)
		if (hex_local_face(a->hex + 8 * (size_t)*p, q) >= 0) {
			if (n < max)
				out[n] = *p;
			n++;
		}
	return n;
}

int32_t hex_adj_neighbor(const struct hex_adj *a, int32_t h, int f)
{
	const int32_t *hn = a->hex + 8 * (size_t)h;
	int32_t q[4], got[3];
	for (int i = 0; i < 4; i++)
		q[i] = hn[hex_face_nodes[f][i]];
	int n = hex_adj_face_hexes(a, q, got, 3);
	if (n == 1)
		return -1;
	if (n != 2)
		return -2;
	return got[0] == h ? got[1] : got[0];
}

int hex_local_node(const int32_t *hn, int32_t n)
{
	for (int i = 0; i < 8; i++)
		if (hn[i] == n)
			return i;
	return -1;
}

int hex_local_edge(const int32_t *hn, int32_t a, int32_t b)
{
	for (int e = 0; e < 12; e++) {
		int32_t x = hn[hex_edge_nodes[e][0]], y = hn[hex_edge_nodes[e][1]];
		if ((x == a && y == b) || (x == b && y == a))
			return e;
	}
	return -1;
}

/* The first face f whose corners equal q's nodes in 4 (corner, q node) pairs.  Each corner's
 * matches are counted once (eq), so a face's count is the sum of its corners' (the same sum as
 * comparing all 16 pairs); no face reaches 4 when all 8 corners together do not, which is
 * most hexes a lookup tries. */
int hex_local_face(const int32_t *hn, const int32_t q[4])
{
	int eq[8], total = 0;
	for (int i = 0; i < 8; i++) {
		eq[i] = (hn[i] == q[0]) + (hn[i] == q[1]) + (hn[i] == q[2]) + (hn[i] == q[3]);
		total += eq[i];
	}
	if (total < 4)
		return -1;
	for (int f = 0; f < 6; f++) {
		const int *c = hex_face_nodes[f];
		if (eq[c[0]] + eq[c[1]] + eq[c[2]] + eq[c[3]] == 4)
			return f;
	}
	return -1;
}
