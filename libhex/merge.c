/* Node merging (hex_mesh_merge_nodes): coincident nodes within a tolerance become one, found
 * through a grid of tolerance-sized cells (each pair of neighbouring cells visited once) and
 * a union-find, so the whole merge is O(n log n).  Used by the importers (--merge) and the
 * generators that glue blocks. */
#include <math.h>
#include <stdlib.h>

#include "hex.h"
#include "uf_impl.h"

struct cellkey {
	long long k[3];
	int32_t id;
};

static int cmp_cellkey(const void *a, const void *b)
{
	const struct cellkey *x = a, *y = b;
	for (int c = 0; c < 3; c++)
		if (x->k[c] != y->k[c])
			return x->k[c] < y->k[c] ? -1 : 1;
	return (x->id > y->id) - (x->id < y->id);
}

/* First index in keys[0..n) whose cell is not below k. */
static size_t cell_lower(const struct cellkey *keys, size_t n, const long long k[3])
{
	size_t lo = 0, hi = n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		int less = 0;
		for (int c = 0; c < 3; c++)
			if (keys[mid].k[c] != k[c]) {
				less = keys[mid].k[c] < k[c];
				goto decided;
			}
	decided:
		if (less)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

int hex_mesh_merge_nodes(struct hex_mesh *m, double tol, size_t *merged, struct hex_err *err)
{
	*merged = 0;
	if (!(tol >= 0) || !isfinite(tol))
		return hex_err_set(err, HEX_EARG, "bad merge tolerance %g", tol);
	size_t n = m->nnodes;
	if (n < 2)
		return HEX_OK;
	double cell = tol > 0 ? tol : 1.0;
	struct cellkey *keys = malloc(n * sizeof *keys);
	int32_t *parent = malloc(n * sizeof *parent), *map = malloc(n * sizeof *map);
	if (!keys || !parent || !map) {
		free(keys), free(parent), free(map);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	const double lim = 4e15;
	for (size_t i = 0; i < n; i++) {
		for (int c = 0; c < 3; c++) {
			double q = floor(m->xyz[3 * i + (size_t)c] / cell);
			keys[i].k[c] = (long long)(q > lim ? lim : q < -lim ? -lim : q);
		}
		keys[i].id = (int32_t)i;
		parent[i] = (int32_t)i;
	}
	qsort(keys, n, sizeof *keys, cmp_cellkey);
	/* Each unordered pair of neighbouring cells is visited once: the cell itself (later
	 * entries only) and the 13 neighbours with a lexicographically larger offset. */
	for (size_t s = 0; s < n; s++) {
		const double *p = m->xyz + 3 * (size_t)keys[s].id;
		for (int dx = 0; dx <= 1; dx++)
			for (int dy = dx ? -1 : 0; dy <= 1; dy++)
				for (int dz = (dx || dy) ? -1 : 0; dz <= 1; dz++) {
					long long k[3] = {keys[s].k[0] + dx, keys[s].k[1] + dy, keys[s].k[2] + dz};
					size_t t = (dx || dy || dz) ? cell_lower(keys, n, k) : s + 1;
					for (; t < n && keys[t].k[0] == k[0] && keys[t].k[1] == k[1] && keys[t].k[2] == k[2]; t++) {
						const double *q = m->xyz + 3 * (size_t)keys[t].id;
						if (fabs(p[0] - q[0]) <= tol && fabs(p[1] - q[1]) <= tol && fabs(p[2] - q[2]) <= tol) {
							int32_t a = uf_find(parent, keys[s].id), b = uf_find(parent, keys[t].id);
							if (a != b) {
								if (a < b)
									parent[b] = a;
								else
									parent[a] = b;
							}
						}
					}
				}
	}
	free(keys);
	size_t next = 0;
	for (size_t i = 0; i < n; i++) {
		int32_t r = uf_find(parent, (int32_t)i);
		map[i] = r == (int32_t)i ? (int32_t)next++ : map[r];
	}
	free(parent);
	if (next == n) {
		free(map);
		return HEX_OK;
	}
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *v = m->hex + 8 * h;
		for (int a = 0; a < 8; a++)
			for (int b = 0; b < a; b++)
				if (map[v[a]] == map[v[b]]) {
					free(map);
					return hex_err_set(err, HEX_EREFUSED,
					                   "merging nodes within %g would collapse hex %zu (nodes %ld and %ld coincide)", tol,
					                   h + 1, (long)v[b] + 1, (long)v[a] + 1);
				}
	}
	int rc = hex_mesh_renumber(m, map, next, NULL, m->nhexes, err);
	free(map);
	if (rc == HEX_OK)
		*merged = n - next;
	return rc;
}
