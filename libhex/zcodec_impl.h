/* Private interface of the block codecs (formats/zcodec.c) that compressed VTU needs: zlib
 * (RFC 1950 around RFC 1951 deflate) and LZ4 raw blocks, written here so the toolkit stays
 * libc-only.  Not part of the public API.
 *
 * Decoders are hardened for hostile input: they write at most cap bytes, never read outside
 * src[0..n), and every malformed stream returns -1 with *why pointing to a static phrase
 * ("bad Huffman code", "adler32 mismatch", ...).  Encoders are deterministic: the same input
 * and level give the same bytes on every machine and run. */
#ifndef HEX_ZCODEC_IMPL_H
#define HEX_ZCODEC_IMPL_H

#include <stddef.h>
#include <stdint.h>

/* Adler-32 of p[0..n) continued from a (start with 1). */
uint32_t hexz_adler32(uint32_t a, const unsigned char *p, size_t n);

/* Inflate one zlib stream src[0..n) into dst[0..cap); *out gets the bytes written.  A stream
 * that would write more than cap bytes fails ("inflates to more than the expected size").
 * Bytes after the adler32 trailer are ignored (zlib's uncompress does the same). */
int hexz_inflate(const unsigned char *src, size_t n, unsigned char *dst, size_t cap, size_t *out,
                 const char **why);

/* Largest zlib stream hexz_deflate can produce for n input bytes (stored blocks + header). */
size_t hexz_deflate_bound(size_t n);
/* Deflate src[0..n) as one zlib stream into dst (hexz_deflate_bound(n) bytes); level 0 stores,
 * 1..9 trade speed for size (LZ77 hash chains, lazy matching from 4, fixed or dynamic Huffman
 * per block, whichever is smaller).  Returns the stream length, or 0 when out of memory or n
 * is too large (>= 2^31: callers compress in blocks, as VTK does). */
size_t hexz_deflate(const unsigned char *src, size_t n, unsigned char *dst, int level);

/* Decompress one raw LZ4 block (no frame) src[0..n) into dst[0..cap); *out gets the size. */
int hexz_lz4_decompress(const unsigned char *src, size_t n, unsigned char *dst, size_t cap, size_t *out,
                        const char **why);
/* Worst-case LZ4 block size for n input bytes (LZ4_compressBound). */
size_t hexz_lz4_bound(size_t n);
/* Compress src[0..n) (n < 2^31) as one raw LZ4 block into dst (hexz_lz4_bound(n) bytes); returns
 * the block length, 0 when out of memory or n is too large. */
size_t hexz_lz4_compress(const unsigned char *src, size_t n, unsigned char *dst);

#endif
