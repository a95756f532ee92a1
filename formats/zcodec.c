/* Block codecs for compressed VTU: zlib inflate/deflate (RFC 1950/1951) and raw LZ4 blocks.
 * See libhex/zcodec_impl.h for the contracts.  The inflater is table-driven (a 10-bit first
 * level, canonical bit-by-bit decoding beyond it) and checks every length, distance, code set
 * and the adler32 trailer; the deflater uses LZ77 hash chains with optional lazy matching
 * and picks stored, fixed or dynamic Huffman per block by exact bit cost. */
#include <stdlib.h>
#include <string.h>

#include "zcodec_impl.h"

/* ---------------------------------------------------------------- adler32 */

uint32_t hexz_adler32(uint32_t a, const unsigned char *p, size_t n)
{
	uint32_t s1 = a & 0xffff, s2 = a >> 16;
	while (n) {
		size_t k = n < 5552 ? n : 5552; /* largest block whose sums cannot overflow 32 bits */
		n -= k;
		while (k--)
			s1 += *p++, s2 += s1;
		s1 %= 65521, s2 %= 65521;
	}
	return s2 << 16 | s1;
}

/* ---------------------------------------------------------------- deflate tables */

static const uint16_t len_base[29] = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                      31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
static const uint8_t len_extra[29] = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
static const uint16_t dist_base[30] = {1,   2,   3,   4,   5,   7,    9,    13,   17,   25,   33,   49,   65,    97,    129,
                                       193, 257, 385, 513, 769, 1025, 1537, 2049, 3073, 4097, 6145, 8193, 12289, 16385, 24577};
static const uint8_t dist_extra[30] = {0, 0, 0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7, 8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13};
static const uint8_t clen_order[19] = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};

static void fixed_lengths(uint8_t *ll, uint8_t *d)
{
	for (int i = 0; i < 288; i++)
		ll[i] = i < 144 ? 8 : i < 256 ? 9 : i < 280 ? 7 : 8;
	for (int i = 0; i < 32; i++) /* 30 and 31 complete the code; they are invalid in a stream */
		d[i] = 5;
}

static uint32_t reverse_bits(uint32_t c, int n)
{
	uint32_t r = 0;
	for (int i = 0; i < n; i++, c >>= 1)
		r = r << 1 | (c & 1);
	return r;
}

/* ---------------------------------------------------------------- inflate */

#define FAST_BITS 10
struct huff {
	uint16_t fast[1 << FAST_BITS]; /* len << 9 | symbol for codes of <= FAST_BITS bits; 0: longer */
	uint16_t count[16];            /* codes per length */
	uint16_t sym[320];             /* symbols in canonical order */
};

/* Canonical code from lengths.  Over-subscribed sets fail; an incomplete set is accepted only
 * for a single one-bit code (or none), as zlib does, except for the code-length code. */
static int huff_build(struct huff *h, const uint8_t *len, int n, int strict)
{
	uint16_t offs[16], next[16];
	memset(h->count, 0, sizeof h->count);
	for (int i = 0; i < n; i++)
		h->count[len[i]]++;
	h->count[0] = 0;
	int left = 1, max = 0;
	for (int l = 1; l <= 15; l++) {
		left = (left << 1) - h->count[l];
		if (left < 0)
			return -1;
		if (h->count[l])
			max = l;
	}
	if (left > 0 && (strict || max > 1))
		return -1;
	offs[1] = 0;
	for (int l = 1; l < 15; l++)
		offs[l + 1] = (uint16_t)(offs[l] + h->count[l]);
	uint32_t code = 0;
	next[0] = 0;
	for (int l = 1; l <= 15; l++)
		next[l] = (uint16_t)(code = (code + h->count[l - 1]) << 1);
	memset(h->fast, 0, sizeof h->fast);
	for (int s = 0; s < n; s++) {
		int l = len[s];
		if (!l)
			continue;
		h->sym[offs[l]++] = (uint16_t)s;
		uint32_t c = next[l]++;
		if (l <= FAST_BITS)
			for (uint32_t k = reverse_bits(c, l); k < (1u << FAST_BITS); k += 1u << l)
				h->fast[k] = (uint16_t)(l << 9 | s);
	}
	return 0;
}

struct bitin {
	const unsigned char *p, *end;
	uint64_t buf;
	unsigned cnt;
	size_t over; /* zero bytes fed past the end: the stream is truncated once they are used */
};

static void refill(struct bitin *b)
{
	b->buf &= ((uint64_t)1 << b->cnt) - 1;
	if (b->end - b->p >= 8) {
		uint64_t w = 0;
		for (int i = 7; i >= 0; i--)
			w = w << 8 | b->p[i];
		b->buf |= w << b->cnt;
		unsigned k = (63 - b->cnt) >> 3;
		b->p += k, b->cnt += 8 * k;
		return;
	}
	while (b->cnt <= 56) {
		uint64_t c = 0;
		if (b->p < b->end)
			c = *b->p++;
		else
			b->over++;
		b->buf |= c << b->cnt;
		b->cnt += 8;
	}
}

static uint32_t getbits(struct bitin *b, unsigned k)
{
	if (b->cnt < k)
		refill(b);
	uint32_t v = (uint32_t)(b->buf & (((uint64_t)1 << k) - 1));
	b->buf >>= k, b->cnt -= k;
	return v;
}

static int truncated(const struct bitin *b) { return b->over && b->over * 8 > b->cnt; }

static int decode_sym(struct bitin *b, const struct huff *h)
{
	if (b->cnt < 15)
		refill(b);
	unsigned e = h->fast[b->buf & ((1u << FAST_BITS) - 1)];
	if (e) {
		b->buf >>= e >> 9, b->cnt -= e >> 9;
		return (int)(e & 511);
	}
	int code = 0, first = 0, index = 0;
	for (int l = 1; l <= 15; l++) {
		code |= (int)(b->buf & 1);
		b->buf >>= 1, b->cnt--;
		int count = h->count[l];
		if (code - count < first)
			return h->sym[index + (code - first)];
		index += count, first += count;
		first <<= 1, code <<= 1;
	}
	return -1; /* a bit pattern of an incomplete code */
}

/* Drop bits to the next byte boundary and hand back the whole bytes still buffered. */
static int byte_align(struct bitin *b)
{
	b->buf >>= b->cnt & 7, b->cnt -= b->cnt & 7;
	size_t whole = b->cnt / 8;
	if (b->over > whole)
		return -1;
	b->p -= whole - b->over;
	b->buf = 0, b->cnt = 0, b->over = 0;
	return 0;
}

static int dynamic_tables(struct bitin *b, struct huff *lit, struct huff *dist, const char **why)
{
	uint8_t lens[320];
	unsigned nlen = getbits(b, 5) + 257, ndist = getbits(b, 5) + 1, ncode = getbits(b, 4) + 4;
	if (nlen > 286 || ndist > 30)
		return *why = "too many length or distance symbols", -1;
	memset(lens, 0, 19);
	for (unsigned i = 0; i < ncode; i++)
		lens[clen_order[i]] = (uint8_t)getbits(b, 3);
	struct huff *cl = lit; /* the code-length code is used up before lit is built */
	if (huff_build(cl, lens, 19, 1))
		return *why = "bad code-length code", -1;
	for (unsigned i = 0; i < nlen + ndist;) {
		int s = decode_sym(b, cl);
		if (s < 0 || truncated(b))
			return *why = s < 0 ? "bad code-length symbol" : "truncated stream", -1;
		if (s < 16) {
			lens[i++] = (uint8_t)s;
			continue;
		}
		unsigned rep, v = 0;
		if (s == 16) {
			if (!i)
				return *why = "repeat with no previous length", -1;
			v = lens[i - 1], rep = 3 + getbits(b, 2);
		} else if (s == 17)
			rep = 3 + getbits(b, 3);
		else
			rep = 11 + getbits(b, 7);
		if (i + rep > nlen + ndist)
			return *why = "code lengths overrun their count", -1;
		while (rep--)
			lens[i++] = (uint8_t)v;
	}
	if (!lens[256])
		return *why = "missing end-of-block code", -1;
	if (huff_build(lit, lens, (int)nlen, 0))
		return *why = "bad literal/length code", -1;
	if (huff_build(dist, lens + nlen, (int)ndist, 0))
		return *why = "bad distance code", -1;
	return 0;
}

static int inflate_codes(struct bitin *b, const struct huff *lit, const struct huff *dist, unsigned char *dst,
                         size_t cap, size_t *o, const char **why)
{
	size_t k = *o;
	for (;;) {
		int s = decode_sym(b, lit);
		if (s < 0)
			return *why = "bad literal/length code", -1;
		if (truncated(b))
			return *why = "truncated stream", -1;
		if (s < 256) {
			if (k >= cap)
				return *why = "inflates to more than the expected size", -1;
			dst[k++] = (unsigned char)s;
			continue;
		}
		if (s == 256)
			break;
		s -= 257;
		if (s >= 29)
			return *why = "bad length symbol", -1;
		size_t len = len_base[s] + getbits(b, len_extra[s]);
		int d = decode_sym(b, dist);
		if (d < 0 || d >= 30)
			return *why = "bad distance symbol", -1;
		size_t dd = dist_base[d] + getbits(b, dist_extra[d]);
		if (truncated(b))
			return *why = "truncated stream", -1;
		if (dd > k)
			return *why = "distance too far back", -1;
		if (len > cap - k)
			return *why = "inflates to more than the expected size", -1;
		unsigned char *q = dst + k, *from = q - dd;
		if (dd >= len)
			memcpy(q, from, len);
		else if (dd >= 8) { /* overlapping, but each 8 bytes come from bytes already written */
			size_t i = 0;
			for (; i + 8 <= len; i += 8)
				memcpy(q + i, from + i, 8);
			for (; i < len; i++)
				q[i] = from[i];
		} else
			for (size_t i = 0; i < len; i++)
				q[i] = from[i];
		k += len;
	}
	*o = k;
	return 0;
}

int hexz_inflate(const unsigned char *src, size_t n, unsigned char *dst, size_t cap, size_t *out, const char **why)
{
	static const char *dummy;
	if (!why)
		why = &dummy;
	*out = 0;
	if (n < 2)
		return *why = "truncated stream", -1;
	if ((src[0] & 15) != 8 || src[0] >> 4 > 7)
		return *why = "not a deflate stream (bad zlib header)", -1;
	if (((unsigned)src[0] << 8 | src[1]) % 31)
		return *why = "bad zlib header check", -1;
	if (src[1] & 0x20)
		return *why = "zlib preset dictionary is not supported", -1;
	struct huff *t = malloc(2 * sizeof *t);
	if (!t)
		return *why = "out of memory", -1;
	struct bitin b = {src + 2, src + n, 0, 0, 0};
	size_t o = 0;
	int last, rc = 0;
	do {
		last = (int)getbits(&b, 1);
		unsigned type = getbits(&b, 2);
		if (truncated(&b)) {
			*why = "truncated stream", rc = -1;
			break;
		}
		if (type == 0) {
			if (byte_align(&b) || b.end - b.p < 4) {
				*why = "truncated stream", rc = -1;
				break;
			}
			size_t len = b.p[0] | (size_t)b.p[1] << 8, nlen = b.p[2] | (size_t)b.p[3] << 8;
			b.p += 4;
			if (len != (~nlen & 0xffff)) {
				*why = "stored block length check fails", rc = -1;
				break;
			}
			if ((size_t)(b.end - b.p) < len) {
				*why = "truncated stream", rc = -1;
				break;
			}
			if (len > cap - o) {
				*why = "inflates to more than the expected size", rc = -1;
				break;
			}
			memcpy(dst + o, b.p, len);
			b.p += len, o += len;
		} else if (type == 1) {
			uint8_t ll[288], dl[32];
			fixed_lengths(ll, dl);
			huff_build(&t[0], ll, 288, 0), huff_build(&t[1], dl, 32, 0);
			rc = inflate_codes(&b, &t[0], &t[1], dst, cap, &o, why);
		} else if (type == 2) {
			rc = dynamic_tables(&b, &t[0], &t[1], why);
			if (!rc)
				rc = inflate_codes(&b, &t[0], &t[1], dst, cap, &o, why);
		} else {
			*why = "bad block type", rc = -1;
		}
	} while (!rc && !last);
	free(t);
	*out = o;
	if (rc)
		return -1;
	if (byte_align(&b) || b.end - b.p < 4)
		return *why = "truncated stream (no adler32 trailer)", -1;
	uint32_t want = (uint32_t)b.p[0] << 24 | (uint32_t)b.p[1] << 16 | (uint32_t)b.p[2] << 8 | b.p[3];
	if (hexz_adler32(1, dst, o) != want)
		return *why = "adler32 mismatch", -1;
	return 0;
}

/* ---------------------------------------------------------------- deflate */

#define WSIZE 32768
#define WMASK (WSIZE - 1)
#define MAX_DIST (WSIZE - 1) /* one short of the format's limit: the chain ring stays valid */
#define HASH_BITS 15
#define BLOCK_SYMS 16384
#define LAZY_MAX 16 /* zlib level 6: no lazy search after a match this long */
#define GOOD_LEN 8  /* ... and a quarter of the chain after one this long */

struct sym {
	uint16_t len; /* literal byte when dist == 0, else match length 3..258 */
	uint16_t dist;
};

struct bitout {
	unsigned char *p;
	uint64_t buf;
	unsigned cnt;
	uint64_t bits; /* total written, for stored-block cost */
};

static void put_bits(struct bitout *w, uint32_t v, unsigned k)
{
	w->buf |= (uint64_t)v << w->cnt;
	w->cnt += k, w->bits += k;
	while (w->cnt >= 8) {
		*w->p++ = (unsigned char)w->buf;
		w->buf >>= 8, w->cnt -= 8;
	}
}

static void put_align(struct bitout *w)
{
	if (w->cnt)
		put_bits(w, 0, 8 - w->cnt);
}

/* Huffman code lengths of at most limit bits: a two-queue Huffman tree over the symbols sorted
 * by (frequency, symbol); frequencies are halved until the tree fits.  Fewer than two used
 * symbols get a second one so every code is complete (some decoders reject incomplete ones). */
static void huff_lengths(const uint32_t *freq_in, int n, int limit, uint8_t *len)
{
	uint32_t freq[288], w[576];
	int leaf[288], parent[576], depth[576];
	memcpy(freq, freq_in, (size_t)n * sizeof *freq);
	memset(len, 0, (size_t)n);
	int used = 0;
	for (int i = 0; i < n; i++)
		used += freq[i] > 0;
	if (used < 2) {
		for (int i = 0, k = used; i < n && k < 2; i++)
			if (!freq[i])
				freq[i] = 1, k++;
	}
	for (;;) {
		int m = 0;
		for (int i = 0; i < n; i++)
			if (freq[i]) {
				/* insertion sort by (freq, symbol): n <= 288 */
				int j = m++;
				while (j > 0 && freq[leaf[j - 1]] > freq[i])
					leaf[j] = leaf[j - 1], j--;
				leaf[j] = i;
			}
		for (int i = 0; i < m; i++)
			w[i] = freq[leaf[i]];
		int nl = 0, ni = m, nx = m; /* next leaf, next unmerged internal node, next new node */
		while (nx < 2 * m - 1) {
			int pick[2];
			for (int t = 0; t < 2; t++) {
				if (nl < m && (ni >= nx || w[nl] <= w[ni]))
					pick[t] = nl++;
				else
					pick[t] = ni++;
			}
			w[nx] = w[pick[0]] + w[pick[1]];
			parent[pick[0]] = parent[pick[1]] = nx++;
		}
		depth[2 * m - 2] = 0;
		int maxd = 0;
		for (int i = 2 * m - 3; i >= 0; i--) {
			depth[i] = depth[parent[i]] + 1;
			if (i < m && depth[i] > maxd)
				maxd = depth[i];
		}
		if (maxd <= limit) {
			for (int i = 0; i < m; i++)
				len[leaf[i]] = (uint8_t)depth[i];
			return;
		}
		for (int i = 0; i < n; i++)
			if (freq[i])
				freq[i] = freq[i] / 2 ? freq[i] / 2 : 1;
	}
}

/* Bit-reversed canonical codes for emission. */
static void huff_codes(const uint8_t *len, int n, uint16_t *code)
{
	uint16_t count[16] = {0}, next[16];
	for (int i = 0; i < n; i++)
		count[len[i]]++;
	count[0] = 0;
	uint32_t c = 0;
	for (int l = 1; l <= 15; l++)
		next[l] = (uint16_t)(c = (c + count[l - 1]) << 1);
	for (int i = 0; i < n; i++)
		code[i] = len[i] ? (uint16_t)reverse_bits(next[len[i]]++, len[i]) : 0;
}

struct deflater {
	const unsigned char *src;
	size_t n;
	uint32_t *head, *prev; /* positions + 1; 0: none */
	int max_chain, nice, lazy;
	size_t inserted;
	uint8_t lcode[259];  /* length -> length symbol - 257 */
	uint8_t dcode[512];  /* distance - 1 -> symbol (small), (distance - 1) >> 7 -> symbol (large) */
	struct sym *syms;
	size_t nsyms;
};

static int dist_sym(const struct deflater *z, unsigned d)
{
	return d <= 256 ? z->dcode[d - 1] : z->dcode[256 + ((d - 1) >> 7)];
}

static uint32_t hash3(const unsigned char *p)
{
	return ((uint32_t)p[0] << 16 | (uint32_t)p[1] << 8 | p[2]) * 2654435761u >> (32 - HASH_BITS);
}

static void insert_upto(struct deflater *z, size_t end)
{
	for (; z->inserted < end; z->inserted++) {
		size_t q = z->inserted;
		if (q + 2 >= z->n)
			continue;
		uint32_t h = hash3(z->src + q);
		z->prev[q & WMASK] = z->head[h];
		z->head[h] = (uint32_t)q + 1;
	}
}

/* Common prefix length of a and b, at most max: 8 bytes at a time while they agree. */
static unsigned match_len(const unsigned char *a, const unsigned char *b, size_t max)
{
	size_t l = 0;
	while (l + 8 <= max) {
		uint64_t x, y;
		memcpy(&x, a + l, 8), memcpy(&y, b + l, 8);
		if (x != y)
			break;
		l += 8;
	}
	while (l < max && a[l] == b[l])
		l++;
	return (unsigned)l;
}

/* Longest match for pos among earlier positions in the window (candidates already inserted)
 * that is longer than best (3 or more); chain bounds the candidates tried. */
static unsigned find_match(const struct deflater *z, size_t pos, unsigned best, int chain, unsigned *dist)
{
	if (pos + 3 > z->n)
		return 0;
	const unsigned char *s = z->src, *cur = s + pos;
	size_t maxlen = z->n - pos < 258 ? z->n - pos : 258;
	unsigned found = best < 2 ? 2 : best, bestd = 0;
	if (found >= maxlen)
		return 0;
	uint32_t c = z->head[hash3(cur)];
	for (; c && chain > 0; chain--) {
		size_t q = c - 1;
		if (pos - q > MAX_DIST)
			break;
		const unsigned char *m = s + q;
		if (m[found] == cur[found] && m[0] == cur[0] && m[1] == cur[1]) {
			unsigned l = match_len(m, cur, maxlen);
			if (l > found) {
				found = l, bestd = (unsigned)(pos - q);
				if (l >= (unsigned)z->nice || l >= maxlen)
					break;
			}
		}
		uint32_t nx = z->prev[q & WMASK];
		if (!nx || nx - 1 >= q)
			break;
		c = nx;
	}
	if (!bestd || found < 3 || (found == 3 && bestd > 4096)) /* a far 3-byte match costs more than literals */
		return 0;
	*dist = bestd;
	return found;
}

/* Bits of the block's symbols under the given lengths (extra bits included). */
static uint64_t block_cost(const struct deflater *z, const uint8_t *ll, const uint8_t *dl)
{
	uint64_t bits = ll[256];
	for (size_t i = 0; i < z->nsyms; i++) {
		const struct sym *s = &z->syms[i];
		if (!s->dist)
			bits += ll[s->len];
		else {
			int lc = z->lcode[s->len], dc = dist_sym(z, s->dist);
			bits += ll[257 + lc] + len_extra[lc] + dl[dc] + dist_extra[dc];
		}
	}
	return bits;
}

static void put_symbols(struct bitout *w, const struct deflater *z, const uint8_t *ll, const uint16_t *lc_,
                        const uint8_t *dl, const uint16_t *dc_)
{
	for (size_t i = 0; i < z->nsyms; i++) {
		const struct sym *s = &z->syms[i];
		if (!s->dist) {
			put_bits(w, lc_[s->len], ll[s->len]);
			continue;
		}
		int lc = z->lcode[s->len], dc = dist_sym(z, s->dist);
		put_bits(w, lc_[257 + lc], ll[257 + lc]);
		put_bits(w, (uint32_t)(s->len - len_base[lc]), len_extra[lc]);
		put_bits(w, dc_[dc], dl[dc]);
		put_bits(w, (uint32_t)(s->dist - dist_base[dc]), dist_extra[dc]);
	}
	put_bits(w, lc_[256], ll[256]);
}

/* Emit the collected symbols (covering src[from..to)) as the cheapest of stored, fixed and
 * dynamic Huffman. */
static void flush_block(struct bitout *w, struct deflater *z, size_t from, size_t to, int last, int store_only)
{
	uint32_t lf[288] = {0}, df[30] = {0};
	for (size_t i = 0; i < z->nsyms; i++) {
		const struct sym *s = &z->syms[i];
		if (!s->dist)
			lf[s->len]++;
		else
			lf[257 + z->lcode[s->len]]++, df[dist_sym(z, s->dist)]++;
	}
	lf[256] = 1;
	uint8_t dll[288], ddl[30], fll[288], fdl[32], cl[19], lens[316];
	huff_lengths(lf, 286, 15, dll);
	huff_lengths(df, 30, 15, ddl);
	int nlen = 286, ndist = 30;
	while (nlen > 257 && !dll[nlen - 1])
		nlen--;
	while (ndist > 1 && !ddl[ndist - 1])
		ndist--;
	memcpy(lens, dll, (size_t)nlen), memcpy(lens + nlen, ddl, (size_t)ndist);
	/* Run-length code of the lengths: symbol | extra << 8. */
	uint16_t rle[316];
	int nrle = 0, total = nlen + ndist;
	uint32_t cf[19] = {0};
	for (int i = 0; i < total;) {
		int l = lens[i], run = 1;
		while (i + run < total && lens[i + run] == l)
			run++;
		i += run;
		if (l == 0) {
			while (run >= 11) {
				int r = run < 138 ? run : 138;
				rle[nrle++] = (uint16_t)(18 | (r - 11) << 8), run -= r;
			}
			if (run >= 3)
				rle[nrle++] = (uint16_t)(17 | (run - 3) << 8), run = 0;
		} else {
			rle[nrle++] = (uint16_t)l, run--;
			while (run >= 3) {
				int r = run < 6 ? run : 6;
				rle[nrle++] = (uint16_t)(16 | (r - 3) << 8), run -= r;
			}
		}
		while (run-- > 0)
			rle[nrle++] = (uint16_t)l;
	}
	for (int i = 0; i < nrle; i++)
		cf[rle[i] & 31]++;
	huff_lengths(cf, 19, 7, cl);
	int ncode = 19;
	while (ncode > 4 && !cl[clen_order[ncode - 1]])
		ncode--;
	uint64_t dyn = 3 + 14 + 3 * (uint64_t)ncode;
	for (int i = 0; i < nrle; i++) {
		int s = rle[i] & 31;
		dyn += cl[s] + (s == 16 ? 2 : s == 17 ? 3 : s == 18 ? 7 : 0);
	}
	dyn += block_cost(z, dll, ddl);
	fixed_lengths(fll, fdl);
	uint64_t fix = 3 + block_cost(z, fll, fdl);
	size_t raw = to - from, chunks = raw / 65535 + (raw % 65535 || !raw);
	uint64_t stored = 0, at = w->bits;
	for (size_t c = 0; c < chunks; c++) {
		uint64_t b = at + 3;
		b += (8 - b % 8) % 8;
		b += 32;
		stored += b - at, at = b;
	}
	stored += 8 * (uint64_t)raw;
	if (store_only || (stored <= dyn && stored <= fix)) {
		for (size_t c = 0; c < chunks; c++) {
			size_t k = raw - c * 65535 < 65535 ? raw - c * 65535 : 65535;
			put_bits(w, (uint32_t)(last && c == chunks - 1), 1);
			put_bits(w, 0, 2);
			put_align(w);
			put_bits(w, (uint32_t)k, 16), put_bits(w, (uint32_t)(~k & 0xffff), 16);
			memcpy(w->p, z->src + from + c * 65535, k);
			w->p += k, w->bits += 8 * (uint64_t)k;
		}
		return;
	}
	uint16_t lcodes[288], dcodes[32];
	put_bits(w, (uint32_t)last, 1);
	if (fix <= dyn) {
		put_bits(w, 1, 2);
		huff_codes(fll, 288, lcodes), huff_codes(fdl, 32, dcodes);
		put_symbols(w, z, fll, lcodes, fdl, dcodes);
		return;
	}
	put_bits(w, 2, 2);
	put_bits(w, (uint32_t)(nlen - 257), 5), put_bits(w, (uint32_t)(ndist - 1), 5), put_bits(w, (uint32_t)(ncode - 4), 4);
	for (int i = 0; i < ncode; i++)
		put_bits(w, cl[clen_order[i]], 3);
	uint16_t ccodes[19];
	huff_codes(cl, 19, ccodes);
	for (int i = 0; i < nrle; i++) {
		int s = rle[i] & 31, x = rle[i] >> 8;
		put_bits(w, ccodes[s], cl[s]);
		if (s >= 16)
			put_bits(w, (uint32_t)x, s == 16 ? 2 : s == 17 ? 3 : 7);
	}
	huff_codes(dll, 286, lcodes), huff_codes(ddl, 30, dcodes);
	put_symbols(w, z, dll, lcodes, ddl, dcodes);
}

size_t hexz_deflate_bound(size_t n) { return n + 5 * (2 * (n / BLOCK_SYMS) + 4) + 16; }

size_t hexz_deflate(const unsigned char *src, size_t n, unsigned char *dst, int level)
{
	static const int chains[10] = {0, 4, 8, 16, 32, 64, 128, 256, 1024, 4096};
	if (n >= (size_t)1 << 31)
		return 0;
	level = level < 0 ? 6 : level > 9 ? 9 : level;
	struct deflater z = {src, n, NULL, NULL, chains[level], level >= 8 ? 258 : 128, level >= 4, 0, {0}, {0}, NULL, 0};
	z.head = calloc((size_t)1 << HASH_BITS, sizeof *z.head);
	z.prev = malloc(WSIZE * sizeof *z.prev);
	z.syms = malloc(BLOCK_SYMS * sizeof *z.syms);
	if (!z.head || !z.prev || !z.syms) {
		free(z.head), free(z.prev), free(z.syms);
		return 0;
	}
	for (int c = 0; c < 29; c++)
		for (unsigned l = len_base[c]; l < len_base[c] + (1u << len_extra[c]) && l <= 258; l++)
			z.lcode[l] = (uint8_t)c;
	z.lcode[258] = 28;
	for (int c = 0; c < 30; c++)
		for (unsigned d = dist_base[c]; d < dist_base[c] + (1u << dist_extra[c]); d++) {
			if (d <= 256)
				z.dcode[d - 1] = (uint8_t)c;
			else
				z.dcode[256 + ((d - 1) >> 7)] = (uint8_t)c;
		}
	struct bitout w = {dst, 0, 0, 0};
	put_bits(&w, 0x78, 8);
	put_bits(&w, level >= 7 ? 0xDA : level >= 6 ? 0x9C : level >= 2 ? 0x5E : 0x01, 8);
	size_t pos = 0, from = 0;
	unsigned next_len = 0, next_dist = 0;
	int have_next = 0;
	do {
		z.nsyms = 0;
		while (pos < n && z.nsyms < BLOCK_SYMS) {
			unsigned len = 0, dist = 0;
			if (level) {
				insert_upto(&z, pos);
				if (have_next)
					len = next_len, dist = next_dist, have_next = 0;
				else
					len = find_match(&z, pos, 0, z.max_chain, &dist);
				insert_upto(&z, pos + 1);
				/* Lazy matching as zlib does it: only after a short match, with a shorter chain
				 * once the match is good, and only for a longer one. */
				if (z.lazy && len && len < LAZY_MAX && pos + 1 < n) {
					unsigned d2 = 0, l2 = find_match(&z, pos + 1, len, len >= GOOD_LEN ? z.max_chain / 4 : z.max_chain, &d2);
					if (l2 > len) {
						z.syms[z.nsyms++] = (struct sym){src[pos], 0};
						pos++;
						next_len = l2, next_dist = d2, have_next = 1;
						continue;
					}
				}
			}
			if (len) {
				z.syms[z.nsyms++] = (struct sym){(uint16_t)len, (uint16_t)dist};
				pos += len;
			} else
				z.syms[z.nsyms++] = (struct sym){src[pos++], 0};
		}
		flush_block(&w, &z, from, pos, pos >= n, level == 0);
		from = pos;
	} while (pos < n);
	put_align(&w);
	uint32_t a = hexz_adler32(1, src, n);
	for (int i = 3; i >= 0; i--)
		*w.p++ = (unsigned char)(a >> (8 * i));
	free(z.head), free(z.prev), free(z.syms);
	return (size_t)(w.p - dst);
}

/* ---------------------------------------------------------------- LZ4 blocks */

int hexz_lz4_decompress(const unsigned char *src, size_t n, unsigned char *dst, size_t cap, size_t *out,
                        const char **why)
{
	static const char *dummy;
	if (!why)
		why = &dummy;
	size_t ip = 0, op = 0;
	*out = 0;
	for (;;) {
		if (ip >= n)
			return *why = "truncated LZ4 block", -1;
		unsigned token = src[ip++];
		size_t lit = token >> 4;
		if (lit == 15) {
			unsigned b;
			do {
				if (ip >= n)
					return *why = "truncated LZ4 block", -1;
				b = src[ip++], lit += b;
			} while (b == 255 && lit <= n);
		}
		if (lit > n - ip)
			return *why = "truncated LZ4 block", -1;
		if (lit > cap - op)
			return *why = "LZ4 block decompresses to more than the expected size", -1;
		memcpy(dst + op, src + ip, lit);
		ip += lit, op += lit;
		if (ip == n)
			break; /* the last sequence has literals only */
		if (n - ip < 2)
			return *why = "truncated LZ4 block", -1;
		size_t off = src[ip] | (size_t)src[ip + 1] << 8;
		ip += 2;
		if (!off || off > op)
			return *why = "bad LZ4 match offset", -1;
		size_t ml = token & 15;
		if (ml == 15) {
			unsigned b;
			do {
				if (ip >= n)
					return *why = "truncated LZ4 block", -1;
				b = src[ip++], ml += b;
			} while (b == 255 && ml <= cap);
		}
		ml += 4;
		if (ml > cap - op)
			return *why = "LZ4 block decompresses to more than the expected size", -1;
		unsigned char *q = dst + op, *from = q - off;
		if (off >= ml)
			memcpy(q, from, ml);
		else
			for (size_t i = 0; i < ml; i++)
				q[i] = from[i];
		op += ml;
	}
	*out = op;
	return 0;
}

size_t hexz_lz4_bound(size_t n) { return n + n / 255 + 16; }

static unsigned char *lz4_length(unsigned char *o, size_t v)
{
	for (; v >= 255; v -= 255)
		*o++ = 255;
	*o++ = (unsigned char)v;
	return o;
}

static unsigned char *lz4_sequence(unsigned char *o, const unsigned char *lit, size_t nlit, size_t off, size_t ml)
{
	unsigned char *token = o++;
	*token = (unsigned char)((nlit < 15 ? nlit : 15) << 4);
	if (nlit >= 15)
		o = lz4_length(o, nlit - 15);
	memcpy(o, lit, nlit);
	o += nlit;
	if (!ml)
		return o;
	*o++ = (unsigned char)off, *o++ = (unsigned char)(off >> 8);
	ml -= 4;
	*token |= (unsigned char)(ml < 15 ? ml : 15);
	if (ml >= 15)
		o = lz4_length(o, ml - 15);
	return o;
}

#define LZ4_HASH_BITS 14
size_t hexz_lz4_compress(const unsigned char *src, size_t n, unsigned char *dst)
{
	/* The format's end rules: the last 5 bytes are literals, the last match starts at least 12
	 * bytes before the end. */
	if (n >= (size_t)1 << 31)
		return 0;
	uint32_t *table = calloc((size_t)1 << LZ4_HASH_BITS, sizeof *table);
	if (!table)
		return 0;
	unsigned char *o = dst;
	size_t ip = 0, anchor = 0;
	while (n >= 13 && ip + 12 <= n) {
		uint32_t v = (uint32_t)src[ip] | (uint32_t)src[ip + 1] << 8 | (uint32_t)src[ip + 2] << 16 | (uint32_t)src[ip + 3] << 24;
		uint32_t h = v * 2654435761u >> (32 - LZ4_HASH_BITS);
		size_t ref = table[h];
		table[h] = (uint32_t)ip + 1;
		if (ref && ip - (ref - 1) <= 65535 && memcmp(src + ref - 1, src + ip, 4) == 0) {
			ref--;
			size_t ml = 4 + match_len(src + ref + 4, src + ip + 4, n - 5 - ip - 4);
			o = lz4_sequence(o, src + anchor, ip - anchor, ip - ref, ml);
			ip += ml, anchor = ip;
		} else
			ip += 1 + ((ip - anchor) >> 6); /* LZ4's acceleration: skip faster through literals */
	}
	o = lz4_sequence(o, src + anchor, n - anchor, 0, 0);
	free(table);
	return (size_t)(o - dst);
}
