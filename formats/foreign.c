/*
 * Foreign formats: detection, import/export dispatch, and what every reader and writer shares:
 * a streaming lexer with exact fast number parsing (no per-token allocation), a buffered writer,
 * label maps, the post-import pipeline (non-hex cells, boundary classification, orientation,
 * node merging) and loss reporting on export.
 */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_impl.h"
#include "fmt_impl.h"
#include "core_impl.h"

/* ---------------------------------------------------------------- lexer */

int hexfmt_lex_init(struct hexfmt_lex *l, FILE *f, const char *name, struct hex_err *err)
{
	memset(l, 0, sizeof *l);
	l->f = f;
	l->name = name;
	l->err = err;
	l->line = 1;
	l->cap = 1 << 20;
	l->buf = hexi_big_alloc_whole(l->cap + 1); /* filled whole: one huge page, not 256 faults */
	if (!l->buf)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	l->buf[0] = 0;
	if (f && fileno(f) >= 0)
		hexi_pipe_widen(fileno(f));
	return HEX_OK;
}

void hexfmt_lex_memory(struct hexfmt_lex *l, const char *buf, size_t len, const char *name, struct hex_err *err)
{
	memset(l, 0, sizeof *l);
	l->name = name;
	l->err = err;
	l->line = 1;
	l->buf = (char *)buf; /* never written: l->mem */
	l->cap = l->len = len;
	l->eof = 1;
	l->mem = 1;
}

void hexfmt_lex_free(struct hexfmt_lex *l)
{
	if (!l->mem)
		hexi_big_free(l->buf);
	free(l->linebuf);
	l->buf = l->linebuf = NULL;
}

size_t hexfmt_avail(struct hexfmt_lex *l, size_t n)
{
	if (l->len - l->pos >= n || l->eof)
		return l->len - l->pos;
	if (l->pos) {
		memmove(l->buf, l->buf + l->pos, l->len - l->pos);
		l->len -= l->pos;
		l->base += l->pos;
		l->pos = 0;
	}
	if (n > l->cap) {
		char *b = hexi_big_realloc(l->buf, n + 1);
		if (!b)
			return l->len - l->pos;
		l->buf = b, l->cap = n;
	}
	while (l->len < n && !l->eof) {
		size_t got = fread(l->buf + l->len, 1, l->cap - l->len, l->f);
		if (got == 0)
			l->eof = 1;
		l->len += got;
	}
	l->buf[l->len] = 0;
	return l->len - l->pos;
}

int hexfmt_skip(struct hexfmt_lex *l)
{
	for (;;) {
		if (hexfmt_avail(l, HEXFMT_TOKEN_MAX) == 0)
			return -1;
		const char *p = l->buf + l->pos, *e = l->buf + l->len;
		while (p < e) {
			char c = *p;
			if (c == '\n')
				l->line++;
			else if (!(c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || (l->comma && c == ',')))
				break;
			p++;
		}
		l->pos = (size_t)(p - l->buf);
		if (p < e) {
			hexfmt_avail(l, HEXFMT_TOKEN_MAX);
			return (unsigned char)l->buf[l->pos];
		}
	}
}

int hexfmt_skip_blank(struct hexfmt_lex *l)
{
	for (;;) {
		if (hexfmt_avail(l, HEXFMT_TOKEN_MAX) == 0)
			return -1;
		const char *p = l->buf + l->pos, *e = l->buf + l->len;
		while (p < e && (*p == ' ' || *p == '\t' || *p == '\r' || (l->comma && *p == ',')))
			p++;
		l->pos = (size_t)(p - l->buf);
		if (p < e) {
			hexfmt_avail(l, HEXFMT_TOKEN_MAX);
			return (unsigned char)l->buf[l->pos];
		}
	}
}

static int is_delim(const struct hexfmt_lex *l, char c)
{
	return c == 0 || c == ' ' || c == '\n' || c == '\t' || c == '\r' || c == '\f' || c == '\v' || c == '<' ||
	       (l->comma && c == ',');
}

int hexfmt_word(struct hexfmt_lex *l, char *out, size_t cap)
{
	if (hexfmt_skip(l) < 0)
		return -1;
	const char *p = l->buf + l->pos;
	size_t n = 0;
	while (!is_delim(l, p[n]) || (p[n] == '<' && n == 0)) {
		if (n + 1 >= cap)
			return hexfmt_fail(l, "word too long: '%.40s'", p); /* cut and escaped */
		out[n] = p[n];
		n++;
	}
	out[n] = 0;
	l->pos += n;
	return 0;
}

void hexfmt_escape(char *out, size_t cap, const char *in)
{
	static const char hex[] = "0123456789abcdef";
	size_t n = 0;
	for (; *in && n + 8 < cap; in++) {
		unsigned char c = (unsigned char)*in;
		if (c >= ' ' && c < 127)
			out[n++] = (char)c;
		else if (c == '\n' || c == '\t' || c == '\r')
			out[n++] = '\\', out[n++] = c == '\n' ? 'n' : c == '\t' ? 't' : 'r';
		else
			out[n++] = '\\', out[n++] = 'x', out[n++] = hex[c >> 4], out[n++] = hex[c & 15];
	}
	if (*in && cap >= 4)
		n = n + 4 > cap ? cap - 4 : n, memcpy(out + n, "...", 3), n += 3;
	if (cap)
		out[n] = 0;
}

/* Messages quote input (words, attribute values): one printable line, escaped and cut. */
int hexfmt_fail(struct hexfmt_lex *l, const char *fmt, ...)
{
	char msg[900], esc[600];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	hexfmt_escape(esc, sizeof esc, msg);
	hex_err_set(l->err, HEX_EDATA, "%s:%ld: %s", l->name, l->line, esc);
	return -1;
}

void hexfmt_warn(struct hexfmt_lex *l, const char *fmt, ...)
{
	if (!l->opts || !l->opts->warn)
		return;
	char msg[900], esc[600], line[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	hexfmt_escape(esc, sizeof esc, msg);
	snprintf(line, sizeof line, "%s: warning: %s", l->name, esc);
	l->opts->warn(l->opts->warn_ctx, line);
}

size_t hexfmt_remaining(struct hexfmt_lex *l)
{
	size_t buffered = l->len - l->pos;
	if (l->eof || l->mem)
		return buffered;
	long cur = ftell(l->f);
	if (cur < 0 || fseek(l->f, 0, SEEK_END) != 0)
		return SIZE_MAX; /* a pipe: allocations follow the data */
	long end = ftell(l->f);
	if (fseek(l->f, cur, SEEK_SET) != 0 || end < cur)
		return SIZE_MAX;
	return buffered + (size_t)(end - cur);
}

int hexfmt_claim(struct hexfmt_lex *l, size_t n, size_t min_bytes, const char *what)
{
	size_t rem = hexfmt_remaining(l);
	if (rem == SIZE_MAX || min_bytes == 0)
		return 0;
	size_t most = (rem + 1) / min_bytes; /* the last item may lack its separator */
	if (n <= most)
		return 0;
	return hexfmt_fail(l, "truncated: header claims %zu %s, the input holds at most %zu", n, what, most);
}

void hexfmt_unique_name(const struct hex_mesh *m, const char *keyword, const char *in, char *out, size_t cap)
{
	char base[200];
	size_t n = 0;
	for (const char *p = in; *p && n + 1 < sizeof base && n + 12 < cap; p++)
		base[n++] = (unsigned char)*p <= ' ' || *p == 127 ? '_' : *p;
	if (!n)
		base[n++] = '_';
	base[n] = 0;
	snprintf(out, cap, "%s", base);
	for (int k = 2; hex_mesh_find(m, keyword, out); k++)
		snprintf(out, cap, "%s-%d", base, k);
}

int hexfmt_nomem(struct hexfmt_lex *l)
{
	hex_err_set(l->err, HEX_ENOMEM, "%s: out of memory", l->name);
	return -1;
}

/* Token text for messages: up to 24 printable bytes. */
static const char *excerpt(const struct hexfmt_lex *l, char *buf)
{
	const char *p = l->buf + l->pos;
	int n = 0;
	while (n < 24 && p[n] && !is_delim(l, p[n])) {
		buf[n] = (unsigned char)p[n] >= ' ' && (unsigned char)p[n] < 127 ? p[n] : '?';
		n++;
	}
	buf[n] = 0;
	return buf;
}

static const double pow10_exact[23] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                       1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                       1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/* Eight ASCII digits at p, little-endian SWAR (Lemire's trick); only where 8 bytes are known
 * to be readable. */
static int eight_digits(const char *p)
{
	uint64_t v;
	memcpy(&v, p, 8);
	return ((v & 0xF0F0F0F0F0F0F0F0ull) | (((v + 0x0606060606060606ull) & 0xF0F0F0F0F0F0F0F0ull) >> 4)) ==
	       0x3333333333333333ull;
}

static uint32_t parse_eight(const char *p)
{
	uint64_t v;
	memcpy(&v, p, 8);
	v = (v & 0x0F0F0F0F0F0F0F0Full) * 2561 >> 8;
	v = (v & 0x00FF00FF00FF00FFull) * 6553601 >> 16;
	return (uint32_t)((v & 0x0000FFFF0000FFFFull) * 42949672960001ull >> 32);
}

static int little_endian_host(void)
{
	const uint16_t one = 1;
	uint8_t b;
	memcpy(&b, &one, 1);
	return b == 1;
}

static const char *parse_f64_until(const char *p, const char *limit, double *v);

const char *hexfmt_parse_f64(const char *p, double *v) { return parse_f64_until(p, NULL, v); }

/* limit: bytes before it are readable (enables the 8-digit steps), or NULL. */
static const char *parse_f64_until(const char *p, const char *limit, double *v)
{
	const char *s = p;
	int neg = 0, nd = 0, exp = 0, any = 0, inexact = 0;
	uint64_t mant = 0;
	if (*p == '-' || *p == '+')
		neg = *p++ == '-';
	for (; *p >= '0' && *p <= '9'; p++, any = 1) {
		if (nd < 19) {
			mant = mant * 10 + (uint64_t)(*p - '0');
			nd += mant != 0;
		} else {
			exp++;
			inexact |= *p != '0';
		}
	}
	if (*p == '.') {
		p++;
		if (limit && little_endian_host())
			while (nd + 8 <= 19 && p + 8 <= limit && eight_digits(p)) {
				mant = mant * 100000000u + parse_eight(p);
				/* Leading zeros count as digits here: conservative for the 19-digit limit. */
				nd = mant ? nd + 8 : 0;
				exp -= 8, p += 8, any = 1;
			}
		for (; *p >= '0' && *p <= '9'; p++, any = 1) {
			if (nd < 19) {
				mant = mant * 10 + (uint64_t)(*p - '0');
				nd += mant != 0;
				exp--;
			} else
				inexact |= *p != '0';
		}
	}
	if (!any)
		goto slow;
	if (*p == 'e' || *p == 'E') {
		const char *q = p + 1;
		int eneg = 0, e = 0, ed = 0;
		if (*q == '-' || *q == '+')
			eneg = *q++ == '-';
		for (; *q >= '0' && *q <= '9'; q++, ed++)
			if (e < 10000)
				e = e * 10 + (*q - '0');
		if (!ed)
			goto slow;
		exp += eneg ? -e : e;
		p = q;
	}
	if (inexact || exp < -27 || exp > 27)
		goto slow;
	if (mant > (1ull << 53) || exp < -22 || exp > 22) {
#if LDBL_MANT_DIG == 64
		/* 17-19 digit mantissas: one correctly rounded 64-bit operation (mant and 10^|exp| are
		 * exact in long double), then to double.  That second rounding is exact unless the
		 * long double lies within one unit of a double midpoint: then strtod decides. */
		static const long double p10l[28] = {
			1e0L,  1e1L,  1e2L,  1e3L,  1e4L,  1e5L,  1e6L,  1e7L,  1e8L,  1e9L,
			1e10L, 1e11L, 1e12L, 1e13L, 1e14L, 1e15L, 1e16L, 1e17L, 1e18L, 1e19L,
			1e20L, 1e21L, 1e22L, 1e23L, 1e24L, 1e25L, 1e26L, 1e27L};
		long double r = (long double)mant;
		r = exp < 0 ? r / p10l[-exp] : r * p10l[exp];
		if (r != 0) {
			uint64_t bits;
#if defined(__x86_64__) || defined(__i386__)
			memcpy(&bits, &r, sizeof bits); /* the x87 format keeps the significand first */
			uint16_t se;
			memcpy(&se, (const char *)&r + 8, sizeof se);
			int ex = (int)(se & 0x7fff) - 16382;
#else
			int ex;
			bits = (uint64_t)ldexpl(frexpl(r, &ex), 64);
#endif
			uint64_t low = bits & 0x7ff;
			if (ex > -1000 && ex < 1000 && (low < 0x3ff || low > 0x401)) {
				*v = neg ? -(double)r : (double)r;
				return p;
			}
		}
#endif
		goto slow;
	}
	double d = (double)mant;
	d = exp < 0 ? d / pow10_exact[-exp] : d * pow10_exact[exp];
	*v = neg ? -d : d;
	return p;
slow:;
	char *e;
	*v = strtod(s, &e);
	return e == s ? NULL : e;
}

int hexfmt_f64(struct hexfmt_lex *l, double *v, const char *what)
{
	char ex[32];
	if (hexfmt_skip(l) < 0)
		return hexfmt_fail(l, "expected %s, found the end of the input", what);
	const char *p = l->buf + l->pos, *e = hexfmt_parse_f64(p, v);
	if (!e || !is_delim(l, *e))
		return hexfmt_fail(l, "expected %s, found '%s'", what, excerpt(l, ex));
	l->pos = (size_t)(e - l->buf);
	return 0;
}

int hexfmt_i64(struct hexfmt_lex *l, long long *v, const char *what)
{
	char ex[32];
	if (hexfmt_skip(l) < 0)
		return hexfmt_fail(l, "expected %s, found the end of the input", what);
	const char *p = l->buf + l->pos;
	int neg = 0;
	if (*p == '-' || *p == '+')
		neg = *p++ == '-';
	long long x = 0;
	const char *d = p;
	for (; *p >= '0' && *p <= '9'; p++) {
		if (x > (1ll << 53))
			return hexfmt_fail(l, "%s too large: '%s'", what, excerpt(l, ex));
		x = x * 10 + (*p - '0');
	}
	if (p == d || !is_delim(l, *p))
		return hexfmt_fail(l, "expected %s (a whole number), found '%s'", what, excerpt(l, ex));
	*v = neg ? -x : x;
	l->pos = (size_t)(p - l->buf);
	return 0;
}

/* Bulk number reading: one pointer walks the window; a refill happens only when fewer than
 * HEXFMT_TOKEN_MAX bytes are left, so no token straddles it. */
static int bulk(struct hexfmt_lex *l, double *d, long long *iv, size_t n, const char *what)
{
	size_t i = 0;
	while (i < n) {
		hexfmt_avail(l, 2 * HEXFMT_TOKEN_MAX); /* so that pos < safe unless the input ends */
		const char *p = l->buf + l->pos, *end = l->buf + l->len;
		const char *safe = l->eof ? end : end - HEXFMT_TOKEN_MAX;
		long line = l->line;
		int comma = l->comma;
		while (i < n && p < safe) {
			char c = *p;
			if (c == ' ' || c == '\t' || c == '\r' || (comma && c == ',')) {
				p++;
				continue;
			}
			if (c == '\n') {
				line++, p++;
				continue;
			}
			if (p == end)
				break;
			const char *e;
			if (d)
				e = parse_f64_until(p, end, &d[i]);
			else {
				const char *q = p;
				int neg = 0;
				if (*q == '-' || *q == '+')
					neg = *q++ == '-';
				long long x = 0;
				const char *s = q;
				while (*q >= '0' && *q <= '9' && x <= (1ll << 53))
					x = x * 10 + (*q++ - '0');
				e = q == s || x > (1ll << 53) ? NULL : q;
				iv[i] = neg ? -x : x;
			}
			if (!e || !is_delim(l, *e)) {
				l->pos = (size_t)(p - l->buf), l->line = line;
				char ex[32];
				return hexfmt_fail(l, "expected %s%s, found '%s'", what, d ? "" : " (a whole number)", excerpt(l, ex));
			}
			p = e;
			i++;
		}
		l->pos = (size_t)(p - l->buf), l->line = line;
		if (i < n && l->eof && l->pos >= l->len)
			return hexfmt_fail(l, "expected %s, found the end of the input", what);
	}
	return 0;
}

int hexfmt_f64s(struct hexfmt_lex *l, double *v, size_t n, const char *what) { return bulk(l, v, NULL, n, what); }
int hexfmt_i64s(struct hexfmt_lex *l, long long *v, size_t n, const char *what) { return bulk(l, NULL, v, n, what); }

int hexfmt_vertices(struct hexfmt_lex *l, struct hex_mesh *m, size_t n)
{
	for (size_t i = 0; i < n; i++) {
		double *p = m->xyz + 3 * i;
		for (int c = 0; c < 3; c++)
			if (hexfmt_f64(l, &p[c], "a coordinate"))
				return -1;
		if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
			return hexfmt_fail(l, "vertex %zu has a non-finite coordinate", i);
	}
	return 0;
}

char *hexfmt_line(struct hexfmt_lex *l, size_t *len)
{
	size_t n = 0;
	if (hexfmt_avail(l, 1) == 0)
		return NULL;
	for (;;) {
		size_t have = hexfmt_avail(l, HEXFMT_TOKEN_MAX);
		const char *p = l->buf + l->pos;
		const char *nl = have ? memchr(p, '\n', have) : NULL;
		size_t take = nl ? (size_t)(nl - p) : have;
		if (l->maxline && n + take > l->maxline) {
			l->toolong = 1;
			return NULL;
		}
		if (n + take + 1 > l->linecap) {
			size_t cap = (n + take + 1) * 2;
			char *b = realloc(l->linebuf, cap);
			if (!b) {
				hexfmt_nomem(l);
				return NULL;
			}
			l->linebuf = b, l->linecap = cap;
		}
		memcpy(l->linebuf + n, p, take);
		n += take;
		l->pos += take;
		if (nl) {
			l->pos++;
			l->line++;
			break;
		}
		if (have == 0)
			break;
	}
	if (n && l->linebuf[n - 1] == '\r')
		n--;
	l->linebuf[n] = 0;
	if (len)
		*len = n;
	return l->linebuf;
}

size_t hexfmt_bytes(struct hexfmt_lex *l, void *dst, size_t n)
{
	size_t have = l->len - l->pos, got = have < n ? have : n;
	memcpy(dst, l->buf + l->pos, got);
	l->pos += got;
	if (got < n && !l->eof) {
		/* Straight from the file into dst: a binary payload lands in its final array. */
		size_t more = fread((char *)dst + got, 1, n - got, l->f);
		if (more < n - got)
			l->eof = 1;
		l->base += more;
		got += more;
	}
	return got;
}

/* ---------------------------------------------------------------- output */

int hexfmt_out_init(struct hexfmt_out *o, FILE *f)
{
	o->f = f;
	o->len = 0;
	o->cap = 1 << 20; /* a few large writes: a 1M-hex binary stream is about 65 of them */
	o->failed = 0;
	o->buf = hexi_big_alloc_whole(o->cap); /* as the lexer's */
	if (f && fileno(f) >= 0)
		hexi_pipe_widen(fileno(f));
	return o->buf ? HEX_OK : HEX_ENOMEM;
}

static void out_flush(struct hexfmt_out *o)
{
	if (o->len && fwrite(o->buf, 1, o->len, o->f) != o->len)
		o->failed = 1;
	o->len = 0;
}

void hexfmt_out_bytes(struct hexfmt_out *o, const void *p, size_t n)
{
	if (o->len + n > o->cap || (n > o->cap / 2 && o->len))
		out_flush(o);
	if (n > o->cap / 2) { /* large: straight from the caller's array */
		if (fwrite(p, 1, n, o->f) != n)
			o->failed = 1;
		return;
	}
	memcpy(o->buf + o->len, p, n);
	o->len += n;
}

char *hexfmt_out_reserve(struct hexfmt_out *o, size_t n)
{
	if (o->len + n > o->cap)
		out_flush(o);
	char *p = o->buf + o->len;
	o->len += n;
	return p;
}

void hexfmt_out_str(struct hexfmt_out *o, const char *s) { hexfmt_out_bytes(o, s, strlen(s)); }

void hexfmt_out_char(struct hexfmt_out *o, char c)
{
	if (o->len + 1 > o->cap)
		out_flush(o);
	o->buf[o->len++] = c;
}

void hexfmt_out_printf(struct hexfmt_out *o, const char *fmt, ...)
{
	char line[1024];
	va_list ap;
	va_start(ap, fmt);
	int n = vsnprintf(line, sizeof line, fmt, ap);
	va_end(ap);
	if (n < 0)
		return;
	hexfmt_out_bytes(o, line, (size_t)n < sizeof line ? (size_t)n : sizeof line - 1);
}

int hexfmt_format_f64(char *buf, double v, int try16)
{
	if (v == 0)
		return snprintf(buf, 32, signbit(v) ? "-0" : "0");
	double back;
	int n = snprintf(buf, 32, "%.15g", v);
	if (hexfmt_parse_f64(buf, &back) && back == v)
		return n;
	if (try16) {
		n = snprintf(buf, 32, "%.16g", v);
		if (hexfmt_parse_f64(buf, &back) && back == v)
			return n;
	}
	return snprintf(buf, 32, "%.17g", v);
}

void hexfmt_out_f64(struct hexfmt_out *o, double v)
{
	char b[40];
	int n = hexfmt_format_f64(b, v, 0);
	hexfmt_out_bytes(o, b, (size_t)n);
}

void hexfmt_out_i64(struct hexfmt_out *o, long long v)
{
	char b[24], *p = b + sizeof b;
	unsigned long long u = v < 0 ? 0ull - (unsigned long long)v : (unsigned long long)v;
	do {
		*--p = (char)('0' + u % 10);
		u /= 10;
	} while (u);
	if (v < 0)
		*--p = '-';
	hexfmt_out_bytes(o, p, (size_t)(b + sizeof b - p));
}

int hexfmt_out_close(struct hexfmt_out *o, struct hex_err *err)
{
	out_flush(o);
	hexi_big_free(o->buf);
	o->buf = NULL;
	if (o->failed || fflush(o->f) != 0 || ferror(o->f))
		return hex_err_set(err, HEX_EIO, "write error: %s", strerror(errno));
	return HEX_OK;
}

/* ---------------------------------------------------------------- reader results */

void hexfmt_extra_free(struct hexfmt_extra *x)
{
	free(x->low);
	memset(x, 0, sizeof *x);
}

void hexfmt_nonhex(struct hexfmt_extra *x, const char *type)
{
	x->nonhex++;
	for (int i = 0; i < x->ntypes; i++)
		if (strcmp(x->types[i].name, type) == 0) {
			x->types[i].count++;
			return;
		}
	int i = x->ntypes < 32 ? x->ntypes++ : 31;
	snprintf(x->types[i].name, sizeof x->types[i].name, "%s", i == 31 ? "other" : type);
	x->types[i].count++;
}

int hexfmt_low(struct hexfmt_extra *x, int dim, int32_t ref, const int32_t *nodes, int nn)
{
	if (x->nlow == x->caplow) {
		size_t cap = x->caplow ? 2 * x->caplow : 1024;
		int32_t *p = realloc(x->low, cap * 6 * sizeof *p);
		if (!p)
			return HEX_ENOMEM;
		x->low = p, x->caplow = cap;
	}
	int32_t *r = x->low + 6 * x->nlow++;
	r[0] = dim, r[1] = ref;
	for (int i = 0; i < 4; i++)
		r[2 + i] = i < nn ? nodes[i] : -1;
	return HEX_OK;
}

/* ---------------------------------------------------------------- label maps */

struct pair {
	long long key;
	int32_t val;
};

static int cmp_pair(const void *a, const void *b)
{
	const struct pair *x = a, *y = b;
	return (x->key > y->key) - (x->key < y->key);
}

int hexfmt_idmap_build(struct hexfmt_idmap *m, const long long *labels, size_t n, long long *dup)
{
	memset(m, 0, sizeof *m);
	m->n = n;
	long long lo = n ? labels[0] : 0, hi = lo;
	for (size_t i = 1; i < n; i++) {
		if (labels[i] < lo)
			lo = labels[i];
		if (labels[i] > hi)
			hi = labels[i];
	}
	if (n && (unsigned long long)(hi - lo) < 4ull * n + 1024) {
		m->dense = 1;
		m->base = lo;
		m->span = hi - lo + 1;
		m->index = malloc((size_t)m->span * sizeof *m->index);
		if (!m->index)
			return -2;
		memset(m->index, 0xff, (size_t)m->span * sizeof *m->index);
		for (size_t i = 0; i < n; i++) {
			int32_t *slot = &m->index[labels[i] - lo];
			if (*slot >= 0) {
				*dup = labels[i];
				return -1;
			}
			*slot = (int32_t)i;
		}
		return 0;
	}
	struct pair *p = malloc((n ? n : 1) * sizeof *p);
	m->keys = malloc((n ? n : 1) * sizeof *m->keys);
	m->vals = malloc((n ? n : 1) * sizeof *m->vals);
	if (!p || !m->keys || !m->vals) {
		free(p);
		return -2;
	}
	for (size_t i = 0; i < n; i++)
		p[i].key = labels[i], p[i].val = (int32_t)i;
	qsort(p, n, sizeof *p, cmp_pair);
	for (size_t i = 0; i < n; i++) {
		if (i && p[i].key == p[i - 1].key) {
			*dup = p[i].key;
			free(p);
			return -1;
		}
		m->keys[i] = p[i].key, m->vals[i] = p[i].val;
	}
	free(p);
	return 0;
}

int32_t hexfmt_idmap_get(const struct hexfmt_idmap *m, long long label)
{
	if (m->dense)
		return label >= m->base && label - m->base < m->span ? m->index[label - m->base] : -1;
	size_t lo = 0, hi = m->n;
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;
		if (m->keys[mid] < label)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < m->n && m->keys[lo] == label ? m->vals[lo] : -1;
}

void hexfmt_idmap_free(struct hexfmt_idmap *m)
{
	free(m->index);
	free(m->keys);
	free(m->vals);
	memset(m, 0, sizeof *m);
}

/* ---------------------------------------------------------------- export helpers */

void hexfmt_lose(struct hexfmt_loss *l, const char *what)
{
	size_t len = strlen(l->list);
	if (len + strlen(what) + 8 < sizeof l->list)
		snprintf(l->list + len, sizeof l->list - len, "%s%s", l->n ? ", " : "", what);
	else if (len + 6 < sizeof l->list && !strstr(l->list, "..."))
		strcat(l->list, ", ...");
	l->n++;
}

int hexfmt_loss_finish(struct hexfmt_loss *l, struct hex_err *err)
{
	if (!l->n)
		return HEX_OK;
	if (l->opts && l->opts->strict)
		return hex_err_set(err, HEX_EREFUSED, "%s cannot hold %s (refused: strict)", l->format, l->list);
	if (l->opts && l->opts->warn) {
		char msg[1024];
		snprintf(msg, sizeof msg, "warning: %s cannot hold %s; not written", l->format, l->list);
		l->opts->warn(l->opts->warn_ctx, msg);
	}
	return HEX_OK;
}

int hexfmt_is_set(const struct hex_section *s, int attach)
{
	return strcmp(s->keyword, HEX_SEC_SET) == 0 && s->attach == attach && s->type == HEX_I32 && s->ncomp == 1;
}

int hexfmt_is_field(const struct hex_section *s, int attach)
{
	return strcmp(s->keyword, HEX_SEC_FIELD) == 0 && s->attach == attach && s->type == HEX_F64;
}

int hexfmt_is_geometry(const struct hex_section *s)
{
	return strcmp(s->keyword, HEX_SEC_GEOMETRY) == 0 && s->attach == HEX_ATTACH_NODE && s->type == HEX_I32 &&
	       s->ncomp == 2;
}

size_t hexfmt_sets(const struct hex_mesh *m, int attach, size_t *idx, size_t max)
{
	size_t n = 0;
	for (size_t i = 0; i < m->nsections; i++)
		if (hexfmt_is_set(&m->sections[i], attach)) {
			if (n < max)
				idx[n] = i;
			n++;
		}
	return n;
}

int hexfmt_geometry_has_curves(const struct hex_mesh *m)
{
	for (size_t i = 0; i < m->nsections; i++)
		if (hexfmt_is_geometry(&m->sections[i])) {
			const struct hex_section *g = &m->sections[i];
			for (size_t n = 0; n < g->count; n++)
				if (g->i32[2 * n] < 2)
					return 1;
		}
	return 0;
}

int hexfmt_boundary_quads(const struct hex_mesh *m, int32_t **quads, int32_t **refs, size_t *n,
                          struct hex_err *err)
{
	*quads = NULL, *refs = NULL, *n = 0;
	const struct hex_section *g = NULL;
	for (size_t i = 0; i < m->nsections && !g; i++)
		if (hexfmt_is_geometry(&m->sections[i]) && m->sections[i].count == m->nnodes)
			g = &m->sections[i];
	struct hex_adj a;
	if (hex_adj_build(&a, m, err))
		return err ? err->status : HEX_ENOMEM;
	size_t cap = 1024, cnt = 0;
	int32_t *q = malloc(cap * 4 * sizeof *q), *r = malloc(cap * sizeof *r);
	if (!q || !r)
		goto nomem;
	for (size_t h = 0; h < m->nhexes; h++)
		for (int f = 0; f < 6; f++) {
			if (hex_adj_neighbor(&a, (int32_t)h, f) != -1)
				continue;
			if (cnt == cap) {
				cap *= 2;
				int32_t *q2 = realloc(q, cap * 4 * sizeof *q), *r2;
				if (!q2)
					goto nomem;
				q = q2;
				if (!(r2 = realloc(r, cap * sizeof *r)))
					goto nomem;
				r = r2;
			}
			int32_t ref = 0;
			int found = 0;
			for (int k = 0; k < 4; k++) {
				int32_t v = m->hex[8 * h + (size_t)hex_face_nodes[f][k]];
				q[4 * cnt + (size_t)k] = v;
				if (g && !found && g->i32[2 * (size_t)v] == 2)
					ref = g->i32[2 * (size_t)v + 1], found = 1;
			}
			if (g && !found) /* a quad of curve and vertex nodes only: take any surface-free ref */
				ref = g->i32[2 * (size_t)q[4 * cnt] + 1];
			r[cnt++] = ref;
		}
	hex_adj_free(&a);
	*quads = q, *refs = r, *n = cnt;
	return HEX_OK;
nomem:
	free(q);
	free(r);
	hex_adj_free(&a);
	return hex_err_set(err, HEX_ENOMEM, "out of memory");
}

/* ---------------------------------------------------------------- references and sets */

int hexfmt_names_add(struct hexfmt_names *nm, int32_t ref, const char *name)
{
	if (nm->n == nm->cap) {
		size_t cap = nm->cap ? 2 * nm->cap : 16;
		int32_t *r = realloc(nm->ref, cap * sizeof *r);
		if (!r)
			return HEX_ENOMEM;
		nm->ref = r;
		char **s = realloc(nm->name, cap * sizeof *s);
		if (!s)
			return HEX_ENOMEM;
		nm->name = s, nm->cap = cap;
	}
	size_t len = strlen(name) + 1;
	if (!(nm->name[nm->n] = malloc(len)))
		return HEX_ENOMEM;
	memcpy(nm->name[nm->n], name, len);
	nm->ref[nm->n++] = ref;
	return HEX_OK;
}

const char *hexfmt_names_get(const struct hexfmt_names *nm, int32_t ref)
{
	for (size_t i = 0; nm && i < nm->n; i++)
		if (nm->ref[i] == ref)
			return nm->name[i];
	return NULL;
}

void hexfmt_names_free(struct hexfmt_names *nm)
{
	for (size_t i = 0; i < nm->n; i++)
		free(nm->name[i]);
	free(nm->ref);
	free(nm->name);
	memset(nm, 0, sizeof *nm);
}

static int cmp_i32(const void *a, const void *b)
{
	int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
	return (x > y) - (x < y);
}

int hexfmt_sets_from_refs(struct hex_mesh *m, const int32_t *ref, int attach, const char *prefix,
                          const struct hexfmt_names *nm, int skip_zero)
{
	size_t n = attach == HEX_ATTACH_HEXID ? m->nhexes : m->nnodes;
	if (!n)
		return HEX_OK;
	int32_t *sorted = malloc(n * sizeof *sorted);
	if (!sorted)
		return HEX_ENOMEM;
	memcpy(sorted, ref, n * sizeof *sorted);
	qsort(sorted, n, sizeof *sorted, cmp_i32);
	for (size_t i = 0; i < n;) {
		size_t j = i;
		while (j < n && sorted[j] == sorted[i])
			j++;
		int32_t r = sorted[i];
		if (!(skip_zero && r == 0)) {
			char name[300], want[300];
			const char *given = hexfmt_names_get(nm, r);
			if (given)
				snprintf(want, sizeof want, "%s", given);
			else
				snprintf(want, sizeof want, "%s%ld", prefix, (long)r);
			hexfmt_unique_name(m, HEX_SEC_SET, want, name, sizeof name);
			struct hex_section *s = hex_mesh_add_section(m, HEX_SEC_SET, name, attach, HEX_I32, 1, j - i);
			if (!s) {
				free(sorted);
				return HEX_ENOMEM;
			}
			size_t k = 0;
			for (size_t e = 0; e < n; e++)
				if (ref[e] == r)
					s->i32[k++] = (int32_t)e;
		}
		i = j;
	}
	free(sorted);
	return HEX_OK;
}

/* N when name is PREFIX<N> with N a positive whole number, else 0. */
static long prefixed_number(const char *name, const char *prefix)
{
	size_t k = strlen(prefix);
	if (strncmp(name, prefix, k) != 0 || !name[k])
		return 0;
	char *e;
	long v = strtol(name + k, &e, 10);
	return *e || v < 1 || v > 2000000000 || name[k] == '0' || name[k] == '+' ? 0 : v;
}

int hexfmt_hex_refs(const struct hex_mesh *m, const char *prefix, int32_t **refp, struct hexfmt_names *names,
                    struct hexfmt_loss *loss, struct hex_err *err)
{
	int32_t *ref = calloc(m->nhexes + 1, sizeof *ref);
	if (!ref)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	long next = 1;
	for (size_t i = 0; i < m->nsections; i++)
		if (hexfmt_is_set(&m->sections[i], HEX_ATTACH_HEXID)) {
			long v = prefixed_number(m->sections[i].name, prefix);
			if (v >= next)
				next = v + 1;
		}
	for (size_t i = 0; i < m->nsections; i++) {
		const struct hex_section *s = &m->sections[i];
		if (!hexfmt_is_set(s, HEX_ATTACH_HEXID))
			continue;
		long v = prefixed_number(s->name, prefix);
		for (size_t k = 0; k < i && v; k++) /* a second set with the same number */
			if (hexfmt_is_set(&m->sections[k], HEX_ATTACH_HEXID) && prefixed_number(m->sections[k].name, prefix) == v)
				v = 0;
		if (!v)
			v = next++;
		int overlap = 0;
		for (size_t k = 0; k < s->count; k++) {
			int32_t h = s->i32[k];
			if (h < 0 || (size_t)h >= m->nhexes)
				continue;
			if (ref[h])
				overlap = 1;
			else
				ref[h] = (int32_t)v;
		}
		if (overlap) {
			char what[300];
			snprintf(what, sizeof what, "hex set %s (overlaps an earlier set)", s->name);
			hexfmt_lose(loss, what);
		}
		if (names && hexfmt_names_add(names, (int32_t)v, s->name)) {
			free(ref);
			return hex_err_set(err, HEX_ENOMEM, "out of memory");
		}
	}
	*refp = ref;
	return HEX_OK;
}

void hexfmt_lose_others(const struct hex_mesh *m, struct hexfmt_loss *loss,
                        int (*handled)(const struct hex_section *s))
{
	for (size_t i = 0; i < m->nsections; i++) {
		const struct hex_section *s = &m->sections[i];
		if (handled(s))
			continue;
		char what[300];
		const char *kind = hexfmt_is_set(s, HEX_ATTACH_NODEID)  ? "node set "
		                   : hexfmt_is_set(s, HEX_ATTACH_HEXID) ? "hex set "
		                   : hexfmt_is_field(s, HEX_ATTACH_NODE) ? "node field "
		                   : hexfmt_is_field(s, HEX_ATTACH_HEX)  ? "hex field "
		                                                         : NULL;
		if (kind)
			snprintf(what, sizeof what, "%s%s", kind, s->name);
		else
			snprintf(what, sizeof what, "%s%s%s", s->keyword, strcmp(s->name, "-") ? " " : "",
			         strcmp(s->name, "-") ? s->name : "");
		hexfmt_lose(loss, what);
	}
}

/* ---------------------------------------------------------------- import */

void hex_io_defaults(struct hex_io_opts *o)
{
	memset(o, 0, sizeof *o);
	o->merge_tol = -1;
}

static void warnf(const struct hex_io_opts *o, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
static void warnf(const struct hex_io_opts *o, const char *fmt, ...)
{
	if (!o || !o->warn)
		return;
	char msg[1024];
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	o->warn(o->warn_ctx, msg);
}

/* Lower-dimensional elements become the geometry section: a node takes the lowest dimension
 * it is found on; among equal dimensions the first element wins. */
static int apply_low(struct hex_mesh *m, const struct hexfmt_extra *x)
{
	if (!x->nlow)
		return HEX_OK;
	struct hex_section *g = NULL;
	for (size_t i = 0; i < m->nsections && !g; i++)
		if (hexfmt_is_geometry(&m->sections[i]))
			g = &m->sections[i];
	if (g)
		return HEX_OK; /* the file carried an explicit classification: keep it */
	g = hex_mesh_add_section(m, HEX_SEC_GEOMETRY, "-", HEX_ATTACH_NODE, HEX_I32, 2, m->nnodes);
	if (!g)
		return HEX_ENOMEM;
	for (size_t n = 0; n < m->nnodes; n++)
		g->i32[2 * n] = 3, g->i32[2 * n + 1] = 0;
	for (size_t i = 0; i < x->nlow; i++) {
		const int32_t *r = x->low + 6 * i;
		for (int k = 0; k < 4; k++) {
			int32_t v = r[2 + k];
			if (v < 0 || (size_t)v >= m->nnodes)
				continue;
			if (r[0] < g->i32[2 * (size_t)v])
				g->i32[2 * (size_t)v] = r[0], g->i32[2 * (size_t)v + 1] = r[1];
		}
	}
	return HEX_OK;
}

struct orient_ctx {
	const struct hex_mesh *m;
	int8_t *sign;
};

static void orient_chunk(void *ctx, size_t begin, size_t end, size_t chunk)
{
	struct orient_ctx *c = ctx;
	(void)chunk;
	for (size_t h = begin; h < end; h++) {
		const int32_t *v = c->m->hex + 8 * h;
		int repeated = 0;
		for (int a = 1; a < 8; a++)
			for (int b = 0; b < a; b++)
				repeated |= v[a] == v[b];
		c->sign[h] = repeated ? 2 : (int8_t)hex_orientation(c->m, (int32_t)h);
	}
}

/* Drop the hexes with a repeated node (sign 2) and list them, 1-based in the order of the
 * input's hex cells, on one line; sign is compacted with the hexes. */
static int drop_degenerate(struct hex_mesh *m, int8_t *sign, const char *name, const struct hex_io_opts *o,
                           struct hex_err *err)
{
	size_t bad = 0, nh = m->nhexes;
	for (size_t h = 0; h < nh; h++)
		bad += sign[h] == 2;
	if (!bad)
		return HEX_OK;
	int32_t *map = malloc(nh * sizeof *map);
	size_t cap = 128 + 12 * bad;
	char *msg = malloc(cap);
	if (!map || !msg) {
		free(map), free(msg);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	size_t kept = 0, len = (size_t)snprintf(msg, cap, "%s: dropped %zu degenerate hexes (a repeated node):", name, bad);
	for (size_t h = 0; h < nh; h++) {
		if (sign[h] == 2) {
			map[h] = -1;
			len += (size_t)snprintf(msg + len, cap - len, " %zu", h + 1);
		} else
			sign[kept] = sign[h], map[h] = (int32_t)kept++;
	}
	int rc = kept ? hex_mesh_renumber(m, NULL, m->nnodes, map, kept, err)
	              : hex_err_set(err, HEX_EDATA, "%s: every hex has a repeated node", name);
	free(map);
	if (!rc && o->warn)
		o->warn(o->warn_ctx, msg);
	free(msg);
	return rc;
}

/* --drop-degenerate on a native stream: the same drop, ids checked first. */
static int drop_repeated_native(struct hex_mesh *m, const char *name, const struct hex_io_opts *o, struct hex_err *err)
{
	int8_t *sign = malloc(m->nhexes + 1);
	if (!sign)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *v = m->hex + 8 * h;
		int repeated = 0;
		for (int a = 1; a < 8; a++)
			for (int b = 0; b < a; b++)
				repeated |= v[a] == v[b];
		sign[h] = repeated ? 2 : 1;
	}
	int rc = drop_degenerate(m, sign, name, o, err);
	free(sign);
	return rc;
}

static int finish_import(struct hex_mesh *m, struct hexfmt_extra *x, const char *name,
                         const struct hex_io_opts *o, struct hex_err *err)
{
	if (x->nonhex) {
		char desc[600] = "";
		for (int i = 0; i < x->ntypes; i++) {
			size_t len = strlen(desc);
			snprintf(desc + len, sizeof desc - len, "%s%zu %s", i ? ", " : "", x->types[i].count,
			         x->types[i].name);
		}
		if (!o->drop_nonhex)
			return hex_err_hint(err, HEX_EREFUSED, HEX_HINT_DROP_NONHEX, "%s: mixed mesh: %zu non-hex cells (%s)",
			                   name, x->nonhex, desc);
		warnf(o, "%s: dropped %zu non-hex cells (%s)", name, x->nonhex, desc);
	}
	if (m->nhexes == 0)
		return hex_err_set(err, HEX_EDATA, "%s: no hex cells in the mesh", name);
	if (apply_low(m, x))
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	/* Readers have checked ids and coordinates; repeated corners and orientation are checked
	 * here on all cores, after any merge. */
	struct orient_ctx c = {m, malloc(m->nhexes + 1)};
	if (!c.sign)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	for (int pass = 0; pass < 2; pass++) {
		if (hexi_parallel_for(m->nhexes, orient_chunk, &c)) {
			free(c.sign);
			return hex_err_set(err, HEX_ENOMEM, "out of memory");
		}
		if (o->drop_degenerate && drop_degenerate(m, c.sign, name, o, err)) {
			free(c.sign);
			return err->status;
		}
		for (size_t h = 0; h < m->nhexes; h++)
			if (c.sign[h] == 2) {
				free(c.sign);
				return hex_mesh_check_basic(m, name, err); /* names the hex and the node */
			}
		if (pass || o->merge_tol < 0)
			break;
		size_t merged = 0;
		if (hex_mesh_merge_nodes(m, o->merge_tol, &merged, err)) {
			free(c.sign);
			return err->status;
		}
		warnf(o, "%s: merged %zu coincident nodes (tolerance %g)", name, merged, o->merge_tol);
		if (!merged)
			break;
	}
	free(c.sign);
	struct hex_orient_stats os;
	if (hex_mesh_orient(m, !o->keep_orientation, &os, err))
		return err->status;
	size_t left = os.mirrored + os.renumbered;
	char how[200] = "";
	if (left)
		snprintf(how, sizeof how, " (%zu in %zu component%s numbered left-handed throughout, mirrored; %zu disagreeing with their neighbours)",
		         os.mirrored, os.mirrored_components, os.mirrored_components == 1 ? "" : "s", os.renumbered);
	if (left && !o->keep_orientation)
		warnf(o, "%s: %zu left-handed hexes reordered to positive orientation%s", name, left, how);
	else if (left)
		warnf(o, "%s: %zu left-handed hexes kept as they are%s", name, left, how);
	if (os.conflicts)
		warnf(o, "%s: warning: %zu shared faces are oriented inconsistently whatever the numbering (non-orientable)", name,
		      os.conflicts);
	if (os.inverted)
		warnf(o, "%s: warning: %zu hexes are inverted (%zu folded: all corner Jacobians negative, numbered like their neighbours; %zu of mixed sign)",
		      name, os.inverted, os.folded, os.inverted - os.folded);
	return HEX_OK;
}

/* The native format: the hexmesh reader takes the lexer over where detection left it, so a
 * pipe is parsed as it arrives (never slurped whole first) and a file is read once. */
static struct hex_mesh *import_native(struct hexfmt_lex *l) { return hexfmt_read_native(l); }

/* Warnings are held until the import succeeds: a refused input gives its one error line only. */
struct held {
	char *text; /* messages, each NUL-terminated */
	size_t len, cap;
	int failed;
};

static void hold_warning(void *ctx, const char *msg)
{
	struct held *h = ctx;
	size_t n = strlen(msg) + 1;
	if (h->len + n > h->cap) {
		size_t cap = 2 * (h->len + n) + 256;
		char *t = realloc(h->text, cap);
		if (!t) {
			h->failed = 1;
			return;
		}
		h->text = t, h->cap = cap;
	}
	memcpy(h->text + h->len, msg, n);
	h->len += n;
}

static struct hex_mesh *import_now(FILE *f, const char *name, int format, const struct hex_io_opts *opts,
                                   struct hex_err *err);

struct hex_mesh *hex_import(FILE *f, const char *name, int format, const struct hex_io_opts *opts,
                            struct hex_err *err)
{
	struct hex_io_opts defaults;
	if (!opts) {
		hex_io_defaults(&defaults);
		opts = &defaults;
	}
	if (!opts->warn)
		return import_now(f, name, format, opts, err);
	struct hex_io_opts held_opts = *opts;
	struct held h = {NULL, 0, 0, 0};
	held_opts.warn = hold_warning, held_opts.warn_ctx = &h;
	struct hex_mesh *m = import_now(f, name, format, &held_opts, err);
	if (m && h.failed) {
		hex_mesh_free(m);
		m = NULL;
		hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	for (size_t i = 0; m && i < h.len; i += strlen(h.text + i) + 1)
		opts->warn(opts->warn_ctx, h.text + i);
	free(h.text);
	return m;
}

static struct hex_mesh *import_now(FILE *f, const char *name, int format, const struct hex_io_opts *opts,
                                   struct hex_err *err)
{
	name = name ? name : "<stdin>";
	struct hex_err local;
	err = err ? err : &local;
	err->status = HEX_OK;
	err->msg[0] = 0;
	struct hexfmt_lex l;
	if (hexfmt_lex_init(&l, f, name, err))
		return NULL;
	l.opts = opts;
	size_t have = hexfmt_avail(&l, 1 << 16);
	if (format == HEX_FORMAT_AUTO) {
		if (have == 0) {
			hex_err_set(err, HEX_EDATA, "%s: empty input", name);
			hexfmt_lex_free(&l);
			return NULL;
		}
		format = hex_format_detect(l.buf, have);
		if (format < 0) {
			char known[200];
			hexfmt_known_formats(known, sizeof known);
			hex_err_set(err, HEX_EDATA, "%s:1: unrecognised mesh format (want %s)", name, known);
			hexfmt_lex_free(&l);
			return NULL;
		}
	}
	struct hexfmt_extra x;
	memset(&x, 0, sizeof x);
	struct hex_mesh *m = NULL;
	const struct hexfmt_format *row = hexfmt_format(format);
	if (!row)
		hex_err_set(err, HEX_EARG, "unknown input format %d", format);
	else if (format == HEX_FORMAT_NATIVE)
		m = import_native(&l);
	else
		m = row->read(&l, &x);
	if (m && format != HEX_FORMAT_NATIVE && ferror(f)) {
		hex_err_set(err, HEX_EIO, "%s: read error: %s", name, strerror(errno));
		hex_mesh_free(m);
		m = NULL;
	}
	hexfmt_lex_free(&l);
	if (m && format != HEX_FORMAT_NATIVE) {
		m->variant = HEX_TEXT_VARIANT;
		if (finish_import(m, &x, name, opts, err)) {
			hex_mesh_free(m);
			m = NULL;
		}
	} else if (m && opts->drop_degenerate && drop_repeated_native(m, name, opts, err)) {
		hex_mesh_free(m);
		m = NULL;
	} else if (m && hex_mesh_check_basic(m, name, err)) {
		/* A native stream is checked like a foreign one: ids, 8 distinct nodes, finite. */
		hex_mesh_free(m);
		m = NULL;
	} else if (m && opts->merge_tol >= 0) {
		size_t merged = 0;
		if (hex_mesh_merge_nodes(m, opts->merge_tol, &merged, err)) {
			hex_mesh_free(m);
			m = NULL;
		} else
			warnf(opts, "%s: merged %zu coincident nodes (tolerance %g)", name, merged, opts->merge_tol);
	}
	hexfmt_extra_free(&x);
	return m;
}

int hex_export(FILE *f, const struct hex_mesh *m, int format, const struct hex_io_opts *opts,
               struct hex_err *err)
{
	struct hex_io_opts defaults;
	if (!opts) {
		hex_io_defaults(&defaults);
		opts = &defaults;
	}
	const struct hexfmt_format *row = hexfmt_format(format);
	if (row)
		return row->write(f, m, opts, err);
	return hex_err_set(err, HEX_EARG, "unknown output format %d", format);
}
