/* Shaping a geometric selection along the mesh's layers before it is pillowed.
 *
 * A ball or a box of hex centroids has a staircase boundary: at every step an interior edge
 * has more of its hexes inside the set than outside (a concave edge) beside one with fewer
 * (a convex edge).  Every pillow column running beside such steps can collapse in one
 * direction only, or in none, so no two neighbouring columns of one side can be paired with
 * a band between them and the layout removes less than the pillow adds (BENCHMARKS.md,
 * "Layout generation on unstructured regions").  A set with no concave edge is bounded by
 * pieces of the mesh's own layers, like a box in a structured block, and leaves most
 * columns free.  The closure of a set (add the outside hexes of every concave interior
 * edge until none is left) is the smallest such superset; among the closures of the k hexes
 * nearest the selection's centre (by the selection's own distance), the one whose size is
 * nearest the selection's (or size times it) is kept: the shaped set is about as large as
 * asked. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "region_impl.h"

struct shape {
	const struct hex_mesh *m;
	const struct hex_adj *a; /* the caller's, or own */
	struct hex_adj own;
	const uint8_t *level;    /* own built over `rings` rings of the selection only (NULL: whole) */
	int rings;
	uint8_t *in;
	int32_t *members; /* hexes now in the set, in the order they joined */
	size_t nmembers;
	int32_t *stack;   /* edges to look at, node pairs */
	size_t nstack, capstack;
};

static int push_edges(struct shape *s, int32_t h)
{
	if (s->nstack + 24 > s->capstack) {
		size_t cap = s->capstack ? 2 * s->capstack : 1024;
		while (cap < s->nstack + 24)
			cap *= 2;
		int32_t *p = realloc(s->stack, cap * sizeof *p);
		if (!p)
			return -1;
		s->stack = p, s->capstack = cap;
	}
	const int32_t *hn = s->m->hex + 8 * (size_t)h;
	for (int e = 0; e < 12; e++) {
		s->stack[s->nstack++] = hn[hex_edge_nodes[e][0]];
		s->stack[s->nstack++] = hn[hex_edge_nodes[e][1]];
	}
	return 0;
}

static int join(struct shape *s, int32_t h)
{
	s->in[h] = 1;
	s->members[s->nmembers++] = h;
	return push_edges(s, h);
}

/* The closure of the first k hexes of order; its size, or limit + 1 once it grows past
 * limit (sizes are monotone in k, so a search needs no more); -1 out of memory; -2 when an
 * edge it reads lies beyond a local adjacency's reach (its answers would not be the whole
 * mesh's: hex_edge_valence reads the lists of the nodes one ring past the edge's). */
static long closure(struct shape *s, const int32_t *order, size_t k, size_t limit)
{
	for (size_t i = 0; i < s->nmembers; i++)
		s->in[s->members[i]] = 0;
	s->nmembers = 0, s->nstack = 0;
	for (size_t i = 0; i < k; i++)
		if (join(s, order[i]))
			return -1;
	while (s->nstack) {
		int32_t n1 = s->stack[--s->nstack], n0 = s->stack[--s->nstack];
		if (s->level && (s->level[n0] >= s->rings || s->level[n1] >= s->rings))
			return -2;
		int32_t hs[64];
		int nh = hex_adj_edge_hexes(s->a, n0, n1, hs, 64), kin = 0;
		if (nh > 64)
			continue;
		for (int i = 0; i < nh; i++)
			kin += s->in[hs[i]];
		if (kin == nh || 2 * kin <= nh)
			continue;
		int bnd = 0;
		hex_edge_valence(s->a, n0, n1, NULL, &bnd);
		if (bnd)
			continue; /* the mesh's boundary bounds the set there */
		for (int i = 0; i < nh; i++)
			if (!s->in[hs[i]]) {
				if (s->nmembers == limit)
					return (long)limit + 1;
				if (join(s, hs[i]))
					return -1;
			}
	}
	return (long)s->nmembers;
}

struct keyed {
	double key;
	int32_t h;
};
static int by_key(const void *x, const void *y)
{
	const struct keyed *a = x, *b = y;
	if (a->key != b->key)
		return a->key < b->key ? -1 : 1;
	return (a->h > b->h) - (a->h < b->h);
}

int hex_region_shape(const struct hex_mesh *m, const double *key, uint8_t *mask, int grow_only, double size,
                     struct hex_region_shaping *res, struct hex_err *err)
{
	return hex_region_shape_adj(m, NULL, key, mask, grow_only, size, res, err);
}

/* The rings of a first, local try: a closure that reaches further (a selection whose
 * staircase runs far along the layers) is redone on the whole mesh's adjacency. */
#define SHAPE_RINGS 8

static int shape_run(const struct hex_mesh *m, const struct hex_adj *a, int local, const double *key, uint8_t *mask,
                     int grow_only, double size, struct hex_region_shaping *res, struct hex_err *err);

int hexi_region_shape_rings(const struct hex_mesh *m, int rings, const double *key, uint8_t *mask, int grow_only,
                            double size, struct hex_region_shaping *res, int *whole, struct hex_err *err)
{
	int rc = shape_run(m, NULL, rings, key, mask, grow_only, size, res, err);
	if (whole)
		*whole = rc == -2;
	return rc != -2 ? rc : shape_run(m, NULL, 0, key, mask, grow_only, size, res, err);
}

int hex_region_shape_adj(const struct hex_mesh *m, const struct hex_adj *a, const double *key, uint8_t *mask,
                         int grow_only, double size, struct hex_region_shaping *res, struct hex_err *err)
{
	if (!a)
		return hexi_region_shape_rings(m, SHAPE_RINGS, key, mask, grow_only, size, res, NULL, err);
	return shape_run(m, a, 0, key, mask, grow_only, size, res, err);
}

/* local > 0: the adjacency over `local` rings of the selection's nodes (a NULL), -2 when a
 * closure reads past it (mask then untouched); 0: a, or the whole mesh's when NULL. */
static int shape_run(const struct hex_mesh *m, const struct hex_adj *a, int local, const double *key, uint8_t *mask,
                     int grow_only, double size, struct hex_region_shaping *res, struct hex_err *err)
{
	memset(res, 0, sizeof *res);
	struct shape s;
	memset(&s, 0, sizeof s);
	s.m = m;
	uint8_t *level = NULL;
	int32_t *order = NULL;
	int rc = HEX_OK;
	size_t n0 = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		n0 += key[h] <= 1;
	res->given = res->shaped = n0;
	if (!n0)
		return HEX_OK;
	if (local) {
		if (!(level = malloc(m->nnodes + 1)))
			return hex_err_set(err, HEX_ENOMEM, "shaping the region: out of memory");
		memset(level, 0xff, m->nnodes + 1);
		for (size_t h = 0; h < m->nhexes; h++)
			if (key[h] <= 1)
				for (int c = 0; c < 8; c++)
					level[m->hex[8 * h + c]] = 0;
		struct hexi_blocks blk = {0, NULL};
		(void)hexi_blocks_build(m, &blk); /* NULL ranges when out of memory: whole passes */
		hexi_region_levels(m, &blk, level, local);
		rc = hexi_adj_build_local(&s.own, m, &blk, level, local, err);
		hexi_blocks_free(&blk);
		if (rc) {
			free(level);
			return rc;
		}
		s.a = &s.own, s.level = level, s.rings = local;
	} else if (!(s.a = a)) {
		if (hex_adj_build(&s.own, m, err))
			return err->status;
		s.a = &s.own;
	}
	s.in = calloc(m->nhexes + 1, 1);
	/* a closure larger than this cannot be nearest the given size (monotone in k) */
	size_t limit = grow_only ? 4 * n0 + 64 : 2 * n0 + 16;
	if (limit > m->nhexes)
		limit = m->nhexes;
	s.members = malloc((limit + 1) * sizeof *s.members);
	order = malloc(n0 * sizeof *order);
	if (!s.in || !s.members || !order) {
		rc = hex_err_set(err, HEX_ENOMEM, "shaping the region: out of memory");
		goto out;
	}
	struct keyed *kv = malloc(n0 * sizeof *kv);
	if (!kv)
		goto nomem;
	size_t j = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (key[h] <= 1)
			kv[j].key = key[h], kv[j++].h = (int32_t)h;
	qsort(kv, n0, sizeof *kv, by_key); /* nearest first, ties by id: deterministic */
	for (j = 0; j < n0; j++)
		order[j] = kv[j].h;
	free(kv);
	long full = closure(&s, order, n0, limit);
	if (full < 0)
		goto failed;
	if ((size_t)full == n0 && !(!grow_only && size > 0 && size < 1))
		goto keep; /* no concave edge: the set is already bounded by layers (and big enough) */
	size_t best = n0;
	if (grow_only) {
		if ((size_t)full > limit)
			goto keep; /* the closure runs away: leave the set to the pillow's adjustment */
	} else {
		/* the smallest k whose closure holds at least the target, then it or k-1, nearer */
		size_t target = size > 0 && size < 1 ? (size_t)(size * (double)n0 + 0.5) : n0;
		if (target < 1)
			target = 1;
		size_t lo = 1, hi = n0;
		while (lo < hi) {
			size_t mid = lo + (hi - lo) / 2;
			long c = closure(&s, order, mid, limit);
			if (c < 0) {
				full = c;
				goto failed;
			}
			if ((size_t)c >= target)
				hi = mid;
			else
				lo = mid + 1;
		}
		long c1 = closure(&s, order, lo, limit), c0 = c1 >= 0 && lo > 1 ? closure(&s, order, lo - 1, limit) : 0;
		if (c1 < 0 || c0 < 0) {
			full = c1 < 0 ? c1 : c0;
			goto failed;
		}
		best = lo;
		if (lo > 1 && (size_t)c1 - target > target - (size_t)c0)
			best = lo - 1;
	}
	long c = closure(&s, order, best, limit);
	if (c < 0) {
		full = c;
		goto failed;
	}
	if ((size_t)c > limit)
		goto keep;
	memset(mask, 0, m->nhexes);
	for (size_t i = 0; i < s.nmembers; i++)
		mask[s.members[i]] = 1;
	res->shaped = (size_t)c;
	res->seeds = best;
	for (size_t h = 0; h < m->nhexes; h++) {
		int given = key[h] <= 1;
		res->added += mask[h] && !given;
		res->dropped += !mask[h] && given;
	}
	goto out;
keep:
	for (size_t h = 0; h < m->nhexes; h++)
		mask[h] = key[h] <= 1;
	goto out;
failed:
	if (full == -2) {
		rc = -2; /* beyond the local reach: redone on the whole mesh */
		goto out;
	}
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "shaping the region: out of memory");
out:
	hex_adj_free(&s.own); /* (zeroed when not built) */
	free(s.in), free(s.members), free(s.stack), free(order), free(level);
	return rc;
}
