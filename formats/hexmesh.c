/*
 * The native hexmesh format, text and binary variants (normative spec: man/hexmesh.5).
 *
 *   hexmesh 1 text|binary
 *   @nodes - node N f64x3
 *   @hexes - nodeid N i32x8
 *   @KEYWORD NAME ATTACH COUNT LAYOUT     (any number of further sections)
 *   @end
 *
 * Header lines are text in both variants; only the payload differs.  Text payload: one
 * record per line.  Binary payload: little-endian f64 / i32, text records as u32 length and
 * bytes.  Ids are 1-based in both variants.
 */
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"

/* ---------------------------------------------------------------- buffered input */

struct in {
	FILE *f;
	const char *name;
	char *buf;
	size_t cap, pos, len; /* unread bytes are buf[pos..len) */
	int eof;
	long line;            /* 1-based number of the last line returned */
	char *linebuf;
	size_t linecap;
};

static int fill(struct in *r)
{
	if (r->eof)
		return 0;
	if (r->pos > 0) {
		memmove(r->buf, r->buf + r->pos, r->len - r->pos);
		r->len -= r->pos;
		r->pos = 0;
	}
	if (r->len == r->cap) {
		size_t cap = r->cap * 2;
		char *b = realloc(r->buf, cap);
		if (!b)
			return -1;
		r->buf = b, r->cap = cap;
	}
	size_t n = fread(r->buf + r->len, 1, r->cap - r->len, r->f);
	if (n == 0)
		r->eof = 1;
	r->len += n;
	return (int)(n > 0);
}

/* Next line without its newline (and without a trailing CR); NULL at end of input.
 * *len gets its length.  The pointer stays valid until the next read. */
static char *read_line(struct in *r, size_t *len, int *nomem)
{
	*nomem = 0;
	for (size_t scan = r->pos;;) {
		char *nl = memchr(r->buf + scan, '\n', r->len - scan);
		if (nl) {
			size_t n = (size_t)(nl - (r->buf + r->pos));
			char *s = r->buf + r->pos;
			r->pos += n + 1;
			if (n && s[n - 1] == '\r')
				n--;
			s[n] = 0;
			*len = n;
			r->line++;
			return s;
		}
		size_t done = r->len - r->pos;
		int got = fill(r);
		if (got < 0) {
			*nomem = 1;
			return NULL;
		}
		scan = r->pos + done;
		if (got == 0) {
			if (r->len == r->pos)
				return NULL;
			/* Last line without newline: terminate it in place. */
			if (r->len == r->cap && fill(r) < 0) {
				*nomem = 1;
				return NULL;
			}
			if (r->len == r->cap) {
				char *b = realloc(r->buf, r->cap + 1);
				if (!b) {
					*nomem = 1;
					return NULL;
				}
				r->buf = b, r->cap++;
			}
			size_t n = r->len - r->pos;
			char *s = r->buf + r->pos;
			if (n && s[n - 1] == '\r')
				n--;
			s[n] = 0;
			r->pos = r->len;
			*len = n;
			r->line++;
			return s;
		}
	}
}

/* Copy n raw bytes; large payloads go straight from the file into dst. */
static size_t read_bytes(struct in *r, void *dst, size_t n)
{
	size_t have = r->len - r->pos, got = have < n ? have : n;
	memcpy(dst, r->buf + r->pos, got);
	r->pos += got;
	if (got < n && !r->eof) {
		size_t more = fread((char *)dst + got, 1, n - got, r->f);
		if (more < n - got)
			r->eof = 1;
		got += more;
	}
	return got;
}

/* ---------------------------------------------------------------- helpers */

static int little_endian(void)
{
	const uint16_t one = 1;
	return *(const uint8_t *)&one == 1;
}

static void swap_bytes(void *p, size_t size, size_t n)
{
	uint8_t *b = p;
	for (size_t i = 0; i < n; i++, b += size)
		for (size_t j = 0; j < size / 2; j++) {
			uint8_t t = b[j];
			b[j] = b[size - 1 - j];
			b[size - 1 - j] = t;
		}
}

static const char *const attach_names[] = {"global", "node", "hex", "nodeid", "hexid", "edge"};

static int parse_attach(const char *s)
{
	for (int i = 0; i < 6; i++)
		if (strcmp(s, attach_names[i]) == 0)
			return i;
	return -1;
}

/* Layout "f64xK", "i32xK" or "text"; returns 0 and fills type, ncomp. */
static int parse_layout(const char *s, int *type, int *ncomp)
{
	if (strcmp(s, "text") == 0) {
		*type = HEX_TEXT, *ncomp = 1;
		return 0;
	}
	if ((strncmp(s, "f64x", 4) != 0 && strncmp(s, "i32x", 4) != 0) || s[4] < '1' || s[4] > '9')
		return -1;
	char *end;
	long k = strtol(s + 4, &end, 10);
	if (*end || k < 1 || k > 64)
		return -1;
	*type = s[0] == 'f' ? HEX_F64 : HEX_I32;
	*ncomp = (int)k;
	return 0;
}

static int valid_word(const char *s)
{
	if (!*s)
		return 0;
	for (; *s; s++)
		if ((unsigned char)*s <= ' ' || *s == 127)
			return 0;
	return 1;
}

/* Known keywords constrain attach and layout so every tool can rely on them. */
static const char *check_known(const char *kw, int attach, int type, int ncomp)
{
	if (strcmp(kw, HEX_SEC_GEOMETRY) == 0 && !(attach == HEX_ATTACH_NODE && type == HEX_I32 && ncomp == 2))
		return "a geometry section must be 'node' with layout i32x2";
	if (strcmp(kw, HEX_SEC_SET) == 0 &&
	    !((attach == HEX_ATTACH_HEXID || attach == HEX_ATTACH_NODEID) && type == HEX_I32 && ncomp == 1))
		return "a set section must be 'hexid' or 'nodeid' with layout i32x1";
	if (strcmp(kw, HEX_SEC_FIELD) == 0 &&
	    !((attach == HEX_ATTACH_NODE || attach == HEX_ATTACH_HEX) && type == HEX_F64))
		return "a field section must be 'node' or 'hex' with layout f64xK";
	if (strcmp(kw, HEX_SEC_HISTORY) == 0 && !(attach == HEX_ATTACH_GLOBAL && type == HEX_TEXT))
		return "a history section must be 'global' with layout text";
	if (strcmp(kw, "nodes") == 0 || strcmp(kw, "hexes") == 0 || strcmp(kw, "end") == 0)
		return "section appears twice or out of place";
	return NULL;
}

/* ---------------------------------------------------------------- reader */

struct reader {
	struct in in;
	struct hex_err *err;
	struct hex_mesh *m;
	int binary;
	int swap;
};

static int failf(struct hex_err *err, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
static int failf(struct hex_err *err, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vsnprintf(err->msg, sizeof err->msg, fmt, ap);
	va_end(ap);
	err->status = HEX_EDATA;
	return -1;
}
#define FAIL(...) failf(rd->err, __VA_ARGS__)

static int fail_here(struct reader *rd, const char *what)
{
	if (rd->binary)
		return FAIL("%s: %s", rd->in.name, what);
	return FAIL("%s:%ld: %s", rd->in.name, rd->in.line, what);
}

/* Next header or text record line; skips blank and comment lines when skip is set. */
static char *next_line(struct reader *rd, int skip)
{
	size_t len;
	int nomem;
	for (;;) {
		char *s = read_line(&rd->in, &len, &nomem);
		if (nomem) {
			hex_err_set(rd->err, HEX_ENOMEM, "%s: out of memory", rd->in.name);
			return NULL;
		}
		if (!s)
			return NULL;
		if (memchr(s, 0, len)) {
			hex_err_set(rd->err, HEX_EDATA, "%s:%ld: NUL byte in a text line", rd->in.name, rd->in.line);
			return NULL;
		}
		if (skip) {
			const char *p = s;
			while (*p == ' ' || *p == '\t')
				p++;
			if (!*p || *p == '#')
				continue;
		}
		return s;
	}
}

static int parse_f64(const char **p, double *v)
{
	char *end;
	while (**p == ' ' || **p == '\t')
		(*p)++;
	if (!**p)
		return -1;
	errno = 0;
	*v = strtod(*p, &end);
	if (end == *p || (*end && *end != ' ' && *end != '\t'))
		return -1;
	if (errno == ERANGE && (*v == HUGE_VAL || *v == -HUGE_VAL))
		return -1;
	*p = end;
	return 0;
}

static int parse_i32(const char **p, int32_t *v)
{
	char *end;
	while (**p == ' ' || **p == '\t')
		(*p)++;
	if (!**p)
		return -1;
	errno = 0;
	long long x = strtoll(*p, &end, 10);
	if (end == *p || (*end && *end != ' ' && *end != '\t') || errno || x < INT32_MIN || x > INT32_MAX)
		return -1;
	*v = (int32_t)x;
	*p = end;
	return 0;
}

static int rest_blank(const char *p)
{
	while (*p == ' ' || *p == '\t')
		p++;
	return *p == 0;
}

/* Where a record is, for messages. */
static void record_where(struct reader *rd, const char *kw, const char *name, size_t rec, char *buf,
                         size_t n)
{
	if (rd->binary)
		snprintf(buf, n, "%s: section @%s %s, record %zu", rd->in.name, kw, name, rec + 1);
	else
		snprintf(buf, n, "%s:%ld", rd->in.name, rd->in.line);
}

/* Read the payload of count records into f64/i32/text storage.  The first nids values of
 * each record are 1-based ids up to limit, converted to 0-based. */
static int read_payload(struct reader *rd, const char *kw, const char *name, int type, int ncomp,
                        size_t count, double *f64, int32_t *i32, char **text, size_t limit, int nids)
{
	char where[600];
	size_t per = (size_t)ncomp;
	if (rd->binary) {
		if (type == HEX_TEXT) {
			for (size_t r = 0; r < count; r++) {
				uint32_t len;
				if (read_bytes(&rd->in, &len, 4) != 4)
					goto truncated;
				if (rd->swap)
					swap_bytes(&len, 4, 1);
				if (len > (1u << 24)) {
					record_where(rd, kw, name, r, where, sizeof where);
					return FAIL("%s: text record of %u bytes is too long", where, len);
				}
				if (!(text[r] = malloc(len + 1u)))
					return hex_err_set(rd->err, HEX_ENOMEM, "out of memory"), -1;
				if (read_bytes(&rd->in, text[r], len) != len)
					goto truncated;
				text[r][len] = 0;
				if (memchr(text[r], '\n', len) || strlen(text[r]) != len) {
					record_where(rd, kw, name, r, where, sizeof where);
					return FAIL("%s: text record holds a newline or NUL byte", where);
				}
			}
		} else {
			size_t sz = type == HEX_F64 ? 8 : 4;
			void *dst = type == HEX_F64 ? (void *)f64 : (void *)i32;
			if (count && read_bytes(&rd->in, dst, count * per * sz) != count * per * sz)
				goto truncated;
			if (rd->swap)
				swap_bytes(dst, sz, count * per);
			if (type == HEX_I32 && nids) {
				for (size_t i = 0; i < count * per; i++) {
					if (i % per >= (size_t)nids)
						continue;
					if (i32[i] < 1 || (size_t)i32[i] > limit) {
						record_where(rd, kw, name, i / per, where, sizeof where);
						return FAIL("%s: id %ld out of range 1..%zu", where, (long)i32[i], limit);
					}
					i32[i]--;
				}
			}
		}
		return 0;
	truncated:
		return FAIL("%s: truncated in section @%s %s (expected %zu records)", rd->in.name, kw, name, count);
	}
	for (size_t r = 0; r < count; r++) {
		char *s = next_line(rd, type != HEX_TEXT);
		if (!s) {
			if (rd->err->status == HEX_ENOMEM)
				return -1;
			return FAIL("%s:%ld: section @%s %s ends after %zu of %zu records", rd->in.name,
			            rd->in.line, kw, name, r, count);
		}
		if (type == HEX_TEXT) {
			if (!(text[r] = malloc(strlen(s) + 1)))
				return hex_err_set(rd->err, HEX_ENOMEM, "out of memory"), -1;
			strcpy(text[r], s);
			continue;
		}
		if (s[0] == '@')
			return FAIL("%s:%ld: section @%s %s ends after %zu of %zu records", rd->in.name,
			            rd->in.line, kw, name, r, count);
		const char *p = s;
		for (size_t c = 0; c < per; c++) {
			if (type == HEX_F64 ? parse_f64(&p, &f64[r * per + c]) : parse_i32(&p, &i32[r * per + c])) {
				record_where(rd, kw, name, r, where, sizeof where);
				return FAIL("%s: expected %zu %s values in record %zu of @%s", where, per,
				            type == HEX_F64 ? "real" : "integer", r + 1, kw);
			}
			if (type == HEX_I32 && c < (size_t)nids) {
				int32_t *v = &i32[r * per + c];
				if (*v < 1 || (size_t)*v > limit) {
					record_where(rd, kw, name, r, where, sizeof where);
					return FAIL("%s: id %ld out of range 1..%zu", where, (long)*v, limit);
				}
				(*v)--;
			}
		}
		if (!rest_blank(p)) {
			record_where(rd, kw, name, r, where, sizeof where);
			return FAIL("%s: more than %zu values in record %zu of @%s", where, per, r + 1, kw);
		}
	}
	return 0;
}

struct header {
	char *kw, *name, *attach, *layout;
	unsigned long long count;
};

/* Split a header line into at most max space-separated words; returns the count. */
static int split_words(char *s, char **w, int max)
{
	int n = 0;
	for (;;) {
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s)
			return n;
		if (n == max)
			return max + 1;
		w[n++] = s;
		while (*s && *s != ' ' && *s != '\t')
			s++;
		if (*s)
			*s++ = 0;
	}
}

/* Parse "@KEYWORD NAME ATTACH COUNT LAYOUT" (or "@end"): 1 for the end marker, 0 for a
 * section, -1 on error.  The words point into s. */
static int parse_header(struct reader *rd, char *s, struct header *h)
{
	char *w[5];
	if (s[0] != '@' || s[1] == ' ' || s[1] == '\t')
		return fail_here(rd, "expected a section header '@KEYWORD NAME ATTACH COUNT LAYOUT'");
	int n = split_words(s + 1, w, 5);
	if (n == 1 && strcmp(w[0], "end") == 0)
		return 1;
	if (n != 5)
		return fail_here(rd, "malformed section header (want '@KEYWORD NAME ATTACH COUNT LAYOUT')");
	char *end;
	errno = 0;
	if (w[3][0] < '0' || w[3][0] > '9')
		return fail_here(rd, "malformed section header: the count is not a whole number");
	unsigned long long c = strtoull(w[3], &end, 10);
	if (*end || errno || c > (1ull << 31) - 2)
		return fail_here(rd, "malformed section header: bad or too large count");
	h->kw = w[0], h->name = w[1], h->attach = w[2], h->layout = w[4], h->count = c;
	return 0;
}

static struct hex_mesh *read_stream(struct reader *rd)
{
	struct hex_mesh *m = rd->m = hex_mesh_new();
	if (!m) {
		hex_err_set(rd->err, HEX_ENOMEM, "out of memory");
		return NULL;
	}
	char *s = next_line(rd, 0);
	if (!s) {
		if (rd->err->status != HEX_ENOMEM)
			FAIL("%s: empty input (expected a hexmesh stream)", rd->in.name);
		goto fail;
	}
	if (strcmp(s, "hexmesh 1 text") == 0)
		rd->binary = 0;
	else if (strcmp(s, "hexmesh 1 binary") == 0)
		rd->binary = 1, rd->swap = !little_endian(), m->variant = HEX_BINARY_VARIANT;
	else if (strncmp(s, "hexmesh ", 8) == 0) {
		FAIL("%s:1: unsupported hexmesh version or variant '%.40s'", rd->in.name, s);
		goto fail;
	} else {
		FAIL("%s:1: not a hexmesh stream (hint: convert with hexconvert)", rd->in.name);
		goto fail;
	}
	struct header h = {0};
	int seen_end = 0;
	for (int index = 0;; index++) {
		s = next_line(rd, !rd->binary);
		if (!s) {
			if (rd->err->status != HEX_ENOMEM)
				FAIL("%s:%ld: truncated stream: no @end marker", rd->in.name, rd->in.line);
			goto fail;
		}
		int r = parse_header(rd, s, &h);
		if (r < 0)
			goto fail;
		if (r == 1) {
			if (index < 2) {
				fail_here(rd, "@end before the @nodes and @hexes sections");
				goto fail;
			}
			seen_end = 1;
			break;
		}
		int attach = parse_attach(h.attach), type, ncomp;
		/* The words live in the line buffer, which the payload reads overwrite. */
		char kwbuf[128], namebuf[256];
		if (strlen(h.kw) >= sizeof kwbuf || strlen(h.name) >= sizeof namebuf) {
			fail_here(rd, "section keyword or name too long");
			goto fail;
		}
		strcpy(kwbuf, h.kw);
		strcpy(namebuf, h.name);
		h.kw = kwbuf, h.name = namebuf;
		if (attach < 0) {
			fail_here(rd, "unknown attach word (want global, node, hex, nodeid or hexid)");
			goto fail;
		}
		if (parse_layout(h.layout, &type, &ncomp)) {
			fail_here(rd, "unknown record layout (want f64xK, i32xK or text)");
			goto fail;
		}
		if (!valid_word(h.kw) || !valid_word(h.name)) {
			fail_here(rd, "bad section keyword or name");
			goto fail;
		}
		size_t count = (size_t)h.count;
		if (index == 0) {
			if (strcmp(h.kw, "nodes") || attach != HEX_ATTACH_NODE || type != HEX_F64 || ncomp != 3) {
				fail_here(rd, "the first section must be '@nodes - node N f64x3'");
				goto fail;
			}
			if (hex_mesh_reserve(m, count, 0)) {
				hex_err_set(rd->err, HEX_ENOMEM, "out of memory");
				goto fail;
			}
			if (read_payload(rd, "nodes", "-", HEX_F64, 3, count, m->xyz, NULL, NULL, 0, 0))
				goto fail;
			m->nnodes = count;
			continue;
		}
		if (index == 1) {
			if (strcmp(h.kw, "hexes") || attach != HEX_ATTACH_NODEID || type != HEX_I32 || ncomp != 8) {
				fail_here(rd, "the second section must be '@hexes - nodeid N i32x8'");
				goto fail;
			}
			if (hex_mesh_reserve(m, m->nnodes, count)) {
				hex_err_set(rd->err, HEX_ENOMEM, "out of memory");
				goto fail;
			}
			if (count && !m->nnodes) {
				fail_here(rd, "hexes but no nodes");
				goto fail;
			}
			if (read_payload(rd, "hexes", "-", HEX_I32, 8, count, NULL, m->hex, NULL, m->nnodes, 8))
				goto fail;
			m->nhexes = count;
			continue;
		}
		const char *why = check_known(h.kw, attach, type, ncomp);
		if (why) {
			fail_here(rd, why);
			goto fail;
		}
		if (hex_mesh_find(m, h.kw, h.name)) {
			fail_here(rd, "duplicate section (keyword and name must be unique)");
			goto fail;
		}
		if ((attach == HEX_ATTACH_NODE && count != m->nnodes) ||
		    (attach == HEX_ATTACH_HEX && count != m->nhexes)) {
			char msg[700];
			snprintf(msg, sizeof msg, "section @%s %s has %zu records, expected one per %s (%zu)",
			         h.kw, h.name, count, attach == HEX_ATTACH_NODE ? "node" : "hex",
			         attach == HEX_ATTACH_NODE ? m->nnodes : m->nhexes);
			fail_here(rd, msg);
			goto fail;
		}
		struct hex_section *sec = hex_mesh_add_section(m, h.kw, h.name, attach, type, ncomp, count);
		if (!sec) {
			hex_err_set(rd->err, HEX_ENOMEM, "out of memory");
			goto fail;
		}
		int ids = attach == HEX_ATTACH_NODEID || attach == HEX_ATTACH_HEXID || attach == HEX_ATTACH_EDGE;
		size_t limit = attach == HEX_ATTACH_HEXID ? m->nhexes : m->nnodes;
		int nids = !ids ? 0 : attach == HEX_ATTACH_EDGE ? 2 : ncomp;
		if (ids && type != HEX_I32) {
			fail_here(rd, "id sections (nodeid, hexid, edge) must have layout i32xK");
			goto fail;
		}
		if (attach == HEX_ATTACH_EDGE && ncomp < 2) {
			fail_here(rd, "an edge section needs at least 2 values per record (i32x2 or more)");
			goto fail;
		}
		if (ids && count && !limit) {
			fail_here(rd, "id section refers to an empty mesh");
			goto fail;
		}
		if (read_payload(rd, h.kw, h.name, type, ncomp, count, sec->f64, sec->i32, sec->text, limit, nids))
			goto fail;
	}
	if (seen_end) {
		/* Anything after @end other than blank lines and comments is an error: a second
		 * stream concatenated by mistake would otherwise be silently ignored. */
		s = next_line(rd, 1);
		if (s) {
			fail_here(rd, "data after @end");
			goto fail;
		}
		if (rd->err->status == HEX_ENOMEM)
			goto fail;
	}
	if (ferror(rd->in.f)) {
		hex_err_set(rd->err, HEX_EIO, "%s: read error: %s", rd->in.name, strerror(errno));
		goto fail;
	}
	return m;
fail:
	hex_mesh_free(m);
	return NULL;
}

struct hex_mesh *hex_read(FILE *f, const char *name, struct hex_err *err)
{
	struct hex_err local;
	struct reader rd = {0};
	rd.err = err ? err : &local;
	rd.err->status = 0;
	rd.err->msg[0] = 0;
	rd.in.f = f;
	rd.in.name = name ? name : "<stdin>";
	rd.in.cap = 1 << 16;
	rd.in.buf = malloc(rd.in.cap);
	if (!rd.in.buf) {
		hex_err_set(rd.err, HEX_ENOMEM, "out of memory");
		return NULL;
	}
	struct hex_mesh *m = read_stream(&rd);
	free(rd.in.buf);
	free(rd.in.linebuf);
	return m;
}

struct hex_mesh *hex_read_buffer(const char *buf, size_t len, const char *name, struct hex_err *err)
{
	if (len == 0) {
		hex_err_set(err, HEX_EDATA, "%s: empty input (expected a hexmesh stream)", name);
		return NULL;
	}
	FILE *f = fmemopen((void *)buf, len, "rb");
	if (!f) {
		hex_err_set(err, HEX_ENOMEM, "out of memory");
		return NULL;
	}
	struct hex_mesh *m = hex_read(f, name, err);
	fclose(f);
	return m;
}

/* ---------------------------------------------------------------- writer */

/* Shortest of %.15g, %.16g, %.17g that reads back to the same double: exact and readable. */
static int format_f64(char *buf, double v)
{
	int n = snprintf(buf, 32, "%.15g", v);
	if (strtod(buf, NULL) != v || (v == 0 && signbit(v) != signbit(strtod(buf, NULL)))) {
		n = snprintf(buf, 32, "%.16g", v);
		if (strtod(buf, NULL) != v)
			n = snprintf(buf, 32, "%.17g", v);
	}
	return n;
}

struct out {
	FILE *f;
	char buf[1 << 16];
	size_t len;
	int failed;
};

static void out_flush(struct out *o)
{
	if (o->len && fwrite(o->buf, 1, o->len, o->f) != o->len)
		o->failed = 1;
	o->len = 0;
}

static void out_bytes(struct out *o, const void *p, size_t n)
{
	if (n > sizeof o->buf / 2) {
		out_flush(o);
		if (fwrite(p, 1, n, o->f) != n)
			o->failed = 1;
		return;
	}
	if (o->len + n > sizeof o->buf)
		out_flush(o);
	memcpy(o->buf + o->len, p, n);
	o->len += n;
}

static void out_str(struct out *o, const char *s) { out_bytes(o, s, strlen(s)); }

static void write_header(struct out *o, const char *kw, const char *name, int attach, size_t count,
                         int type, int ncomp)
{
	char line[512];
	if (type == HEX_TEXT)
		snprintf(line, sizeof line, "@%s %s %s %zu text\n", kw, name, attach_names[attach], count);
	else
		snprintf(line, sizeof line, "@%s %s %s %zu %s%d\n", kw, name, attach_names[attach], count,
		         type == HEX_F64 ? "f64x" : "i32x", ncomp);
	out_str(o, line);
}

/* The first nids values of each record are ids: written 1-based. */
static void write_payload(struct out *o, int binary, int type, int ncomp, size_t count,
                          const double *f64, const int32_t *i32, char *const *text, int nids)
{
	size_t per = (size_t)ncomp;
	if (binary) {
		if (type == HEX_TEXT) {
			for (size_t r = 0; r < count; r++) {
				const char *t = text[r] ? text[r] : "";
				uint32_t len = (uint32_t)strlen(t);
				uint32_t le = len;
				if (!little_endian())
					swap_bytes(&le, 4, 1);
				out_bytes(o, &le, 4);
				out_bytes(o, t, len);
			}
			return;
		}
		size_t n = count * per;
		if (type == HEX_F64 && little_endian() && n) {
			out_bytes(o, f64, n * 8);
			return;
		}
		/* Ids shift to 1-based (and everything swaps on big-endian hosts) in chunks. */
		enum { CH = 4096 };
		uint8_t tmp[CH * 8];
		size_t sz = type == HEX_F64 ? 8 : 4;
		for (size_t i = 0; i < n; i += CH) {
			size_t k = n - i < CH ? n - i : CH;
			if (type == HEX_F64)
				memcpy(tmp, f64 + i, k * 8);
			else {
				int32_t *t = (int32_t *)(void *)tmp;
				for (size_t j = 0; j < k; j++)
					t[j] = i32[i + j] + ((i + j) % per < (size_t)nids ? 1 : 0);
			}
			if (!little_endian())
				swap_bytes(tmp, sz, k);
			out_bytes(o, tmp, k * sz);
		}
		return;
	}
	char line[64 * 32 + 2];
	for (size_t r = 0; r < count; r++) {
		if (type == HEX_TEXT) {
			out_str(o, text[r] ? text[r] : "");
			out_bytes(o, "\n", 1);
			continue;
		}
		size_t len = 0;
		for (size_t c = 0; c < per; c++) {
			if (c)
				line[len++] = ' ';
			if (type == HEX_F64)
				len += (size_t)format_f64(line + len, f64[r * per + c]);
			else
				len += (size_t)sprintf(line + len, "%ld", (long)i32[r * per + c] + (c < (size_t)nids ? 1 : 0));
		}
		line[len++] = '\n';
		out_bytes(o, line, len);
	}
}

int hex_write(FILE *f, const struct hex_mesh *m, int variant, struct hex_err *err)
{
	struct out *o = malloc(sizeof *o);
	if (!o)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	o->f = f, o->len = 0, o->failed = 0;
	int binary = variant == HEX_BINARY_VARIANT;
	out_str(o, binary ? "hexmesh 1 binary\n" : "hexmesh 1 text\n");
	write_header(o, "nodes", "-", HEX_ATTACH_NODE, m->nnodes, HEX_F64, 3);
	write_payload(o, binary, HEX_F64, 3, m->nnodes, m->xyz, NULL, NULL, 0);
	write_header(o, "hexes", "-", HEX_ATTACH_NODEID, m->nhexes, HEX_I32, 8);
	write_payload(o, binary, HEX_I32, 8, m->nhexes, NULL, m->hex, NULL, 8);
	for (size_t i = 0; i < m->nsections; i++) {
		const struct hex_section *s = &m->sections[i];
		write_header(o, s->keyword, s->name, s->attach, s->count, s->type, s->ncomp);
		int nids = s->attach == HEX_ATTACH_NODEID || s->attach == HEX_ATTACH_HEXID ? s->ncomp
		           : s->attach == HEX_ATTACH_EDGE                                 ? 2
		                                                                          : 0;
		write_payload(o, binary, s->type, s->ncomp, s->count, s->f64, s->i32, s->text, nids);
	}
	out_str(o, "@end\n");
	out_flush(o);
	int failed = o->failed;
	free(o);
	if (failed || fflush(f) != 0 || ferror(f))
		return hex_err_set(err, HEX_EIO, "write error: %s", strerror(errno));
	return HEX_OK;
}
