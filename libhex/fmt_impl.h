/* Private interface shared by the foreign-format readers and writers (the files in formats/).  Not part
 * of the public API: never include it from cmd/. */
#ifndef HEX_FMT_IMPL_H
#define HEX_FMT_IMPL_H

#include <stdint.h>
#include <stdio.h>

#include "hex.h"

/* ---------------------------------------------------------------- streaming lexer */

/* A refillable window over the input: tokens never straddle a refill because every scan
 * first asks for HEXFMT_TOKEN_MAX bytes.  buf[len] is always 0 (a sentinel for strtod). */
#define HEXFMT_TOKEN_MAX 512
struct hexfmt_lex {
	FILE *f;
	const char *name;
	struct hex_err *err;
	char *buf;
	size_t cap, pos, len;
	int eof;
	long line;      /* 1-based line of buf[pos] */
	int comma;      /* treat ',' as white space (Abaqus) */
	char *linebuf;  /* hexfmt_line copies here */
	size_t linecap;
	const struct hex_io_opts *opts; /* for warnings about what a reader skips */
	unsigned long long base; /* input offset of buf[0]: offset of the next byte is base + pos */
	int mem;        /* buf is the caller's whole input (hexfmt_lex_memory): never written or refilled */
	size_t maxline; /* hexfmt_line: longer lines fail (toolong set); 0: no limit */
	int toolong;
};
/* A warning through opts->warn, prefixed "name: warning: ". */
void hexfmt_warn(struct hexfmt_lex *l, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
/* Make a section name a valid unique word: blanks become '_'; "-2", "-3" ... on collision. */
void hexfmt_unique_name(const struct hex_mesh *m, const char *keyword, const char *in, char *out, size_t cap);

int hexfmt_lex_init(struct hexfmt_lex *l, FILE *f, const char *name, struct hex_err *err);
/* A lexer over len bytes in memory (no sentinel: only hexfmt_line, hexfmt_bytes and
 * hexfmt_remaining may be used on it, as the hexmesh reader does). */
void hexfmt_lex_memory(struct hexfmt_lex *l, const char *buf, size_t len, const char *name, struct hex_err *err);
void hexfmt_lex_free(struct hexfmt_lex *l);
/* Make at least n bytes from pos available unless the input ends; returns what is there. */
size_t hexfmt_avail(struct hexfmt_lex *l, size_t n);
/* Skip white space (and newlines); returns the next byte or -1 at the end. */
int hexfmt_skip(struct hexfmt_lex *l);
/* Skip spaces and tabs (and commas in comma mode) but not newlines; next byte, -1 at end. */
int hexfmt_skip_blank(struct hexfmt_lex *l);
/* Next white-space-delimited word into out (NUL-terminated); -1 at the end of input. */
int hexfmt_word(struct hexfmt_lex *l, char *out, size_t cap);
/* Numbers: 0 ok, -1 with a located message in err (what names the expected value). */
int hexfmt_f64(struct hexfmt_lex *l, double *v, const char *what);
int hexfmt_i64(struct hexfmt_lex *l, long long *v, const char *what);
/* n numbers in a row (any white space between them): the fast path for big payloads. */
int hexfmt_f64s(struct hexfmt_lex *l, double *v, size_t n, const char *what);
int hexfmt_i64s(struct hexfmt_lex *l, long long *v, size_t n, const char *what);
/* n vertices (x y z each) into m->xyz, reserved by the caller; a non-finite coordinate fails
 * naming the 0-based vertex, as MFEM and OVM number them. */
int hexfmt_vertices(struct hexfmt_lex *l, struct hex_mesh *m, size_t n);
/* Rest of the current line without its newline (copied, NUL-terminated, one trailing CR
 * dropped); NULL at the end, out of memory (err set) or past maxline (toolong set). */
char *hexfmt_line(struct hexfmt_lex *l, size_t *len);
/* Raw bytes (binary payloads); returns the count copied. */
size_t hexfmt_bytes(struct hexfmt_lex *l, void *dst, size_t n);
/* "name:line: what" with HEX_EDATA (or status); returns -1. */
int hexfmt_fail(struct hexfmt_lex *l, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
int hexfmt_nomem(struct hexfmt_lex *l);
/* Input bytes as one printable line: \n \t \r and \xNN escapes, cut with "..." to fit cap. */
void hexfmt_escape(char *out, size_t cap, const char *in);
/* Bytes left in the input (buffered plus the rest of a seekable file); SIZE_MAX when unknown. */
size_t hexfmt_remaining(struct hexfmt_lex *l);
/* Before reserving for n items of at least min_bytes each: fails "truncated: header claims N
 * what, the input holds at most M" when the rest of the input cannot hold them. */
int hexfmt_claim(struct hexfmt_lex *l, size_t n, size_t min_bytes, const char *what);

/* Parse a number at p (fast exact path, strtod otherwise); returns the end or NULL. */
const char *hexfmt_parse_f64(const char *p, double *v);

/* ---------------------------------------------------------------- buffered output */

struct hexfmt_out {
	FILE *f;
	char *buf;
	size_t len, cap;
	int failed;
};
int hexfmt_out_init(struct hexfmt_out *o, FILE *f);
void hexfmt_out_bytes(struct hexfmt_out *o, const void *p, size_t n);
void hexfmt_out_str(struct hexfmt_out *o, const char *s);
void hexfmt_out_printf(struct hexfmt_out *o, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
/* The shortest-double formatter of every writer: %.15g when it reads back to v exactly,
 * else (try16) %.16g when that does, else %.17g; 0 and -0 as "0" and "-0".  Returns the
 * length written to buf (32 bytes).  The hexmesh writer tries 16 digits; the foreign
 * writers always have gone from 15 straight to 17, and keep their bytes. */
int hexfmt_format_f64(char *buf, double v, int try16);
/* A double through hexfmt_format_f64 (15 or 17 digits). */
void hexfmt_out_f64(struct hexfmt_out *o, double v);
/* n bytes (n <= 1 MB) of the buffer for the caller to fill: no staging copy. */
char *hexfmt_out_reserve(struct hexfmt_out *o, size_t n);
void hexfmt_out_i64(struct hexfmt_out *o, long long v);
void hexfmt_out_char(struct hexfmt_out *o, char c);
/* Flush and free; returns HEX_OK or sets an I/O error. */
int hexfmt_out_close(struct hexfmt_out *o, struct hex_err *err);

/* The hexmesh reader (formats/hexmesh.c) continuing from what the lexer holds: a piped
 * stream is parsed as it arrives.  The lexer stays the caller's to free. */
struct hex_mesh *hexfmt_read_native(struct hexfmt_lex *l);

/* ---------------------------------------------------------------- reader results */

/* What a reader found beside the hexes: non-hex cells by type, and lower-dimensional
 * elements with a reference (boundary quads, lines, points) that become classification. */
struct hexfmt_extra {
	size_t nonhex;
	int ntypes;
	struct {
		char name[32];
		size_t count;
	} types[32];
	int32_t *low;   /* 6 per element: dim, ref, n0..n3 (-1 unused), 0-based node ids */
	size_t nlow, caplow;
};
void hexfmt_extra_free(struct hexfmt_extra *x);
void hexfmt_nonhex(struct hexfmt_extra *x, const char *type);
int hexfmt_low(struct hexfmt_extra *x, int dim, int32_t ref, const int32_t *nodes, int nn);

/* Maps file labels (arbitrary positive integers) to 0-based indices: dense when the labels
 * are compact, sorted pairs otherwise. */
struct hexfmt_idmap {
	int dense;
	long long base, span; /* dense: index[label - base] */
	int32_t *index;
	long long *keys; /* sorted labels */
	int32_t *vals;
	size_t n;
};
/* Build from labels[i] -> i; returns -1 (and sets *dup to the repeated label) on duplicates,
 * -2 when out of memory. */
int hexfmt_idmap_build(struct hexfmt_idmap *m, const long long *labels, size_t n, long long *dup);
int32_t hexfmt_idmap_get(const struct hexfmt_idmap *m, long long label); /* -1 when absent */
void hexfmt_idmap_free(struct hexfmt_idmap *m);

/* ---------------------------------------------------------------- export helpers */

/* Exporters announce what they cannot carry: under strict the first call refuses. */
struct hexfmt_loss {
	const struct hex_io_opts *opts;
	const char *format;
	char list[768];
	int n;
};
void hexfmt_lose(struct hexfmt_loss *l, const char *what);
/* Returns HEX_EREFUSED under strict when something was lost, else warns once and returns 0. */
int hexfmt_loss_finish(struct hexfmt_loss *l, struct hex_err *err);

/* Boundary quads (4 per quad, outward order) and the classification entity of each (from the
 * geometry section: entity of a dimension-2 node of the quad, else 0). */
int hexfmt_boundary_quads(const struct hex_mesh *m, int32_t **quads, int32_t **refs, size_t *n,
                          struct hex_err *err);
/* Sets by attach (HEX_ATTACH_HEXID or NODEID), as section indices. */
size_t hexfmt_sets(const struct hex_mesh *m, int attach, size_t *idx, size_t max);
int hexfmt_is_set(const struct hex_section *s, int attach);
int hexfmt_is_field(const struct hex_section *s, int attach);
int hexfmt_is_geometry(const struct hex_section *s);
/* Geometry section has nodes of dimension 0 or 1 (which surface-only formats lose). */
int hexfmt_geometry_has_curves(const struct hex_mesh *m);

/* Named references (MEDIT refs, Gmsh physical tags, MFEM attributes). */
struct hexfmt_names {
	size_t n, cap;
	int32_t *ref;
	char **name;
};
int hexfmt_names_add(struct hexfmt_names *nm, int32_t ref, const char *name);
const char *hexfmt_names_get(const struct hexfmt_names *nm, int32_t ref);
void hexfmt_names_free(struct hexfmt_names *nm);

/* Reader side: one hex set per distinct non-zero reference (ascending), named by nm or
 * PREFIX<ref>; skip_zero leaves reference 0 out.  attach HEXID: ref has nhexes entries;
 * NODEID: nnodes. */
int hexfmt_sets_from_refs(struct hex_mesh *m, const int32_t *ref, int attach, const char *prefix,
                          const struct hexfmt_names *nm, int skip_zero);
/* Writer side: hex sets as a partition.  ref[h] = reference of the first set holding hex h,
 * 0 when none; a set named PREFIX<N> gets N, others the next free numbers; names gets the
 * (ref, set name) pairs.  A set overlapping an earlier one is reported to loss. */
int hexfmt_hex_refs(const struct hex_mesh *m, const char *prefix, int32_t **ref, struct hexfmt_names *names,
                    struct hexfmt_loss *loss, struct hex_err *err);
/* Report every section the writer does not handle: handled(s) says which it does. */
void hexfmt_lose_others(const struct hex_mesh *m, struct hexfmt_loss *loss,
                        int (*handled)(const struct hex_section *s));

/* ---------------------------------------------------------------- per-format entry points */

struct hex_mesh *hexfmt_read_vtk(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_vtu(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_medit(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_msh(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_abaqus(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_mfem(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_ovm(struct hexfmt_lex *l, struct hexfmt_extra *x);
struct hex_mesh *hexfmt_read_ucd(struct hexfmt_lex *l, struct hexfmt_extra *x);

int hexfmt_write_vtk(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_vtu(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_medit(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_msh(FILE *f, const struct hex_mesh *m, int version41, const struct hex_io_opts *o,
                     struct hex_err *err);
int hexfmt_write_abaqus(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_mfem(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_ovm(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
int hexfmt_write_ucd(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);

/* ---------------------------------------------------------------- the format registry */

/* What a detector looks at: raw (the first bytes as read), first (after a UTF-8 byte order
 * mark), p (after blank and '#' comment lines), end. */
struct hexfmt_sniff {
	const char *raw, *first, *p, *end;
};
#define HEXFMT_MAX_ALIASES 2
#define HEXFMT_MAX_EXTS 1
/* One row per format (formats/registry.c). */
struct hexfmt_format {
	int id;
	const char *name;                        /* hex_format_name, -f/-t word */
	const char *display;                     /* in "unrecognised mesh format (want ...)" */
	const char *aliases[HEXFMT_MAX_ALIASES]; /* further -f/-t words */
	const char *exts[HEXFMT_MAX_EXTS];       /* output file extensions choosing it */
	int (*detect)(const struct hexfmt_sniff *s);
	struct hex_mesh *(*read)(struct hexfmt_lex *l, struct hexfmt_extra *x);
	int (*write)(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err);
};
/* The row of a format, NULL for HEX_FORMAT_AUTO or an unknown number. */
const struct hexfmt_format *hexfmt_format(int format);
/* The display names for messages: "hexmesh, VTK, ... or UCD". */
void hexfmt_known_formats(char *out, size_t cap);

#endif
