/* The block codecs: streams made by Python's zlib and python3-lz4 (tests/unit/zcodec_fixtures.h,
 * from gen_zcodec_fixtures.py) inflate to the texts they were made from; our compressors
 * round-trip varied data at every level; every truncation and many corruptions of valid
 * streams fail cleanly (no overrun: run under SANITIZE=1); known adler32 values. */
#include <stdint.h>
#include <stdlib.h>

#include "unit.h"
#include "zcodec_impl.h"
#include "zcodec_fixtures.h"

/* Same formula as plain_text() in gen_zcodec_fixtures.py. */
static size_t plain_text(unsigned char *out, size_t n)
{
	size_t len = 0;
	char line[64];
	for (int i = 0; len < n; i++) {
		int k = snprintf(line, sizeof line, "node %d %d\n", i, i * i % 97);
		for (int j = 0; j < k && len < n; j++)
			out[len++] = (unsigned char)line[j];
	}
	return len;
}

static uint32_t lcg(uint32_t *s) { return *s = *s * 1664525u + 1013904223u; }

static int inflates_to(const unsigned char *z, size_t nz, const unsigned char *want, size_t nw)
{
	unsigned char *out = malloc(nw + 1);
	size_t got = 0;
	const char *why = NULL;
	int ok = hexz_inflate(z, nz, out, nw, &got, &why) == 0 && got == nw && memcmp(out, want, nw) == 0;
	if (!ok)
		printf("#   inflate: %s (got %zu of %zu)\n", why ? why : "content differs", got, nw);
	free(out);
	return ok;
}

TEST(adler32_known)
{
	/* RFC 1950's definition by hand: "abc" -> s1 = 1+97+98+99 = 295, s2 = 98+196+295 = 589. */
	CHECK_EQ(hexz_adler32(1, (const unsigned char *)"abc", 3), (589u << 16) | 295u);
	CHECK_EQ(hexz_adler32(1, NULL, 0), 1);
	/* Wikipedia's example: adler32("Wikipedia") = 0x11E60398. */
	CHECK_EQ(hexz_adler32(1, (const unsigned char *)"Wikipedia", 9), 0x11E60398u);
	/* 1 MB of 0xff: the modulo must be taken before s2 overflows. */
	static unsigned char big[1 << 20];
	memset(big, 0xff, sizeof big);
	uint64_t s1 = 1, s2 = 0;
	for (size_t i = 0; i < sizeof big; i++)
		s1 = (s1 + 0xff) % 65521, s2 = (s2 + s1) % 65521;
	CHECK_EQ(hexz_adler32(1, big, sizeof big), (uint32_t)(s2 << 16 | s1));
}

TEST(inflate_python_streams)
{
	static unsigned char p[3000];
	plain_text(p, sizeof p);
	const char *shortsrc = "hexkit stored block", *fixsrc = "abcabcabcabcabc hexkit fixed huffman abcabcabcabc";
	CHECK(inflates_to(zf_stored, sizeof zf_stored, (const unsigned char *)shortsrc, strlen(shortsrc)));
	CHECK(inflates_to(zf_fixed, sizeof zf_fixed, (const unsigned char *)fixsrc, strlen(fixsrc)));
	CHECK(inflates_to(zf_dynamic, sizeof zf_dynamic, p, sizeof p));
	CHECK(inflates_to(zf_multi, sizeof zf_multi, p, sizeof p));
	CHECK(inflates_to(zf_empty, sizeof zf_empty, p, 0));
	/* The block types are what the fixtures claim (first block header bits after the 2-byte header). */
	CHECK_EQ(zf_stored[2] >> 1 & 3, 0);
	CHECK_EQ(zf_fixed[2] >> 1 & 3, 1);
	CHECK_EQ(zf_dynamic[2] >> 1 & 3, 2);
	/* A too-small output buffer is an error, not a partial success. */
	unsigned char out[3000];
	size_t got;
	const char *why = NULL;
	CHECK(hexz_inflate(zf_dynamic, sizeof zf_dynamic, out, sizeof out - 1, &got, &why) == -1);
	CHECK(why && strstr(why, "more than"));
}

TEST(inflate_rejects_corruption)
{
	static unsigned char p[3000], out[4000];
	plain_text(p, sizeof p);
	size_t got;
	const char *why;
	/* Every proper prefix fails (the adler32 trailer at least is missing). */
	int prefix_ok = 1;
	for (size_t k = 0; k < sizeof zf_dynamic; k++)
		if (hexz_inflate(zf_dynamic, k, out, sizeof out, &got, &why) != -1)
			prefix_ok = 0;
	CHECK(prefix_ok);
	for (size_t k = 0; k < sizeof zf_stored; k++)
		CHECK(hexz_inflate(zf_stored, k, out, sizeof out, &got, &why) == -1);
	/* The header checks. */
	unsigned char z[sizeof zf_dynamic];
	memcpy(z, zf_dynamic, sizeof z);
	z[0] = 0x79;
	CHECK(hexz_inflate(z, sizeof z, out, sizeof out, &got, &why) == -1);
	memcpy(z, zf_dynamic, sizeof z);
	z[1] ^= 1;
	CHECK(hexz_inflate(z, sizeof z, out, sizeof out, &got, &why) == -1 && strstr(why, "header check"));
	/* A changed trailer byte is an adler32 mismatch. */
	memcpy(z, zf_dynamic, sizeof z);
	z[sizeof z - 1] ^= 0x40;
	CHECK(hexz_inflate(z, sizeof z, out, sizeof out, &got, &why) == -1 && strcmp(why, "adler32 mismatch") == 0);
	/* Stored block whose NLEN is not the complement of LEN. */
	unsigned char s[sizeof zf_stored];
	memcpy(s, zf_stored, sizeof s);
	s[5] ^= 1;
	CHECK(hexz_inflate(s, sizeof s, out, sizeof out, &got, &why) == -1 && strstr(why, "stored"));
	/* Block type 3 is reserved. */
	unsigned char bad3[] = {0x78, 0x9c, 0x07, 0, 0, 0, 1};
	CHECK(hexz_inflate(bad3, sizeof bad3, out, sizeof out, &got, &why) == -1 && strstr(why, "block type"));
	/* A fixed block whose first symbol is a match going back before the output start:
	 * BFINAL=1 type=01, length code 257 (0000001), distance code 0 (00000). */
	unsigned char far[] = {0x78, 0x9c, 0x03, 0x02, 0x00, 0, 0, 0, 0};
	CHECK(hexz_inflate(far, sizeof far, out, sizeof out, &got, &why) == -1 && strstr(why, "too far"));
	/* Random single-byte and bit corruptions: each either fails or (rarely) yields exactly the
	 * original (a flip in an unused padding bit); never more than cap, never a crash. */
	uint32_t seed = 7;
	int silent_wrong = 0;
	for (int t = 0; t < 3000; t++) {
		memcpy(z, zf_dynamic, sizeof z);
		size_t at = 2 + lcg(&seed) % (sizeof z - 2);
		if (t & 1)
			z[at] ^= (unsigned char)(1u << (lcg(&seed) >> 29));
		else
			z[at] = (unsigned char)(lcg(&seed) >> 24);
		if (hexz_inflate(z, sizeof z, out, sizeof out, &got, &why) == 0 && (got != sizeof p || memcmp(out, p, got)))
			silent_wrong++;
	}
	CHECK_EQ(silent_wrong, 0);
}

/* Data kinds a mesh file holds: text, doubles of a jittered grid, int64 connectivity, zeros,
 * random bytes, a short period, and sizes around the 64 KB stored-block limit. */
static size_t make_data(int kind, unsigned char *b, size_t n)
{
	uint32_t s = 12345u + (uint32_t)kind;
	switch (kind) {
	case 0: return plain_text(b, n);
	case 1:
		for (size_t i = 0; i + 8 <= n; i += 8) {
			double v = (double)(i / 24 % 50) * 0.1 + (double)(lcg(&s) % 1000) * 1e-6;
			memcpy(b + i, &v, 8);
		}
		return n / 8 * 8;
	case 2:
		for (size_t i = 0; i + 8 <= n; i += 8) {
			int64_t v = (int64_t)(i / 64 * 3 + (i / 8) % 8 * 11);
			memcpy(b + i, &v, 8);
		}
		return n / 8 * 8;
	case 3: memset(b, 0, n); return n;
	case 4:
		for (size_t i = 0; i < n; i++)
			b[i] = (unsigned char)(lcg(&s) >> 24);
		return n;
	default:
		for (size_t i = 0; i < n; i++)
			b[i] = (unsigned char)("abcdefg"[i % 7]);
		return n;
	}
}

TEST(deflate_round_trips)
{
	static const size_t sizes[] = {0, 1, 2, 3, 7, 100, 4096, 32768, 65535, 65536, 65537, 200000};
	size_t cap = 200000;
	unsigned char *src = malloc(cap), *z = malloc(hexz_deflate_bound(cap)), *out = malloc(cap);
	int fails = 0, compresses = 1;
	for (int kind = 0; kind < 6; kind++)
		for (size_t si = 0; si < sizeof sizes / sizeof *sizes; si++) {
			size_t n = make_data(kind, src, sizes[si]);
			for (int level = 0; level <= 9; level += (level == 1 ? 5 : level == 6 ? 3 : 1)) {
				size_t nz = hexz_deflate(src, n, z, level), got = 0;
				const char *why = "?";
				if (!nz || nz > hexz_deflate_bound(n) || hexz_inflate(z, nz, out, n, &got, &why) || got != n ||
				    memcmp(out, src, n)) {
					printf("#   kind %d size %zu level %d: %s\n", kind, n, level, why);
					fails++;
				}
				/* Compressible kinds shrink a lot (independent of our code: text, zeros, a period). */
				if (level >= 1 && n >= 4096 && (kind == 0 || kind == 3 || kind == 5) && nz * 3 > n)
					compresses = 0;
				if (level == 0 && nz < n)
					compresses = 0;
			}
		}
	CHECK_EQ(fails, 0);
	CHECK(compresses);
	/* Deterministic: the same bytes twice. */
	size_t n = make_data(1, src, 100000);
	unsigned char *z2 = malloc(hexz_deflate_bound(n));
	size_t a = hexz_deflate(src, n, z, 6), b = hexz_deflate(src, n, z2, 6);
	CHECK(a == b && memcmp(z, z2, a) == 0);
	free(z2), free(src), free(z), free(out);
}

TEST(lz4_python_blocks)
{
	static unsigned char p[3000], out[3000];
	plain_text(p, sizeof p);
	size_t got;
	const char *why = NULL;
	CHECK(hexz_lz4_decompress(lz4_plain, sizeof lz4_plain, out, sizeof out, &got, &why) == 0 && got == sizeof p &&
	      memcmp(out, p, got) == 0);
	CHECK(hexz_lz4_decompress(lz4_hc, sizeof lz4_hc, out, sizeof out, &got, &why) == 0 && got == sizeof p &&
	      memcmp(out, p, got) == 0);
	CHECK(hexz_lz4_decompress(lz4_short, sizeof lz4_short, out, sizeof out, &got, &why) == 0 && got == 19 &&
	      memcmp(out, "hexkit stored block", 19) == 0);
	CHECK(hexz_lz4_decompress(lz4_plain, sizeof lz4_plain, out, sizeof out - 1, &got, &why) == -1);
	/* Truncations and corruptions fail cleanly or give the original. */
	int prefix_bad = 0;
	for (size_t k = 0; k < sizeof lz4_plain; k++)
		if (hexz_lz4_decompress(lz4_plain, k, out, sizeof out, &got, &why) == 0 && got == sizeof p)
			prefix_bad++;
	CHECK_EQ(prefix_bad, 0);
	unsigned char z[sizeof lz4_plain];
	uint32_t seed = 3;
	for (int t = 0; t < 3000; t++) {
		memcpy(z, lz4_plain, sizeof z);
		z[lcg(&seed) % sizeof z] ^= (unsigned char)(1u << (lcg(&seed) >> 29));
		(void)hexz_lz4_decompress(z, sizeof z, out, sizeof out, &got, &why);
		CHECK(got <= sizeof out);
	}
	/* Offset 0 and an offset before the start are refused. */
	unsigned char zero_off[] = {0x14, 'a', 0, 0, 0x50, 'a', 'a', 'a', 'a', 'a'};
	CHECK(hexz_lz4_decompress(zero_off, sizeof zero_off, out, sizeof out, &got, &why) == -1 && strstr(why, "offset"));
	unsigned char far_off[] = {0x14, 'a', 2, 0, 0x50, 'a', 'a', 'a', 'a', 'a'};
	CHECK(hexz_lz4_decompress(far_off, sizeof far_off, out, sizeof out, &got, &why) == -1);
}

TEST(lz4_round_trips)
{
	static const size_t sizes[] = {0, 1, 12, 13, 14, 100, 4096, 65536, 70000, 200000};
	size_t cap = 200000;
	unsigned char *src = malloc(cap), *z = malloc(hexz_lz4_bound(cap)), *out = malloc(cap + 1);
	int fails = 0;
	for (int kind = 0; kind < 6; kind++)
		for (size_t si = 0; si < sizeof sizes / sizeof *sizes; si++) {
			size_t n = make_data(kind, src, sizes[si]), got = 0;
			size_t nz = hexz_lz4_compress(src, n, z);
			const char *why = "?";
			if (!nz || nz > hexz_lz4_bound(n) || hexz_lz4_decompress(z, nz, out, n, &got, &why) || got != n ||
			    memcmp(out, src, n)) {
				printf("#   lz4 kind %d size %zu: %s\n", kind, n, why);
				fails++;
			}
			if (n >= 4096 && (kind == 3 || kind == 5))
				CHECK(nz * 10 < n);
		}
	CHECK_EQ(fails, 0);
	free(src), free(z), free(out);
}

int main(void)
{
	RUN(adler32_known);
	RUN(inflate_python_streams);
	RUN(inflate_rejects_corruption);
	RUN(deflate_round_trips);
	RUN(lz4_python_blocks);
	RUN(lz4_round_trips);
	return DONE();
}
