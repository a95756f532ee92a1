/* Smoothing restricted to a hex set and rings of neighbours: a smart Laplacian that never
 * lowers the local minimum scaled Jacobian, then a pattern-search optimisation of each node's
 * worst hex (which also untangles inverted hexes, the objective being the signed scaled
 * Jacobian).  Boundary nodes stay on the original boundary: surface nodes are projected back
 * onto the original boundary quads of their surface, curve nodes onto the original boundary
 * edges of their curve; vertices, and every node with a hex outside the smoothed hexes, stay
 * fixed, so nothing outside changes.  Gauss-Seidel in ascending node order: deterministic.
 * Cost: proportional to the smoothed hexes times the iterations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "hex.h"
#include "alloc_impl.h"
#include "core_impl.h"
#include "region_impl.h"
#include "smooth_impl.h"
#include "surface_impl.h"

void hex_smooth_defaults(struct hex_smooth_opts *o)
{
	o->layers = 1;
	o->iterations = 10;
}

/* The scaled Jacobian of a hex: the minimum over the 8 corners and the centre of the
 * determinant of the three edge (or principal axis) vectors divided by their lengths, as
 * Verdict's hex scaled Jacobian.  Kept here, split by corner, rather than calling
 * hex_metrics_eval: moving one node changes only 4 corners and the centre, and the pattern
 * search re-evaluates just those (see struct nodecache).  Agrees with hex_metrics_compute on
 * non-degenerate hexes; a degenerate corner scores -1 so the search moves away from it. */
static double det3(const double u[3], const double v[3], const double w[3])
{
	return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
	       u[2] * (v[0] * w[1] - v[1] * w[0]);
}

static const int corner_nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                     {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};

static inline __attribute__((always_inline)) double corner_sj(const double p[24], int k)
{
	double u[3], v[3], w[3];
	for (int c = 0; c < 3; c++) {
		u[c] = p[3 * corner_nb[k][0] + c] - p[3 * k + c];
		v[c] = p[3 * corner_nb[k][1] + c] - p[3 * k + c];
		w[c] = p[3 * corner_nb[k][2] + c] - p[3 * k + c];
	}
	double l = sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) *
	                (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
	return l > 0 ? det3(u, v, w) / l : -1;
}

/* Principal axes at the centre. */
static double centre_sj(const double p[24])
{
	double x[3][3];
	for (int c = 0; c < 3; c++) {
		x[0][c] = (p[3 * 1 + c] + p[3 * 2 + c] + p[3 * 5 + c] + p[3 * 6 + c]) -
		          (p[3 * 0 + c] + p[3 * 3 + c] + p[3 * 4 + c] + p[3 * 7 + c]);
		x[1][c] = (p[3 * 2 + c] + p[3 * 3 + c] + p[3 * 6 + c] + p[3 * 7 + c]) -
		          (p[3 * 0 + c] + p[3 * 1 + c] + p[3 * 4 + c] + p[3 * 5 + c]);
		x[2][c] = (p[3 * 4 + c] + p[3 * 5 + c] + p[3 * 6 + c] + p[3 * 7 + c]) -
		          (p[3 * 0 + c] + p[3 * 1 + c] + p[3 * 2 + c] + p[3 * 3 + c]);
	}
	double l = sqrt((x[0][0] * x[0][0] + x[0][1] * x[0][1] + x[0][2] * x[0][2]) *
	                (x[1][0] * x[1][0] + x[1][1] * x[1][1] + x[1][2] * x[1][2]) *
	                (x[2][0] * x[2][0] + x[2][1] * x[2][1] + x[2][2] * x[2][2]));
	return l > 0 ? det3(x[0], x[1], x[2]) / l : -1;
}

static double scaled_jac(const double p[24])
{
	double best = centre_sj(p);
	for (int k = 0; k < 8; k++) {
		double s = corner_sj(p, k);
		best = s < best ? s : best;
	}
	return best;
}

/* ---------------------------------------------------------------- per-node data */

struct snode {
	int32_t id;
	int dim;          /* 1 curve, 2 surface, 3 interior (vertices and fixed nodes are not listed) */
	size_t off, n;    /* reconstructed boundary pieces: quad patches (dim 2) or curve segments (dim 1) */
};

struct smoother {
	struct hex_mesh *m;
	const struct hex_adj *a;
	const uint8_t *in; /* smoothed hexes */
	struct snode *node;
	size_t nnode;
	double *piece;     /* HEXI_PIECE doubles a piece: the reconstructed boundary (surface_impl.h) */
	size_t npiece, cappiece;
	const int32_t *hl; /* the smoothed hexes */
	int32_t *slot;     /* per mesh node: its index in node + 1, 0 when it does not move */
	size_t nh;
	/* Move stamps, so the pattern and Laplacian passes skip a node whose hexes have not
	 * changed since their last look at it left it where it was (the look would be the
	 * same): the tick of each free node's last move, and of each pass's last look. */
	uint64_t tick, *moved_at, *seen_at, *lap_at; /* lap_at: the Laplacian pass's last look */
	/* The smoothed hexes' scaled Jacobians by corner (0..7) and centre (8), as corner_sj
	 * and centre_sj give them, each valid (bit set in sjok) while none of the nodes it
	 * reads moved since it was computed: note_move clears what a move changes.  hrow: per
	 * mesh hex its row (index in hl) + 1, 0 outside the smoothed hexes. */
	int32_t *hrow;
	double (*sj)[9];
	uint16_t *sjok;
	int32_t *nbr;      /* each node's laplace_nbrs, node i's from nbr_off[i] to nbr_off[i + 1] */
	size_t *nbr_off;
	uint8_t *bf;       /* per mesh hex: bnd_faces's answer (bit 7: known), 0 until asked */
};

/* The table entries a move of local node k changes: its corner, its 3 neighbours', the centre. */
static uint16_t moved_mask(int k)
{
	return (uint16_t)(1u << k | 1u << corner_nb[k][0] | 1u << corner_nb[k][1] | 1u << corner_nb[k][2] | 1u << 8);
}

static void note_move(struct smoother *s, size_t i)
{
	s->moved_at[i] = ++s->tick;
	int32_t n = s->node[i].id;
	for (int32_t j = s->a->off[n]; j < s->a->off[n + 1]; j++) {
		int32_t h = s->a->list[j], r = s->hrow[h];
		if (r) /* always: a free node's hexes are all smoothed */
			s->sjok[r - 1] &= (uint16_t)~moved_mask(hex_local_node(s->m->hex + 8 * (size_t)h, n));
	}
}

/* Entry q (corner 0..7, centre 8) of table row r, p the hex's corner positions now: the
 * test inline where it is read (most reads find the entry valid), the value computed out
 * of line. */
static __attribute__((noinline)) double table_fill(struct smoother *s, int32_t r, const double p[24], int q)
{
	double v = q < 8 ? corner_sj(p, q) : centre_sj(p);
	s->sj[r][q] = v;
	s->sjok[r] |= (uint16_t)(1u << q);
	return v;
}

static inline double table_sj(struct smoother *s, int32_t r, const double p[24], int q)
{
	if (s->sjok[r] >> q & 1)
		return s->sj[r][q];
	return table_fill(s, r, p, q);
}

/* The scaled Jacobian of row r's hex as scaled_jac computes it (the centre, then the
 * corners in order): hex_sj, bit for bit. */
static double table_hex_sj(struct smoother *s, int32_t r)
{
	const double *v = s->sj[r];
	if (s->sjok[r] != 0x1ff) {
		double p[24];
		hex_corners(s->m, s->hl[r], p);
		for (int q = 0; q < 9; q++)
			table_sj(s, r, p, q);
	}
	double best = v[8];
	for (int k = 0; k < 8; k++)
		best = v[k] < best ? v[k] : best;
	return best;
}

/* Moving one node changes only its own corner, the corners of its 3 neighbours and the
 * centre; the pattern search caches the minimum of the 4 others per hex, and the hexes'
 * corner positions (the other nodes stay while one node is optimised). */
struct nodecache {
	int nh;
	int32_t hex[64];
	int local[64];
	double fixed[64];
	double p[64][24];
	/* the order cached_min_below visits the hexes: the one that stopped it last comes
	 * first, since a trial position is usually rejected by the same worst hex */
	int order[64];
	/* node_cost's last position: per hex, the determinant and the squared-length product
	 * of each corner it moves (its own, then its 3 neighbours'), as corner_sj forms them */
	double det[64][4], len2[64][4];
	int32_t tix[64];   /* each hex's row in the smoother's table (struct smoother, sj) */
	double mv[64][5];  /* moved_below's values: the moved corners (as det), the centre */
};

/* Hex i of the cache with the node at x: its corner positions, the node's own slot
 * overwritten in place (every reader puts its trial position there first, and the cached
 * minimum of the other corners does not read it), so no copy of the 24 doubles. */
static double *cache_at(struct nodecache *c, int i, const double x[3])
{
	double *p = c->p[i];
	memcpy(p + 3 * c->local[i], x, 3 * sizeof *p);
	return p;
}

/* The cache of node n: its hexes' corners, and the minimum of the corners it does not move
 * unless without_fixed (then -HUGE_VAL: the Newton pass knows they are above its floor). */
static void cache_node_fixed(struct smoother *s, int32_t n, struct nodecache *c, int without_fixed)
{
	const struct hex_mesh *m = s->m;
	const struct hex_adj *a = s->a;
	c->nh = 0;
	for (int32_t j = a->off[n]; j < a->off[n + 1] && c->nh < 64; j++) {
		int32_t h = a->list[j];
		double *p = c->p[c->nh];
		hex_corners(m, h, p);
		int k = hex_local_node(m->hex + 8 * (size_t)h, n);
		int32_t r = s->hrow[h] - 1; /* a free node's hexes are all smoothed */
		double f = without_fixed ? -HUGE_VAL : HUGE_VAL;
		for (int q = 0; q < 8 && !without_fixed; q++)
			if (q != k && q != corner_nb[k][0] && q != corner_nb[k][1] && q != corner_nb[k][2]) {
				double v = table_sj(s, r, p, q);
				f = v < f ? v : f;
			}
		c->hex[c->nh] = h, c->local[c->nh] = k, c->fixed[c->nh] = f, c->order[c->nh] = c->nh, c->tix[c->nh] = r;
		c->nh++;
	}
}

static void cache_node(struct smoother *s, int32_t n, struct nodecache *c)
{
	cache_node_fixed(s, n, c, 0);
}

/* cached_min(c, x) with the node at its position x now, the values from the table where
 * they are valid (the same visits, values and minima in the same order: bit for bit). */
static double cached_min_now(struct smoother *s, struct nodecache *c, const double x[3])
{
	double mn = HUGE_VAL;
	for (int r = 0; r < c->nh; r++) {
		int i = c->order[r], k = c->local[i];
		int32_t t = c->tix[i];
		const double *p = cache_at(c, i, x);
		double q = c->fixed[i], v = table_sj(s, t, p, k);
		q = v < q ? v : q;
		for (int j = 0; j < 3; j++) {
			v = table_sj(s, t, p, corner_nb[k][j]);
			q = v < q ? v : q;
		}
		v = table_sj(s, t, p, 8);
		q = v < q ? v : q;
		mn = q < mn ? q : mn;
	}
	return mn;
}

/* Minimum scaled Jacobian of the cached hexes with node n at position x: equal, bit for bit,
 * to recomputing every corner (a minimum does not depend on the order). */
static double cached_min_below(struct nodecache *c, const double x[3], double stop);

static double cached_min(struct nodecache *c, const double x[3])
{
	return cached_min_below(c, x, -HUGE_VAL);
}

/* The same, returning as soon as a value is below stop (then some value below stop, not
 * necessarily the minimum): a caller that only asks "is it below stop?" gets the answer of
 * the whole minimum at the cost of the corners up to the first one below.  Only the order
 * of the visits (c->order) changes, never the cache's hex order that node_cost sums in.
 * The scalar loop, kept for tests/unit/test_smooth.c: cached_min_below does it in lanes. */
static double cached_min_below_scalar(struct nodecache *c, const double x[3], double stop)
{
	double mn = HUGE_VAL;
	for (int r = 0; r < c->nh; r++) {
		int i = c->order[r], k = c->local[i];
		const double *p = cache_at(c, i, x);
		double q = c->fixed[i];
		if (!(q < stop)) {
			double v = corner_sj(p, k);
			q = v < q ? v : q;
			for (int j = 0; j < 3 && !(q < stop); j++) {
				v = corner_sj(p, corner_nb[k][j]);
				q = v < q ? v : q;
			}
			if (!(q < stop)) {
				v = centre_sj(p);
				q = v < q ? v : q;
			}
		}
		mn = q < mn ? q : mn;
		if (mn < stop) {
			memmove(c->order + 1, c->order, (size_t)r * sizeof *c->order);
			c->order[0] = i;
			break;
		}
	}
	return mn;
}

static double hex_sj(const struct hex_mesh *m, int32_t h)
{
	double p[24];
	hex_corners(m, h, p);
	return scaled_jac(p);
}


/* Whether no node of node i's hexes moved since tick seen (0: never, so changed).  Every
 * pass reads nothing but the positions of the nodes of node i's hexes (its cache, its
 * Laplacian target and free basis come from them; the boundary pieces are fixed), so a
 * visit that left the node where it was gives the same answer again while this holds. */
static int unchanged_since(const struct smoother *s, size_t i, uint64_t seen)
{
	const struct hex_adj *a = s->a;
	int32_t n = s->node[i].id;
	if (!seen)
		return 0;
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		const int32_t *hn = s->m->hex + 8 * (size_t)a->list[j];
		for (int c = 0; c < 8; c++) {
			int32_t k = s->slot[hn[c]];
			if (k && s->moved_at[k - 1] > seen)
				return 0;
		}
	}
	return 1;
}

static int push_piece(struct smoother *s, const double *x, int len)
{
	if (s->npiece + (size_t)len > s->cappiece) {
		size_t cap = s->cappiece ? 2 * s->cappiece : 4096;
		while (cap < s->npiece + (size_t)len)
			cap *= 2;
		double *p = realloc(s->piece, cap * sizeof *p);
		if (!p)
			return -1;
		s->piece = p, s->cappiece = cap;
	}
	memcpy(s->piece + s->npiece, x, (size_t)len * sizeof *x);
	s->npiece += (size_t)len;
	return 0;
}

/* Bit f set when face f of hex h is on the boundary (hex_adj_neighbor -1), each hex's six
 * asked once: a face is asked by each of its 4 nodes, and a node's by every hex around it
 * (the adjacency does not change while smoothing). */
static unsigned bnd_faces(struct smoother *s, int32_t h)
{
	uint8_t *b = &s->bf[h];
	if (!(*b & 0x80)) {
		unsigned v = 0x80;
		for (int f = 0; f < 6; f++)
			if (hex_adj_neighbor(s->a, h, f) == -1)
				v |= 1u << f;
		*b = (uint8_t)v;
	}
	return *b & 0x3fu;
}

static int is_boundary_node(struct smoother *s, int32_t n)
{
	const struct hex_adj *a = s->a;
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		const int32_t *hn = a->hex + 8 * (size_t)a->list[j];
		unsigned bf = bnd_faces(s, a->list[j]);
		for (int f = 0; f < 6; f++) {
			int has = 0;
			for (int c = 0; c < 4; c++)
				has |= hn[hex_face_nodes[f][c]] == n;
			if (has && bf >> f & 1)
				return 1;
		}
	}
	return 0;
}

/* Boundary quads at node n on surface entity s, appended as original coordinates. */
static int add_quads_at(struct smoother *s, int32_t n, int32_t ent, int32_t *seen, int *nseen)
{
	const struct hex_adj *a = s->a;
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		int32_t h = a->list[j];
		const int32_t *hn = s->m->hex + 8 * (size_t)h;
		for (int f = 0; f < 6; f++) {
			int32_t q[4];
			int has = 0;
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[f][c]], has |= q[c] == n;
			if (!has || !(bnd_faces(s, h) >> f & 1))
				continue;
			int32_t fe = hexi_bnd_face_entity(s->m, q);
			if (fe != ent && fe != 0)
				continue;
			int key = f;
			int dup = 0;
			for (int i = 0; i < *nseen; i++)
				dup |= seen[2 * i] == h && seen[2 * i + 1] == key;
			if (dup || *nseen >= 256)
				continue;
			seen[2 * *nseen] = h, seen[2 * *nseen + 1] = key;
			(*nseen)++;
			double x[HEXI_PIECE];
			hexi_bnd_quad_piece(s->m, a, q, ent, x);
			if (push_piece(s, x, HEXI_PIECE))
				return -1;
		}
	}
	return 0;
}

/* ---------------------------------------------------------------- projection */

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* Project p onto the node's reconstructed boundary pieces (in place). */
static void project(const struct smoother *s, const struct snode *nd, double p[3])
{
	if (nd->dim == 3 || nd->n == 0)
		return;
	hexi_bnd_project(s->piece + nd->off, nd->n, nd->dim, p);
}

/* Minimum scaled Jacobian of the hexes of node n. */
static double local_min(const struct smoother *s, int32_t n)
{
	double mn = HUGE_VAL;
	for (int32_t j = s->a->off[n]; j < s->a->off[n + 1]; j++) {
		double q = hex_sj(s->m, s->a->list[j]);
		if (q < mn)
			mn = q;
	}
	return mn;
}

/* Quality of the node's hexes with the node at p (the node is put back afterwards). */
static double try_at(struct smoother *s, int32_t n, const double p[3])
{
	double *x = s->m->xyz + 3 * (size_t)n, keep[3];
	memcpy(keep, x, sizeof keep);
	memcpy(x, p, 3 * sizeof *x);
	double q = local_min(s, n);
	memcpy(x, keep, sizeof keep);
	return q;
}

/* The Laplacian target's neighbours of a node: its edge neighbours (curve neighbours for a
 * curve node), in nb[64]; returns how many.  The topology and the classification do not
 * change while smoothing, so each node's list is made once (struct smoother, nbr). */
static int laplace_nbrs(const struct smoother *s, const struct snode *nd, int32_t nb[64])
{
	int32_t n = nd->id;
	int k = 0;
	int32_t ent = 0;
	if (nd->dim == 1) {
		hex_mesh_node_dim(s->m, n, &ent);
		k = hexi_bnd_curve_nbrs(s->m, s->a, n, ent, nb);
	} else {
		for (int32_t j = s->a->off[n]; j < s->a->off[n + 1]; j++) {
			const int32_t *hn = s->m->hex + 8 * (size_t)s->a->list[j];
			for (int e = 0; e < 12; e++) {
				int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
				if (u != n && v != n)
					continue;
				int32_t x = u == n ? v : u;
				int dup = 0;
				for (int i = 0; i < k; i++)
					dup |= nb[i] == x;
				if (!dup && k < 64)
					nb[k++] = x;
			}
		}
	}
	return k;
}

/* The mean distance to the node's laplace_nbrs (laplace_target's value, bit for bit: the
 * same sum in the same order), without the target. */
static double laplace_len(const struct smoother *s, const struct snode *nd)
{
	size_t i0 = s->nbr_off[nd - s->node];
	const int32_t *nb = s->nbr + i0;
	int k = (int)(s->nbr_off[nd - s->node + 1] - i0);
	double len = 0;
	const double *p = s->m->xyz + 3 * (size_t)nd->id;
	for (int i = 0; i < k; i++) {
		const double *x = s->m->xyz + 3 * (size_t)nb[i];
		len += sqrt((x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]));
	}
	return k ? len / k : 0;
}

/* Laplacian target: mean of the node's laplace_nbrs; returns their mean distance. */
static double laplace_target(const struct smoother *s, const struct snode *nd, double t[3])
{
	int32_t n = nd->id;
	size_t i0 = s->nbr_off[nd - s->node];
	const int32_t *nb = s->nbr + i0;
	int k = (int)(s->nbr_off[nd - s->node + 1] - i0);
	double len = 0;
	t[0] = t[1] = t[2] = 0;
	const double *p = s->m->xyz + 3 * (size_t)n;
	for (int i = 0; i < k; i++) {
		const double *x = s->m->xyz + 3 * (size_t)nb[i];
		for (int c = 0; c < 3; c++)
			t[c] += x[c] / k;
		len += sqrt((x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) + (x[2] - p[2]) * (x[2] - p[2]));
	}
	if (!k)
		memcpy(t, p, 3 * sizeof *t);
	return k ? len / k : 0;
}

/* ---------------------------------------------------------------- optimisation */

/* The objective of the optimisation pass at node n: the sum over the corners its position
 * changes (its own corner and its 3 neighbours' in each of its hexes) of (1/sj)^OPT_POWER,
 * sj the corner's scaled Jacobian.  Smooth where every corner is positive, a barrier at a
 * flat corner (+inf at or past it, so steps stay feasible, as Mesquite's feasible Newton),
 * invariant to scale, and the power makes the worst corners dominate: it is a smooth stand-in
 * for raising the minimum scaled Jacobian, with which it is judged. */
#define OPT_POWER 4
#ifndef SMOOTH_ROUNDS
#define SMOOTH_ROUNDS 3
#endif
#ifndef OPT_KIND
#define OPT_KIND 1
#endif
static void cross3(const double a[3], const double b[3], double o[3])
{
	o[0] = a[1] * b[2] - a[2] * b[1], o[1] = a[2] * b[0] - a[0] * b[2], o[2] = a[0] * b[1] - a[1] * b[0];
}

/* corner_cost, and the corner's determinant and product of squared edge lengths in *det
 * and *len2, the same bits as corner_sj's (the same vectors, sums and products in its
 * order), so corner_sj's value is sqrt(*len2) > 0 ? *det / sqrt(*len2) : -1. */
static inline __attribute__((always_inline)) double corner_cost_dl(const double p[24], int k, double *det, double *len2);

static double corner_cost(const double p[24], int k)
{
	double det, len2;
	return corner_cost_dl(p, k, &det, &len2);
}

static inline __attribute__((always_inline)) double corner_cost_dl(const double p[24], int k, double *det, double *len2)
{
	double u[3], v[3], w[3];
	for (int c = 0; c < 3; c++) {
		u[c] = p[3 * corner_nb[k][0] + c] - p[3 * k + c];
		v[c] = p[3 * corner_nb[k][1] + c] - p[3 * k + c];
		w[c] = p[3 * corner_nb[k][2] + c] - p[3 * k + c];
	}
	double d = det3(u, v, w), uu = dot(u, u), vv = dot(v, v), ww = dot(w, w);
	*det = d, *len2 = uu * vv * ww;
	if (!(d > 0))
		return HUGE_VAL;
#if OPT_KIND == 0
	double l = sqrt(dot(u, u) * dot(v, v) * dot(w, w)), r = l / d, r2 = r * r;
	return r2 * r2;
#else
	double a[3], b[3], c[3];
	cross3(v, w, a), cross3(w, u, b), cross3(u, v, c);
	double kap = sqrt((uu + vv + ww) * (dot(a, a) + dot(b, b) + dot(c, c))) / (3 * d);
	double k2 = kap * kap;
#if OPT_KIND == 1
	return k2;
#else
	double l = sqrt(dot(u, u) * dot(v, v) * dot(w, w)), r = l / d, r2 = r * r;
	return r2 * r2 + k2;
#endif
#endif
}

double hexi_corner_cost(const double p[24], int k) { return corner_cost(p, k); }

/* Add 2|e|^2 s m - 2 (m.e) s e and 2|e|^2 I - 2 e e^T: the gradient and Hessian of |m x e|^2
 * in x, where m moves with s x (s = +1 or -1) and e is fixed (the Hessian's upper triangle). */
static inline __attribute__((always_inline)) void add_cross2(const double m[3], const double e[3], double s, double g[3], double H[3][3])
{
	double ee = dot(e, e), me = dot(m, e);
	for (int i = 0; i < 3; i++) {
		g[i] += s * 2 * (ee * m[i] - me * e[i]);
		for (int j = i; j < 3; j++) /* the upper triangle: all corner_cost_derivs2 reads */
			H[i][j] += 2 * ((i == j ? ee : 0) - e[i] * e[j]);
	}
}

/* The objective is kappa^2 = F G / (9 D^2) with F = |u|^2+|v|^2+|w|^2, G the squared cross
 * products and D = det(u, v, w).  As functions of the moving node x: at its own corner
 * (u, v, w all move with -x) D is affine (6 times the volume of a tetrahedron with apex x)
 * and v x w = v x (w - v), so G is a sum of |m x e|^2 with e fixed; at a neighbour's corner
 * one vector m moves with +x, D = m . (n1 x n2) and G = |n1 x n2|^2 + |n2 x m|^2 + |m x n1|^2.
 * So F and G are quadratic, D affine, and with L = ln F + ln G - 2 ln D:
 * grad c = c grad L, Hess c = c (grad L grad L^T + Hess L),
 * Hess L = HF/F - gF gF^T/F^2 + HG/G - gG gG^T/G^2 + 2 gD gD^T/D^2 (HD = 0). */
/* As hexi_corner_cost_derivs; *k2 = corner_cost(p, q), bit for bit (the same vectors, and
 * its sums in its order), HUGE_VAL when the corner is not positive. */
static inline __attribute__((always_inline)) double corner_cost_derivs2(const double p[24], int q, int k, double g[3], double H[3][3], double *k2);

double hexi_corner_cost_derivs(const double p[24], int q, int k, double g[3], double H[3][3])
{
	double k2;
	return corner_cost_derivs2(p, q, k, g, H, &k2);
}

static inline __attribute__((always_inline)) double corner_cost_derivs2(const double p[24], int q, int k, double g[3], double H[3][3], double *k2)
{
#if OPT_KIND != 1
#error "analytic derivatives are written for OPT_KIND 1"
#endif
	double vec[3][3];
	for (int i = 0; i < 3; i++)
		for (int c = 0; c < 3; c++)
			vec[i][c] = p[3 * corner_nb[q][i] + c] - p[3 * q + c];
	double D = det3(vec[0], vec[1], vec[2]);
	*k2 = HUGE_VAL;
	if (!(D > 0))
		return HUGE_VAL;
	double F = dot(vec[0], vec[0]) + dot(vec[1], vec[1]) + dot(vec[2], vec[2]);
	double gF[3], gG[3] = {0, 0, 0}, gD[3], HF, HG[3][3] = {{0}}, G = 0;
	if (q == k) {
		double a[3], b[3], c[3];
		cross3(vec[1], vec[2], a), cross3(vec[2], vec[0], b), cross3(vec[0], vec[1], c);
		G = dot(a, a) + dot(b, b) + dot(c, c);
		double kap = sqrt(F * G) / (3 * D);
		*k2 = kap * kap;
		for (int i = 0; i < 3; i++) {
			gF[i] = -2 * (vec[0][i] + vec[1][i] + vec[2][i]);
			gD[i] = -(a[i] + b[i] + c[i]);
		}
		HF = 6;
		for (int i = 0; i < 3; i++) {
			const double *m = vec[(i + 1) % 3], *n = vec[(i + 2) % 3];
			double e[3] = {n[0] - m[0], n[1] - m[1], n[2] - m[2]};
			add_cross2(m, e, -1, gG, HG);
		}
	} else {
		int sl = corner_nb[q][0] == k ? 0 : corner_nb[q][1] == k ? 1 : 2;
		const double *m = vec[sl], *n1 = vec[(sl + 1) % 3], *n2 = vec[(sl + 2) % 3];
		double a[3], b[3], c[3];
		cross3(n1, n2, a), cross3(n2, m, b), cross3(m, n1, c);
		G = dot(a, a) + dot(b, b) + dot(c, c);
		/* corner_cost's cross products are those of (u, v, w) = vec in order: with m =
		 * vec[sl], a, b, c are its (v x w, w x u, u x v) rotated by sl */
		double da = dot(a, a), db = dot(b, b), dc = dot(c, c);
		double Gc = sl == 0 ? da + db + dc : sl == 1 ? dc + da + db : db + dc + da;
		double kap = sqrt(F * Gc) / (3 * D);
		*k2 = kap * kap;
		for (int i = 0; i < 3; i++)
			gF[i] = 2 * m[i], gD[i] = a[i];
		HF = 2;
		add_cross2(m, n1, 1, gG, HG);
		add_cross2(m, n2, 1, gG, HG);
	}
	double iF = 1 / F, iG = 1 / G, iD = 1 / D, cost = F * G * (iD * iD) / 9, gL[3], uF[3], uG[3], uD[3];
	for (int i = 0; i < 3; i++) {
		uF[i] = gF[i] * iF, uG[i] = gG[i] * iG, uD[i] = gD[i] * iD;
		gL[i] = uF[i] + uG[i] - 2 * uD[i];
		g[i] += cost * gL[i];
	}
	for (int i = 0; i < 3; i++)
		for (int j = i; j < 3; j++) {
			double hl = (i == j ? HF * iF : 0) - uF[i] * uF[j] + HG[i][j] * iG - uG[i] * uG[j] + 2 * uD[i] * uD[j];
			double v = cost * (gL[i] * gL[j] + hl);
			H[i][j] += v;
			if (j != i)
				H[j][i] += v;
		}
	return cost;
}


/* ---------------------------------------------------------------- the derivatives in lanes */

/* node_cost_with_derivs's corner terms 8 hexes at a time, as structure of arrays (lane s
 * of every array belongs to hex s of the block), so that the compiler vectorises each step
 * across the hexes (as hexi_block_eval in metrics.c).  Every lane does corner_cost_derivs2's
 * operations in its order (-ffp-contract=off: no FMA), computed whatever the sign of the
 * determinant, so each term has its bits; node_cost_with_derivs then adds the terms in the
 * corners' order, scalar, as before.  node_cost's corners likewise (hexi_smooth_costs). */
#define DL 8
#define DEACH(s) for (int s = 0; s < DL; s++)
typedef double dlanes[DL];

/* On x86-64 the lanes run with AVX-512 or AVX2 where the processor has it (8 or 4 lanes per
 * instruction), where HEXI_AVX2_CLONES would (core_impl.h): the same operations lane by lane
 * in every clone (no FMA: -ffp-contract=off; square roots and quotients correctly rounded
 * at any width), so the same bits. */
#if HEXI_HAVE_CLONES
#define DERIV_TARGETS __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define DERIV_TARGETS
#endif

/* A term t of a hex (0: the node's own corner k, 1..3: its neighbour corner_nb[k][t - 1]):
 * the determinant D, the cost corner_cost_derivs2 returns (F G / (9 D^2)), F Gc and 3 D (so
 * kappa^2 = (sqrt(F Gc) / (3 D))^2 as it computes *k2), the gradient terms cost gL and the
 * Hessian's upper triangle cost (gL gL^T + Hess L) by rows. */
struct dterms {
	dlanes D[4], cost[4], fg[4], d3[4], k2[4], gt[4][3], ht[4][6];
};

/* The loops inside a lane are unrolled, so that the loop over the lanes vectorises. */
#define LANE_UNROLL _Pragma("GCC unroll 9")

/* centre_sj of the hex in lane s of P (P[corner][coordinate][lane], w lanes), as its
 * denominator *len and its value *sj, by centre_sj's operations in its order (the same bits). */
static inline __attribute__((always_inline)) void lane_centre(const double *P, int w, int s, double *len, double *sj)
{
#define PC(k, c) P[((k) * 3 + (c)) * w + s]
	double x[3][3];
	LANE_UNROLL
	for (int c = 0; c < 3; c++) {
		x[0][c] = (PC(1, c) + PC(2, c) + PC(5, c) + PC(6, c)) - (PC(0, c) + PC(3, c) + PC(4, c) + PC(7, c));
		x[1][c] = (PC(2, c) + PC(3, c) + PC(6, c) + PC(7, c)) - (PC(0, c) + PC(1, c) + PC(4, c) + PC(5, c));
		x[2][c] = (PC(4, c) + PC(5, c) + PC(6, c) + PC(7, c)) - (PC(0, c) + PC(1, c) + PC(2, c) + PC(3, c));
	}
#undef PC
	*len = sqrt((x[0][0] * x[0][0] + x[0][1] * x[0][1] + x[0][2] * x[0][2]) *
	            (x[1][0] * x[1][0] + x[1][1] * x[1][1] + x[1][2] * x[1][2]) *
	            (x[2][0] * x[2][0] + x[2][1] * x[2][1] + x[2][2] * x[2][2]));
	*sj = det3(x[0], x[1], x[2]) / *len;
}

/* Which of its vectors moves with the node at a neighbour corner: corner_nb[q][sl] == k for
 * q = corner_nb[k][j], sl = NB_SLOTj, the same for every k. */
enum { NB_SLOT0 = 1, NB_SLOT1 = 0, NB_SLOT2 = 2 };

/* corner_cost_derivs2's add_cross2, into zeroed gG and HG (the same expressions). */
static inline __attribute__((always_inline)) void lane_cross2(const double m[3], const double e[3], double s, double g[3], double H[3][3])
{
	double ee = dot(e, e), me = dot(m, e);
	LANE_UNROLL
	for (int i = 0; i < 3; i++) {
		g[i] += s * 2 * (ee * m[i] - me * e[i]);
		LANE_UNROLL
		for (int j = i; j < 3; j++)
			H[i][j] += 2 * ((i == j ? ee : 0) - e[i] * e[j]);
	}
}

/* One lane's term: corner_cost_derivs2's operations on the corner's vectors vec (in
 * corner_nb's order), own (q == k) or a neighbour whose vector sl moves. */
static inline __attribute__((always_inline)) void lane_term(const double vec[3][3], int own, int sl, double *oD,
                                                            double *ocost, double *ofg, double *od3, double gt[3],
                                                            double ht[6])
{
	double D = det3(vec[0], vec[1], vec[2]);
	double F = dot(vec[0], vec[0]) + dot(vec[1], vec[1]) + dot(vec[2], vec[2]);
	double gF[3], gG[3] = {0, 0, 0}, gD[3], HF, HG[3][3] = {{0}}, G, Gc;
	if (own) {
		double a[3], b[3], c[3];
		cross3(vec[1], vec[2], a), cross3(vec[2], vec[0], b), cross3(vec[0], vec[1], c);
		G = dot(a, a) + dot(b, b) + dot(c, c);
		Gc = G;
		LANE_UNROLL
		for (int i = 0; i < 3; i++) {
			gF[i] = -2 * (vec[0][i] + vec[1][i] + vec[2][i]);
			gD[i] = -(a[i] + b[i] + c[i]);
		}
		HF = 6;
		LANE_UNROLL
		for (int i = 0; i < 3; i++) {
			const double *m = vec[(i + 1) % 3], *n = vec[(i + 2) % 3];
			double e[3] = {n[0] - m[0], n[1] - m[1], n[2] - m[2]};
			lane_cross2(m, e, -1, gG, HG);
		}
	} else {
		const double *m = vec[sl], *n1 = vec[(sl + 1) % 3], *n2 = vec[(sl + 2) % 3];
		double a[3], b[3], c[3];
		cross3(n1, n2, a), cross3(n2, m, b), cross3(m, n1, c);
		G = dot(a, a) + dot(b, b) + dot(c, c);
		double da = dot(a, a), db = dot(b, b), dc = dot(c, c);
		Gc = sl == 0 ? da + db + dc : sl == 1 ? dc + da + db : db + dc + da;
		LANE_UNROLL
		for (int i = 0; i < 3; i++)
			gF[i] = 2 * m[i], gD[i] = a[i];
		HF = 2;
		lane_cross2(m, n1, 1, gG, HG);
		lane_cross2(m, n2, 1, gG, HG);
	}
	*oD = D, *ofg = F * Gc, *od3 = 3 * D;
	double iF = 1 / F, iG = 1 / G, iD = 1 / D, cost = F * G * (iD * iD) / 9, gL[3], uF[3], uG[3], uD[3];
	*ocost = cost;
	LANE_UNROLL
	for (int i = 0; i < 3; i++) {
		uF[i] = gF[i] * iF, uG[i] = gG[i] * iG, uD[i] = gD[i] * iD;
		gL[i] = uF[i] + uG[i] - 2 * uD[i];
		gt[i] = cost * gL[i];
	}
	int h = 0;
	LANE_UNROLL
	for (int i = 0; i < 3; i++)
		LANE_UNROLL
		for (int j = i; j < 3; j++) {
			double hl = (i == j ? HF * iF : 0) - uF[i] * uF[j] + HG[i][j] * iG - uG[i] * uG[j] + 2 * uD[i] * uD[j];
			ht[h++] = cost * (gL[i] * gL[j] + hl);
		}
}

/* Term t of every lane from its 4 points P (the corner, then its corner_nb). */
static inline __attribute__((always_inline)) void lane_block(const dlanes Q[8][3], int q, int own, int sl, struct dterms *o, int t)
{
	DEACH(s)
	{
		double vec[3][3], gt[3], ht[6];
		LANE_UNROLL
		for (int v = 0; v < 3; v++)
			LANE_UNROLL
			for (int c = 0; c < 3; c++)
				vec[v][c] = Q[corner_nb[q][v]][c][s] - Q[q][c][s];
		lane_term((const double(*)[3])vec, own, sl, &o->D[t][s], &o->cost[t][s], &o->fg[t][s], &o->d3[t][s], gt, ht);
		LANE_UNROLL
		for (int i = 0; i < 3; i++)
			o->gt[t][i][s] = gt[i];
		LANE_UNROLL
		for (int i = 0; i < 6; i++)
			o->ht[t][i][s] = ht[i];
	}
}

/* kappa^2 = (sqrt(F G) / (3 D))^2 of every lane, as corner_cost_dl and corner_cost_derivs2
 * compute it.  The square roots in lanes: a loop of sqrt vectorises only without errno
 * (-fno-math-errno), else SSE2's sqrtpd two at a time (correctly rounded, as sqrt). */
static inline __attribute__((always_inline)) void lane_k2(const double *fg, const double *d3, double *k2)
{
	dlanes r;
#if defined(__NO_MATH_ERRNO__) || !defined(__SSE2__)
	DEACH(s) r[s] = sqrt(fg[s]);
#else
	for (int s = 0; s < DL; s += 2)
		_mm_storeu_pd(r + s, _mm_sqrt_pd(_mm_loadu_pd(fg + s)));
#endif
	DEACH(s)
	{
		double kap = r[s] / d3[s];
		k2[s] = kap * kap;
	}
}

/* Hex i's corners renumbered so that the node is corner 0: corner c of the renumbered hex
 * is corner canon[k][c] of the hex (k the node's corner), a rotation of the cube that maps
 * every corner's frame (the corner, then its corner_nb) onto the renumbered corner's frame
 * in order, so each term's vectors are the same differences of the same points and the
 * lanes index the points by constants: the own corner 0, the neighbours 1, 3, 4
 * (corner_nb[0]), whose frames use corners 0, 1, 2, 3, 4, 5, 7 (6 is not read). */
static const int8_t canon[8][8] = {{0, 1, 2, 3, 4, 5, 6, 7}, {1, 2, 3, 0, 5, 6, 7, 4}, {2, 3, 0, 1, 6, 7, 4, 5},
                                   {3, 0, 1, 2, 7, 4, 5, 6}, {4, 7, 6, 5, 0, 3, 2, 1}, {5, 4, 7, 6, 1, 0, 3, 2},
                                   {6, 5, 4, 7, 2, 1, 0, 3}, {7, 6, 5, 4, 3, 2, 1, 0}};

/* The renumbered corners of hexes 0..n-1 of p in lanes (Q[c][x][s]: coordinate x of corner
 * c of lane s's hex; corner 6 not filled); the lanes from n on repeat hex n - 1 (computed,
 * not used). */
static inline __attribute__((always_inline)) void lane_gather(const double (*p)[24], const int *local, int n, dlanes Q[8][3])
{
	for (int s = 0; s < DL; s++) {
		int i = s < n ? s : n - 1;
		const int8_t *r = canon[local[i]];
		const double *x = p[i];
		for (int c = 0; c < 8; c++)
			if (c != 6)
				for (int y = 0; y < 3; y++)
					Q[c][y][s] = x[3 * r[c] + y];
	}
}

/* corner_cost_dl's values of term t in every lane: the determinant, the product of squared
 * edge lengths, F G and 3 D (kappa^2 = (sqrt(F G) / (3 D))^2 where D > 0). */
struct cterms {
	dlanes D[4], len2[4], fg[4], d3[4], k2[4];
};

static inline __attribute__((always_inline)) void lane_cost_block(const dlanes Q[8][3], int q, struct cterms *o, int t)
{
	DEACH(s)
	{
		double vec[3][3];
		LANE_UNROLL
		for (int v = 0; v < 3; v++)
			LANE_UNROLL
			for (int c = 0; c < 3; c++)
				vec[v][c] = Q[corner_nb[q][v]][c][s] - Q[q][c][s];
		const double *u = vec[0], *v = vec[1], *w = vec[2];
		double d = det3(u, v, w), uu = dot(u, u), vv = dot(v, v), ww = dot(w, w), a[3], b[3], c[3];
		o->D[t][s] = d, o->len2[t][s] = uu * vv * ww;
		cross3(v, w, a), cross3(w, u, b), cross3(u, v, c);
		o->fg[t][s] = (uu + vv + ww) * (dot(a, a) + dot(b, b) + dot(c, c));
		o->d3[t][s] = 3 * d;
	}
}

/* The 4 terms' corner_cost_dl values of hexes 0..n-1 (n <= DL) of p (see hexi_smooth_terms). */
DERIV_TARGETS static void hexi_smooth_costs(const double (*p)[24], const int *local, int n, struct cterms *o)
{
	dlanes Q[8][3];
	lane_gather(p, local, n, Q);
	lane_cost_block((const dlanes(*)[3])Q, 0, o, 0);
	lane_cost_block((const dlanes(*)[3])Q, 1, o, 1);
	lane_cost_block((const dlanes(*)[3])Q, 3, o, 2);
	lane_cost_block((const dlanes(*)[3])Q, 4, o, 3);
	for (int t = 0; t < 4; t++)
		lane_k2(o->fg[t], o->d3[t], o->k2[t]);
}

/* The 4 terms of hexes 0..n-1 (n <= DL) of p, the node at local[i] of hex i; the lanes
 * from n on repeat hex n - 1 (computed, not used).  Named as an internal symbol though
 * static: clang exports the clones' resolver under the function's name (tests/api.bats). */
DERIV_TARGETS static void hexi_smooth_terms(const double (*p)[24], const int *local, int n, struct dterms *o)
{
	dlanes Q[8][3];
	lane_gather(p, local, n, Q);
	lane_block((const dlanes(*)[3])Q, 0, 1, 0, o, 0);
	lane_block((const dlanes(*)[3])Q, 1, 0, NB_SLOT0, o, 1);
	lane_block((const dlanes(*)[3])Q, 3, 0, NB_SLOT1, o, 2);
	lane_block((const dlanes(*)[3])Q, 4, 0, NB_SLOT2, o, 3);
	for (int t = 0; t < 4; t++)
		lane_k2(o->fg[t], o->d3[t], o->k2[t]);
}

/* node_cost_with_derivs of hexes 0..nh-1 of p (the node at local[i] of hex i, its position
 * already there): the terms in lanes, then added in the corners' order (each hex's own
 * corner, then its 3 neighbours'), as the scalar loop did; 0 at the first corner that is
 * not positive or whose cost is not finite (the caller then ignores f, g and H). */
static int derivs_lanes(const double (*p)[24], const int *local, int nh, double *f, double g[3], double H[3][3])
{
	double sum = 0, h6[6] = {0, 0, 0, 0, 0, 0};
	struct dterms o;
	memset(g, 0, 3 * sizeof *g);
	for (int b = 0; b < nh; b += DL) {
		int n = nh - b < DL ? nh - b : DL;
		hexi_smooth_terms(p + b, local + b, n, &o);
		for (int s = 0; s < n; s++)
			for (int t = 0; t < 4; t++) {
				if (!(o.D[t][s] > 0) || !isfinite(o.cost[t][s]))
					return 0;
				sum += o.k2[t][s];
				for (int i = 0; i < 3; i++)
					g[i] += o.gt[t][i][s];
				for (int i = 0; i < 6; i++)
					h6[i] += o.ht[t][i][s];
			}
	}
	*f = sum;
	H[0][0] = h6[0], H[0][1] = H[1][0] = h6[1], H[0][2] = H[2][0] = h6[2];
	H[1][1] = h6[3], H[1][2] = H[2][1] = h6[4], H[2][2] = h6[5];
	return 1;
}

/* The scalar sum derivs_lanes replaced (kept for tests/unit/test_smooth.c): each corner's
 * corner_cost_derivs2 added as it is computed. */
static int derivs_scalar(const double (*p)[24], const int *local, int nh, double *f, double g[3], double H[3][3])
{
	double sum = 0;
	int ok = 1;
	memset(g, 0, 3 * sizeof *g);
	memset(H, 0, 9 * sizeof **H);
	for (int i = 0; i < nh; i++) {
		double k2;
		int k = local[i];
		if (ok) {
			ok = isfinite(corner_cost_derivs2(p[i], k, k, g, H, &k2));
			sum += k2;
		} else
			sum += corner_cost(p[i], k);
		for (int j = 0; j < 3; j++)
			if (ok) {
				ok = isfinite(corner_cost_derivs2(p[i], corner_nb[k][j], k, g, H, &k2));
				sum += k2;
			} else
				sum += corner_cost(p[i], corner_nb[k][j]);
	}
	*f = sum;
	return ok;
}

int hexi_node_cost_derivs(int nh, const double (*p)[24], const int *local, int lanes, double *f, double g[3],
                          double H[3][3])
{
	return (lanes ? derivs_lanes : derivs_scalar)(p, local, nh, f, g, H);
}

/* node_cost of hexes 0..nh-1 of p (the node's position already there), each moved
 * corner's determinant and squared-length product in det and len2: the corners in lanes,
 * their kappa^2 added in order, scalar (corner_cost_dl's operations: the same bits). */
static double cost_lanes(const double (*p)[24], const int *local, int nh, double (*det)[4], double (*len2)[4])
{
	double sum = 0;
	struct cterms o;
	for (int b = 0; b < nh; b += DL) {
		int n = nh - b < DL ? nh - b : DL;
		hexi_smooth_costs(p + b, local + b, n, &o);
		for (int s = 0; s < n; s++)
			for (int t = 0; t < 4; t++) {
				det[b + s][t] = o.D[t][s], len2[b + s][t] = o.len2[t][s];
				if (o.D[t][s] > 0) {
					sum += o.k2[t][s];
				} else
					sum += HUGE_VAL;
			}
	}
	return sum;
}

/* The scalar loop cost_lanes replaced (kept for tests/unit/test_smooth.c). */
static double cost_scalar(const double (*p)[24], const int *local, int nh, double (*det)[4], double (*len2)[4])
{
	double sum = 0;
	for (int i = 0; i < nh; i++) {
		int k = local[i];
		sum += corner_cost_dl(p[i], k, &det[i][0], &len2[i][0]);
		for (int j = 0; j < 3; j++)
			sum += corner_cost_dl(p[i], corner_nb[k][j], &det[i][j + 1], &len2[i][j + 1]);
	}
	return sum;
}

double hexi_node_cost(int nh, const double (*p)[24], const int *local, int lanes, double (*det)[4], double (*len2)[4])
{
	return (lanes ? cost_lanes : cost_scalar)(p, local, nh, det, len2);
}

/* The objective at node c's position x: kappa^2 summed over the corners it moves, its hexes
 * in the cache's order, each hex's own corner then its 3 neighbours' (and their
 * determinants and squared-length products in c->det and c->len2, for moved_below). */
static double node_cost(struct nodecache *c, const double x[3])
{
	for (int i = 0; i < c->nh; i++)
		cache_at(c, i, x);
	return cost_lanes((const double(*)[24])c->p, c->local, c->nh, c->det, c->len2);
}

/* Whether a corner node_cost(c, x) last evaluated (the corners node n moves), or a hex's
 * centre with the node at x, is below stop: cached_min_below(c, x, stop) < stop without
 * the corners the node does not move (the caller knows they are not below) and without
 * recomputing the moved corners (their scaled Jacobians come from node_cost's determinants
 * and length products, bit for bit corner_sj's).  Their values in c->mv (all of them when
 * none is below).  The scalar loop, kept for tests/unit/test_smooth.c: moved_below does the
 * same in lanes. */
static int moved_below_scalar(struct nodecache *c, const double x[3], double stop)
{
	for (int r = 0; r < c->nh; r++) {
		int i = c->order[r], below = 0;
		for (int j = 0; j < 4 && !below; j++) {
			double l = sqrt(c->len2[i][j]), v = l > 0 ? c->det[i][j] / l : -1;
			c->mv[i][j] = v;
			below = v < stop;
		}
		if (!below)
			below = (c->mv[i][4] = centre_sj(cache_at(c, i, x))) < stop;
		if (below) {
			memmove(c->order + 1, c->order, (size_t)r * sizeof *c->order);
			c->order[0] = i;
			return 1;
		}
	}
	return 0;
}

/* moved_below's 5 values of hexes 0..n-1 (n <= DL) of p (the node's position there): the
 * moved corners' l > 0 ? det / l : -1 with l = sqrt(len2), and centre_sj, in lanes (the same
 * operations: the same bits); the lanes from n on repeat hex n - 1 (computed, not used).
 * The quotients are taken whatever l and chosen in a loop of their own (lane_pick), so
 * that the loops vectorise. */
static inline __attribute__((always_inline)) void lane_pick(const double *l, const double *t, double *v)
{
	DEACH(s) v[s] = l[s] > 0 ? t[s] : -1;
}

DERIV_TARGETS static void hexi_smooth_moved_vals(const double (*p)[24], const double (*det)[4], const double (*len2)[4],
                                                 int n, double (*mv)[5])
{
	dlanes P[8][3], l[5], t[5], v[5];
	for (int s = 0; s < DL; s++) {
		int i = s < n ? s : n - 1;
		for (int c = 0; c < 8; c++)
			for (int y = 0; y < 3; y++)
				P[c][y][s] = p[i][3 * c + y];
		for (int j = 0; j < 4; j++)
			l[j][s] = len2[i][j], t[j][s] = det[i][j];
	}
	for (int j = 0; j < 4; j++)
		DEACH(s)
		{
			l[j][s] = sqrt(l[j][s]);
			t[j][s] = t[j][s] / l[j][s];
		}
	DEACH(s) lane_centre(&P[0][0][0], DL, s, &l[4][s], &t[4][s]);
	for (int j = 0; j < 5; j++)
		lane_pick(l[j], t[j], v[j]);
	for (int s = 0; s < n; s++)
		for (int j = 0; j < 5; j++)
			mv[s][j] = v[j][s];
}

/* moved_below_scalar's answer and order, its values in lanes: every hex's 5 values first
 * (they are all needed when none is below, the usual case: the step is taken), then the
 * same scan in the visiting order for the first hex with one below stop.  The values of the
 * hexes the scalar loop would not have reached are written too; c->mv is read only when none
 * is below, and then both computed every value. */
static int moved_below(struct nodecache *c, const double x[3], double stop)
{
	for (int i = 0; i < c->nh; i++)
		cache_at(c, i, x);
	for (int b = 0; b < c->nh; b += DL)
		hexi_smooth_moved_vals((const double(*)[24])c->p + b, (const double(*)[4])c->det + b,
		                       (const double(*)[4])c->len2 + b, c->nh - b < DL ? c->nh - b : DL, c->mv + b);
	for (int r = 0; r < c->nh; r++) {
		int i = c->order[r], below = 0;
		for (int j = 0; j < 5; j++)
			below |= c->mv[i][j] < stop;
		if (below) {
			memmove(c->order + 1, c->order, (size_t)r * sizeof *c->order);
			c->order[0] = i;
			return 1;
		}
	}
	return 0;
}

int hexi_moved_below(int nh, const double (*p)[24], const int *local, const double x[3], const double (*det)[4],
                     const double (*len2)[4], double stop, int lanes, double (*mv)[5])
{
	struct nodecache *c = malloc(sizeof *c);
	if (!c)
		return -2;
	c->nh = nh;
	for (int i = 0; i < nh; i++) {
		memcpy(c->p[i], p[i], sizeof c->p[i]);
		memcpy(c->det[i], det[i], sizeof c->det[i]);
		memcpy(c->len2[i], len2[i], sizeof c->len2[i]);
		c->local[i] = local[i], c->order[i] = i;
	}
	int below = (lanes ? moved_below : moved_below_scalar)(c, x, stop);
	int first = below ? c->order[0] : -1;
	if (!below)
		memcpy(mv, c->mv, (size_t)nh * sizeof *mv);
	free(c);
	return first;
}

/* node_cost(c, x) in *f (bit for bit: the same corners summed in the same order), and the
 * gradient and Hessian of node_cost in x (analytic, see hexi_corner_cost_derivs); returns 0
 * when a corner is not positive (g and H then incomplete). */
static int node_cost_with_derivs(struct nodecache *c, const double x[3], double *f, double g[3], double H[3][3])
{
	for (int i = 0; i < c->nh; i++)
		cache_at(c, i, x);
	return derivs_lanes((const double(*)[24])c->p, c->local, c->nh, f, g, H);
}

/* The node's free directions: the axes inside, the tangent plane of its surface, the tangent
 * of its curve (from the current positions); returns how many. */
static int free_basis(const struct smoother *s, const struct snode *nd, double b[3][3])
{
	memset(b, 0, 9 * sizeof **b);
	if (nd->dim == 3) {
		b[0][0] = b[1][1] = b[2][2] = 1;
		return 3;
	}
	int32_t ent;
	hex_mesh_node_dim(s->m, nd->id, &ent);
	if (nd->dim == 1)
		return hexi_bnd_node_tangent(s->m, s->a, nd->id, ent, b[0]) ? 1 : 0;
	double nr[3];
	if (!hexi_bnd_node_normal(s->m, s->a, nd->id, ent, nr))
		return 0;
	int ax = fabs(nr[0]) < fabs(nr[1]) ? (fabs(nr[0]) < fabs(nr[2]) ? 0 : 2) : (fabs(nr[1]) < fabs(nr[2]) ? 1 : 2);
	double e[3] = {0, 0, 0};
	e[ax] = 1;
	double t = dot(e, nr);
	for (int c = 0; c < 3; c++)
		b[0][c] = e[c] - t * nr[c];
	double l = sqrt(dot(b[0], b[0]));
	for (int c = 0; c < 3; c++)
		b[0][c] /= l;
	b[1][0] = nr[1] * b[0][2] - nr[2] * b[0][1];
	b[1][1] = nr[2] * b[0][0] - nr[0] * b[0][2];
	b[1][2] = nr[0] * b[0][1] - nr[1] * b[0][0];
	return 2;
}

/* The point at coordinates t of the free basis from x, back on the reconstructed boundary. */
static void basis_point(const struct smoother *s, const struct snode *nd, const double x[3], double b[3][3], int d,
                        const double t[3], double out[3])
{
	memcpy(out, x, 3 * sizeof *out);
	for (int i = 0; i < d; i++)
		for (int c = 0; c < 3; c++)
			out[c] += t[i] * b[i][c];
	project(s, nd, out);
}

/* Solve (H + lambda I) y = -g for d <= 3 by Cholesky, raising lambda until it is positive
 * definite (a Levenberg-Marquardt safeguard of the Newton step); 0 when it fails. */
static int damped_newton(int d, const double H[3][3], const double g[3], double y[3])
{
	double scale = 0;
	for (int i = 0; i < d; i++)
		scale = fabs(H[i][i]) > scale ? fabs(H[i][i]) : scale;
	if (!(scale > 0) || !isfinite(scale))
		return 0;
	for (double lambda = 0; lambda < 1e6 * scale; lambda = lambda ? 10 * lambda : 1e-6 * scale) {
		double L[3][3] = {{0}};
		int ok = 1;
		for (int i = 0; i < d && ok; i++)
			for (int j = 0; j <= i && ok; j++) {
				double v = H[i][j] + (i == j ? lambda : 0);
				for (int k = 0; k < j; k++)
					v -= L[i][k] * L[j][k];
				if (i == j) {
					ok = v > 1e-14 * scale;
					L[i][i] = ok ? sqrt(v) : 0;
				} else
					L[i][j] = v / L[j][j];
			}
		if (!ok)
			continue;
		double z[3];
		for (int i = 0; i < d; i++) {
			z[i] = -g[i];
			for (int k = 0; k < i; k++)
				z[i] -= L[i][k] * z[k];
			z[i] /= L[i][i];
		}
		for (int i = d - 1; i >= 0; i--) {
			y[i] = z[i];
			for (int k = i + 1; k < d; k++)
				y[i] -= L[k][i] * y[k];
			y[i] /= L[i][i];
		}
		return 1;
	}
	return 0;
}

/* A boundary node's gradient and Hessian in its free basis, through the projection onto
 * the reconstructed boundary: central differences of step h from 1 + 2d + 2d(d-1) values of
 * node_cost; 0 when one is not finite. */
static int fd_derivs(const struct smoother *s, const struct snode *nd, struct nodecache *nc, const double x[3],
                     double b[3][3], int d, double len, double f0, double g[3], double H[3][3])
{
	double h = 1e-3 * len, fp[3], fm[3], z[3] = {0, 0, 0}, q[3];
	for (int i = 0; i < d; i++) {
		z[i] = h, basis_point(s, nd, x, b, d, z, q), fp[i] = node_cost(nc, q);
		z[i] = -h, basis_point(s, nd, x, b, d, z, q), fm[i] = node_cost(nc, q);
		z[i] = 0;
		if (!isfinite(fp[i]) || !isfinite(fm[i]))
			return 0;
		g[i] = (fp[i] - fm[i]) / (2 * h);
		H[i][i] = (fp[i] - 2 * f0 + fm[i]) / (h * h);
	}
	for (int i = 0; i < d; i++)
		for (int j = i + 1; j < d; j++) {
			double v[4];
			for (int k = 0; k < 4; k++) {
				z[i] = k & 1 ? -h : h, z[j] = k & 2 ? -h : h;
				basis_point(s, nd, x, b, d, z, q);
				v[k] = node_cost(nc, q);
			}
			z[i] = z[j] = 0;
			if (!isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2]) || !isfinite(v[3]))
				return 0;
			H[i][j] = H[j][i] = (v[0] - v[1] - v[2] + v[3]) / (4 * h * h);
		}
	return 1;
}

/* One damped Newton step of node nd on the objective, with its derivatives in its free basis
 * (analytic inside, finite differences through the projection on the boundary) and a
 * backtracking line search.  A step is taken only when it lowers the objective and keeps
 * every hex of the node at or above min(its minimum before, floor), so the minimum over the
 * smoothed hexes never falls below floor.  Returns the relative decrease of the objective
 * (0 when the node stays). */
static double newton_step(struct smoother *s, const struct snode *nd, struct nodecache *nc, double floor, int bounded)
{
	struct hex_mesh *m = s->m;
	double *x = m->xyz + 3 * (size_t)nd->id, b[3][3];
	int d = free_basis(s, nd, b);
	if (!d)
		return 0;
	double len = laplace_len(s, nd);
	if (!(len > 0))
		return 0;
	cache_node_fixed(s, nd->id, nc, bounded);
	double f0, g[3], H[3][3], z[3] = {0, 0, 0}, q[3];
	if (nd->dim == 3) {
		/* inside: the free basis is the axes, so the exact derivatives in x are the ones;
		 * the objective comes with them (node_cost_with_derivs) */
		int ok = node_cost_with_derivs(nc, x, &f0, g, H);
		if (!isfinite(f0) || !ok)
			return 0;
	} else {
		f0 = node_cost(nc, x);
		if (!isfinite(f0))
			return 0;
		if (!fd_derivs(s, nd, nc, x, b, d, len, f0, g, H))
			return 0;
	}
	double y[3];
	if (!damped_newton(d, (const double(*)[3])H, g, y))
		return 0;
	double ly = 0, slope = 0;
	for (int i = 0; i < d; i++)
		ly += y[i] * y[i], slope += g[i] * y[i];
	ly = sqrt(ly);
	if (!(slope < 0) || !(ly > 1e-9 * len))
		return 0;
	double alpha = ly > 0.5 * len ? 0.5 * len / ly : 1; /* a step of at most half an edge */
	/* The bar is need = min(the node's minimum before, floor).  A trial at or above floor
	 * passes whatever the minimum before was, so that minimum (a full pass over the node's
	 * hexes) is computed only for a trial below floor: the same answers, fewer corners.
	 * When bounded (see newton_pass) every hex of the smoothed set is at or above floor
	 * through the sweep (floor is their minimum at its start, and each move keeps the
	 * node's hexes at or above it), so the minimum before is too and a trial below floor
	 * fails; the corners the node does not move are at or above floor: only its moved
	 * corners and its hexes' centres are tested, with the moved corners' values from
	 * node_cost.  The same answers again. */
	double before = HUGE_VAL;
	int have_before = 0;
	for (int ls = 0; ls < 12; ls++, alpha *= 0.5) {
		for (int i = 0; i < d; i++)
			z[i] = alpha * y[i];
		basis_point(s, nd, x, b, d, z, q);
		double f = node_cost(nc, q);
		if (!(f < f0 + 1e-4 * alpha * slope))
			continue;
		if (bounded) {
			if (moved_below(nc, q, floor))
				continue;
		} else if (cached_min_below(nc, q, floor) < floor) {
			if (!have_before)
				before = cached_min(nc, x), have_before = 1;
			if (!(before < floor) || cached_min_below(nc, q, before) < before)
				continue;
		}
		memcpy(x, q, sizeof q);
		note_move(s, (size_t)(nd - s->node));
		if (bounded) /* moved_below computed every value the move changed: keep them */
			for (int i = 0; i < nc->nh; i++) {
				int32_t t = nc->tix[i];
				int k = nc->local[i];
				s->sj[t][k] = nc->mv[i][0];
				for (int j = 0; j < 3; j++)
					s->sj[t][corner_nb[k][j]] = nc->mv[i][j + 1];
				s->sj[t][8] = nc->mv[i][4];
				s->sjok[t] |= moved_mask(k);
			}
		return (f0 - f) / f0;
	}
	return 0;
}

/* Minimum scaled Jacobian of the smoothed hexes (from the table: hex_sj's, bit for bit). */
static double set_min(struct smoother *s)
{
	double mn = HUGE_VAL;
	for (size_t i = 0; i < s->nh; i++) {
		double q = table_hex_sj(s, (int32_t)i);
		mn = q < mn ? q : mn;
	}
	return mn;
}

/* Whether every coordinate of the smoothed hexes' nodes is below lim in magnitude.  Below
 * 1e100 every scaled Jacobian is finite or -1 (no product of three differences overflows),
 * never NaN, so a hex's minimum (scaled_jac, which starts from the centre) is at most each
 * of its corners' values, whatever the order: a sweep (whose steps are at most half an edge)
 * stays far from overflow.  NaN is skipped by one minimum and not the other. */
static int coords_below(const struct smoother *s, double lim)
{
	for (size_t i = 0; i < s->nh; i++) {
		const int32_t *hn = s->m->hex + 8 * (size_t)s->hl[i];
		for (int c = 0; c < 8; c++) {
			const double *x = s->m->xyz + 3 * (size_t)hn[c];
			if (!(fabs(x[0]) < lim && fabs(x[1]) < lim && fabs(x[2]) < lim))
				return 0;
		}
	}
	return 1;
}

/* Pass 2: node-wise damped Newton on the objective (see node_cost), every free node in
 * ascending order, until no node lowers its objective by more than 1e-4 of it; the floor,
 * the minimum over the smoothed hexes at the start of each sweep, never drops. */
static void newton_pass(struct smoother *s, int iterations, uint8_t *moved, struct nodecache *nc, uint8_t *act)
{
	const struct hex_adj *a = s->a;
	/* Active set: the first sweep visits every node, later sweeps the nodes that share a hex
	 * with a node the sweep before moved by more than 1e-4 of its objective (the others'
	 * objectives have not changed, so their Newton step would be the same no-op). */
	memset(act, 1, s->nnode);
	for (int it = 0; it < iterations; it++) {
		double floor = set_min(s), gain = 0;
		int bounded = coords_below(s, 1e100);
		for (size_t i = 0; i < s->nnode; i++) {
			int32_t n = s->node[i].id;
			if (!(act[i] & 1))
				continue;
			if (a->off[n + 1] - a->off[n] > 64)
				continue; /* the cache holds 64 hexes: a node with more stays for pass 3 */
			double r = newton_step(s, &s->node[i], nc, floor, bounded);
			if (r > 0)
				moved[i] = 1;
			gain = r > gain ? r : gain;
			if (r > 1e-4)
				for (int32_t j = a->off[n]; j < a->off[n + 1]; j++)
					for (int c = 0; c < 8; c++) {
						int32_t k = s->slot[a->hex[8 * (size_t)a->list[j] + c]];
						if (k)
							act[k - 1] |= 2;
					}
		}
		if (gain < 1e-4)
			break;
		for (size_t i = 0; i < s->nnode; i++)
			act[i] >>= 1;
	}
}

/* ---------------------------------------------------------------- the pattern trials in lanes */

/* A pattern round tries the 6 positions X[d] around the node in order, each by
 * cached_min_below_scalar(c, X[d], nextafter(bestq, +inf)) with bestq the best so far (from the
 * node's minimum cur): trial d is taken when its minimum m_d over the node's hexes is above
 * bestq, and bestq becomes m_d (a value below the stop is at most bestq, so an early stop is
 * a refusal).  In lanes (trials_lanes) the 6 trials go together, hex by hex: lane d holds the
 * node at X[d], and each lane does corner_sj's and centre_sj's operations on the same points
 * in their order (-ffp-contract=off), so every (trial, hex) value has the scalar loop's bits. */

/* The lanes: up to 4 trials (those not refused yet) at a time, one vector of 4 doubles with
 * AVX2 or AVX-512 (two of 2 without). */
#define TL 4
#define TEACH(s) for (int s = 0; s < TL; s++)
typedef double tlanes[TL];

/* corner_sj's value from its length product's root l and quotient t (l > 0 ? t : -1), into
 * m (v < m ? v : m).  The quotient taken whatever l, in a loop of its own: a quotient under
 * the condition (which may trap) keeps the loop from vectorising. */
static inline __attribute__((always_inline)) void lane_pick_min(const double *l, const double *t, double *m)
{
	TEACH(s)
	{
		double v = l[s] > 0 ? t[s] : -1;
		m[s] = v < m[s] ? v : m[s];
	}
}

/* Coordinate y of corner c of lane s's hex: the node (corner K) at X[.][s], the other corners
 * fixed (the same in every lane, so the compiler computes what depends on them alone once,
 * outside the lanes: the same operations, the same bits). */
#define TP(c, y, s) ((c) == K ? X[y][s] : p[3 * (c) + (y)])

/* corner_sj of corner q in every lane, into m as cached_min_below's minimum takes it. */
static inline __attribute__((always_inline)) void lane_sj_min(const double p[24], const int K, const int q,
                                                              const tlanes X[3], double *m)
{
	const int a = corner_nb[q][0], b = corner_nb[q][1], e = corner_nb[q][2];
	tlanes l, t;
	TEACH(s)
	{
		double u[3], v[3], w[3];
		LANE_UNROLL
		for (int c = 0; c < 3; c++) {
			u[c] = TP(a, c, s) - TP(q, c, s);
			v[c] = TP(b, c, s) - TP(q, c, s);
			w[c] = TP(e, c, s) - TP(q, c, s);
		}
		l[s] = sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) *
		            (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
		t[s] = det3(u, v, w) / l[s];
	}
	lane_pick_min(l, t, m);
}

/* centre_sj in every lane, into m likewise. */
static inline __attribute__((always_inline)) void lane_centre_min(const double p[24], const int K, const tlanes X[3],
                                                                  double *m)
{
	tlanes l, t;
	TEACH(s)
	{
		double x[3][3];
		LANE_UNROLL
		for (int c = 0; c < 3; c++) {
			x[0][c] = (TP(1, c, s) + TP(2, c, s) + TP(5, c, s) + TP(6, c, s)) -
			          (TP(0, c, s) + TP(3, c, s) + TP(4, c, s) + TP(7, c, s));
			x[1][c] = (TP(2, c, s) + TP(3, c, s) + TP(6, c, s) + TP(7, c, s)) -
			          (TP(0, c, s) + TP(1, c, s) + TP(4, c, s) + TP(5, c, s));
			x[2][c] = (TP(4, c, s) + TP(5, c, s) + TP(6, c, s) + TP(7, c, s)) -
			          (TP(0, c, s) + TP(1, c, s) + TP(2, c, s) + TP(3, c, s));
		}
		l[s] = sqrt((x[0][0] * x[0][0] + x[0][1] * x[0][1] + x[0][2] * x[0][2]) *
		            (x[1][0] * x[1][0] + x[1][1] * x[1][1] + x[1][2] * x[1][2]) *
		            (x[2][0] * x[2][0] + x[2][1] * x[2][1] + x[2][2] * x[2][2]));
		t[s] = det3(x[0], x[1], x[2]) / l[s];
	}
	lane_pick_min(l, t, m);
}
#undef TP

/* Hex p with its node (corner K, a constant where inlined) at lane s's position X[.][s]: its
 * minimum q[s] as cached_min_below forms it (fixed, the node's corner, its 3 neighbours', the
 * centre), lane by lane. */
static inline __attribute__((always_inline)) void trial_hex(const double p[24], const int K, const tlanes X[3],
                                                            double fixed, double *q)
{
	TEACH(s) q[s] = fixed;
	lane_sj_min(p, K, K, X, q);
	lane_sj_min(p, K, corner_nb[K][0], X, q);
	lane_sj_min(p, K, corner_nb[K][1], X, q);
	lane_sj_min(p, K, corner_nb[K][2], X, q);
	lane_centre_min(p, K, X, q);
}

/* trial_hex with the node at corner k of hex p, made for each k. */
DERIV_TARGETS static void hexi_smooth_trial_hex(const double p[24], int k, const tlanes X[3], double fixed, double *q)
{
	switch (k) {
	case 0: trial_hex(p, 0, X, fixed, q); break;
	case 1: trial_hex(p, 1, X, fixed, q); break;
	case 2: trial_hex(p, 2, X, fixed, q); break;
	case 3: trial_hex(p, 3, X, fixed, q); break;
	case 4: trial_hex(p, 4, X, fixed, q); break;
	case 5: trial_hex(p, 5, X, fixed, q); break;
	case 6: trial_hex(p, 6, X, fixed, q); break;
	default: trial_hex(p, 7, X, fixed, q); break;
	}
}

/* The same values for lanes of different hexes: lane s is hex hp[s] with its node (corner
 * k[s]) at X[.][s].  Each lane's hex is read twice: as it is (P, for the centre, whose sums
 * run in the hex's corner order) and renumbered so the node is corner 0 (Q: corner c of Q is
 * corner canon[k][c] of P, a rotation that keeps every corner's frame in order, so corner c
 * of Q has corner canon[k][c]'s vectors, the same differences of the same points: the own
 * corner is Q's 0, its neighbours corner_nb[k][0..2] are Q's 1, 3 and 4), so the corners are
 * read by constant indices. */
static inline __attribute__((always_inline)) void pair_sj_min(const tlanes Q[8][3], const int q, double *m)
{
	const int a = corner_nb[q][0], b = corner_nb[q][1], e = corner_nb[q][2];
	tlanes l, t;
	TEACH(s)
	{
		double u[3], v[3], w[3];
		LANE_UNROLL
		for (int c = 0; c < 3; c++) {
			u[c] = Q[a][c][s] - Q[q][c][s];
			v[c] = Q[b][c][s] - Q[q][c][s];
			w[c] = Q[e][c][s] - Q[q][c][s];
		}
		l[s] = sqrt((u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) *
		            (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]));
		t[s] = det3(u, v, w) / l[s];
	}
	lane_pick_min(l, t, m);
}

DERIV_TARGETS static void hexi_smooth_trial_pairs(const double *const hp[TL], const int k[TL], const tlanes X[3],
                                                  const double fixed[TL], double *q)
{
	tlanes P[8][3], Q[8][3], l, t;
	for (int s = 0; s < TL; s++) {
		for (int c = 0; c < 8; c++)
			for (int y = 0; y < 3; y++)
				P[c][y][s] = hp[s][3 * c + y];
		for (int y = 0; y < 3; y++)
			P[k[s]][y][s] = X[y][s];
		const int8_t *r = canon[k[s]];
		for (int c = 0; c < 8; c++)
			if (c != 6)
				for (int y = 0; y < 3; y++)
					Q[c][y][s] = P[r[c]][y][s];
		q[s] = fixed[s];
	}
	pair_sj_min((const tlanes(*)[3])Q, 0, q);
	pair_sj_min((const tlanes(*)[3])Q, 1, q);
	pair_sj_min((const tlanes(*)[3])Q, 3, q);
	pair_sj_min((const tlanes(*)[3])Q, 4, q);
	TEACH(s) lane_centre(&P[0][0][0], TL, s, &l[s], &t[s]);
	lane_pick_min(l, t, q);
}

/* cached_min_below_scalar's answer with the hexes in lanes, 4 at a time in the visiting
 * order (hexi_smooth_trial_pairs, every lane the same position x): the same values, their
 * minimum in the same order, and the same stop (at the first hex in order whose minimum takes
 * it below stop, which then goes first): the same value, or a value below stop when the
 * scalar loop stops too (its callers ask only whether it is below stop; a hex whose fixed
 * corners are below stop has its moved values computed as well here, which only lowers the
 * value returned below stop). */
static double cached_min_below(struct nodecache *c, const double x[3], double stop)
{
	double mn = HUGE_VAL;
	tlanes Xl[3];
	TEACH(s)
	for (int y = 0; y < 3; y++)
		Xl[y][s] = x[y];
	for (int r = 0; r < c->nh; r += TL) {
		const double *hp[TL];
		int kk[TL], n = c->nh - r < TL ? c->nh - r : TL;
		double fx[TL], q[TL];
		TEACH(s)
		{
			int i = c->order[r + (s < n ? s : n - 1)]; /* the lanes past the last repeat it */
			hp[s] = c->p[i], kk[s] = c->local[i], fx[s] = c->fixed[i];
		}
		hexi_smooth_trial_pairs(hp, kk, (const tlanes *)Xl, fx, q);
		for (int s = 0; s < n; s++) {
			mn = q[s] < mn ? q[s] : mn;
			if (mn < stop) {
				int i = c->order[r + s];
				memmove(c->order + 1, c->order, (size_t)(r + s) * sizeof *c->order);
				c->order[0] = i;
				return mn;
			}
		}
	}
	return mn;
}

/* Hex i first in the cache's visiting order (it refused a trial: it probably refuses the next). */
static void visit_first(struct nodecache *c, int i)
{
	int r = 0;
	while (c->order[r] != i)
		r++;
	memmove(c->order + 1, c->order, (size_t)r * sizeof *c->order);
	c->order[0] = i;
}

/* The round of trials X[0..5] from the node's minimum cur, the scalar way (the loop
 * trials_lanes replaced, kept for tests/unit/test_smooth.c): the trial taken last (-1: none),
 * the best value in *best. */
static int trials_scalar(struct nodecache *c, const double X[6][3], double cur, double *best)
{
	double bestq = cur;
	int bd = -1;
	for (int d = 0; d < 6; d++) {
		double q = cached_min_below_scalar(c, X[d], nextafter(bestq, HUGE_VAL));
		if (q > bestq)
			bestq = q, bd = d;
	}
	*best = bestq;
	return bd;
}

/* trials_scalar's answer with the 6 trials in lanes, hex by hex in the visiting order (the
 * last 1 or 2 trials several hexes at a time, in lanes of (hex, trial) pairs).
 * Lane d is refused once its minimum so far is below stop = nextafter(cur, +inf), that is at
 * most cur: its m_d is at most cur, at most every bestq, which trials_scalar refuses too.
 * Once every lane is refused the rest cannot change that; a lane never refused has visited
 * every hex, so its minimum is m_d: the same values, the minimum of the same (trial, hex)
 * values (never NaN: each starts from the fixed corners' minimum, never NaN, and takes a value
 * only when it is smaller; so a minimum's value does not depend on the visiting order, but
 * for the sign of a zero, which no caller can tell: they compare it, take nextafter up and
 * subtract it from a different value), taken as trials_scalar takes them (m_d > bestq, in
 * the trials' order).  The visiting order is a heuristic only (which hex refuses first): each
 * refused trial's first refusing hex goes first, in the trials' order, as trials_scalar's
 * early stops leave it. */
static int trials_lanes(struct nodecache *c, const double X[6][3], double cur, double *best)
{
	double mn[6], stop = nextafter(cur, HUGE_VAL);
	int alive = 0x3f, by[6];
	for (int d = 0; d < 6; d++)
		mn[d] = HUGE_VAL;
	for (int r = 0; r < c->nh && alive;) {
		int id[6], na = 0;
		for (int d = 0; d < 6; d++)
			if (alive >> d & 1)
				id[na++] = d;
		if (na > 2) { /* one hex, the trials in lanes (the fixed corners' terms computed once) */
			int i = c->order[r++];
			for (int g = 0; g < na; g += TL) {
				tlanes Xl[3], q;
				TEACH(s)
				{
					int d = id[g + s < na ? g + s : na - 1]; /* the lanes past the last repeat it */
					for (int y = 0; y < 3; y++)
						Xl[y][s] = X[d][y];
				}
				hexi_smooth_trial_hex(c->p[i], c->local[i], (const tlanes *)Xl, c->fixed[i], q);
				for (int s = 0; s < TL && g + s < na; s++) {
					int d = id[g + s];
					mn[d] = q[s] < mn[d] ? q[s] : mn[d];
					if (mn[d] < stop)
						alive &= ~(1 << d), by[d] = i;
				}
			}
			continue;
		}
		/* 1 or 2 trials left (most of them taken, so they visit every hex): the next 4 / na
		 * hexes for each at once, each lane a (hex, trial) pair, taken in the visiting order;
		 * a pair of a trial refused at an earlier hex of the same lanes is not used */
		const double *hp[TL];
		int kk[TL], pd[TL], pi[TL], np = 0;
		double fx[TL];
		tlanes Xl[3], q;
		for (; r < c->nh && np + na <= TL; r++)
			for (int j = 0; j < na; j++, np++) {
				int i = c->order[r];
				hp[np] = c->p[i], kk[np] = c->local[i], fx[np] = c->fixed[i], pd[np] = id[j], pi[np] = i;
			}
		TEACH(s)
		{
			int t = s < np ? s : np - 1; /* the lanes past the last repeat it */
			hp[s] = hp[t], kk[s] = kk[t], fx[s] = fx[t];
			for (int y = 0; y < 3; y++)
				Xl[y][s] = X[pd[t]][y];
		}
		hexi_smooth_trial_pairs(hp, kk, (const tlanes *)Xl, fx, q);
		for (int t = 0; t < np; t++) {
			int d = pd[t];
			if (!(alive >> d & 1))
				continue;
			mn[d] = q[t] < mn[d] ? q[t] : mn[d];
			if (mn[d] < stop)
				alive &= ~(1 << d), by[d] = pi[t];
		}
	}
	for (int d = 0; d < 6; d++)
		if (!(alive >> d & 1))
			visit_first(c, by[d]);
	double bestq = cur;
	int bd = -1;
	for (int d = 0; d < 6; d++)
		if (alive >> d & 1 && mn[d] > bestq)
			bestq = mn[d], bd = d;
	*best = bestq;
	return bd;
}

double hexi_min_below(int nh, const double (*p)[24], const int *local, const double *fixed, const double x[3],
                      double stop, int lanes, int *first)
{
	struct nodecache *c = malloc(sizeof *c);
	if (!c)
		return NAN;
	c->nh = nh;
	for (int i = 0; i < nh; i++) {
		memcpy(c->p[i], p[i], sizeof c->p[i]);
		c->local[i] = local[i], c->fixed[i] = fixed[i], c->order[i] = i;
	}
	double v = (lanes ? cached_min_below : cached_min_below_scalar)(c, x, stop);
	*first = c->order[0];
	free(c);
	return v;
}

int hexi_pattern_trials(int nh, const double (*p)[24], const int *local, const double *fixed, const double X[6][3],
                        double cur, int lanes, double *best)
{
	struct nodecache *c = malloc(sizeof *c);
	if (!c)
		return -2;
	c->nh = nh;
	for (int i = 0; i < nh; i++) {
		memcpy(c->p[i], p[i], sizeof c->p[i]);
		c->local[i] = local[i], c->fixed[i] = fixed[i], c->order[i] = i;
	}
	int bd = (lanes ? trials_lanes : trials_scalar)(c, X, cur, best);
	free(c);
	return bd;
}

/* Whether a corner the node does not move is at or below cur (its hexes' minimum). */
static int fixed_at_min(const struct nodecache *c, double cur)
{
	int at = 0;
	for (int h = 0; h < c->nh; h++)
		at |= c->fixed[h] <= cur;
	return at;
}

/* Pass 3: pattern search on the node's worst hex, for nodes whose hexes are below 0.9
 * (inverted hexes have a negative objective, so they are untangled first). */
static void pattern_pass(struct smoother *s, int iterations, uint8_t *moved, struct nodecache *nc)
{
	struct hex_mesh *m = s->m;
	static const double dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
	for (int it = 0; it < iterations; it++) {
		double sweep_gain = 0; /* largest gain of the sweep: stop when it is negligible */
		for (size_t i = 0; i < s->nnode; i++) {
			struct snode *nd = &s->node[i];
			double *x = m->xyz + 3 * (size_t)nd->id, cur;
			if (unchanged_since(s, i, s->seen_at[i]))
				continue; /* the same look as last time: above the bar, or a search that
				           * found no better position (a node that moved is changed) */
			int cached = s->a->off[nd->id + 1] - s->a->off[nd->id] <= 64;
			if (cached) {
				cache_node(s, nd->id, nc);
				cur = cached_min_now(s, nc, x); /* = local_min, bit for bit */
			} else
				cur = local_min(s, nd->id);
			s->seen_at[i] = s->tick;
			if (cur >= 0.9)
				continue;
			/* A corner the node does not move at the minimum refuses every trial (each
			 * trial's bar is just above the minimum, and those corners are the same at
			 * every trial): the search would end where it is. */
			if (cached && fixed_at_min(nc, cur))
				continue;
			double step = 0.25 * laplace_len(s, nd);
			for (int level = 0, rounds = 0; level < 6 && step > 0 && rounds < 24; rounds++) {
				double bestq = cur, bestp[3], X[6][3];
				for (int d = 0; d < 6; d++) {
					for (int c = 0; c < 3; c++)
						X[d][c] = x[c] + step * dirs[d][c];
					project(s, nd, X[d]);
				}
				if (cached) { /* cached_min_below's answers, the 6 trials in lanes */
					int d = trials_lanes(nc, (const double(*)[3])X, cur, &bestq);
					if (d >= 0)
						memcpy(bestp, X[d], sizeof bestp);
				} else
					for (int d = 0; d < 6; d++) {
						double q = try_at(s, nd->id, X[d]);
						if (q > bestq)
							bestq = q, memcpy(bestp, X[d], sizeof bestp);
					}
				if (bestq > cur + 1e-9) {
					memcpy(x, bestp, sizeof bestp);
					note_move(s, i);
					sweep_gain = bestq - cur > sweep_gain ? bestq - cur : sweep_gain;
					cur = bestq;
					moved[i] = 1;
					if (cached && fixed_at_min(nc, cur))
						break; /* the same from here on */
				} else {
					step *= 0.5;
					level++;
				}
			}
		}
		if (sweep_gain < 1e-4)
			break;
	}
}

static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

int hex_smooth(struct hex_mesh *m, const uint8_t *set, const struct hex_smooth_opts *o,
               struct hex_smooth_stats *st, struct hex_err *err)
{
	return hex_smooth_moved(m, set, o, st, NULL, NULL, err);
}

/* The adjacency of the smoothed region: the set's nodes and `layers` rings hold the smoothed
 * hexes; the candidates' boundary quads, their neighbours' quads and the curve pieces two
 * steps along read lists up to four rings further.  SMOOTH_MARGIN rings beyond the layers
 * cover them with room to spare, so every list the smoother reads is complete and the result
 * is the one of the whole-mesh adjacency, at the region's cost.  Without a set (the whole
 * mesh) or with more rings than a level holds, the whole mesh's. */
#define SMOOTH_MARGIN 6
static int smooth_adj(struct hex_adj *a, const struct hex_mesh *m, const uint8_t *set, int layers,
                      struct hex_err *err)
{
	int rings = layers + SMOOTH_MARGIN;
	if (!set || rings > 250)
		return hex_adj_build(a, m, err);
	uint8_t *level = hexi_big_alloc_whole(m->nnodes + 1); /* set whole */
	if (!level)
		return hex_err_set(err, HEX_ENOMEM, "smooth: out of memory");
	memset(level, 0xff, m->nnodes + 1);
	for (size_t h = 0; h < m->nhexes; h++)
		if (set[h])
			for (int c = 0; c < 8; c++)
				level[m->hex[8 * h + c]] = 0;
	struct hexi_blocks blk = {0, NULL};
	(void)hexi_blocks_build(m, &blk); /* NULL ranges when out of memory: whole passes */
	hexi_region_levels(m, &blk, level, rings);
	int rc = hexi_adj_build_local(a, m, &blk, level, rings, err);
	hexi_blocks_free(&blk);
	hexi_big_free(level);
	return rc;
}

int hex_smooth_moved(struct hex_mesh *m, const uint8_t *set, const struct hex_smooth_opts *o,
                     struct hex_smooth_stats *st, int32_t **moved_ids, size_t *nmoved, struct hex_err *err)
{
	if (moved_ids)
		*moved_ids = NULL, *nmoved = 0;
	struct hex_smooth_opts def;
	struct hex_smooth_stats dummy;
	if (!o) {
		hex_smooth_defaults(&def);
		o = &def;
	}
	if (!st)
		st = &dummy;
	memset(st, 0, sizeof *st);
	if (o->layers < 0 || o->iterations < 0)
		return hex_err_set(err, HEX_EARG, "smooth: layers and iterations must be 0 or more");
	struct hex_adj a;
	int rc = smooth_adj(&a, m, set, o->layers, err);
	if (rc)
		return rc;
	uint8_t *in = calloc(m->nhexes + 1, 1);
	int32_t *hl = NULL, *nl = NULL, *seen = NULL;
	double *start = NULL; /* the free nodes' positions before (moved_ids) */
	struct smoother s = {m, &a, in, NULL, 0, NULL, 0, 0, NULL, NULL, 0, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL};
	size_t nh = 0, capn = 0, nn = 0;
	s.bf = hexi_sparse_calloc(m->nhexes + 1, 1); /* pages near the set only */
	if (!in || !s.bf)
		goto nomem;
	/* The smoothed hexes: the set plus `layers` rings of hexes sharing a node. */
	hl = malloc((m->nhexes + 1) * sizeof *hl);
	if (!hl)
		goto nomem;
	for (size_t h = 0; h < m->nhexes; h++)
		if (!set || set[h])
			in[h] = 1, hl[nh++] = (int32_t)h;
	size_t from = 0;
	for (int layer = 0; layer < o->layers && set; layer++) {
		size_t end = nh;
		for (size_t i = (size_t)from; i < end; i++) {
			const int32_t *hn = m->hex + 8 * (size_t)hl[i];
			for (int c = 0; c < 8; c++)
				for (int32_t j = a.off[hn[c]]; j < a.off[hn[c] + 1]; j++)
					if (!in[a.list[j]])
						in[a.list[j]] = 1, hl[nh++] = a.list[j];
		}
		from = end;
	}
	st->hexes = nh;
	s.hl = hl, s.nh = nh;
	/* Candidate nodes: nodes of the smoothed hexes, sorted, unique. */
	capn = 8 * nh + 1;
	nl = malloc(capn * sizeof *nl);
	if (!nl)
		goto nomem;
	for (size_t i = 0; i < nh; i++)
		for (int c = 0; c < 8; c++)
			nl[nn++] = m->hex[8 * (size_t)hl[i] + c];
	qsort(nl, nn, sizeof *nl, cmp_i32);
	{
		size_t u = 0;
		for (size_t i = 0; i < nn; i++)
			if (!u || nl[i] != nl[u - 1])
				nl[u++] = nl[i];
		nn = u;
	}
	const struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	int has_geom = g && g->attach == HEX_ATTACH_NODE && g->type == HEX_I32 && g->ncomp >= 2 && g->count == m->nnodes;
	s.node = malloc((nn + 1) * sizeof *s.node);
	seen = malloc(2 * 256 * sizeof *seen);
	if (!s.node || !seen)
		goto nomem;
	for (size_t i = 0; i < nn; i++) {
		int32_t n = nl[i], ent;
		int fixed = 0;
		for (int32_t j = a.off[n]; j < a.off[n + 1]; j++)
			fixed |= !in[a.list[j]];
		if (fixed)
			continue;
		int dim = has_geom ? hex_mesh_node_dim(m, n, &ent) : 3;
		int bnd = is_boundary_node(&s, n);
		if (bnd && (dim == 3 || dim == 0))
			continue; /* vertices, and boundary nodes without a classification, stay */
		if (!bnd && dim < 3)
			continue; /* an internal surface, curve or vertex (e.g. between materials): stays */
		struct snode *nd = &s.node[s.nnode];
		nd->id = n, nd->dim = dim, nd->off = s.npiece, nd->n = 0;
		if (dim == 2) {
			/* Original boundary quads of the surface at n and at its boundary neighbours. */
			int nseen = 0;
			if (add_quads_at(&s, n, ent, seen, &nseen))
				goto nomem;
			int32_t nb[64]; /* boundary-face neighbours of n */
			int k = 0;
			for (int32_t j = a.off[n]; j < a.off[n + 1]; j++) {
				const int32_t *hn = m->hex + 8 * (size_t)a.list[j];
				for (int f = 0; f < 6; f++) {
					int has = 0;
					for (int c = 0; c < 4; c++)
						has |= hn[hex_face_nodes[f][c]] == n;
					if (!has || !(bnd_faces(&s, a.list[j]) >> f & 1))
						continue;
					for (int c = 0; c < 4; c++) {
						int32_t x = hn[hex_face_nodes[f][c]];
						int dup = x == n;
						for (int t = 0; t < k; t++)
							dup |= nb[t] == x;
						if (!dup && k < 64)
							nb[k++] = x;
					}
				}
			}
			for (int t = 0; t < k; t++)
				if (add_quads_at(&s, nb[t], ent, seen, &nseen))
					goto nomem;
			nd->n = (size_t)nseen;
		} else if (dim == 1) {
			/* Original boundary edges of the curve within two steps along it. */
			int32_t nb[8], nb2[8];
			int k = hexi_bnd_curve_nbrs(m, &a, n, ent, nb);
			for (int t = 0; t < k; t++) {
				double x[HEXI_PIECE];
				hexi_bnd_seg_piece(m, &a, n, nb[t], ent, x);
				if (push_piece(&s, x, HEXI_PIECE))
					goto nomem;
				nd->n++;
				int32_t xe, xd = hex_mesh_node_dim(m, nb[t], &xe);
				if (xd != 1)
					continue;
				int k2 = hexi_bnd_curve_nbrs(m, &a, nb[t], ent, nb2);
				for (int u = 0; u < k2; u++) {
					if (nb2[u] == n)
						continue;
					hexi_bnd_seg_piece(m, &a, nb[t], nb2[u], ent, x);
					if (push_piece(&s, x, HEXI_PIECE))
						goto nomem;
					nd->n++;
				}
			}
			if (nd->n == 0)
				continue; /* a curve node with no curve edges: keep it fixed */
		}
		s.nnode++;
	}
	st->free_nodes = s.nnode;
	st->min_before = HUGE_VAL;
	for (size_t i = 0; i < nh; i++) {
		double q = hex_sj(m, hl[i]);
		st->min_before = q < st->min_before ? q : st->min_before;
		st->inverted_before += q <= 0;
	}
	uint8_t *moved = calloc(s.nnode + 1, 1), *act = malloc(s.nnode + 1);
	s.slot = hexi_sparse_calloc(m->nnodes + 1, sizeof *s.slot); /* pages near the set only */
	s.moved_at = calloc(s.nnode + 1, sizeof *s.moved_at);
	s.seen_at = calloc(s.nnode + 1, sizeof *s.seen_at);
	s.lap_at = calloc(s.nnode + 1, sizeof *s.lap_at);
	s.hrow = hexi_sparse_calloc(m->nhexes + 1, sizeof *s.hrow); /* pages near the set only */
	s.sj = malloc((nh + 1) * sizeof *s.sj);
	s.sjok = calloc(nh + 1, sizeof *s.sjok); /* nothing valid yet */
	s.tick = 1; /* seen_at 0: never looked at */
	if (!moved || !act || !s.slot || !s.moved_at || !s.seen_at || !s.lap_at || !s.hrow || !s.sj || !s.sjok) {
		free(moved), free(act);
		goto nomem;
	}
	for (size_t i = 0; i < s.nnode; i++)
		s.slot[s.node[i].id] = (int32_t)i + 1;
	for (size_t i = 0; i < nh; i++)
		s.hrow[hl[i]] = (int32_t)i + 1;
	s.nbr_off = malloc((s.nnode + 1) * sizeof *s.nbr_off);
	if (!s.nbr_off) {
		free(moved), free(act);
		goto nomem;
	}
	{
		size_t cap = 8 * s.nnode + 64, len = 0;
		if (!(s.nbr = malloc(cap * sizeof *s.nbr))) {
			free(moved), free(act);
			goto nomem;
		}
		for (size_t i = 0; i < s.nnode; i++) {
			int32_t nb[64];
			int k = laplace_nbrs(&s, &s.node[i], nb);
			if (len + (size_t)k > cap) {
				size_t c2 = 2 * cap;
				while (c2 < len + (size_t)k)
					c2 *= 2;
				int32_t *p = realloc(s.nbr, c2 * sizeof *p);
				if (!p) {
					free(moved), free(act);
					goto nomem;
				}
				s.nbr = p, cap = c2;
			}
			s.nbr_off[i] = len;
			memcpy(s.nbr + len, nb, (size_t)k * sizeof *nb);
			len += (size_t)k;
		}
		s.nbr_off[s.nnode] = len;
	}
	if (moved_ids) {
		if (!(start = malloc((3 * s.nnode + 1) * sizeof *start))) {
			free(moved), free(act);
			goto nomem;
		}
		for (size_t i = 0; i < s.nnode; i++)
			memcpy(start + 3 * i, m->xyz + 3 * (size_t)s.node[i].id, 3 * sizeof *start);
	}
	struct nodecache nc;
	nc.nh = 0;
	/* Pass 1: smart Laplacian. */
	for (int it = 0; it < o->iterations; it++) {
		size_t accepted = 0;
		for (size_t i = 0; i < s.nnode; i++) {
			struct snode *nd = &s.node[i];
			if (unchanged_since(&s, i, s.lap_at[i]))
				continue; /* rejected or at its target last time, and nothing changed */
			s.lap_at[i] = s.tick;
			double t[3];
			laplace_target(&s, nd, t);
			project(&s, nd, t);
			double *x = m->xyz + 3 * (size_t)nd->id;
			if (t[0] == x[0] && t[1] == x[1] && t[2] == x[2])
				continue;
			double before, after;
			if (a.off[nd->id + 1] - a.off[nd->id] <= 64) {
				cache_node(&s, nd->id, &nc);
				before = cached_min_now(&s, &nc, x), after = cached_min_below(&nc, t, before);
			} else
				before = local_min(&s, nd->id), after = try_at(&s, nd->id, t);
			if (after >= before) {
				memcpy(x, t, sizeof t);
				note_move(&s, i);
				moved[i] = 1;
				accepted++;
			}
		}
		if (!accepted)
			break;
	}
	/* An inverted start is untangled (pattern search, signed objective) before the Newton
	 * pass, whose barrier needs positive corners; the pattern search polishes last. */
	if (set_min(&s) <= 0)
		pattern_pass(&s, o->iterations, moved, &nc);
	for (int round = 0; round < SMOOTH_ROUNDS; round++) {
		double q = set_min(&s);
		newton_pass(&s, o->iterations, moved, &nc, act);
		pattern_pass(&s, o->iterations, moved, &nc);
		if (set_min(&s) < q + 1e-3)
			break; /* another round would not pay */
	}
	for (size_t i = 0; i < s.nnode; i++)
		st->moved += moved[i];
	free(moved), free(act);
	if (moved_ids) { /* by position, not by the passes' flags: whatever changed is reported */
		*moved_ids = malloc((s.nnode + 1) * sizeof **moved_ids);
		if (!*moved_ids)
			goto nomem;
		for (size_t i = 0; i < s.nnode; i++)
			if (memcmp(start + 3 * i, m->xyz + 3 * (size_t)s.node[i].id, 3 * sizeof *start))
				(*moved_ids)[(*nmoved)++] = s.node[i].id;
	}
	st->min_after = HUGE_VAL;
	for (size_t i = 0; i < nh; i++) {
		double q = hex_sj(m, hl[i]);
		st->min_after = q < st->min_after ? q : st->min_after;
		st->inverted_after += q <= 0;
	}
	rc = HEX_OK;
	goto out;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "smooth: out of memory");
out:
	free(in), free(hl), free(nl), free(seen), free(s.node), free(s.piece), hexi_big_free(s.slot), free(start);
	free(s.moved_at), free(s.seen_at), free(s.lap_at);
	hexi_big_free(s.hrow), free(s.sj), free(s.sjok), free(s.nbr), free(s.nbr_off), hexi_big_free(s.bf);
	if (rc && moved_ids) {
		free(*moved_ids);
		*moved_ids = NULL, *nmoved = 0;
	}
	hex_adj_free(&a);
	return rc;
}
