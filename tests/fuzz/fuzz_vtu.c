/* libFuzzer target for the block codecs and the VTU reader (make fuzz-vtu).  The first byte
 * picks the target: inflate, LZ4 block decompression (into a buffer of a size the second byte
 * scales), or hex_import of the rest as a VTU file.  Every input must be decoded or refused
 * cleanly (one-line message), never read or write out of bounds; what inflate accepts must
 * match its adler32 (checked inside) and re-encode (deflate at a level the second byte picks,
 * and LZ4) to streams that decode to the same. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "zcodec_impl.h"

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	if (size < 2)
		return 0;
	int mode = data[0] % 3;
	size_t cap = (size_t)data[1] * 64 + 1;
	const unsigned char *p = data + 2;
	size_t n = size - 2;
	if (mode < 2) {
		unsigned char *out = malloc(cap);
		size_t got = 0;
		const char *why = NULL;
		int rc = mode == 0 ? hexz_inflate(p, n, out, cap, &got, &why) : hexz_lz4_decompress(p, n, out, cap, &got, &why);
		if (rc && (!why || !*why))
			abort();
		if (got > cap)
			abort();
		if (!rc) { /* what decoded re-encodes, with both codecs, to the same bytes */
			size_t bound = hexz_deflate_bound(got) > hexz_lz4_bound(got) ? hexz_deflate_bound(got) : hexz_lz4_bound(got);
			unsigned char *z = malloc(bound), *back = malloc(got + 1);
			size_t nz = hexz_deflate(out, got, z, data[1] % 10), got2 = 0;
			if (!nz || hexz_inflate(z, nz, back, got, &got2, &why) || got2 != got || memcmp(back, out, got))
				abort();
			nz = hexz_lz4_compress(out, got, z);
			if (!nz || hexz_lz4_decompress(z, nz, back, got, &got2, &why) || got2 != got || memcmp(back, out, got))
				abort();
			free(z), free(back);
		}
		free(out);
		return 0;
	}
	FILE *f = fmemopen((void *)p, n ? n : 1, "rb");
	if (!f)
		return 0;
	struct hex_io_opts o;
	hex_io_defaults(&o);
	struct hex_err err;
	struct hex_mesh *m = hex_import(f, "fuzz.vtu", HEX_FORMAT_VTU, &o, &err);
	fclose(f);
	if (!m) {
		if (err.status == HEX_OK || !err.msg[0] || strchr(err.msg, '\n'))
			abort();
		return 0;
	}
	hex_mesh_free(m);
	return 0;
}
