/* Codec throughput: reads a file, then deflates (level 6, VTK's 32 KB blocks), inflates, LZ4
 * compresses and decompresses it block by block, REPS times each; prints "key value" lines
 * (MB/s of uncompressed data per CPU second, best run) and checks every round trip. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "zcodec_impl.h"

#define BLK 32768
#define SLOT (hexz_lz4_bound(BLK) > hexz_deflate_bound(BLK) ? hexz_lz4_bound(BLK) : hexz_deflate_bound(BLK))
/* CPU seconds of this process: the machine is shared, wall time would measure the others. */
static double now(void)
{
	struct timespec t;
	clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
	return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

int main(int argc, char **argv)
{
	FILE *f = argc > 1 ? fopen(argv[1], "rb") : NULL;
	int reps = argc > 2 ? atoi(argv[2]) : 3;
	if (!f)
		return 2;
	fseek(f, 0, SEEK_END);
	size_t n = (size_t)ftell(f), nb = (n + BLK - 1) / BLK;
	rewind(f);
	unsigned char *src = malloc(n), *z = malloc(nb * SLOT), *out = malloc(n);
	size_t *zs = malloc(nb * sizeof *zs);
	if (!src || !z || !out || !zs || fread(src, 1, n, f) != n)
		return 2;
	fclose(f);
	for (int codec = 0; codec < 2; codec++) {
		double best_c = 1e30, best_d = 1e30;
		size_t total = 0;
		for (int r = 0; r < reps; r++) {
			double t0 = now();
			total = 0;
			for (size_t b = 0; b < nb; b++) {
				size_t k = b + 1 < nb ? BLK : n - b * BLK;
				unsigned char *dst = z + b * SLOT;
				zs[b] = codec ? hexz_lz4_compress(src + b * BLK, k, dst) : hexz_deflate(src + b * BLK, k, dst, 6);
				total += zs[b];
			}
			double t1 = now();
			for (size_t b = 0; b < nb; b++) {
				size_t k = b + 1 < nb ? BLK : n - b * BLK, got;
				unsigned char *dst = z + b * SLOT;
				int rc = codec ? hexz_lz4_decompress(dst, zs[b], out + b * BLK, k, &got, NULL)
				               : hexz_inflate(dst, zs[b], out + b * BLK, k, &got, NULL);
				if (rc || got != k)
					return fprintf(stderr, "round trip failed\n"), 1;
			}
			double t2 = now();
			if (memcmp(out, src, n))
				return fprintf(stderr, "round trip differs\n"), 1;
			best_c = t1 - t0 < best_c ? t1 - t0 : best_c;
			best_d = t2 - t1 < best_d ? t2 - t1 : best_d;
		}
		const char *name = codec ? "lz4" : "zlib";
		printf("%s_ratio %.3f\n%s_compress_MBps %.1f\n%s_decompress_MBps %.1f\n", name, (double)total / (double)n, name,
		       (double)n / best_c / 1e6, name, (double)n / best_d / 1e6);
	}
	return 0;
}
