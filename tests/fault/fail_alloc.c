/* Allocation fault injection in the manner of SQLite's: linked into a test build of a tool
 * with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup,--wrap=mmap,--wrap=mremap
 * (no source changes; mmap and mremap are how libhex/alloc.c gets large arrays), it
 * makes the Nth allocation of the program fail when HEX_FAIL_ALLOC=N, and only that one.
 * Used by tests/full/fault.bats with HEXKIT_THREADS=1 (the countdown is not atomic). */
#define _GNU_SOURCE 1 /* mremap */
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/types.h>

void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
char *__real_strdup(const char *s);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t n);
char *__wrap_strdup(const char *s);
void *__real_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off);
void *__wrap_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off);
void *__real_mremap(void *old, size_t oldlen, size_t len, int flags, ...);
void *__wrap_mremap(void *old, size_t oldlen, size_t len, int flags, ...);

static long countdown = -2; /* -2: not read yet, -1: off (or already failed) */
static long calls;          /* allocations so far (HEX_FAIL_ALLOC=count prints it at exit) */

static void print_calls(void)
{
	char buf[32], *p = buf + sizeof buf;
	long n = calls;
	*--p = '\n';
	do
		*--p = (char)('0' + n % 10);
	while ((n /= 10) > 0);
	fwrite(p, 1, (size_t)(buf + sizeof buf - p), stderr);
}

static int fail_now(void)
{
	calls++;
	if (countdown == -2) {
		const char *e = getenv("HEX_FAIL_ALLOC");
		if (e && strcmp(e, "count") == 0)
			atexit(print_calls);
		countdown = e && *e ? atol(e) : -1;
		if (countdown <= 0)
			countdown = -1;
	}
	if (countdown > 0 && --countdown == 0) {
		countdown = -1;
		return 1;
	}
	return 0;
}

void *__wrap_malloc(size_t n) { return fail_now() ? NULL : __real_malloc(n); }
void *__wrap_calloc(size_t n, size_t size) { return fail_now() ? NULL : __real_calloc(n, size); }
void *__wrap_realloc(void *p, size_t n) { return fail_now() ? NULL : __real_realloc(p, n); }
char *__wrap_strdup(const char *s) { return fail_now() ? NULL : __real_strdup(s); }

/* Anonymous mappings are allocations; a file mapping is not. */
void *__wrap_mmap(void *addr, size_t len, int prot, int flags, int fd, off_t off)
{
	if ((flags & MAP_ANONYMOUS) && fail_now())
		return MAP_FAILED;
	return __real_mmap(addr, len, prot, flags, fd, off);
}

void *__wrap_mremap(void *old, size_t oldlen, size_t len, int flags, ...)
{
	void *to = NULL;
	if (flags & MREMAP_FIXED) {
		va_list ap;
		va_start(ap, flags);
		to = va_arg(ap, void *);
		va_end(ap);
	}
	if (fail_now())
		return MAP_FAILED;
	return (flags & MREMAP_FIXED) ? __real_mremap(old, oldlen, len, flags, to) : __real_mremap(old, oldlen, len, flags);
}
