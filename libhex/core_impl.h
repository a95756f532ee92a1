/* core_impl.h - internal to libhex: the thread pool and the deterministic random generator,
 * used by the library and its tests, not part of the API (hex.h). */
#ifndef HEX_CORE_IMPL_H
#define HEX_CORE_IMPL_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

/* Run fn(ctx, begin, end) over [0,n) in fixed chunks on up to hexi_threads() threads. The
 * split does not depend on the thread count, so reductions over chunks are deterministic. */
typedef void (*hexi_range_fn)(void *ctx, size_t begin, size_t end, size_t chunk);
#define HEXI_CHUNK 65536
size_t hexi_nchunks(size_t n);
int hexi_parallel_for(size_t n, hexi_range_fn fn, void *ctx);
int hexi_threads(void); /* HEXKIT_THREADS or the number of online cores (at most 64) */
/* fn(ctx, t, t + 1, t) for each task t < ntasks, on up to hexi_threads() threads (tasks taken
 * in order as threads come free). */
int hexi_parallel_tasks(size_t ntasks, hexi_range_fn fn, void *ctx);
/* The same on up to nt threads (nt < 1: hexi_threads()), for a pass that runs beside another
 * thread's work: the chunks and so the results are the same. */
int hexi_parallel_for_at(size_t n, hexi_range_fn fn, void *ctx, int nt);
int hexi_parallel_tasks_at(size_t ntasks, hexi_range_fn fn, void *ctx, int nt);

/* HEXI_AVX2_CLONES before a static function: on x86-64 Linux it is compiled twice, for AVX2
 * and for the baseline, and the loader picks one once (target_clones; no FMA is enabled, so
 * both give the same bits).  Empty elsewhere, and under ThreadSanitizer, whose runtime is not
 * up when the instrumented load-time resolver runs (it crashes at start).  HEXI_HAVE_CLONES
 * is 1 where it is not empty.  The function stays static or hexi_-named: clang exports the
 * resolver under the function's own name. */
#if defined(__SANITIZE_THREAD__)
#define HEXI_NO_CLONES 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define HEXI_NO_CLONES 1
#endif
#endif
#if defined(__x86_64__) && defined(__linux__) && !defined(HEXI_NO_CLONES) && \
    (defined(__clang__) ? __clang_major__ >= 14 : __GNUC__ >= 8)
#define HEXI_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#define HEXI_HAVE_CLONES 1
#else
#define HEXI_AVX2_CLONES
#define HEXI_HAVE_CLONES 0
#endif

/* A deterministic 64-bit generator (splitmix64) for the generators' jitter and for tests. */
uint64_t hexi_random(uint64_t *state);
double hexi_random_unit(uint64_t *state); /* uniform in [0, 1) */

/* hex_metrics_eval(p, 0, ...) of the n <= HEXI_METRIC_LANES hexes hs[] of m at once,
 * vectorised across them (metrics.c): the same bits as one hex at a time. */
#define HEXI_METRIC_LANES 8
void hexi_metrics_block(const struct hex_mesh *m, const int32_t *hs, int n, struct hex_metrics *out,
                        unsigned *st);
/* The status bits alone (HEX_DEGENERATE, HEX_INVERTED) of the same hexes: the same bits. */
void hexi_metrics_status(const struct hex_mesh *m, const int32_t *hs, int n, unsigned *st);

/* hex_mesh_validate_adj's topological counts alone (non-manifold faces and edges, duplicates,
 * face and edge doublets, first_bad among them) into v, for a mesh that passed
 * hex_mesh_check_basic and its adjacency a: no node or orientation test (topo.c).  -1: out
 * of memory. */
struct hex_validity;
struct hex_adj;
int hexi_topo_offences(const struct hex_mesh *m, const struct hex_adj *a, struct hex_validity *v);

/* The node-to-hex lists of m by a counting sort on threads (topo.c): off (nnodes + 1, zeroed)
 * and list (8 nhexes) exactly as the serial sort leaves them, entries hex ids or, with codes,
 * 8 * hex + the node's first corner in it.  0; 1 with *bad the first corner (8 * hex + k)
 * whose node id is out of range; -1, nothing done, where the serial sort is the better (one
 * thread, a small mesh, ids spread so the node ranges would share most hexes) or out of memory. */
struct hex_mesh;
int hexi_node_lists(const struct hex_mesh *m, int codes, int32_t *off, int32_t *list, size_t *bad);
/* The same in nparts node ranges over blocks of `block` hexes (hexi_node_lists: one part per
 * thread, blocks of 1024), with always also where the serial sort would be the better (for
 * tests: the arrays are the serial sort's for any nparts and block). */
int hexi_node_lists_split(const struct hex_mesh *m, int codes, int32_t *off, int32_t *list, size_t *bad,
                          size_t nparts, size_t block, int always);

/* hex_valence_count on up to nt threads (nt < 1: hexi_threads()): the same results. */
struct hex_adj;
struct hex_valence;
struct hex_err;
int hexi_valence_count_at(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *mask,
                          struct hex_valence *v, struct hex_err *err, int nt);

/* Bit k set when corner k of hn repeats an earlier corner (0 for a valid hex): a lane-wise
 * test first (vectorisable), the exact bits only when some corner repeats. */
static inline unsigned hexi_corner_repeats(const int32_t *hn)
{
	int32_t v[16];
	memcpy(v, hn, 8 * sizeof *v);
	memcpy(v + 8, v, 8 * sizeof *v);
	int any = 0;
	for (int d = 1; d <= 4; d++)
		for (int i = 0; i < 8; i++)
			any |= v[i] == v[i + d];
	unsigned r = 0;
	if (any)
		for (int k = 1; k < 8; k++) {
			int dup = 0;
			for (int j = 0; j < k; j++)
				dup |= hn[j] == hn[k];
			r |= (unsigned)dup << k;
		}
	return r;
}

#endif
