/* libFuzzer target for one foreign reader, chosen at build time with -DFUZZ_FORMAT=HEX_FORMAT_X
 * (make fuzz builds one per format).  Every input must be imported or refused with one
 * printable line; an accepted mesh must round-trip: exporting it in the same format and
 * importing that again gives the same counts, and exporting that gives the same bytes (the
 * writer's output is a fixed point of import + export). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"

#ifndef FUZZ_FORMAT
#define FUZZ_FORMAT HEX_FORMAT_AUTO
#endif

static char *export_mem(const struct hex_mesh *m, int format, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_io_opts o;
	hex_io_defaults(&o);
	struct hex_err err;
	if (!f)
		abort();
	int rc = hex_export(f, m, format, &o, &err);
	fclose(f);
	if (rc != HEX_OK) {
		free(buf);
		return NULL;
	}
	return buf;
}

static struct hex_mesh *import_mem(const char *buf, size_t len, int format, struct hex_err *err)
{
	FILE *f = fmemopen((void *)buf, len, "rb");
	if (!f)
		return NULL;
	struct hex_io_opts o;
	hex_io_defaults(&o);
	struct hex_mesh *m = hex_import(f, "fuzz", format, &o, err);
	fclose(f);
	return m;
}

static void one_line(const struct hex_err *err)
{
	if (err->status == HEX_OK || !err->msg[0])
		abort();
	for (const char *p = err->msg; *p; p++)
		if (*p == '\n')
			abort(); /* a refusal is one line */
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	if (size == 0)
		return 0; /* fmemopen refuses an empty buffer */
	struct hex_err err = {0};
	struct hex_mesh *m = import_mem((const char *)data, size, FUZZ_FORMAT, &err);
	if (!m) {
		one_line(&err);
		return 0;
	}
	int format = FUZZ_FORMAT == HEX_FORMAT_AUTO ? HEX_FORMAT_NATIVE : FUZZ_FORMAT;
	size_t l1, l2;
	char *e1 = export_mem(m, format, &l1);
	if (e1 && l1 > 0) {
		struct hex_mesh *back = import_mem(e1, l1, format, &err);
		if (!back || back->nnodes != m->nnodes || back->nhexes != m->nhexes)
			abort(); /* the writer produced something its reader refuses or miscounts */
		char *e2 = export_mem(back, format, &l2);
		if (!e2 || l2 != l1 || memcmp(e1, e2, l1))
			abort(); /* export(import(export(m))) differs from export(m) */
		free(e2);
		hex_mesh_free(back);
	}
	free(e1);
	hex_mesh_free(m);
	return 0;
}
