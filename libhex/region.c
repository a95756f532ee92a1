/* The region a local stage acts on (issue 12): ring levels of the nodes around a seed set, a
 * node-to-hex adjacency of the region alone, the digest of the mesh that the validity stamp
 * records, and the validity check of the hexes a stage touched.
 *
 * Why: hexcollapse, hexextract and hexsmooth act on a few thousand hexes of a stream of a
 * million.  Reading and writing the stream is unavoidable; building the whole-mesh adjacency
 * (36 MB at 1M hexes, most of it page faults) and checking every hex twice is not.  Each
 * piece here costs a few linear passes over the connectivity (no allocation proportional to
 * the mesh but one byte per node and lazily zeroed pages) plus work proportional to the
 * region. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "alloc_impl.h"
#include "core_impl.h"
#include "region_impl.h"

/* ---------------------------------------------------------------- ring levels */

/* On x86-64 with AVX2 (HEXI_AVX2_CLONES, core_impl.h): 8 corners' minima and maxima in one
 * instruction each (SSE2 has no 32-bit min/max: compares and blends). */
#define BLOCKS_TARGETS HEXI_AVX2_CLONES

/* Static, as metrics.c's cloned block: clang resolves a cloned function called from other
 * files under another name (the link failed); named hexi_ since clang exports the resolver. */
BLOCKS_TARGETS static void hexi_blocks_fill(const struct hex_mesh *m, struct hexi_blocks *b)
{
	const int32_t *hx = m->hex;
	for (size_t k = 0; k < b->n; k++) {
		size_t h0 = k * HEXI_BLOCK, h1 = h0 + HEXI_BLOCK < m->nhexes ? h0 + HEXI_BLOCK : m->nhexes;
		/* One lane per corner (8 lanes of constant count: vectorised), halves reduced after. */
		int32_t lo[8], hi[8];
		for (int c = 0; c < 8; c++)
			lo[c] = INT32_MAX, hi[c] = INT32_MIN;
		for (size_t h = h0; h < h1; h++) {
			const int32_t *hn = hx + 8 * h;
			for (int c = 0; c < 8; c++) {
				lo[c] = hn[c] < lo[c] ? hn[c] : lo[c];
				hi[c] = hn[c] > hi[c] ? hn[c] : hi[c];
			}
		}
		int32_t *r = b->range + 4 * k;
		r[0] = r[2] = INT32_MAX, r[1] = r[3] = INT32_MIN;
		for (int c = 0; c < 8; c++) {
			int32_t *q = r + 2 * (c >> 2);
			q[0] = lo[c] < q[0] ? lo[c] : q[0];
			q[1] = hi[c] > q[1] ? hi[c] : q[1];
		}
	}
}

int hexi_blocks_build(const struct hex_mesh *m, struct hexi_blocks *b)
{
	b->n = (m->nhexes + HEXI_BLOCK - 1) / HEXI_BLOCK;
	b->range = malloc((4 * b->n + 1) * sizeof *b->range);
	if (!b->range)
		return b->n = 0, -1;
	hexi_blocks_fill(m, b);
	return 0;
}

void hexi_blocks_free(struct hexi_blocks *b)
{
	free(b->range);
	b->range = NULL, b->n = 0;
}

/* Which blocks can hold a node with level < below: the nodes counted by buckets of 64 ids,
 * prefix sums over the buckets, a block kept when either of its ranges spans a bucket with
 * such a node.  Exact in the direction that matters: a block with such a node is kept. */
enum { BUCKET_SHIFT = 6 };
struct block_filter {
	size_t nbucket;
	int32_t *pre; /* nbucket + 1 prefix counts */
};

static int filter_build(const struct hex_mesh *m, const uint8_t *level, uint8_t below, struct block_filter *f)
{
	f->nbucket = (m->nnodes >> BUCKET_SHIFT) + 1;
	f->pre = calloc(f->nbucket + 1, sizeof *f->pre);
	if (!f->pre)
		return -1;
	/* Counted a bucket at a time into a local (vectorised; one read-modify-write of pre[] a
	 * node was a store-to-load chain, most of a ring pass), then the prefix sums. */
	size_t full = m->nnodes >> BUCKET_SHIFT;
	for (size_t b = 0; b < full; b++) {
		const uint8_t *lv = level + (b << BUCKET_SHIFT);
		int32_t c = 0;
		for (int j = 0; j < 1 << BUCKET_SHIFT; j++)
			c += lv[j] < below;
		f->pre[b + 1] = c;
	}
	for (size_t n = full << BUCKET_SHIFT; n < m->nnodes; n++)
		f->pre[(n >> BUCKET_SHIFT) + 1] += level[n] < below;
	for (size_t i = 1; i <= f->nbucket; i++)
		f->pre[i] += f->pre[i - 1];
	return 0;
}

static int block_kept(const struct block_filter *f, const int32_t *r)
{
	for (int half = 0; half < 2; half++) {
		size_t lo = (size_t)(uint32_t)r[2 * half] >> BUCKET_SHIFT, hi = (size_t)(uint32_t)r[2 * half + 1] >> BUCKET_SHIFT;
		if (lo < f->nbucket && hi < f->nbucket && f->pre[hi + 1] - f->pre[lo] > 0)
			return 1;
	}
	return 0;
}

/* Hex ranges [*h0, *h1) to visit for a pass over the hexes with a node of level < below:
 * the kept blocks, merged when consecutive; the whole mesh without blocks (or memory). */
struct spans {
	size_t n;
	size_t *v; /* 2 per span: whole, or allocated */
	size_t whole[2];
};

static void spans_make(const struct hex_mesh *m, const struct hexi_blocks *b, const uint8_t *level, uint8_t below,
                       struct spans *s)
{
	struct block_filter f;
	s->n = 1, s->v = s->whole;
	s->whole[0] = 0, s->whole[1] = m->nhexes;
	if (!b || !b->range || b->n != (m->nhexes + HEXI_BLOCK - 1) / HEXI_BLOCK || filter_build(m, level, below, &f))
		return;
	size_t *v = malloc((2 * b->n + 2) * sizeof *v), n = 0;
	if (!v) {
		free(f.pre);
		return;
	}
	for (size_t k = 0; k < b->n; k++) {
		if (!block_kept(&f, b->range + 4 * k))
			continue;
		size_t h0 = k * HEXI_BLOCK, h1 = h0 + HEXI_BLOCK < m->nhexes ? h0 + HEXI_BLOCK : m->nhexes;
		if (n && v[2 * n - 1] == h0)
			v[2 * n - 1] = h1;
		else
			v[2 * n] = h0, v[2 * n + 1] = h1, n++;
	}
	free(f.pre);
	s->n = n, s->v = v;
}

static void spans_free(struct spans *s)
{
	if (s->v != s->whole)
		free(s->v);
	s->v = s->whole, s->n = 0;
}

void hexi_region_levels(const struct hex_mesh *m, const struct hexi_blocks *b, uint8_t *level, int rings)
{
	/* One pass per ring (Jacobi order, so a pass adds exactly one ring): a hex with a node
	 * below ring r puts its other nodes at r.  Nodes set at r in this pass do not spread
	 * further in the same pass (their level is r, not below it). */
	const int32_t *hx = m->hex;
	for (int r = 1; r <= rings; r++) {
		uint8_t lr = (uint8_t)r;
		struct spans sp;
		spans_make(m, b, level, lr, &sp);
		for (size_t i = 0; i < sp.n; i++)
			for (size_t h = sp.v[2 * i]; h < sp.v[2 * i + 1]; h++) {
				const int32_t *hn = hx + 8 * h;
				uint8_t lo = level[hn[0]];
				for (int k = 1; k < 8; k++)
					lo = level[hn[k]] < lo ? level[hn[k]] : lo;
				if (lo >= lr)
					continue;
				for (int k = 0; k < 8; k++)
					if (level[hn[k]] > lr)
						level[hn[k]] = lr;
			}
		spans_free(&sp);
	}
}

int hexi_adj_build_local(struct hex_adj *a, const struct hex_mesh *m, const struct hexi_blocks *b,
                        const uint8_t *level, int rings, struct hex_err *err)
{
	memset(a, 0, sizeof *a);
	a->nnodes = m->nnodes, a->nhexes = m->nhexes, a->hex = m->hex;
	if (m->nhexes > (size_t)INT32_MAX / 8)
		return hex_err_set(err, HEX_EDATA, "mesh too large (%zu hexes)", m->nhexes);
	a->off = hexi_big_calloc_whole(m->nnodes + 1, sizeof *a->off); /* hex_adj_free frees it */
	size_t nr = 0, cap = 1024;
	int32_t *rh = malloc(cap * sizeof *rh);
	struct spans sp = {0, NULL, {0, 0}};
	sp.v = sp.whole;
	if (!a->off || !rh)
		goto nomem;
	/* One pass: the hexes with a covered node, counted at their covered nodes (a node
	 * repeated in a hex once, as hex_adj_build does). */
	uint8_t lr = (uint8_t)rings;
	spans_make(m, b, level, (uint8_t)(lr + 1), &sp);
	for (size_t i = 0; i < sp.n; i++)
	for (size_t h = sp.v[2 * i]; h < sp.v[2 * i + 1]; h++) {
		const int32_t *hn = m->hex + 8 * h;
		uint8_t lo = level[hn[0]];
		for (int k = 1; k < 8; k++)
			lo = level[hn[k]] < lo ? level[hn[k]] : lo;
		if (lo > lr)
			continue;
		if (nr == cap) {
			int32_t *g = realloc(rh, 2 * cap * sizeof *rh);
			if (!g)
				goto nomem;
			rh = g, cap *= 2;
		}
		rh[nr++] = (int32_t)h;
		for (int k = 0; k < 8; k++) {
			int dup = 0;
			for (int j = 0; j < k; j++)
				dup |= hn[j] == hn[k];
			a->off[hn[k]] += !dup && level[hn[k]] <= lr;
		}
	}
	spans_free(&sp);
	for (size_t n = 1; n < m->nnodes; n++)
		a->off[n] += a->off[n - 1];
	a->off[m->nnodes] = m->nnodes ? a->off[m->nnodes - 1] : 0;
	a->list = hexi_big_alloc_whole(((size_t)a->off[m->nnodes] + 1) * sizeof *a->list); /* filled whole */
	if (!a->list)
		goto nomem;
	/* Backwards over the region's hexes: every list ascending, as in hex_adj_build, so any
	 * query on a covered node answers exactly as on the whole-mesh adjacency. */
	for (size_t i = nr; i-- > 0;) {
		const int32_t *hn = m->hex + 8 * (size_t)rh[i];
		for (int k = 0; k < 8; k++) {
			int dup = 0;
			for (int j = 0; j < k; j++)
				dup |= hn[j] == hn[k];
			if (!dup && level[hn[k]] <= lr)
				a->list[--a->off[hn[k]]] = rh[i];
		}
	}
	free(rh);
	spans_free(&sp);
	return HEX_OK;
nomem:
	free(rh);
	spans_free(&sp);
	hex_adj_free(a);
	return hex_err_set(err, HEX_ENOMEM, "out of memory building the region's adjacency");
}

/* ---------------------------------------------------------------- digest */

static uint64_t mix(uint64_t h, uint64_t w)
{
	h ^= w * 0x9e3779b97f4a7c15u;
	h = (h << 29 | h >> 35) * 0xbf58476d1ce4e5b9u;
	return h;
}

/* Eight independent lanes, one multiply a word each: memory speed.  Each lane is a
 * position-dependent chain, so a changed, moved or swapped word changes the digest. */
static void digest_words(const unsigned char *p, size_t nbytes, uint64_t lane[8])
{
	/* The lanes in eight scalar locals: p is a character pointer, which may alias lane[], so
	 * through the array every word was a load and a store of its lane, and a local array is
	 * "vectorised" with emulated 64-bit multiplies; in registers the loop runs 4x faster. */
	uint64_t v0 = lane[0], v1 = lane[1], v2 = lane[2], v3 = lane[3], v4 = lane[4], v5 = lane[5], v6 = lane[6],
	         v7 = lane[7];
	size_t i = 0;
#define DIGEST_STEP(v, l)                                                                          \
	do {                                                                                       \
		uint64_t w_, h_;                                                                   \
		memcpy(&w_, p + i + 8 * (l), 8);                                                   \
		h_ = ((v) ^ w_) * 0xff51afd7ed558ccdu;                                             \
		(v) = h_ ^ (h_ >> 32);                                                             \
	} while (0)
	for (; i + 64 <= nbytes; i += 64) {
		DIGEST_STEP(v0, 0);
		DIGEST_STEP(v1, 1);
		DIGEST_STEP(v2, 2);
		DIGEST_STEP(v3, 3);
		DIGEST_STEP(v4, 4);
		DIGEST_STEP(v5, 5);
		DIGEST_STEP(v6, 6);
		DIGEST_STEP(v7, 7);
	}
#undef DIGEST_STEP
	for (; i < nbytes; i++)
		v0 = mix(v0, p[i]);
	lane[0] = v0, lane[1] = v1, lane[2] = v2, lane[3] = v3, lane[4] = v4, lane[5] = v5, lane[6] = v6, lane[7] = v7;
}

uint64_t hex_mesh_digest(const struct hex_mesh *m)
{
	uint64_t lane[8] = {1, 2, 3, 4, 5, 6, 7, 8};
	lane[0] = mix(lane[0], m->nnodes), lane[1] = mix(lane[1], m->nhexes);
	if (m->nnodes)
		digest_words((const unsigned char *)m->xyz, 3 * m->nnodes * sizeof *m->xyz, lane);
	lane[2] = mix(lane[2], 0x5eedu); /* where the positions end */
	if (m->nhexes)
		digest_words((const unsigned char *)m->hex, 8 * m->nhexes * sizeof *m->hex, lane);
	uint64_t h = 0;
	for (int l = 0; l < 8; l++)
		h = mix(h, lane[l]);
	h ^= h >> 31;
	return h;
}

/* ---------------------------------------------------------------- local check */

static uint64_t pos_hash(const double *p)
{
	uint64_t h = 0x9e3779b97f4a7c15u;
	for (int x = 0; x < 3; x++) {
		double v = p[x] + 0.0; /* -0 and +0 are the same position */
		uint64_t u;
		memcpy(&u, &v, sizeof u);
		h = mix(h, u);
	}
	return h ^ h >> 29;
}

/* 1 when a node other than the touched ones sits exactly where a touched node does. */
static int touched_coincide(const struct hex_mesh *m, const int32_t *nodes, size_t n, const uint8_t *level)
{
	size_t cap = 16;
	while (cap < 2 * n)
		cap *= 2;
	int32_t *slot = malloc(cap * sizeof *slot);
	if (!slot)
		return -1;
	memset(slot, 0xff, cap * sizeof *slot);
	int hit = 0;
	for (size_t i = 0; i < n && !hit; i++) {
		const double *p = m->xyz + 3 * (size_t)nodes[i];
		for (size_t s = pos_hash(p) & (cap - 1);; s = (s + 1) & (cap - 1)) {
			if (slot[s] < 0) {
				slot[s] = nodes[i];
				break;
			}
			const double *q = m->xyz + 3 * (size_t)slot[s];
			if (slot[s] != nodes[i] && p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
				hit = 1;
				break;
			}
			if (slot[s] == nodes[i])
				break;
		}
	}
	/* Only a node inside the touched nodes' bounding box can sit on one: three comparisons
	 * for almost every node instead of a hash. */
	double lo[3], hi[3];
	for (int c = 0; c < 3; c++)
		lo[c] = hi[c] = n ? m->xyz[3 * (size_t)nodes[0] + c] : 0;
	for (size_t i = 1; i < n; i++)
		for (int c = 0; c < 3; c++) {
			double x = m->xyz[3 * (size_t)nodes[i] + c];
			lo[c] = x < lo[c] ? x : lo[c], hi[c] = x > hi[c] ? x : hi[c];
		}
	for (size_t v = 0; v < m->nnodes && !hit; v++) {
		const double *p = m->xyz + 3 * v;
		if (!(p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] && p[2] <= hi[2]))
			continue; /* outside (a NaN too: it equals nothing) */
		if (level[v] == 0)
			continue;
		for (size_t s = pos_hash(p) & (cap - 1); slot[s] >= 0; s = (s + 1) & (cap - 1)) {
			const double *q = m->xyz + 3 * (size_t)slot[s];
			if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
				hit = 1;
				break;
			}
		}
	}
	free(slot);
	return hit;
}

int hex_mesh_check_local(const struct hex_mesh *m, const int32_t *nodes, size_t n, unsigned what, int *clean,
                         struct hex_err *err)
{
	*clean = 0;
	/* The touched nodes T (level 0), the nodes of the hexes at T (level 1).  Core hexes: a
	 * node in T.  Context hexes: a node at level 0 or 1, i.e. every hex sharing a node with a
	 * core hex, so a core hex's duplicate, doublet and non-manifold flags are the same on the
	 * sub-mesh of the context hexes as on the whole mesh. */
	uint8_t *level = hexi_big_alloc_whole(m->nnodes + 1); /* set whole */
	struct hex_mesh sub;
	memset(&sub, 0, sizeof sub);
	int32_t *core = NULL, *ctx = NULL, *map = NULL;
	uint8_t *flags = NULL;
	struct hex_adj sa = {0};
	int rc = HEX_OK;
	if (!level)
		goto nomem;
	memset(level, 0xff, m->nnodes + 1);
	for (size_t i = 0; i < n; i++) {
		if (nodes[i] < 0 || (size_t)nodes[i] >= m->nnodes) {
			hexi_big_free(level);
			return hex_err_set(err, HEX_EARG, "local check: node id %ld out of range", (long)nodes[i] + 1);
		}
		level[nodes[i]] = 0;
	}
	/* The blocks of hexes that can hold a touched node or its neighbours (NULL ranges when
	 * out of memory: whole passes, the same result). */
	struct hexi_blocks blk = {0, NULL};
	(void)hexi_blocks_build(m, &blk);
	hexi_region_levels(m, &blk, level, 1);
	struct spans sp;
	spans_make(m, &blk, level, 2, &sp);
	hexi_blocks_free(&blk);
	size_t ncore = 0, nctx = 0, capc = 256, capx = 256;
	core = malloc(capc * sizeof *core), ctx = malloc(capx * sizeof *ctx);
	if (!core || !ctx) {
		spans_free(&sp);
		goto nomem;
	}
	for (size_t i = 0; i < sp.n; i++)
	for (size_t h = sp.v[2 * i]; h < sp.v[2 * i + 1]; h++) {
		const int32_t *hn = m->hex + 8 * h;
		uint8_t lo = level[hn[0]];
		for (int k = 1; k < 8; k++)
			lo = level[hn[k]] < lo ? level[hn[k]] : lo;
		if (lo > 1)
			continue;
		if (nctx == capx) {
			int32_t *g = realloc(ctx, 2 * capx * sizeof *g);
			if (!g) {
				spans_free(&sp);
				goto nomem;
			}
			ctx = g, capx *= 2;
		}
		ctx[nctx++] = (int32_t)h;
		if (lo == 0) {
			if (ncore == capc) {
				int32_t *g = realloc(core, 2 * capc * sizeof *g);
				if (!g) {
					spans_free(&sp);
					goto nomem;
				}
				core = g, capc *= 2;
			}
			core[ncore++] = (int32_t)h;
		}
	}
	spans_free(&sp);
	if (what & HEX_CHECK_GEOMETRY)
		for (size_t i = 0; i < ncore; i++) {
			double p[24];
			struct hex_metrics x;
			hex_corners(m, core[i], p);
			if (hex_metrics_eval(p, 0, &x))
				goto done; /* found: the caller's whole check names it */
		}
	if (what & HEX_CHECK_NODES) {
		int c = touched_coincide(m, nodes, n, level);
		if (c < 0)
			goto nomem;
		if (c)
			goto done; /* a coincidence may be a crack: the whole check decides */
	}
	if (what & HEX_CHECK_TOPOLOGY && ncore) {
		map = hexi_sparse_calloc_huge(m->nnodes + 1, sizeof *map); /* extents near the region only */
		sub.hex = malloc(8 * nctx * sizeof *sub.hex);
		flags = malloc(nctx + 1);
		if (!map || !sub.hex || !flags)
			goto nomem;
		int32_t nn = 0;
		for (size_t i = 0; i < nctx; i++)
			for (int k = 0; k < 8; k++) {
				int32_t v = m->hex[8 * (size_t)ctx[i] + k];
				if (!map[v])
					map[v] = ++nn;
				sub.hex[8 * i + k] = map[v] - 1;
			}
		sub.nnodes = (size_t)nn, sub.nhexes = nctx;
		sub.xyz = calloc(3 * (size_t)nn + 1, sizeof *sub.xyz); /* topology only: positions unused */
		if (!sub.xyz || hex_adj_build(&sa, &sub, NULL) || hex_mesh_offenders(&sub, &sa, flags, NULL))
			goto nomem;
		for (size_t i = 0, j = 0; i < nctx; i++) {
			while (j < ncore && core[j] < ctx[i])
				j++;
			if (j < ncore && core[j] == ctx[i] && flags[i])
				goto done;
		}
	}
	*clean = 1;
done:
	goto out;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the touched region");
out:
	hexi_big_free(level), free(core), free(ctx), hexi_big_free(map), free(flags), free(sub.hex), free(sub.xyz);
	hex_adj_free(&sa);
	return rc;
}

int hex_adj_build_at(struct hex_adj *a, const struct hex_mesh *m, const int32_t *nodes, size_t n, int rings,
                     struct hex_err *err)
{
	memset(a, 0, sizeof *a);
	if (rings < 0 || rings > 254)
		return hex_err_set(err, HEX_EARG, "rings %d out of range 0..254", rings);
	for (size_t h = 0; h < 8 * m->nhexes; h++)
		if (m->hex[h] < 0 || (size_t)m->hex[h] >= m->nnodes)
			return hex_err_set(err, HEX_EDATA, "hex %zu: node id %ld out of range 1..%zu", h / 8 + 1,
			                   (long)m->hex[h] + 1, m->nnodes);
	uint8_t *level = malloc(m->nnodes + 1);
	if (!level)
		return hex_err_set(err, HEX_ENOMEM, "out of memory building the adjacency");
	memset(level, 255, m->nnodes + 1);
	for (size_t i = 0; i < n; i++) {
		if (nodes[i] < 0 || (size_t)nodes[i] >= m->nnodes) {
			free(level);
			return hex_err_set(err, HEX_EARG, "node id %ld out of range 1..%zu", (long)nodes[i] + 1, m->nnodes);
		}
		level[nodes[i]] = 0;
	}
	hexi_region_levels(m, NULL, level, rings);
	int rc = hexi_adj_build_local(a, m, NULL, level, rings, err);
	free(level);
	return rc;
}
