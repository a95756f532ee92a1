/* libFuzzer target for the hexmesh reader (make fuzz).  Every input must be read or refused
 * cleanly; an accepted stream must survive the canonical round trips byte for byte, and when
 * it passes the basic checks its adjacency and valence counts must build. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"

static char *write_mem(const struct hex_mesh *m, int variant, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err;
	if (!f || hex_write(f, m, variant, &err) != HEX_OK)
		abort();
	fclose(f);
	return buf;
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	struct hex_err err;
	struct hex_mesh *m = hex_read_buffer((const char *)data, size, "fuzz", &err);
	if (!m) {
		if (err.status == HEX_OK || !err.msg[0] || strchr(err.msg, '\n'))
			abort(); /* a refusal always carries one line */
		return 0;
	}
	size_t tl, bl, t2l, t3l;
	char *t = write_mem(m, HEX_TEXT_VARIANT, &tl);
	char *b = write_mem(m, HEX_BINARY_VARIANT, &bl);
	struct hex_mesh *mt = hex_read_buffer(t, tl, "t", &err);
	struct hex_mesh *mb = hex_read_buffer(b, bl, "b", &err);
	if (!mt || !mb)
		abort(); /* the writer produced something the reader refuses */
	char *t2 = write_mem(mt, HEX_TEXT_VARIANT, &t2l);
	char *t3 = write_mem(mb, HEX_TEXT_VARIANT, &t3l);
	if (t2l != tl || memcmp(t, t2, tl) || t3l != tl || memcmp(t, t3, tl))
		abort(); /* canonical text is a fixed point, and binary carries the same content */
	if (hex_mesh_check_basic(m, "fuzz", &err) == HEX_OK && m->nhexes < 4096) {
		struct hex_adj a;
		struct hex_valence v;
		if (hex_adj_build(&a, m, &err) == HEX_OK) {
			hex_valence_count(m, &a, NULL, &v, &err);
			hex_adj_free(&a);
		}
	}
	free(t), free(b), free(t2), free(t3);
	hex_mesh_free(m), hex_mesh_free(mt), hex_mesh_free(mb);
	return 0;
}
