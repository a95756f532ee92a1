/* The large-array allocator (libhex/alloc.c) and the stream reader built on it: contents kept
 * across every kind of growth, fresh blocks zeroed by calloc, a stream read in pieces equal
 * to one read whole, a pipe read as it arrives. */
#include <stdint.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include "alloc_impl.h"
#include "hex.h"
#include "unit.h"

/* A pattern no two offsets share within 2^32 bytes. */
static uint32_t pattern(size_t i) { return (uint32_t)(i * 2654435761u + 12345u); }

static int holds_pattern(const uint32_t *p, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if (p[i] != pattern(i))
			return 0;
	return 1;
}

TEST(growth_keeps_contents)
{
	/* From a small malloc block, across the 1 MB switch to a mapping, then through mapped
	 * growth (pages moved, not copied) up to 24 MB, filling each new part. */
	size_t n = 16;
	uint32_t *p = hexi_big_alloc(n * sizeof *p);
	CHECK(p != NULL);
	for (size_t i = 0; i < n; i++)
		p[i] = pattern(i);
	int ok = 1;
	while (n < (size_t)6 << 20) {
		size_t m = n * 3 / 2 + 7;
		uint32_t *q = hexi_big_realloc(p, m * sizeof *q);
		CHECK(q != NULL);
		if (!q)
			break;
		p = q;
		ok &= holds_pattern(p, n);
		for (size_t i = n; i < m; i++)
			p[i] = pattern(i);
		n = m;
	}
	CHECK(ok);
	CHECK(holds_pattern(p, n));
	/* Shrinking keeps the front. */
	uint32_t *q = hexi_big_realloc(p, 1000 * sizeof *q);
	CHECK(q != NULL);
	if (q)
		p = q;
	CHECK(holds_pattern(p, 1000));
	hexi_big_free(p);
	hexi_big_free(NULL);
}

TEST(calloc_is_zero_at_every_size)
{
	size_t sizes[] = {1, 100, (size_t)1 << 19, (size_t)1 << 20, ((size_t)3 << 20) + 5};
	for (size_t k = 0; k < 2 * (sizeof sizes / sizeof *sizes); k++) {
		/* hexi_big_calloc, then hexi_big_calloc_whole (whole huge pages from 512 KB) */
		size_t nk = sizeof sizes / sizeof *sizes, sz = sizes[k % nk];
		unsigned char *p = k < nk ? hexi_big_calloc(sz, 1) : hexi_big_calloc_whole(sz, 1);
		CHECK(p != NULL);
		if (!p)
			continue;
		size_t nonzero = 0;
		for (size_t i = 0; i < sz; i++)
			nonzero += p[i] != 0;
		CHECK_EQ(nonzero, 0);
		CHECK_EQ((uintptr_t)p % 16, 0);
		p[sz - 1] = 1; /* writable to the end */
		hexi_big_free(p);
	}
	CHECK(hexi_big_calloc(SIZE_MAX / 2, 4) == NULL);
	CHECK(hexi_big_calloc_whole(SIZE_MAX / 2, 4) == NULL);
	CHECK(hexi_big_alloc(SIZE_MAX - 8) == NULL);
	CHECK(hexi_big_alloc_whole(SIZE_MAX - 8) == NULL);
}

static char *write_mem(const struct hex_mesh *m, int variant, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err;
	CHECK(hex_write(f, m, variant, &err) == HEX_OK);
	fclose(f);
	return buf;
}

/* A mesh whose arrays are mappings (over 1 MB each), read from a file, from a pipe (grown as
 * records arrive) and from memory: the same mesh each time, written back byte for byte. */
TEST(big_stream_reads_the_same_from_file_pipe_and_memory)
{
	double size[3] = {60, 60, 60};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(60, 60, 60, size, 0.2, 3, &err);
	CHECK(m != NULL);
	if (!m)
		return;
	size_t len;
	char *bin = write_mem(m, HEX_BINARY_VARIANT, &len);
	CHECK(len > ((size_t)8 << 20));

	struct hex_mesh *a = hex_read_buffer(bin, len, "mem", &err);
	CHECK(a != NULL);

	FILE *tf = tmpfile();
	CHECK(tf && fwrite(bin, 1, len, tf) == len && fseek(tf, 0, SEEK_SET) == 0);
	struct hex_mesh *b = tf ? hex_read(tf, "file", &err) : NULL;
	CHECK(b != NULL);
	if (tf)
		fclose(tf);

	int fd[2];
	struct hex_mesh *c = NULL;
	if (pipe(fd) == 0) {
		pid_t pid = fork();
		if (pid == 0) { /* the writer, in pieces of odd sizes */
			close(fd[0]);
			for (size_t off = 0; off < len;) {
				size_t k = len - off < 777777 ? len - off : 777777;
				ssize_t w = write(fd[1], bin + off, k);
				if (w <= 0)
					_exit(1);
				off += (size_t)w;
			}
			_exit(0);
		}
		close(fd[1]);
		FILE *pf = fdopen(fd[0], "rb");
		c = pf ? hex_import(pf, "pipe", HEX_FORMAT_AUTO, NULL, &err) : NULL;
		if (pf)
			fclose(pf);
		int st;
		CHECK(waitpid(pid, &st, 0) == pid && WIFEXITED(st) && WEXITSTATUS(st) == 0);
	}
	CHECK(c != NULL);
	struct hex_mesh *got[3] = {a, b, c};
	for (int k = 0; k < 3; k++) {
		if (!got[k])
			continue;
		CHECK_EQ(got[k]->nnodes, m->nnodes);
		CHECK_EQ(got[k]->nhexes, m->nhexes);
		size_t l2;
		char *again = write_mem(got[k], HEX_BINARY_VARIANT, &l2);
		CHECK(l2 == len && memcmp(again, bin, len) == 0);
		free(again);
		hex_mesh_free(got[k]);
	}
	free(bin);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(growth_keeps_contents);
	RUN(calloc_is_zero_at_every_size);
	RUN(big_stream_reads_the_same_from_file_pipe_and_memory);
	return DONE();
}
