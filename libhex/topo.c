/* Derived topology (unique edges and faces), validation and edge valence counting.
 * Everything is built from the node-to-hex adjacency with node-local work, so cost is linear
 * in the mesh and the edge and face numbering is deterministic. */
#include <math.h>
#include <pthread.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "alloc_impl.h"
#include "core_impl.h"

/* Local edge joining corners i and j, -1 when they are not an edge. */
static int8_t corner_edge[8][8];
/* The two local faces containing each local edge. */
static int8_t edge_faces[12][2];
/* The 3 corners joined to each corner by an edge, and those edges. */
static int8_t corner_nb[8][3], corner_nb_edge[8][3];
/* Corner bitmask of each local face; the face on which two corners are diagonal (-1 if
 * none) and the other two corners of that face. */
static uint8_t face_mask[6];
static int8_t diag_face[8][8], diag_other[8][8][2];
/* For the edge from corner l to its j-th neighbour o, and each of the edge's 2 faces: the
 * face's corner next to l other than o, and the one next to o other than l.  With the edge's
 * end nodes these name the face the same way from every hex that has it. */
static int8_t edge_face_cd[8][3][2][2];

static void build_tables(void)
{
	memset(corner_edge, -1, sizeof corner_edge);
	int nnb[8] = {0};
	memset(diag_face, -1, sizeof diag_face);
	for (int f = 0; f < 6; f++) {
		for (int c = 0; c < 4; c++) {
			int a = hex_face_nodes[f][c], b = hex_face_nodes[f][(c + 2) % 4];
			diag_face[a][b] = (int8_t)f;
			diag_other[a][b][0] = (int8_t)hex_face_nodes[f][(c + 1) % 4];
			diag_other[a][b][1] = (int8_t)hex_face_nodes[f][(c + 3) % 4];
		}
		face_mask[f] = 0;
		for (int c = 0; c < 4; c++)
			face_mask[f] |= (uint8_t)(1u << hex_face_nodes[f][c]);
	}
	for (int e = 0; e < 12; e++) {
		for (int s = 0; s < 2; s++) {
			int c = hex_edge_nodes[e][s];
			corner_nb[c][nnb[c]] = (int8_t)hex_edge_nodes[e][1 - s];
			corner_nb_edge[c][nnb[c]++] = (int8_t)e;
		}
		int i = hex_edge_nodes[e][0], j = hex_edge_nodes[e][1];
		corner_edge[i][j] = corner_edge[j][i] = (int8_t)e;
		int k = 0;
		for (int f = 0; f < 6; f++) {
			int hit = 0;
			for (int c = 0; c < 4; c++)
				hit += hex_face_nodes[f][c] == i || hex_face_nodes[f][c] == j;
			if (hit == 2)
				edge_faces[e][k++] = (int8_t)f;
		}
	}
	for (int l = 0; l < 8; l++)
		for (int j = 0; j < 3; j++) {
			int o = corner_nb[l][j], e = corner_nb_edge[l][j];
			for (int k = 0; k < 2; k++) {
				const int *fc = hex_face_nodes[edge_faces[e][k]];
				for (int i = 0; i < 4; i++) {
					int prev = fc[(i + 3) % 4], next = fc[(i + 1) % 4];
					if (fc[i] == l)
						edge_face_cd[l][j][k][0] = (int8_t)(prev == o ? next : prev);
					if (fc[i] == o)
						edge_face_cd[l][j][k][1] = (int8_t)(prev == l ? next : prev);
				}
			}
		}
}

/* Built once, whichever thread calls first: libhex may be called from several threads. */
static pthread_once_t tables_once = PTHREAD_ONCE_INIT;
static void init_tables(void) { pthread_once(&tables_once, build_tables); }

/* ---------------------------------------------------------------- geometry checks */

static void corner_dets(const double p[24], double det[8])
{
	static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
	                             {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
	for (int k = 0; k < 8; k++) {
		double u[3], v[3], w[3];
		for (int c = 0; c < 3; c++) {
			u[c] = p[3 * nb[k][0] + c] - p[3 * k + c];
			v[c] = p[3 * nb[k][1] + c] - p[3 * k + c];
			w[c] = p[3 * nb[k][2] + c] - p[3 * k + c];
		}
		det[k] = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
		         u[2] * (v[0] * w[1] - v[1] * w[0]);
	}
}

void hex_corners(const struct hex_mesh *m, int32_t h, double p[24])
{
	for (int k = 0; k < 8; k++)
		memcpy(p + 3 * k, m->xyz + 3 * (size_t)m->hex[8 * (size_t)h + k], 3 * sizeof(double));
}

int hex_corner_orientation(const double p[24])
{
	double d[8];
	corner_dets(p, d);
	int pos = 0, neg = 0;
	for (int k = 0; k < 8; k++)
		pos += d[k] > 0, neg += d[k] < 0;
	return pos == 8 ? 1 : neg == 8 ? -1 : 0;
}

int hex_orientation(const struct hex_mesh *m, int32_t h)
{
	double p[24];
	hex_corners(m, h, p);
	return hex_corner_orientation(p);
}

size_t hex_mesh_fix_orientation(struct hex_mesh *m)
{
	size_t fixed = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (hex_orientation(m, (int32_t)h) < 0) {
			int32_t *n = m->hex + 8 * h, t[4];
			memcpy(t, n, sizeof t);
			memcpy(n, n + 4, sizeof t);
			memcpy(n + 4, t, sizeof t);
			fixed++;
		}
	return fixed;
}

/* First hex in [b, e) with an id out of range or a repeated node, per chunk. */
struct basic_ctx {
	const struct hex_mesh *m;
	size_t *first; /* one per chunk; SIZE_MAX when none */
};

static int hex_basic_bad(const struct hex_mesh *m, size_t h)
{
	int32_t v[16];
	memcpy(v, m->hex + 8 * h, 8 * sizeof *v);
	memcpy(v + 8, v, 8 * sizeof *v);
	int bad = 0;
	/* Straight-line lane-wise tests (the compiler vectorises them): ids in range, and every
	 * corner differs from the corners 1 to 4 places further round, which covers all pairs. */
	for (int i = 0; i < 8; i++)
		bad |= (size_t)(uint32_t)v[i] >= m->nnodes;
	for (int r = 1; r <= 4; r++)
		for (int i = 0; i < 8; i++)
			bad |= v[i] == v[i + r];
	return bad;
}

static void basic_range(void *vc, size_t b, size_t e, size_t chunk)
{
	struct basic_ctx *c = vc;
	c->first[chunk] = SIZE_MAX;
	for (size_t h = b; h < e; h++)
		if (hex_basic_bad(c->m, h)) {
			c->first[chunk] = h;
			return;
		}
}

int hex_mesh_check_basic(const struct hex_mesh *m, const char *name, struct hex_err *err)
{
	for (size_t n = 0; n < m->nnodes; n++)
		if (!isfinite(m->xyz[3 * n]) || !isfinite(m->xyz[3 * n + 1]) || !isfinite(m->xyz[3 * n + 2]))
			return hex_err_set(err, HEX_EDATA, "%s: node %zu has a non-finite coordinate", name, n + 1);
	/* The scan runs on all cores; the message names the first offender in hex order. */
	size_t nch = hexi_nchunks(m->nhexes), first = SIZE_MAX;
	size_t *part = malloc((nch + 1) * sizeof *part);
	if (part) {
		struct basic_ctx c = {m, part};
		hexi_parallel_for(m->nhexes, basic_range, &c);
		for (size_t i = 0; i < nch && first == SIZE_MAX; i++)
			first = part[i];
		free(part);
	} else {
		for (size_t h = 0; h < m->nhexes && first == SIZE_MAX; h++)
			if (hex_basic_bad(m, h))
				first = h;
	}
	if (first == SIZE_MAX)
		return HEX_OK;
	const int32_t *hn = m->hex + 8 * first;
	for (int k = 0; k < 8; k++) {
		if (hn[k] < 0 || (size_t)hn[k] >= m->nnodes)
			return hex_err_set(err, HEX_EDATA, "%s: hex %zu: node id %ld out of range 1..%zu", name,
			                   first + 1, (long)hn[k] + 1, m->nnodes);
		for (int j = 0; j < k; j++)
			if (hn[j] == hn[k])
				return hex_err_set(err, HEX_EDATA, "%s: hex %zu: node %ld appears twice", name, first + 1,
				                   (long)hn[k] + 1);
	}
	return HEX_OK;
}

/* ---------------------------------------------------------------- faces */

/* 1 when nodes q0..q3 (q0 and q2 diagonal) are the corners of some face of hex g, which
 * contains q0 and q2. */
static int is_face_of(const int32_t *g, int32_t q0, int32_t q1, int32_t q2, int32_t q3)
{
	int l0 = hex_local_node(g, q0), l2 = hex_local_node(g, q2);
	if (l0 < 0 || l2 < 0 || diag_face[l0][l2] < 0)
		return 0;
	int32_t a = g[diag_other[l0][l2][0]], b = g[diag_other[l0][l2][1]];
	return (a == q1 && b == q3) || (a == q3 && b == q1);
}

/* Hexes containing local face f of hex h: intersect the lists of two diagonal corners, then
 * check that the hex has all 4 corners as one of its faces.  Returns the count; out gets up
 * to max.  Needs init_tables(). */
static int face_hexes(const struct hex_adj *a, int32_t h, int f, int32_t *out, int max)
{
	const int32_t *hn = a->hex + 8 * (size_t)h;
	int32_t q0 = hn[hex_face_nodes[f][0]], q1 = hn[hex_face_nodes[f][1]];
	int32_t q2 = hn[hex_face_nodes[f][2]], q3 = hn[hex_face_nodes[f][3]];
	const int32_t *p = a->list + a->off[q0], *pe = a->list + a->off[q0 + 1];
	const int32_t *q = a->list + a->off[q2], *qe = a->list + a->off[q2 + 1];
	int n = 0;
	while (p < pe && q < qe) {
		int32_t x = *p, y = *q;
		if (x == y && (x == h || is_face_of(a->hex + 8 * (size_t)x, q0, q1, q2, q3))) {
			if (n < max)
				out[n] = x;
			n++;
		}
		/* Branch-free steps: the lists are short and the comparisons unpredictable. */
		p += x <= y;
		q += y <= x;
	}
	return n;
}

/* Bit f of bits[h] set when local face f of hex h is on the boundary (one hex); bit 6 set
 * when some face of h is non-manifold (more than two hexes). */
struct facebits_ctx {
	const struct hex_adj *a;
	uint8_t *bits;
};

static void facebits_range(void *vc, size_t b, size_t e, size_t chunk)
{
	(void)chunk;
	struct facebits_ctx *c = vc;
	for (size_t h = b; h < e; h++) {
		uint8_t bits = 0;
		for (int f = 0; f < 6; f++) {
			int32_t tmp[3];
			int n = face_hexes(c->a, (int32_t)h, f, tmp, 3);
			if (n == 1)
				bits |= (uint8_t)(1u << f);
			else if (n > 2)
				bits |= 64u;
		}
		c->bits[h] = bits;
	}
}

static uint8_t *boundary_face_bits(const struct hex_adj *a)
{
	uint8_t *bits = malloc(a->nhexes ? a->nhexes : 1);
	if (!bits)
		return NULL;
	struct facebits_ctx c = {a, bits};
	hexi_parallel_for(a->nhexes, facebits_range, &c);
	return bits;
}

/* ---------------------------------------------------------------- edges, node-local */

/* Edges (n, b) with b > n: from every hex around n, the 3 edge-neighbours of n.  For each
 * distinct b: hexes around the edge and boundary faces around it. */
struct nbr {
	int32_t b;
	int32_t nhex;
	int32_t nbnd;  /* boundary faces containing the edge */
	int32_t inmask; /* some hex around the edge is in the mask */
};

/* Fills out (capacity cap) with the distinct higher neighbours of node n, ascending; returns
 * the count or -1 when cap is too small.  Needs init_tables(). */
static int node_edges(const struct hex_adj *a, const uint8_t *bits, const uint8_t *mask, int32_t n,
                      struct nbr *out, int cap)
{
	int k = 0;
	for (int32_t i = a->off[n]; i < a->off[n + 1]; i++) {
		int32_t h = a->list[i];
		const int32_t *hn = a->hex + 8 * (size_t)h;
		int l = hex_local_node(hn, n);
		for (int j = 0; j < 3; j++) {
			int32_t b = hn[corner_nb[l][j]];
			if (b <= n)
				continue;
			if (k == cap)
				return -1;
			int e = corner_nb_edge[l][j];
			struct nbr x = {b, 1,
			                bits ? ((bits[h] >> edge_faces[e][0]) & 1) + ((bits[h] >> edge_faces[e][1]) & 1) : 0,
			                mask ? mask[h] != 0 : 1};
			/* Insertion sort by b, merging equal neighbours: lists are short (12 for a
			 * regular interior node). */
			int at = k;
			while (at > 0 && out[at - 1].b > b)
				at--;
			if (at > 0 && out[at - 1].b == b) {
				out[at - 1].nhex++;
				out[at - 1].nbnd += x.nbnd;
				out[at - 1].inmask |= x.inmask;
				continue;
			}
			memmove(out + at + 1, out + at, (size_t)(k - at) * sizeof *out);
			out[at] = x;
			k++;
		}
	}
	return k;
}

static int node_cap(const struct hex_adj *a, int32_t n) { return 3 * (a->off[n + 1] - a->off[n]) + 1; }

/* Node n's incidences of its higher edges (b > n), one per hex at the edge, unsorted: the
 * edge's far node b, the edge's two faces in that hex (each packed from the nodes next to n
 * and to b) and whether the hex is in the mask.  Needs init_tables(). */
struct incidences {
	int cap;
	int32_t *b;
	uint64_t *key; /* 2 per incidence */
	uint8_t *inmask, *done;
};

static int incidences_reserve(struct incidences *x, int need)
{
	if (need <= x->cap)
		return 0;
	int32_t *b = realloc(x->b, (size_t)need * sizeof *b);
	if (b)
		x->b = b;
	uint64_t *key = realloc(x->key, 2 * (size_t)need * sizeof *key);
	if (key)
		x->key = key;
	uint8_t *m = realloc(x->inmask, 2 * (size_t)need);
	if (m)
		x->inmask = m, x->done = m + need;
	if (!b || !key || !m)
		return -1;
	x->cap = need;
	return 0;
}

struct valence_ctx {
	const struct hex_adj *a;
	const int32_t *codes; /* when not NULL, a->off indexes these corner codes (a->list unused) */
	const uint8_t *mask;
	struct hex_valence *part; /* one per chunk */
	int failed;
	size_t *strict;           /* when not NULL, per chunk: edges hex_topo_build flags
	                             HEX_NONMANIFOLD (also faces - hexes != 0 or 1 as expected) */
	uint8_t *over;            /* when not NULL, per chunk: 1 when a face key is seen more than
	                             twice at an edge, that is some face has more than two hexes */
	const int32_t *off;       /* node n's entries: off[n - olo] .. off[n - olo + 1] (a->off and 0,
	                             or a window's own lists, count_window) */
	size_t olo;
};

static inline const int32_t *node_off(const struct valence_ctx *c, size_t n) { return c->off + (n - c->olo); }

/* Node n's i-th hex in a (its corner in *l): from the corner code (8 * hex + corner) when the
 * lists are corner_lists', else searched in the hex. */
static inline int32_t node_corner(const struct hex_adj *a, const int32_t *codes, int32_t i, int32_t n, int *l)
{
	if (codes) {
		*l = codes[i] & 7;
		return codes[i] >> 3;
	}
	int32_t h = a->list[i];
	*l = hex_local_node(a->hex + 8 * (size_t)h, n);
	return h;
}

/* The same from a corner list (8 * hex + the node's first corner in it, corner_lists): no
 * search for the node's corner in each hex. */
static int node_edge_incidences(const struct valence_ctx *c, int32_t n, struct incidences *x)
{
	const struct hex_adj *a = c->a;
	const int32_t *codes = c->codes, *o = node_off(c, (size_t)n);
	const uint8_t *mask = c->mask;
	int k = 0;
	for (int32_t i = o[0]; i < o[1]; i++) {
		int l;
		int32_t h = node_corner(a, codes, i, n, &l);
		const int32_t *hn = a->hex + 8 * (size_t)h;
		uint8_t in = mask ? mask[h] != 0 : 1;
		for (int j = 0; j < 3; j++) {
			int32_t b = hn[corner_nb[l][j]];
			if (b <= n)
				continue;
			const int8_t *cd = &edge_face_cd[l][j][0][0];
			x->b[k] = b;
			x->key[2 * k] = (uint64_t)(uint32_t)hn[cd[0]] << 32 | (uint32_t)hn[cd[1]];
			x->key[2 * k + 1] = (uint64_t)(uint32_t)hn[cd[2]] << 32 | (uint32_t)hn[cd[3]];
			x->inmask[k] = in;
			k++;
		}
	}
	return k;
}


/* One edge's counts from its hexes' 2 nh face keys (reordered): the 2 face keys of each hex,
 * sorted: faces are the distinct keys, boundary faces those seen once. */
static inline void tally_edge(struct valence_ctx *c, struct hex_valence *v, size_t chunk, uint64_t *keys, int nh)
{
	int nk = 2 * nh;
	for (int p = 1; p < nk; p++) {
		uint64_t key = keys[p];
		int at = p;
		for (; at > 0 && keys[at - 1] > key; at--)
			keys[at] = keys[at - 1];
		keys[at] = key;
	}
	int faces = 0, nb = 0;
	for (int p = 0; p < nk;) {
		int q = p + 1;
		while (q < nk && keys[q] == keys[p])
			q++;
		faces++;
		nb += q - p == 1;
		if (q - p > 2 && c->over)
			c->over[chunk] = 1;
		p = q;
	}
	if (c->strict && ((nb != 0 && nb != 2) || faces - nh != (nb ? 1 : 0)))
		c->strict[chunk]++;
	int bin = faces < HEX_VALENCE_MAX ? faces : HEX_VALENCE_MAX - 1;
	if (nb == 0) {
		v->interior[bin]++;
		v->interior_edges++;
	} else {
		v->boundary[bin]++;
		v->boundary_edges++;
		if (nb != 2)
			v->nonmanifold++;
	}
}

/* A node of at most DIRECT_HEXES hexes: the keys are written straight into their edge's slot
 * (the edges found in a short list of the distinct far nodes), with no incidence list to group
 * afterwards.  -1, nothing counted, when an edge has more incidences than a slot holds (only
 * hexes with repeated corners give an edge more incidences than the node has hexes). */
#define DIRECT_HEXES 16
static int node_direct(struct valence_ctx *c, struct hex_valence *v, size_t chunk, int32_t n)
{
	const struct hex_adj *a = c->a;
	const int32_t *codes = c->codes;
	const uint8_t *mask = c->mask;
	int32_t far[3 * DIRECT_HEXES];
	int cnt[3 * DIRECT_HEXES];
	uint8_t in[3 * DIRECT_HEXES];
	uint64_t keys[3 * DIRECT_HEXES][2 * DIRECT_HEXES];
	int nd = 0;
	const int32_t *o = node_off(c, (size_t)n);
	for (int32_t i = o[0]; i < o[1]; i++) {
		int l;
		int32_t h = node_corner(a, codes, i, n, &l);
		const int32_t *hn = a->hex + 8 * (size_t)h;
		uint8_t im = mask ? mask[h] != 0 : 1;
		for (int j = 0; j < 3; j++) {
			int32_t b = hn[corner_nb[l][j]];
			if (b <= n)
				continue;
			int g = 0;
			while (g < nd && far[g] != b)
				g++;
			if (g == nd)
				far[nd] = b, cnt[nd] = 0, in[nd] = 0, nd++;
			if (cnt[g] == DIRECT_HEXES)
				return -1; /* hexes repeating b: more incidences than hexes at n */
			const int8_t *cd = &edge_face_cd[l][j][0][0];
			uint64_t *w = &keys[g][2 * cnt[g]++];
			w[0] = (uint64_t)(uint32_t)hn[cd[0]] << 32 | (uint32_t)hn[cd[1]];
			w[1] = (uint64_t)(uint32_t)hn[cd[2]] << 32 | (uint32_t)hn[cd[3]];
			in[g] |= im;
		}
	}
	for (int g = 0; g < nd; g++)
		if (in[g])
			tally_edge(c, v, chunk, keys[g], cnt[g]);
	return 0;
}

/* Edge valences are node-local: the faces at an edge belong to the hexes at the edge, so the
 * faces (distinct keys) and boundary faces (keys seen once) are counted from the edge's own
 * incidences, with no whole-mesh face search.  The counts do not depend on the order the
 * edges are met in, so a node's incidences are grouped by edge without sorting them. */
static void valence_range(void *vc, size_t b, size_t e, size_t chunk)
{
	struct valence_ctx *c = vc;
	struct hex_valence *v = &c->part[chunk];
	memset(v, 0, sizeof *v);
	struct incidences x = {0, NULL, NULL, NULL, NULL};
	uint64_t *keys = NULL;
	for (size_t n = b; n < e; n++) {
		const int32_t *o = node_off(c, n);
		if (o[1] - o[0] <= DIRECT_HEXES && node_direct(c, v, chunk, (int32_t)n) == 0)
			continue;
		int need = 3 * (o[1] - o[0]) + 1;
		if (need > x.cap) {
			uint64_t *q = realloc(keys, 2 * (size_t)need * sizeof *q);
			if (q)
				keys = q;
			if (!q || incidences_reserve(&x, need)) {
				c->failed = 1;
				break;
			}
		}
		int k = node_edge_incidences(c, (int32_t)n, &x);
		memset(x.done, 0, (size_t)k);
		for (int i = 0; i < k; i++) {
			if (x.done[i])
				continue;
			/* The edge (n, x.b[i]): its incidences are at i and after. */
			int32_t far = x.b[i];
			int nk = 0, nh = 0, inmask = 0;
			for (int y = i; y < k; y++)
				if (x.b[y] == far) {
					x.done[y] = 1;
					inmask |= x.inmask[y];
					keys[nk++] = x.key[2 * y];
					keys[nk++] = x.key[2 * y + 1];
					nh++;
				}
			if (!inmask)
				continue;
			tally_edge(c, v, chunk, keys, nh);
		}
	}
	free(x.b), free(x.key), free(x.inmask);
	free(keys);
}

/* ---- node lists on threads: the counting sort of hex_adj_build and corner_lists split by
 * node range, each range's offsets and entries counted, summed and filled by one thread from
 * the blocks of hexes whose id range meets it (a first pass over the blocks finds their id
 * ranges, the first id out of range and the blocks with repeated corners), so the arrays are
 * exactly the serial sort's whatever the threads and ranges.  hexi_node_lists: the whole
 * arrays, one range per thread (hex_adj_build); count_windows: the valence count in windows of
 * nodes, each window's corner lists sorted into a buffer of its thread and counted there. */
#define LIST_BLOCK 1024 /* hexes per block of the id ranges */
#define LIST_TASK 64    /* blocks per task of the block pass */
#define LIST_MIN_HEXES 32768

struct lists_buf {
	int32_t *off, *codes;
	size_t cap;
	int busy;
};

struct lists_ctx {
	const int32_t *hx;
	size_t nhexes, nblocks, block;
	uint32_t nn;
	int codes;             /* entries 8 * hex + corner (corner_lists) or hex ids (hex_adj_build) */
	uint32_t *bmin, *bmax; /* per block: least and greatest id (as unsigned: a negative id is large) */
	uint8_t *brep;         /* per block: some hex repeats a corner */
	size_t *bbad;          /* per block: first corner (8 * hex + k) out of range, or SIZE_MAX */
	uint32_t *plo;         /* nparts + 1 node bounds */
	int32_t *off, *list;
	int32_t *ptotal, *pbase;
	/* count_windows */
	const struct valence_ctx *vc;
	size_t wchunks; /* HEXI_CHUNK node chunks per window */
	pthread_mutex_t lock;
	struct lists_buf *buf; /* one per thread */
	int nbuf, failed;
};

/* The blocks' id ranges (8 lanes of constant count: vectorised, one instruction each for the
 * minima and maxima on AVX2, HEXI_AVX2_CLONES; as region.c's blocks), first ids out of range
 * and repeated corners.  Static and hexi_-named as region.c's cloned function. */
HEXI_AVX2_CLONES static void hexi_lists_blocks(void *vc, size_t t, size_t te, size_t chunk)
{
	(void)te, (void)chunk;
	struct lists_ctx *c = vc;
	size_t b0 = t * LIST_TASK, b1 = b0 + LIST_TASK < c->nblocks ? b0 + LIST_TASK : c->nblocks;
	for (size_t b = b0; b < b1; b++) {
		size_t h0 = b * c->block, h1 = h0 + c->block < c->nhexes ? h0 + c->block : c->nhexes;
		const uint32_t *u = (const uint32_t *)(const void *)(c->hx + 8 * h0);
		uint32_t lo[8], hi[8];
		for (int k = 0; k < 8; k++)
			lo[k] = UINT32_MAX, hi[k] = 0;
		for (size_t h = 0; h < h1 - h0; h++)
			for (int k = 0; k < 8; k++) {
				lo[k] = u[8 * h + k] < lo[k] ? u[8 * h + k] : lo[k];
				hi[k] = u[8 * h + k] > hi[k] ? u[8 * h + k] : hi[k];
			}
		uint32_t mn = UINT32_MAX, mx = 0;
		for (int k = 0; k < 8; k++) {
			mn = lo[k] < mn ? lo[k] : mn;
			mx = hi[k] > mx ? hi[k] : mx;
		}
		c->bmin[b] = mn, c->bmax[b] = mx;
		c->bbad[b] = SIZE_MAX;
		if (mx >= c->nn) {
			size_t i = 0;
			while (u[i] < c->nn)
				i++;
			c->bbad[b] = 8 * h0 + i;
		}
		/* some corner equal to another (hexi_corner_repeats' lane test, the 8 lanes each hex) */
		unsigned eq = 0;
		for (size_t h = 0; h < h1 - h0; h++)
			for (int d = 1; d <= 4; d++)
				for (int k = 0; k < 8; k++)
					eq |= u[8 * h + k] == u[8 * h + ((k + d) & 7)];
		c->brep[b] = eq != 0;
	}
}

static int block_meets(const struct lists_ctx *c, size_t b, uint32_t lo, uint32_t hi)
{
	return c->bmax[b] >= lo && c->bmin[b] < hi;
}

/* Nodes [lo, hi): cnt[n - lo] += the hexes listing n (at its first corner), as the serial
 * sort's counting pass. */
static void range_count(const struct lists_ctx *c, uint32_t lo, uint32_t hi, int32_t *cnt)
{
	uint32_t span = hi - lo;
	for (size_t b = 0; b < c->nblocks; b++) {
		if (!block_meets(c, b, lo, hi))
			continue;
		size_t h0 = b * c->block, h1 = h0 + c->block < c->nhexes ? h0 + c->block : c->nhexes;
		if (c->bmin[b] >= lo && c->bmax[b] < hi && !c->brep[b]) {
			const int32_t *hn = c->hx + 8 * h0;
			for (size_t i = 0; i < 8 * (h1 - h0); i++)
				cnt[hn[i] - (int32_t)lo]++;
			continue;
		}
		for (size_t h = h0; h < h1; h++) {
			const int32_t *hn = c->hx + 8 * h;
			unsigned r = c->brep[b] ? hexi_corner_repeats(hn) : 0;
			for (int k = 0; k < 8; k++)
				if (!((r >> k) & 1) && (uint32_t)hn[k] - lo < span)
					cnt[hn[k] - (int32_t)lo]++;
		}
	}
}

/* Nodes [lo, hi): pos[n - lo] at the end of n's entries in list, the entries filled from the
 * last hex back (as the serial sort's fill), leaving pos[n - lo] at their start. */
static void range_fill(const struct lists_ctx *c, uint32_t lo, uint32_t hi, int32_t *pos, int32_t *list)
{
	uint32_t span = hi - lo;
	int sh = c->codes ? 3 : 0, dk = c->codes; /* the corner in the code */
	for (size_t b = c->nblocks; b-- > 0;) {
		if (!block_meets(c, b, lo, hi))
			continue;
		size_t h0 = b * c->block, h1 = h0 + c->block < c->nhexes ? h0 + c->block : c->nhexes;
		int inside = c->bmin[b] >= lo && c->bmax[b] < hi;
		for (size_t h = h1; h-- > h0;) {
			const int32_t *hn = c->hx + 8 * h;
			int32_t v = (int32_t)(h << sh);
			unsigned r = c->brep[b] ? hexi_corner_repeats(hn) : 0;
			if (inside && !r) {
				for (int k = 0; k < 8; k++)
					list[--pos[hn[k] - (int32_t)lo]] = v + dk * k;
				continue;
			}
			for (int k = 0; k < 8; k++)
				if (!((r >> k) & 1) && (uint32_t)hn[k] - lo < span)
					list[--pos[hn[k] - (int32_t)lo]] = v + dk * k;
		}
	}
}

/* Part p's counts summed (the whole arrays: one part of off and list per thread). */
static void lists_count(void *vc, size_t p, size_t pe, size_t chunk)
{
	(void)pe, (void)chunk;
	struct lists_ctx *c = vc;
	uint32_t lo = c->plo[p], hi = c->plo[p + 1];
	int32_t *off = c->off + lo;
	range_count(c, lo, hi, off);
	for (uint32_t i = 1; i < hi - lo; i++)
		off[i] += off[i - 1];
	c->ptotal[p] = hi > lo ? off[hi - lo - 1] : 0;
}

static void lists_fill(void *vc, size_t p, size_t pe, size_t chunk)
{
	(void)pe, (void)chunk;
	struct lists_ctx *c = vc;
	uint32_t lo = c->plo[p], hi = c->plo[p + 1];
	int32_t *off = c->off + lo, base = c->pbase[p];
	for (uint32_t i = 0; i < hi - lo; i++)
		off[i] += base;
	range_fill(c, lo, hi, off, c->list);
}

/* The block pass; 0, 1 with *bad (an id out of range), -1 out of memory; c->bmin then owns the
 * per-block arrays and np + 1 part bounds. */
static int lists_begin(struct lists_ctx *c, const struct hex_mesh *m, int codes, size_t block, size_t np, int nt,
                       size_t *bad)
{
	c->hx = m->hex, c->nhexes = m->nhexes, c->block = block, c->nblocks = (m->nhexes + block - 1) / block;
	c->nn = (uint32_t)m->nnodes, c->codes = codes;
	c->bmin = malloc(c->nblocks * (2 * sizeof *c->bmin + sizeof *c->bbad + 1) + (np + 1) * sizeof *c->plo +
	                 2 * np * sizeof *c->ptotal + 1);
	if (!c->bmin)
		return -1;
	c->bmax = c->bmin + c->nblocks;
	c->bbad = (size_t *)(void *)(c->bmax + c->nblocks);
	c->ptotal = (int32_t *)(void *)(c->bbad + c->nblocks);
	c->pbase = c->ptotal + np;
	c->plo = (uint32_t *)(void *)(c->pbase + np);
	c->brep = (uint8_t *)(c->plo + np + 1);
	hexi_parallel_tasks_at((c->nblocks + LIST_TASK - 1) / LIST_TASK, hexi_lists_blocks, c, nt);
	for (size_t b = 0; b < c->nblocks; b++)
		if (c->bbad[b] != SIZE_MAX) {
			*bad = c->bbad[b];
			free(c->bmin);
			return 1;
		}
	return 0;
}

/* Blocks read by np parts of these bounds, against one read of each. */
static int lists_spread(const struct lists_ctx *c, size_t np)
{
	size_t reads = 0;
	for (size_t p = 0; p < np; p++)
		for (size_t b = 0; b < c->nblocks; b++)
			reads += block_meets(c, b, c->plo[p], c->plo[p + 1]);
	return reads > c->nblocks + c->nblocks / 2;
}

static int node_lists_split(const struct hex_mesh *m, int codes, int32_t *off, int32_t *list, size_t *bad,
                            size_t nparts, size_t block, int always, int nt)
{
	if (!nparts || !block || m->nnodes >= (size_t)INT32_MAX || m->nhexes > (size_t)INT32_MAX / 8)
		return -1;
	struct lists_ctx c;
	memset(&c, 0, sizeof c);
	size_t np = nparts;
	int rc = lists_begin(&c, m, codes, block, np, nt, bad);
	if (rc)
		return rc;
	/* equal node ranges, their bounds on 64-byte lines of off (none written by two parts) */
	for (size_t p = 0; p <= np; p++)
		c.plo[p] = (uint32_t)(p == np ? m->nnodes : (m->nnodes * p / np) & ~(size_t)15);
	if (!always && lists_spread(&c, np)) {
		free(c.bmin);
		return -1;
	}
	c.off = off, c.list = list;
	hexi_parallel_tasks_at(np, lists_count, &c, nt);
	int32_t sum = 0;
	for (size_t p = 0; p < np; p++)
		c.pbase[p] = sum, sum += c.ptotal[p];
	hexi_parallel_tasks_at(np, lists_fill, &c, nt);
	off[m->nnodes] = sum;
	free(c.bmin);
	return 0;
}

int hexi_node_lists_split(const struct hex_mesh *m, int codes, int32_t *off, int32_t *list, size_t *bad,
                          size_t nparts, size_t block, int always)
{
	return node_lists_split(m, codes, off, list, bad, nparts, block, always, 0);
}

int hexi_node_lists(const struct hex_mesh *m, int codes, int32_t *off, int32_t *list, size_t *bad)
{
	int nt = hexi_threads();
	if (nt < 2 || m->nhexes < LIST_MIN_HEXES || m->nnodes < 16 * (size_t)nt)
		return -1;
	return node_lists_split(m, codes, off, list, bad, (size_t)nt, LIST_BLOCK, 0, nt);
}

static void valence_range(void *vc, size_t b, size_t e, size_t chunk);

/* Window w of the count: its nodes' corner lists sorted into a buffer of this thread (the
 * serial corner lists' entries for those nodes, offsets from the window's first entry), then
 * valence_range over the window's chunks as on the whole lists: the same partials. */
static void count_window(void *vc, size_t w, size_t we, size_t chunk)
{
	(void)we, (void)chunk;
	struct lists_ctx *c = vc;
	uint32_t lo = c->plo[w], hi = c->plo[w + 1], n = hi - lo;
	pthread_mutex_lock(&c->lock);
	struct lists_buf *wb = c->buf;
	while (wb->busy)
		wb++; /* as many buffers as threads */
	wb->busy = 1;
	pthread_mutex_unlock(&c->lock);
	int failed = 0;
	if (!wb->off)
		wb->off = hexi_big_alloc_whole((c->wchunks * HEXI_CHUNK + 1) * sizeof *wb->off);
	if (!wb->off) {
		failed = 1;
		goto out;
	}
	memset(wb->off, 0, ((size_t)n + 1) * sizeof *wb->off);
	range_count(c, lo, hi, wb->off);
	for (uint32_t i = 1; i < n; i++)
		wb->off[i] += wb->off[i - 1];
	size_t total = n ? (size_t)wb->off[n - 1] : 0;
	wb->off[n] = (int32_t)total;
	if (total > wb->cap) {
		hexi_big_free(wb->codes);
		wb->cap = total + total / 8;
		if (!(wb->codes = hexi_big_alloc(wb->cap * sizeof *wb->codes))) {
			wb->cap = 0;
			failed = 1;
			goto out;
		}
	}
	range_fill(c, lo, hi, wb->off, wb->codes);
	struct valence_ctx v = *c->vc;
	v.codes = wb->codes, v.off = wb->off, v.olo = lo, v.failed = 0;
	for (size_t b = lo; b < hi; b += HEXI_CHUNK)
		valence_range(&v, b, b + HEXI_CHUNK < hi ? b + HEXI_CHUNK : hi, b / HEXI_CHUNK);
	failed = v.failed;
out:
	pthread_mutex_lock(&c->lock);
	wb->busy = 0;
	c->failed |= failed;
	pthread_mutex_unlock(&c->lock);
}

/* The count without an adjacency in windows of nodes on nt >= 2 threads, into v->part: 0; 1
 * with *bad (an id out of range); -1 when the serial corner lists are the better (a small
 * mesh, ids spread so the windows would read much of the mesh more than once); -2 out of
 * memory. */
static int count_windows(const struct hex_mesh *m, struct valence_ctx *v, int nt, size_t *bad)
{
	size_t nch = hexi_nchunks(m->nnodes);
	if (nt < 2 || m->nhexes < LIST_MIN_HEXES || m->nnodes >= (size_t)INT32_MAX || nch < 2)
		return -1;
	/* about two windows per thread, at most 8 chunks (8 x 64K nodes' lists: 16 MB) each */
	size_t wch = nch / (2 * (size_t)nt);
	wch = wch < 1 ? 1 : wch > 8 ? 8 : wch;
	size_t nw = (nch + wch - 1) / wch;
	struct lists_ctx c;
	memset(&c, 0, sizeof c);
	int rc = lists_begin(&c, m, 1, LIST_BLOCK, nw, nt, bad);
	if (rc)
		return rc < 0 ? -2 : 1;
	for (size_t w = 0; w <= nw; w++)
		c.plo[w] = (uint32_t)(w == nw ? m->nnodes : w * wch * HEXI_CHUNK);
	if (lists_spread(&c, nw)) {
		free(c.bmin);
		return -1;
	}
	c.vc = v, c.wchunks = wch, c.nbuf = nt;
	c.buf = calloc((size_t)nt, sizeof *c.buf);
	if (!c.buf || pthread_mutex_init(&c.lock, NULL)) {
		free(c.buf), free(c.bmin);
		return -2;
	}
	hexi_parallel_tasks_at(nw, count_window, &c, nt);
	pthread_mutex_destroy(&c.lock);
	for (int i = 0; i < nt; i++)
		hexi_big_free(c.buf[i].off), hexi_big_free(c.buf[i].codes);
	free(c.buf), free(c.bmin);
	return c.failed ? -2 : 0;
}

/* Each node's corners: off (nnodes + 1) indexes codes (8 * hex + corner), a node repeated in
 * a hex listed at its first corner only (as hex_adj_build lists the hex once).  Ids must be
 * in range.  The counting sort of hex_adj_build, with the corner kept: the valence count then
 * need not search each hex for the node. */
static int corner_lists(const struct hex_mesh *m, int32_t **off_out, int32_t **codes_out, size_t *bad)
{
	int32_t *off = hexi_big_calloc(m->nnodes + 1, sizeof *off);
	int32_t *codes = hexi_big_alloc((8 * m->nhexes + 1) * sizeof *codes);
	if (!off || !codes) {
		hexi_big_free(off), hexi_big_free(codes);
		return -1;
	}
	/* The ids' range is tested here, hex by hex before its counts (one pass over the ids
	 * fewer).  The repeats are found again in the second pass, and only when the first saw
	 * some (no per-hex array: it would add to the peak, which is the mesh and these lists). */
	const int32_t *hx = m->hex;
	uint32_t nn = (uint32_t)(m->nnodes < (size_t)UINT32_MAX ? m->nnodes : UINT32_MAX);
	size_t nrep = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *hn = hx + 8 * h;
		int out = 0;
		for (int k = 0; k < 8; k++)
			out |= (uint32_t)hn[k] >= nn;
		if (out) {
			int k = 0;
			while ((uint32_t)hn[k] < nn)
				k++;
			*bad = 8 * h + (size_t)k;
			hexi_big_free(off), hexi_big_free(codes);
			return 1;
		}
		unsigned r = hexi_corner_repeats(hn);
		nrep += r != 0;
		for (int k = 0; k < 8; k++)
			off[hn[k]] += !((r >> k) & 1);
	}
	for (size_t n = 1; n < m->nnodes; n++)
		off[n] += off[n - 1];
	off[m->nnodes] = m->nnodes ? off[m->nnodes - 1] : 0;
	for (size_t h = m->nhexes; h-- > 0;) {
		const int32_t *hn = hx + 8 * h;
		int32_t c = (int32_t)(8 * h);
		unsigned r = nrep ? hexi_corner_repeats(hn) : 0;
		if (!r) {
			for (int k = 0; k < 8; k++)
				codes[--off[hn[k]]] = c + k;
			continue;
		}
		for (int k = 0; k < 8; k++)
			if (!((r >> k) & 1))
				codes[--off[hn[k]]] = c + k;
	}
	*off_out = off, *codes_out = codes;
	return 0;
}

int hex_valence_count(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *mask,
                      struct hex_valence *v, struct hex_err *err)
{
	return hexi_valence_count_at(m, a, mask, v, err, 0);
}

int hexi_valence_count_at(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *mask,
                          struct hex_valence *v, struct hex_err *err, int nt)
{
	init_tables();
	memset(v, 0, sizeof *v);
	if (nt < 1)
		nt = hexi_threads();
	size_t nch = hexi_nchunks(m->nnodes);
	struct hex_adj own = {m->nnodes, m->nhexes, m->hex, NULL, NULL};
	int32_t *codes = NULL;
	struct valence_ctx c = {a ? a : &own, NULL, mask, calloc(nch + 1, sizeof *c.part), 0, NULL, NULL, NULL, 0};
	if (!c.part)
		return hex_err_set(err, HEX_ENOMEM, "out of memory counting edge valences");
	int counted = 0;
	if (!a) {
		if (m->nhexes > (size_t)INT32_MAX / 8) {
			free(c.part);
			return hex_err_set(err, HEX_EDATA, "mesh too large (%zu hexes)", m->nhexes);
		}
		size_t h = 0;
		/* in windows of nodes on threads where that pays, else the whole corner lists */
		int rc = count_windows(m, &c, nt, &h);
		counted = rc == 0;
		if (rc == -1)
			rc = corner_lists(m, &own.off, &codes, &h);
		if (rc == 1 || rc == -2 || (rc && !counted)) {
			free(c.part);
			if (rc > 0)
				return hex_err_set(err, HEX_EDATA, "hex %zu: node id %ld out of range 1..%zu", h / 8 + 1,
				                   (long)m->hex[h] + 1, m->nnodes);
			return hex_err_set(err, HEX_ENOMEM, "out of memory counting edge valences");
		}
		c.codes = codes;
	}
	if (!counted) {
		c.off = c.a->off;
		hexi_parallel_for_at(m->nnodes, valence_range, &c, nt);
	}
	hexi_big_free(own.off), hexi_big_free(codes);
	for (size_t i = 0; i < nch; i++) {
		for (int k = 0; k < HEX_VALENCE_MAX; k++) {
			v->interior[k] += c.part[i].interior[k];
			v->boundary[k] += c.part[i].boundary[k];
		}
		v->nonmanifold += c.part[i].nonmanifold;
		v->interior_edges += c.part[i].interior_edges;
		v->boundary_edges += c.part[i].boundary_edges;
	}
	free(c.part);
	if (c.failed)
		return hex_err_set(err, HEX_ENOMEM, "out of memory counting edge valences");
	return HEX_OK;
}

int hex_edge_valence(const struct hex_adj *a, int32_t n0, int32_t n1, int *nhex, int *boundary)
{
	init_tables();
	int32_t hs[64];
	int m = hex_adj_edge_hexes(a, n0, n1, hs, 64);
	if (m > 64)
		m = 64;
	int nbnd = 0, nonman = 0;
	for (int i = 0; i < m; i++) {
		const int32_t *hn = a->hex + 8 * (size_t)hs[i];
		int le = hex_local_edge(hn, n0, n1);
		for (int j = 0; j < 2; j++) {
			int32_t tmp[3];
			int k = face_hexes(a, hs[i], edge_faces[le][j], tmp, 3);
			nbnd += k == 1;
			nonman |= k > 2;
		}
	}
	if (nhex)
		*nhex = m;
	if (boundary)
		*boundary = (nonman || (nbnd != 0 && nbnd != 2)) ? 2 : nbnd ? 1 : 0;
	return m + nbnd / 2;
}

/* ---------------------------------------------------------------- whole-mesh topology */

void hex_topo_free(struct hex_topo *t)
{
	free(t->edge);
	free(t->edge_nhex);
	free(t->edge_nface);
	free(t->edge_flag);
	free(t->hex_edge);
	free(t->face);
	free(t->face_hex);
	free(t->face_nhex);
	free(t->hex_face);
	free(t->node_flag);
	memset(t, 0, sizeof *t);
}

int hex_topo_build(struct hex_topo *t, const struct hex_mesh *m, const struct hex_adj *a,
                   struct hex_err *err)
{
	init_tables();
	memset(t, 0, sizeof *t);
	size_t nh = m->nhexes, nn = m->nnodes;
	uint8_t *bits = boundary_face_bits(a);
	int32_t *eoff = calloc(nn + 1, sizeof *eoff);
	t->hex_edge = malloc((12 * nh + 1) * sizeof *t->hex_edge);
	t->hex_face = malloc((6 * nh + 1) * sizeof *t->hex_face);
	t->node_flag = calloc(nn + 1, 1);
	if (!bits || !eoff || !t->hex_edge || !t->hex_face || !t->node_flag)
		goto nomem;
	/* Edges: node-local enumeration, numbered by (lower node, higher node). */
	struct nbr *buf = NULL;
	int cap = 0;
	size_t ne = 0, ecap = 0;
	for (size_t pass = 0; pass < 2; pass++) {
		ne = 0;
		for (size_t n = 0; n < nn; n++) {
			int need = node_cap(a, (int32_t)n);
			if (need > cap) {
				struct nbr *p = realloc(buf, (size_t)need * sizeof *p);
				if (!p) {
					free(buf);
					goto nomem;
				}
				buf = p, cap = need;
			}
			int k = node_edges(a, bits, NULL, (int32_t)n, buf, cap);
			if (pass == 1)
				for (int i = 0; i < k; i++) {
					t->edge[2 * (ne + i)] = (int32_t)n;
					t->edge[2 * (ne + i) + 1] = buf[i].b;
					t->edge_nhex[ne + i] = buf[i].nhex;
					t->edge_flag[ne + i] = buf[i].nbnd ? HEX_BOUNDARY : 0;
					if (buf[i].nbnd != 0 && buf[i].nbnd != 2)
						t->edge_flag[ne + i] |= HEX_NONMANIFOLD;
				}
			else
				eoff[n] = (int32_t)ne;
			ne += (size_t)k;
		}
		if (pass == 0) {
			eoff[nn] = (int32_t)ne;
			ecap = ne;
			t->edge = malloc((2 * ecap + 1) * sizeof *t->edge);
			t->edge_nhex = malloc((ecap + 1) * sizeof *t->edge_nhex);
			t->edge_nface = calloc(ecap + 1, sizeof *t->edge_nface);
			t->edge_flag = calloc(ecap + 1, 1);
			if (!t->edge || !t->edge_nhex || !t->edge_nface || !t->edge_flag) {
				free(buf);
				goto nomem;
			}
		}
	}
	free(buf);
	t->nedges = ne;
	for (size_t h = 0; h < nh; h++)
		for (int e = 0; e < 12; e++) {
			int32_t x = m->hex[8 * h + hex_edge_nodes[e][0]], y = m->hex[8 * h + hex_edge_nodes[e][1]];
			if (x > y) {
				int32_t s = x;
				x = y, y = s;
			}
			int32_t lo = eoff[x], hi = eoff[x + 1] - 1;
			while (lo < hi) { /* binary search among x's edges, sorted by higher node */
				int32_t mid = (lo + hi) / 2;
				if (t->edge[2 * mid + 1] < y)
					lo = mid + 1;
				else
					hi = mid;
			}
			t->hex_edge[12 * h + e] = lo;
		}
	/* Faces: owned by the lowest hex that has them. */
	size_t nf = 0, fcap = 3 * nh + 16;
	t->face = malloc(4 * fcap * sizeof *t->face);
	t->face_hex = malloc(2 * fcap * sizeof *t->face_hex);
	t->face_nhex = malloc(fcap * sizeof *t->face_nhex);
	if (!t->face || !t->face_hex || !t->face_nhex)
		goto nomem;
	for (size_t h = 0; h < nh; h++)
		for (int f = 0; f < 6; f++) {
			int32_t hs[8];
			int k = face_hexes(a, (int32_t)h, f, hs, 8);
			if (k > 8)
				k = 8;
			if (hs[0] == (int32_t)h) {
				if (nf == fcap) {
					fcap *= 2;
					int32_t *p1 = realloc(t->face, 4 * fcap * sizeof *p1);
					if (p1)
						t->face = p1;
					int32_t *p2 = realloc(t->face_hex, 2 * fcap * sizeof *p2);
					if (p2)
						t->face_hex = p2;
					int32_t *p3 = realloc(t->face_nhex, fcap * sizeof *p3);
					if (p3)
						t->face_nhex = p3;
					if (!p1 || !p2 || !p3)
						goto nomem;
				}
				for (int c = 0; c < 4; c++)
					t->face[4 * nf + c] = m->hex[8 * h + hex_face_nodes[f][c]];
				t->face_hex[2 * nf] = (int32_t)h;
				t->face_hex[2 * nf + 1] = k >= 2 ? hs[1] : -1;
				t->face_nhex[nf] = k;
				t->hex_face[6 * h + f] = (int32_t)nf;
				if (k == 1)
					for (int c = 0; c < 4; c++)
						t->node_flag[t->face[4 * nf + c]] |= HEX_BOUNDARY;
				if (k > 2)
					for (int c = 0; c < 4; c++)
						t->node_flag[t->face[4 * nf + c]] |= HEX_NONMANIFOLD;
				/* Every face counts once around each of its 4 edges. */
				static const int fe[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
				for (int c = 0; c < 4; c++) {
					int le = corner_edge[hex_face_nodes[f][fe[c][0]]][hex_face_nodes[f][fe[c][1]]];
					t->edge_nface[t->hex_edge[12 * h + le]]++;
				}
				nf++;
			} else {
				int32_t q[4];
				for (int c = 0; c < 4; c++)
					q[c] = m->hex[8 * h + hex_face_nodes[f][c]];
				int of = hex_local_face(m->hex + 8 * (size_t)hs[0], q);
				t->hex_face[6 * h + f] = t->hex_face[6 * (size_t)hs[0] + of];
			}
		}
	t->nfaces = nf;
	for (size_t e = 0; e < ne; e++) {
		int d = t->edge_nface[e] - t->edge_nhex[e];
		if (d != ((t->edge_flag[e] & HEX_BOUNDARY) ? 1 : 0))
			t->edge_flag[e] |= HEX_NONMANIFOLD;
	}
	free(bits);
	free(eoff);
	return HEX_OK;
nomem:
	free(bits);
	free(eoff);
	hex_topo_free(t);
	return hex_err_set(err, HEX_ENOMEM, "out of memory building topology");
}

/* ---------------------------------------------------------------- validation */

/* Pairs of hexes sharing 3 or more nodes: hexes with all 8 nodes of another are duplicates,
 * pairs with 2 or more common faces face doublets, pairs without a common face but with 2 or
 * more common edges edge doublets.  One rule for hex_mesh_validate (counts) and
 * hex_mesh_offenders (flags by hex).  pair_scan looks at hex h against every later hex g
 * sharing a node and reports each bad pair to the sink. */
struct pair_sink {
	size_t duplicates, face_doublets, edge_doublets;
	int32_t first_bad; /* lowest h of a bad pair, -1 if none */
	uint8_t *flags;    /* when not NULL: HEX_OFFENCE_* bits of both hexes */
};

/* The later hexes sharing a node with h, with the corners of h each shares, gathered in a
 * small open-addressing table keyed by hex id (no sort of the candidates); its slots are
 * emptied again after each hex, so one table serves a whole range. */
enum { PAIR_CAP = 8 * 64, PAIR_TAB = 1024 };
struct pair_tab {
	int32_t g[PAIR_TAB];   /* -1: empty */
	uint8_t mask[PAIR_TAB]; /* corners of h shared with g */
	int16_t used[PAIR_CAP];
};

static void pair_tab_init(struct pair_tab *t)
{
	for (int i = 0; i < PAIR_TAB; i++)
		t->g[i] = -1;
}

static int popcount8(unsigned x)
{
	x = x - ((x >> 1) & 0x55u);
	x = (x & 0x33u) + ((x >> 2) & 0x33u);
	return (int)((x + (x >> 4)) & 0x0fu);
}

static void pair_scan(const struct hex_mesh *m, const struct hex_adj *a, int32_t h, struct pair_sink *s,
                      struct pair_tab *t)
{
	const int32_t *hn = m->hex + 8 * (size_t)h;
	int k = 0, nu = 0;
	/* At most PAIR_CAP candidates (later hex, corner), met corner by corner in list order. */
	for (int c = 0; c < 8; c++)
		for (int32_t i = a->off[hn[c]]; i < a->off[hn[c] + 1] && k < PAIR_CAP; i++) {
			int32_t g = a->list[i];
			if (g <= h)
				continue;
			k++;
			unsigned at = ((uint32_t)g * 2654435761u) >> 22;
			while (t->g[at] >= 0 && t->g[at] != g)
				at = (at + 1) & (PAIR_TAB - 1);
			if (t->g[at] < 0) {
				t->g[at] = g, t->mask[at] = 0;
				t->used[nu++] = (int16_t)at;
			}
			t->mask[at] |= (uint8_t)(1u << c);
		}
	for (int u = 0; u < nu; u++) {
		int at = t->used[u];
		int32_t gid = t->g[at];
		unsigned mask = t->mask[at];
		t->g[at] = -1;
		int shared = popcount8(mask);
		if (shared < 3)
			continue;
		const int32_t *g = m->hex + 8 * (size_t)gid;
		if (shared == 4) {
			/* The common case, a face neighbour: 4 shared nodes that are a face of both
			 * hexes make one face and no doublet. */
			int f = 0;
			while (f < 6 && mask != face_mask[f])
				f++;
			if (f < 6 && is_face_of(g, hn[hex_face_nodes[f][0]], hn[hex_face_nodes[f][1]],
			                        hn[hex_face_nodes[f][2]], hn[hex_face_nodes[f][3]]))
				continue;
		}
		if (shared >= 3) {
			int faces = 0, edges = 0;
			for (int f = 0; f < 6; f++) {
				int32_t q[4];
				for (int c = 0; c < 4; c++)
					q[c] = hn[hex_face_nodes[f][c]];
				faces += hex_local_face(g, q) >= 0;
			}
			for (int e = 0; e < 12; e++)
				edges += hex_local_edge(g, hn[hex_edge_nodes[e][0]], hn[hex_edge_nodes[e][1]]) >= 0;
			uint8_t bit = shared == 8                ? HEX_OFFENCE_DUPLICATE
			            : faces >= 2                 ? HEX_OFFENCE_FACE_DOUBLET
			            : faces == 0 && edges >= 2   ? HEX_OFFENCE_EDGE_DOUBLET
			                                         : 0;
			s->duplicates += bit == HEX_OFFENCE_DUPLICATE;
			s->face_doublets += bit == HEX_OFFENCE_FACE_DOUBLET;
			s->edge_doublets += bit == HEX_OFFENCE_EDGE_DOUBLET;
			if (bit && s->first_bad < 0)
				s->first_bad = h;
			if (bit && s->flags) {
				s->flags[h] |= bit;
				s->flags[gid] |= bit;
			}
		}
	}
}

struct pairs_ctx {
	const struct hex_mesh *m;
	const struct hex_adj *a;
	struct pair_sink *part; /* one per chunk */
};

static void pairs_range(void *vc, size_t b, size_t e, size_t chunk)
{
	struct pairs_ctx *c = vc;
	struct pair_sink *s = &c->part[chunk];
	*s = (struct pair_sink){0, 0, 0, -1, NULL};
	struct pair_tab t;
	pair_tab_init(&t);
	for (size_t h = b; h < e; h++)
		pair_scan(c->m, c->a, (int32_t)h, s, &t);
}

/* Counts of bad pairs into v, on all cores (chunks reduced in order: deterministic). */
static int check_pairs(const struct hex_mesh *m, const struct hex_adj *a, struct hex_validity *v)
{
	size_t nch = hexi_nchunks(m->nhexes);
	struct pairs_ctx c = {m, a, calloc(nch + 1, sizeof *c.part)};
	if (!c.part)
		return -1;
	hexi_parallel_for(m->nhexes, pairs_range, &c);
	for (size_t i = 0; i < nch; i++) {
		const struct pair_sink *s = &c.part[i];
		v->duplicates += s->duplicates;
		v->face_doublets += s->face_doublets;
		v->edge_doublets += s->edge_doublets;
		if (s->first_bad >= 0 && v->first_bad < 0)
			v->first_bad = s->first_bad;
	}
	free(c.part);
	return 0;
}

/* Orientation of every hex on all cores: per chunk the inverted and left-handed counts and
 * the first inverted hex. */
struct orient_ctx {
	const struct hex_mesh *m;
	size_t (*part)[3]; /* inverted, left-handed, first + 1 (0: none) */
};

static void orient_range(void *vc, size_t b, size_t e, size_t chunk)
{
	struct orient_ctx *c = vc;
	size_t *p = c->part[chunk];
	p[0] = p[1] = p[2] = 0;
	for (size_t h = b; h < e; h++) {
		int o = hex_orientation(c->m, (int32_t)h);
		if (o <= 0) {
			p[0]++;
			p[1] += o < 0;
			if (!p[2])
				p[2] = h + 1;
		}
	}
}

/* Non-manifold faces and edges and the bad pairs into v, from the node-to-hex adjacency alone
 * (the whole-mesh topology would cost several times the mesh in memory): a face is
 * non-manifold when more than 2 hexes have it, counted at its lowest hex; an edge as
 * hex_topo_build flags it.  The edge pass sees every face at each of its edges, so the face
 * search runs only when it saw a face of more than two hexes.  -1: out of memory. */
static int topo_offences(const struct hex_mesh *m, const struct hex_adj *a, struct hex_validity *v)
{
	size_t nch = hexi_nchunks(m->nnodes);
	struct valence_ctx c = {a, NULL, NULL, calloc(nch + 1, sizeof *c.part), 0, calloc(nch + 1, sizeof(size_t)),
	                        calloc(nch + 1, 1), a->off, 0};
	uint8_t *bits = NULL;
	int rc = 0, over = 0;
	if (!c.part || !c.strict || !c.over)
		goto nomem;
	hexi_parallel_for(m->nnodes, valence_range, &c);
	if (c.failed)
		goto nomem;
	for (size_t i = 0; i < nch; i++) {
		v->nonmanifold_edges += c.strict[i];
		over |= c.over[i];
	}
	if (over) {
		if (!(bits = boundary_face_bits(a)))
			goto nomem;
		for (size_t h = 0; h < m->nhexes; h++) {
			if (!(bits[h] & 64u))
				continue;
			for (int f = 0; f < 6; f++) {
				int32_t hs[8];
				int k = face_hexes(a, (int32_t)h, f, hs, 8);
				if (k > 2 && hs[0] == (int32_t)h) {
					v->nonmanifold_faces++;
					if (v->first_bad < 0)
						v->first_bad = (int32_t)h;
				}
			}
		}
	}
	if (check_pairs(m, a, v))
		goto nomem;
	goto done;
nomem:
	rc = -1;
done:
	free(bits), free(c.part), free(c.strict), free(c.over);
	return rc;
}

int hexi_topo_offences(const struct hex_mesh *m, const struct hex_adj *a, struct hex_validity *v)
{
	init_tables();
	memset(v, 0, sizeof *v);
	v->first_bad = -1;
	return topo_offences(m, a, v);
}

int hex_mesh_validate(const struct hex_mesh *m, struct hex_validity *v, struct hex_err *err)
{
	return hex_mesh_validate_adj(m, NULL, v, err);
}

int hex_mesh_validate_adj(const struct hex_mesh *m, const struct hex_adj *given, struct hex_validity *v,
                          struct hex_err *err)
{
	init_tables();
	memset(v, 0, sizeof *v);
	v->first_bad = -1;
	for (size_t n = 0; n < m->nnodes; n++)
		if (!isfinite(m->xyz[3 * n]) || !isfinite(m->xyz[3 * n + 1]) || !isfinite(m->xyz[3 * n + 2]))
			v->nonfinite++;
	int structural = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		if (!hex_basic_bad(m, h)) /* the vectorised test first: almost every hex passes */
			continue;
		const int32_t *hn = m->hex + 8 * h;
		int bad = 0, rep = 0;
		for (int k = 0; k < 8; k++) {
			if (hn[k] < 0 || (size_t)hn[k] >= m->nnodes)
				bad = 1;
			for (int j = 0; j < k; j++)
				rep |= hn[j] == hn[k];
		}
		v->bad_ids += bad;
		v->repeated_nodes += rep && !bad;
		if ((bad || rep) && v->first_bad < 0)
			v->first_bad = (int32_t)h;
		structural |= bad;
	}
	if (structural)
		return HEX_OK; /* topology needs ids in range */
	size_t nch = hexi_nchunks(m->nhexes);
	struct orient_ctx oc = {m, calloc(nch + 1, sizeof *oc.part)};
	if (!oc.part)
		return hex_err_set(err, HEX_ENOMEM, "out of memory validating the mesh");
	hexi_parallel_for(m->nhexes, orient_range, &oc);
	for (size_t i = 0; i < nch; i++) {
		v->inverted += oc.part[i][0];
		v->left_handed += oc.part[i][1];
		if (oc.part[i][2] && v->first_bad < 0)
			v->first_bad = (int32_t)(oc.part[i][2] - 1);
	}
	free(oc.part);
	/* The topology from the node-to-hex adjacency (topo_offences). */
	struct hex_adj own;
	const struct hex_adj *a = given;
	if (!a) {
		if (hex_adj_build(&own, m, err))
			return err ? err->status : HEX_ENOMEM;
		a = &own;
	}
	int rc = topo_offences(m, a, v);
	if (rc)
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory validating the mesh");
	if (a == &own)
		hex_adj_free(&own);
	return rc;
}

/* ---------------------------------------------------------------- offenders by id */

int hex_mesh_offenders(const struct hex_mesh *m, const struct hex_adj *a, uint8_t *flags,
                       struct hex_err *err)
{
	init_tables();
	memset(flags, 0, m->nhexes);
	/* How many hexes have each hex's faces (capped at 3), found once: the edge test below
	 * reads the two faces at an edge of every hex around it (hex_edge_valence's boundary
	 * value, 2 for a non-manifold edge) from here instead of searching them again. */
	uint8_t *fc = malloc(6 * m->nhexes + 1);
	if (!fc)
		return hex_err_set(err, HEX_ENOMEM, "out of memory naming the offending hexes");
	for (size_t h = 0; h < m->nhexes; h++)
		for (int f = 0; f < 6; f++) {
			int32_t tmp[3];
			int k = face_hexes(a, (int32_t)h, f, tmp, 3);
			fc[6 * h + (size_t)f] = (uint8_t)(k < 3 ? k : 3);
			if (k > 2)
				flags[h] |= HEX_OFFENCE_NONMANIFOLD;
		}
	/* An edge's verdict depends on the edge alone: it is judged once, at its lowest hex,
	 * and marks every hex around it (the hexes above find themselves listed and skip it),
	 * unless more hexes share it than are listed (then each judges it, as before). */
	struct pair_sink sink = {0, 0, 0, -1, flags};
	struct pair_tab *tab = malloc(sizeof *tab);
	if (!tab) {
		free(fc);
		return hex_err_set(err, HEX_ENOMEM, "out of memory naming the offending hexes");
	}
	pair_tab_init(tab);
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *hn = m->hex + 8 * h;
		for (int e = 0; e < 12; e++) {
			int32_t n0 = hn[hex_edge_nodes[e][0]], n1 = hn[hex_edge_nodes[e][1]], hs[64];
			int k = hex_adj_edge_hexes(a, n0, n1, hs, 64), nbnd = 0, nonman = 0;
			int shared = k >= 1 && k <= 64;
			if (shared && hs[0] < (int32_t)h)
				continue; /* judged at hs[0], which marked h */
			if (!shared && (flags[h] & HEX_OFFENCE_NONMANIFOLD))
				continue;
			for (int i = 0; i < k && i < 64; i++) {
				int le = hex_local_edge(a->hex + 8 * (size_t)hs[i], n0, n1);
				for (int j = 0; j < 2; j++) {
					uint8_t c = fc[6 * (size_t)hs[i] + (size_t)edge_faces[le][j]];
					nbnd += c == 1;
					nonman |= c > 2;
				}
			}
			if (nonman || (nbnd != 0 && nbnd != 2)) {
				flags[h] |= HEX_OFFENCE_NONMANIFOLD;
				for (int i = 0; shared && i < k; i++)
					flags[hs[i]] |= HEX_OFFENCE_NONMANIFOLD;
			}
		}
		pair_scan(m, a, (int32_t)h, &sink, tab);
	}
	free(tab);
	free(fc);
	return HEX_OK;
}
