/* The allocator for large arrays (coordinates, connectivity, section payloads): on Linux a
 * block of 1 MB or more is its own anonymous mapping, advised for transparent huge pages,
 * so filling it costs one page fault per 2 MB instead of one per 4 KB (the first-touch
 * faults were most of a stage's time, issue 12); it grows with mremap, which moves page
 * tables instead of copying.  Smaller blocks, and other systems, use malloc.  A 64-byte
 * header before each block says which it is.  mmap and mremap are called by name so the
 * fault-injection build (tests/fault) can make them fail like malloc. */
#if defined(__linux__)
#define _GNU_SOURCE 1 /* mremap, MAP_ANONYMOUS */
#endif
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_impl.h"

#if defined(__linux__)
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#define BIG_MAPPED 1
#else
#define BIG_MAPPED 0
#endif

#define HEAD 64u                  /* keeps malloc's alignment (64 bytes in a mapping) */
#define MAP_MIN ((size_t)1 << 20) /* blocks from here on are mappings */
#define HUGE ((size_t)2 << 20)    /* transparent huge page size on x86-64 and arm64 */

struct head {
	size_t size;   /* payload bytes asked for */
	size_t mapped; /* length of the mapping from the head on, 0 for a malloc block */
};

static struct head *head_of(void *p) { return (struct head *)(void *)((char *)p - HEAD); }

#if BIG_MAPPED
/* A block allocated at its final size ends on small pages when its last partial 2 MB extent
 * is less than half used (so it holds at most 1 MB more than malloc would); a growing block
 * is whole huge pages, since small pages at its end would stay small as it grows. */
static size_t page_round(size_t n)
{
	long sz = sysconf(_SC_PAGESIZE);
	size_t page = sz > 0 ? (size_t)sz : 4096;
	return (n + page - 1) / page * page;
}
static size_t huge_round(size_t n) { return (n + HUGE - 1) / HUGE * HUGE; }

/* A mapping of len bytes starting on a huge-page boundary (the kernel only backs whole
 * aligned 2 MB extents with huge pages): map len + 2 MB, then unmap the ends. */
static void *map_aligned(size_t len)
{
	if (len > SIZE_MAX - HUGE)
		return NULL;
	char *raw = mmap(NULL, len + HUGE, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
	if (raw == MAP_FAILED)
		return NULL;
	uintptr_t a = ((uintptr_t)raw + HUGE - 1) & ~(uintptr_t)(HUGE - 1);
	char *base = (char *)a;
	if (base > raw)
		munmap(raw, (size_t)(base - raw));
	size_t tail = (size_t)(raw + len + HUGE - (base + len));
	if (tail)
		munmap(base + len, tail);
	madvise(base, len, MADV_HUGEPAGE); /* a hint: refused advice changes nothing */
	return base;
}
#endif

void *hexi_big_alloc(size_t n)
{
	if (n > SIZE_MAX - HEAD - HUGE)
		return NULL;
	struct head *h;
#if BIG_MAPPED
	if (n + HEAD >= MAP_MIN) {
		/* The last 2 MB extent gets a huge page too when it is at least half used (at
		 * most 1 MB more than asked; filling 1 to 2 MB of small pages costs 256 to 512
		 * first-touch faults, about 10 us each on the virtual machines measured). */
		size_t len = page_round(n + HEAD);
		if (len % HUGE >= HUGE / 2)
			len = huge_round(len);
		if (!(h = map_aligned(len)))
			return NULL;
		h->mapped = len;
	} else
#endif
	{
		if (!(h = malloc(n + HEAD)))
			return NULL;
		h->mapped = 0;
	}
	h->size = n;
	return (char *)h + HEAD;
}

void *hexi_big_alloc_whole(size_t n)
{
#if BIG_MAPPED
	if (n <= SIZE_MAX - HEAD - HUGE && n + HEAD >= HUGE / 4) {
		size_t len = huge_round(n + HEAD);
		struct head *h = map_aligned(len);
		if (!h)
			return NULL;
		h->mapped = len, h->size = n;
		return (char *)h + HEAD;
	}
#endif
	return hexi_big_alloc(n);
}

void *hexi_big_calloc_whole(size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
	void *p = hexi_big_alloc_whole(n * size);
	if (p && !head_of(p)->mapped)
		memset(p, 0, n * size);
	return p;
}

static void *sparse_calloc(size_t n, size_t size, int huge)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
#if BIG_MAPPED
	size_t b = n * size;
	if (huge && b <= SIZE_MAX - HEAD - HUGE && b + HEAD >= MAP_MIN) {
		/* From 1 MB on, huge pages: a region's nodes touch pages all over the array (a 20^3
		 * region of a 100^3 box: a few rows of every layer), and each first touch of a small
		 * page costs about 9 us on the virtual machines measured (twice when read before
		 * written: the zero page, then its copy), a 2 MB extent zeroed 0.11 ms.  Extents
		 * never touched still cost nothing. */
		size_t len = huge_round(b + HEAD);
		struct head *h = map_aligned(len);
		if (!h)
			return NULL;
		h->mapped = len, h->size = b;
		return (char *)h + HEAD;
	}
	if (b <= SIZE_MAX - HEAD - HUGE && b + HEAD >= ((size_t)64 << 10)) {
		size_t len = page_round(b + HEAD);
		char *raw = mmap(NULL, len, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
		if (raw == MAP_FAILED)
			return NULL;
		struct head *h = (struct head *)(void *)raw;
		h->mapped = len, h->size = b;
		return raw + HEAD;
	}
#else
	(void)huge;
#endif
	return hexi_big_calloc(n, size);
}

void *hexi_sparse_calloc(size_t n, size_t size) { return sparse_calloc(n, size, 0); }
void *hexi_sparse_calloc_huge(size_t n, size_t size) { return sparse_calloc(n, size, 1); }

void *hexi_big_calloc(size_t n, size_t size)
{
	if (size && n > SIZE_MAX / size)
		return NULL;
	void *p = hexi_big_alloc(n * size);
	if (p && !head_of(p)->mapped) /* fresh mappings are zero already */
		memset(p, 0, n * size);
	return p;
}

void *hexi_big_realloc(void *p, size_t n)
{
	if (!p)
		return hexi_big_alloc(n);
	if (n > SIZE_MAX - HEAD - HUGE)
		return NULL;
	struct head *h = head_of(p);
#if BIG_MAPPED
	if (h->mapped) {
		if (page_round(n + HEAD) > h->mapped) {
			/* Double at least, so a block grown record by record moves O(log n) times. */
			size_t len = huge_round(n + HEAD);
			if (len < 2 * h->mapped && h->mapped <= SIZE_MAX / 4)
				len = huge_round(2 * h->mapped);
			/* The pages move (mremap: page tables, no copy) to the start of a new aligned
			 * mapping, so the grown block is still backed by whole huge pages. */
			char *q = map_aligned(len);
			if (!q)
				return NULL;
			if (mremap(h, h->mapped, h->mapped, MREMAP_MAYMOVE | MREMAP_FIXED, q) == MAP_FAILED) {
				munmap(q, len);
				return NULL;
			}
			h = (struct head *)(void *)q;
			h->mapped = len;
		}
		h->size = n;
		return (char *)h + HEAD;
	}
	if (n + HEAD >= MAP_MIN) {
		/* Crossing into a mapping (whole huge pages: it is growing): one copy of less
		 * than MAP_MIN bytes. */
		size_t len = huge_round(n + HEAD);
		struct head *q = map_aligned(len);
		if (!q)
			return NULL;
		memcpy((char *)q + HEAD, p, h->size < n ? h->size : n);
		free(h);
		q->size = n, q->mapped = len;
		return (char *)q + HEAD;
	}
#endif
	struct head *q = realloc(h, n + HEAD);
	if (!q)
		return NULL;
	q->size = n;
	return (char *)q + HEAD;
}

void hexi_big_free(void *p)
{
	if (!p)
		return;
	struct head *h = head_of(p);
#if BIG_MAPPED
	if (h->mapped) {
		munmap(h, h->mapped);
		return;
	}
#endif
	free(h);
}

void hexi_pipe_widen(int fd)
{
#if defined(__linux__) && defined(F_SETPIPE_SZ)
	struct stat st;
	if (fd >= 0 && fstat(fd, &st) == 0 && S_ISFIFO(st.st_mode) && fcntl(fd, F_GETPIPE_SZ) < (1 << 20))
		(void)fcntl(fd, F_SETPIPE_SZ, 1 << 20); /* past the limit (fs.pipe-max-size) it fails: fine */
#else
	(void)fd;
#endif
}

void hexi_huge_advise(void *p, size_t n)
{
#if BIG_MAPPED && defined(MADV_HUGEPAGE)
	uintptr_t lo = ((uintptr_t)p + HUGE - 1) & ~(uintptr_t)(HUGE - 1);
	uintptr_t hi = ((uintptr_t)p + n) & ~(uintptr_t)(HUGE - 1);
	if (p && hi > lo)
		madvise((void *)lo, hi - lo, MADV_HUGEPAGE);
#else
	(void)p, (void)n;
#endif
}
