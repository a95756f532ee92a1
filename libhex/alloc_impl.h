/* alloc_impl.h - internal: the one allocator for large arrays (libhex/alloc.c).  Mesh arrays
 * (xyz, hex, section payloads) come from it: resize and free them with these, never with
 * realloc or free.  Blocks of 1 MB or more are huge-page-advised mappings on Linux. */
#ifndef HEX_ALLOC_IMPL_H
#define HEX_ALLOC_IMPL_H

#include <stddef.h>

void *hexi_big_alloc(size_t n);               /* uninitialised; NULL when out of memory */
void *hexi_big_calloc(size_t n, size_t size); /* zeroed */
void *hexi_big_realloc(void *p, size_t n);    /* p NULL: alloc; contents kept up to n */
void hexi_big_free(void *p);                  /* p NULL: nothing */
/* The same for an array that is filled (or read) whole: from 512 KB on, whole huge pages (one
 * first-touch fault per 2 MB instead of per 4 KB, about 10 us each on the virtual machines
 * measured; at most 2 MB more memory than asked). */
void *hexi_big_alloc_whole(size_t n);
void *hexi_big_calloc_whole(size_t n, size_t size);
/* A zeroed array of which only a few pages are touched (per-node lookups near a region): from
 * 64 KB on Linux its own mapping on small pages, so untouched pages cost nothing (calloc may
 * take it from the heap and clear it whole, once glibc's mapping threshold has grown).  Freed
 * with hexi_big_free.  _huge: from 1 MB on, on huge pages (untouched 2 MB extents cost
 * nothing), for a region spread over the whole id range (a box region: rows of every layer),
 * where small pages were hundreds of first-touch faults; up to 2 MB resident per extent
 * touched, so not for the overlays hexpredict keeps many of. */
void *hexi_sparse_calloc(size_t n, size_t size);
void *hexi_sparse_calloc_huge(size_t n, size_t size);

/* Advises transparent huge pages for the whole 2 MB extents inside a block from malloc
 * (Linux; elsewhere, or when the kernel says no, nothing changes): for large arrays that
 * others free with free(). */
void hexi_huge_advise(void *p, size_t n);

/* A pipe on fd gets a 1 MB buffer where the system allows (Linux F_SETPIPE_SZ; a failure
 * changes nothing): a stage then moves the stream in a few large reads and writes. */
void hexi_pipe_widen(int fd);

#endif
