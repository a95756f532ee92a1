/*
 * VTK: legacy UNSTRUCTURED_GRID (ASCII and big-endian binary, versions 2.0 to 5.1) and XML
 * UnstructuredGrid .vtu: read ascii, inline base64 and appended (raw or base64) data, plain or
 * in zlib / LZ4 blocks (formats/zcodec.c) with UInt32 or UInt64 headers; written ascii, inline
 * base64, or inline base64 in zlib / LZ4 blocks.
 *
 * Point i -> node i+1, cell j -> hex j+1 among the hex cells (VTK_HEXAHEDRON 12, VTK_VOXEL 11
 * reordered).  Quads, lines and vertices become classification (reference 0); other cells are
 * non-hex.  Data arrays: "geometry" (point, 2 int components) is the geometry section,
 * "set:NAME" (0/1) a node or hex set, anything else a field.  The writers produce the same.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"
#include "core_impl.h"
#include "zcodec_impl.h"

/* ---------------------------------------------------------------- shared */

struct array {
	char name[256];
	int ncomp;
	size_t n;     /* tuples */
	double *v;    /* n*ncomp */
	int point;    /* 1 point data, 0 cell data */
	int integer;
};

struct arrays {
	struct array *a;
	size_t n, cap;
};

static void arrays_free(struct arrays *s)
{
	for (size_t i = 0; i < s->n; i++)
		free(s->a[i].v);
	free(s->a);
	memset(s, 0, sizeof *s);
}

static struct array *arrays_add(struct arrays *s)
{
	if (s->n == s->cap) {
		size_t cap = s->cap ? 2 * s->cap : 8;
		struct array *p = realloc(s->a, cap * sizeof *p);
		if (!p)
			return NULL;
		s->a = p, s->cap = cap;
	}
	struct array *a = &s->a[s->n++];
	memset(a, 0, sizeof *a);
	return a;
}

static const char *cell_name(int type)
{
	switch (type) {
	case 1: return "vertex";
	case 3: return "line";
	case 5: return "triangle";
	case 7: return "polygon";
	case 8: return "pixel";
	case 9: return "quad";
	case 10: return "tetra";
	case 13: return "wedge";
	case 14: return "pyramid";
	case 24: return "quadratic_tetra";
	case 25: return "quadratic_hexahedron";
	case 29: return "triquadratic_hexahedron";
	case 42: return "polyhedron";
	}
	return "other";
}

/* Turn cells into hexes and classification; hexof[j] = hex index of cell j or -1. */
static struct hex_mesh *build_mesh(struct hexfmt_lex *l, struct hexfmt_extra *x, double **xyzp, size_t np,
                                   const long long *conn, size_t nconn, const long long *off, const long long *types,
                                   size_t nc, int32_t **hexof_out, long cells_line)
{
	struct hex_mesh *m = hex_mesh_new();
	int32_t *hexof = malloc((nc ? nc : 1) * sizeof *hexof);
	size_t nh = 0;
	if (!m || !hexof)
		goto nomem;
	for (size_t j = 0; j < nc; j++)
		nh += (types[j] == 12 || types[j] == 11) && off[j + 1] - off[j] == 8;
	/* The coordinates move into the mesh's own arrays (libhex/alloc.c); the caller's array is
	 * freed and its pointer cleared. */
	if (hex_mesh_reserve(m, np, nh))
		goto nomem;
	if (np)
		memcpy(m->xyz, *xyzp, 3 * np * sizeof *m->xyz);
	free(*xyzp);
	*xyzp = NULL;
	m->nnodes = np;
	if (cells_line > 0)
		l->line = cells_line; /* messages about cells point at the cell list */
	for (size_t j = 0; j < nc; j++) {
		long long a = off[j], b = off[j + 1];
		hexof[j] = -1;
		if (a < 0 || b < a || (size_t)b > nconn) {
			hexfmt_fail(l, "cell %zu: bad connectivity offsets", j + 1);
			goto fail;
		}
		for (long long k = a; k < b; k++)
			if (conn[k] < 0 || (size_t)conn[k] >= np) {
				hexfmt_fail(l, "cell %zu: point id %lld out of range 0..%zu", j + 1, (long long)conn[k],
				            np ? np - 1 : 0);
				goto fail;
			}
		int t = (int)types[j], k = (int)(b - a);
		int32_t v[8];
		if ((t == 12 || t == 11) && k == 8) {
			static const int voxel[8] = {0, 1, 3, 2, 4, 5, 7, 6};
			for (int i = 0; i < 8; i++)
				v[i] = (int32_t)conn[a + (t == 11 ? voxel[i] : i)];
			hexof[j] = (int32_t)m->nhexes;
			memcpy(m->hex + 8 * m->nhexes++, v, sizeof v);
		} else if ((t == 9 || t == 8) && k == 4) {
			static const int pixel[4] = {0, 1, 3, 2};
			for (int i = 0; i < 4; i++)
				v[i] = (int32_t)conn[a + (t == 8 ? pixel[i] : i)];
			if (hexfmt_low(x, 2, 0, v, 4))
				goto nomem;
		} else if ((t == 3 && k == 2) || (t == 1 && k == 1)) {
			for (int i = 0; i < k; i++)
				v[i] = (int32_t)conn[a + i];
			if (hexfmt_low(x, t == 3 ? 1 : 0, 0, v, k))
				goto nomem;
		} else if (t == 12 || t == 11) {
			hexfmt_fail(l, "cell %zu: a hexahedron with %d points (want 8)", j + 1, k);
			goto fail;
		} else
			hexfmt_nonhex(x, cell_name(t));
	}
	*hexof_out = hexof;
	return m;
nomem:
	hexfmt_nomem(l);
fail:
	free(hexof);
	hex_mesh_free(m);
	return NULL;
}

/* Data arrays to sections. */
static int attach_arrays(struct hexfmt_lex *l, struct hex_mesh *m, struct arrays *as, const int32_t *hexof,
                         size_t ncells)
{
	char name[300];
	for (size_t i = 0; i < as->n; i++) {
		struct array *a = &as->a[i];
		size_t want = a->point ? m->nnodes : ncells;
		if (a->n != want)
			return hexfmt_fail(l, "%s data array '%s' has %zu tuples, expected %zu", a->point ? "point" : "cell",
			                   a->name, a->n, want);
		if (a->point && a->ncomp == 2 && strcmp(a->name, "geometry") == 0 && !hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL)) {
			struct hex_section *g = hex_mesh_add_section(m, HEX_SEC_GEOMETRY, "-", HEX_ATTACH_NODE, HEX_I32, 2, m->nnodes);
			if (!g)
				return hexfmt_nomem(l);
			for (size_t k = 0; k < 2 * m->nnodes; k++) {
				double v = a->v[k];
				if (v != floor(v) || v < (k % 2 ? 0 : 0) || v > (k % 2 ? 2147483647.0 : 3))
					return hexfmt_fail(l, "array 'geometry' value %g is not a dimension 0..3 / entity id", v);
				g->i32[k] = (int32_t)v;
			}
			continue;
		}
		if (a->ncomp == 1 && strncmp(a->name, "set:", 4) == 0 && a->name[4]) {
			int attach = a->point ? HEX_ATTACH_NODEID : HEX_ATTACH_HEXID;
			size_t cnt = 0;
			for (size_t k = 0; k < a->n; k++)
				cnt += a->v[k] != 0 && (a->point || hexof[k] >= 0);
			hexfmt_unique_name(m, HEX_SEC_SET, a->name + 4, name, sizeof name);
			struct hex_section *s = hex_mesh_add_section(m, HEX_SEC_SET, name, attach, HEX_I32, 1, cnt);
			if (!s)
				return hexfmt_nomem(l);
			cnt = 0;
			for (size_t k = 0; k < a->n; k++)
				if (a->v[k] != 0 && (a->point || hexof[k] >= 0))
					s->i32[cnt++] = a->point ? (int32_t)k : hexof[k];
			continue;
		}
		hexfmt_unique_name(m, HEX_SEC_FIELD, a->name, name, sizeof name);
		size_t count = a->point ? m->nnodes : m->nhexes, per = (size_t)a->ncomp;
		struct hex_section *s =
			hex_mesh_add_section(m, HEX_SEC_FIELD, name, a->point ? HEX_ATTACH_NODE : HEX_ATTACH_HEX, HEX_F64, a->ncomp, count);
		if (!s)
			return hexfmt_nomem(l);
		if (a->point)
			memcpy(s->f64, a->v, count * per * sizeof *s->f64);
		else
			for (size_t k = 0; k < a->n; k++)
				if (hexof[k] >= 0)
					memcpy(s->f64 + (size_t)hexof[k] * per, a->v + k * per, per * sizeof *s->f64);
	}
	return 0;
}

/* ---------------------------------------------------------------- legacy reader */

/* VTK compares keywords and type names case-insensitively ("POINTS n FLOAT" reads). */
static int eq(const char *a, const char *b)
{
	for (; *a && *b; a++, b++) {
		int x = *a >= 'A' && *a <= 'Z' ? *a + 32 : *a, y = *b >= 'A' && *b <= 'Z' ? *b + 32 : *b;
		if (x != y)
			return 0;
	}
	return *a == *b;
}

/* What the reader skips (the native format cannot hold it), named in one warning at the end. */
struct skipped {
	char list[400];
	int n;
};

static void skip_note(struct skipped *k, const char *kind, const char *name)
{
	size_t len = strlen(k->list);
	if (len + 4 >= sizeof k->list)
		return;
	snprintf(k->list + len, sizeof k->list - len, "%s%s%s%.60s%s", k->n ? ", " : "", kind, name ? " '" : "",
	         name ? name : "", name ? "'" : "");
	k->n++;
}

enum { T_F32, T_F64, T_I8, T_U8, T_I16, T_U16, T_I32, T_U32, T_I64, T_U64, T_BIT };

static int legacy_type(const char *s)
{
	static const struct {
		const char *name;
		int t;
	} types[] = {{"float", T_F32},         {"double", T_F64},          {"char", T_I8},
	             {"unsigned_char", T_U8},  {"short", T_I16},           {"unsigned_short", T_U16},
	             {"int", T_I32},           {"unsigned_int", T_U32},    {"long", T_I64},
	             {"unsigned_long", T_U64}, {"vtktypeint64", T_I64},    {"vtktypeuint64", T_U64},
	             {"vtkIdType", T_I32},     {"vtktypeint32", T_I32},    {"bit", T_BIT}};
	for (size_t i = 0; i < sizeof types / sizeof *types; i++)
		if (eq(s, types[i].name))
			return types[i].t;
	return -1;
}

static size_t type_size(int t)
{
	static const size_t sz[] = {4, 8, 1, 1, 2, 2, 4, 4, 8, 8, 1};
	return sz[t];
}

static uint64_t load_be(const unsigned char *p, size_t n)
{
	uint64_t v = 0;
	for (size_t i = 0; i < n; i++)
		v = v << 8 | p[i];
	return v;
}

static double decode(const unsigned char *p, int t, int big)
{
	size_t n = type_size(t);
	unsigned char b[8];
	for (size_t i = 0; i < n; i++)
		b[i] = big ? p[i] : p[n - 1 - i];
	uint64_t u = load_be(b, n);
	switch (t) {
	case T_F32: {
		uint32_t w = (uint32_t)u;
		float f;
		memcpy(&f, &w, 4);
		return f;
	}
	case T_F64: {
		double d;
		memcpy(&d, &u, 8);
		return d;
	}
	case T_I8: return (int8_t)u;
	case T_I16: return (int16_t)u;
	case T_I32: return (int32_t)u;
	case T_I64: return (double)(long long)u;
	default: return (double)u;
	}
}

/* n values of type t into d (doubles) or i (integers), whichever is non-NULL. */
static int read_values(struct hexfmt_lex *l, int binary, int t, size_t n, double *d, long long *iv, const char *what)
{
	if (t == T_BIT)
		return hexfmt_fail(l, "bit arrays are not supported (%s)", what);
	if (!binary) {
		if (d || t == T_F32 || t == T_F64) {
			double *dst = d ? d : (double *)(void *)iv; /* same size: convert in place below */
			if (hexfmt_f64s(l, dst, n, what))
				return -1;
			if (t == T_F32) /* VTK reads float arrays as float32: keep the values it computes on */
				for (size_t k = 0; k < n; k++)
					dst[k] = (float)dst[k];
			if (!d)
				for (size_t k = 0; k < n; k++) {
					double v = dst[k];
					if (v != floor(v) || fabs(v) > 9e15)
						return hexfmt_fail(l, "expected a whole number in %s, found %g", what, v);
					iv[k] = (long long)v;
				}
			return 0;
		}
		return hexfmt_i64s(l, iv, n, what);
	}
	size_t sz = type_size(t);
	unsigned char chunk[8192];
	size_t per = sizeof chunk / sz;
	for (size_t k = 0; k < n; k += per) {
		size_t c = n - k < per ? n - k : per;
		if (hexfmt_bytes(l, chunk, c * sz) != c * sz)
			return hexfmt_fail(l, "binary %s truncated (expected %zu values)", what, n);
		for (size_t j = 0; j < c; j++) {
			double v = decode(chunk + j * sz, t, 1);
			if (d)
				d[k + j] = v;
			else
				iv[k + j] = (long long)v;
		}
	}
	return 0;
}

/* Read and drop n values of type t (arrays the native format cannot hold). */
static int discard_values(struct hexfmt_lex *l, int binary, int t, size_t n, const char *what)
{
	double chunk[4096];
	for (size_t k = 0; k < n; k += 4096) {
		size_t c = n - k < 4096 ? n - k : 4096;
		if (read_values(l, binary, t, c, chunk, NULL, what))
			return -1;
	}
	return 0;
}

static int is_string_type(const char *type) { return eq(type, "string") || eq(type, "utf8_string"); }

/* n strings: one %-encoded string a line in ASCII; in binary a length (its top two bits say
 * whether 1, 2, 4 or 8 bytes hold it) then the bytes, as vtkDataWriter writes them. */
static int discard_strings(struct hexfmt_lex *l, int binary, size_t n, const char *what)
{
	for (size_t k = 0; k < n; k++) {
		if (!binary) {
			if (!hexfmt_line(l, NULL))
				return hexfmt_fail(l, "string array '%s' truncated (expected %zu strings)", what, n);
			continue;
		}
		unsigned char b[8], junk[4096];
		if (hexfmt_bytes(l, b, 1) != 1)
			return hexfmt_fail(l, "string array '%s' truncated (expected %zu strings)", what, n);
		int top = b[0] >> 6;
		size_t extra = top == 3 ? 0 : top == 2 ? 1 : top == 1 ? 3 : 7;
		uint64_t len = b[0] & 0x3f;
		if (extra && hexfmt_bytes(l, b + 1, extra) != extra)
			return hexfmt_fail(l, "string array '%s' truncated (expected %zu strings)", what, n);
		for (size_t i = 1; i <= extra; i++)
			len = len << 8 | b[i];
		while (len) {
			size_t c = len < sizeof junk ? (size_t)len : sizeof junk;
			if (hexfmt_bytes(l, junk, c) != c)
				return hexfmt_fail(l, "string array '%s' truncated (expected %zu strings)", what, n);
			len -= c;
		}
	}
	return 0;
}

static int expect_word(struct hexfmt_lex *l, char *w, size_t cap, const char *what)
{
	if (hexfmt_word(l, w, cap))
		return l->err->status ? -1 : hexfmt_fail(l, "expected %s, found the end of the input", what);
	return 0;
}

static int read_count(struct hexfmt_lex *l, size_t *n, const char *what)
{
	long long v;
	if (hexfmt_i64(l, &v, what))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "bad %s %lld", what, v);
	*n = (size_t)v;
	return 0;
}

/* Bytes the smallest value of type t takes: its size in binary, a digit and a separator in ASCII. */
static size_t min_bytes(int binary, int t) { return binary ? type_size(t) : 2; }

/* One attribute (SCALARS, VECTORS, NORMALS, TENSORS, TEXTURE_COORDINATES, GLOBAL_IDS,
 * PEDIGREE_IDS) into as; string attributes are skipped and noted. */
static int read_attribute(struct hexfmt_lex *l, int binary, const char *kind, int point, size_t ntuples,
                          struct arrays *as, struct skipped *sk)
{
	char name[256], type[64];
	int ncomp = 1;
	if (expect_word(l, name, sizeof name, "an array name"))
		return -1;
	if (eq(kind, "TEXTURE_COORDINATES")) {
		long long k;
		if (hexfmt_i64(l, &k, "a dimension"))
			return -1;
		if (k < 1 || k > 3)
			return hexfmt_fail(l, "TEXTURE_COORDINATES %s: dimension %lld (want 1..3)", name, k);
		ncomp = (int)k;
	}
	if (expect_word(l, type, sizeof type, "a data type"))
		return -1;
	if (eq(kind, "SCALARS")) {
		int c = hexfmt_skip_blank(l);
		if (c >= '1' && c <= '9') {
			long long k;
			if (hexfmt_i64(l, &k, "a component count"))
				return -1;
			if (k < 1 || k > 4)
				return hexfmt_fail(l, "SCALARS %s: %lld components (want 1..4)", name, k);
			ncomp = (int)k;
		}
		hexfmt_line(l, NULL);
		/* An optional LOOKUP_TABLE line naming the table (the values are the scalars). */
		if (hexfmt_skip(l) >= 0 && hexfmt_avail(l, 12) >= 12) {
			char kw[13];
			memcpy(kw, l->buf + l->pos, 12), kw[12] = 0;
			if (eq(kw, "LOOKUP_TABLE"))
				hexfmt_line(l, NULL);
		}
	} else {
		if (eq(kind, "TENSORS") || eq(kind, "TENSORS6"))
			ncomp = eq(kind, "TENSORS") ? 9 : 6;
		else if (eq(kind, "VECTORS") || eq(kind, "NORMALS"))
			ncomp = 3;
		hexfmt_line(l, NULL);
	}
	if (is_string_type(type)) {
		skip_note(sk, "string array", name);
		return discard_strings(l, binary, ntuples * (size_t)ncomp, name);
	}
	int t = legacy_type(type);
	if (t < 0)
		return hexfmt_fail(l, "unknown data type '%s'", type);
	if (hexfmt_claim(l, ntuples * (size_t)ncomp, min_bytes(binary, t), "array values"))
		return -1;
	struct array *a = arrays_add(as);
	if (!a || !(a->v = malloc((ntuples * (size_t)ncomp + 1) * sizeof *a->v)))
		return hexfmt_nomem(l);
	snprintf(a->name, sizeof a->name, "%s", name);
	a->ncomp = ncomp, a->n = ntuples, a->point = point, a->integer = t != T_F32 && t != T_F64;
	return read_values(l, binary, t, ntuples * (size_t)ncomp, a->v, NULL, name);
}

static int read_field(struct hexfmt_lex *l, int binary, int point, size_t want, struct arrays *as, int keep,
                      struct skipped *sk)
{
	char name[256], type[64];
	size_t narrays = 0;
	if (expect_word(l, name, sizeof name, "a field name") || read_count(l, &narrays, "array count"))
		return -1;
	hexfmt_line(l, NULL);
	for (size_t i = 0; i < narrays; i++) {
		size_t ncomp = 0, ntup = 0;
		if (expect_word(l, name, sizeof name, "an array name") || read_count(l, &ncomp, "component count") ||
		    read_count(l, &ntup, "tuple count") || expect_word(l, type, sizeof type, "a data type"))
			return -1;
		hexfmt_line(l, NULL);
		if (ncomp < 1 || ncomp > 64)
			return hexfmt_fail(l, "field array %s: %zu components (want 1..64)", name, ncomp);
		if (is_string_type(type)) {
			skip_note(sk, "string array", name);
			if (discard_strings(l, binary, ntup * ncomp, name))
				return -1;
			continue;
		}
		int t = legacy_type(type);
		if (t < 0)
			return hexfmt_fail(l, "unknown data type '%s'", type);
		if (keep && ntup != want)
			return hexfmt_fail(l, "field array %s has %zu tuples, expected %zu", name, ntup, want);
		if (!keep) {
			skip_note(sk, "dataset field array", name);
			if (discard_values(l, binary, t, ntup * ncomp, name))
				return -1;
			continue;
		}
		if (hexfmt_claim(l, ntup * ncomp, min_bytes(binary, t), "array values"))
			return -1;
		struct array *a = arrays_add(as);
		if (!a || !(a->v = malloc((ntup * ncomp + 1) * sizeof *a->v)))
			return hexfmt_nomem(l);
		snprintf(a->name, sizeof a->name, "%s", name);
		a->ncomp = (int)ncomp, a->n = ntup, a->point = point, a->integer = t != T_F32 && t != T_F64;
			if (read_values(l, binary, t, ntup * ncomp, a->v, NULL, name))
			return -1;
	}
	return 0;
}

struct hex_mesh *hexfmt_read_vtk(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct hex_mesh *m = NULL;
	double *xyz = NULL;
	long long *conn = NULL, *off = NULL, *types = NULL;
	int32_t *hexof = NULL;
	struct arrays as = {0};
	struct skipped sk = {"", 0};
	size_t np = 0, nc = 0, nconn = 0, ntypes = 0;
	int have_points = 0, have_cells = 0, have_types = 0;
	long cells_line = 0;
	char *s = hexfmt_line(l, NULL);
	int major = 0, minor = 0;
	if (!s || sscanf(s, "# vtk DataFile Version %d.%d", &major, &minor) != 2) {
		hexfmt_fail(l, "not a VTK legacy file");
		return NULL;
	}
	hexfmt_line(l, NULL); /* title */
	char w[256];
	if (expect_word(l, w, sizeof w, "ASCII or BINARY"))
		return NULL;
	int binary;
	if (eq(w, "ASCII"))
		binary = 0;
	else if (eq(w, "BINARY"))
		binary = 1;
	else {
		hexfmt_fail(l, "expected ASCII or BINARY, found '%.40s'", w);
		return NULL;
	}
	if (expect_word(l, w, sizeof w, "DATASET") || !eq(w, "DATASET")) {
		if (!l->err->status || l->err->status == HEX_OK)
			hexfmt_fail(l, "expected DATASET UNSTRUCTURED_GRID");
		return NULL;
	}
	if (expect_word(l, w, sizeof w, "a dataset type"))
		return NULL;
	if (!eq(w, "UNSTRUCTURED_GRID")) {
		hexfmt_fail(l, "dataset %s is not supported (want UNSTRUCTURED_GRID)", w);
		return NULL;
	}
	int point = -1; /* attribute context: 1 point data, 0 cell data */
	size_t want = 0;
	while (hexfmt_word(l, w, sizeof w) == 0) {
		if (eq(w, "POINTS")) {
			char type[64];
			if (read_count(l, &np, "point count") || expect_word(l, type, sizeof type, "a data type"))
				goto fail;
			hexfmt_line(l, NULL);
			int t = legacy_type(type);
			if (t < 0) {
				hexfmt_fail(l, "unknown point type '%s'", type);
				goto fail;
			}
			if (hexfmt_claim(l, np, 3 * min_bytes(binary, t), "points"))
				goto fail;
			free(xyz); /* a repeated POINTS replaces the first (it leaked before) */
			if (!(xyz = malloc((3 * np + 1) * sizeof *xyz))) {
				hexfmt_nomem(l);
				goto fail;
			}
			if (read_values(l, binary, t, 3 * np, xyz, NULL, "point coordinates"))
				goto fail;
			for (size_t i = 0; i < 3 * np; i++)
				if (!isfinite(xyz[i])) {
					hexfmt_fail(l, "point %zu has a non-finite coordinate", i / 3);
					goto fail;
				}
			have_points = 1;
		} else if (eq(w, "CELLS")) {
			size_t a = 0, b = 0;
			cells_line = l->line;
			if (read_count(l, &a, "cell count") || read_count(l, &b, "cell list size"))
				goto fail;
			hexfmt_line(l, NULL);
			if (major >= 5) {
				/* CELLS noffsets nconn, then OFFSETS type and CONNECTIVITY type arrays. */
				char type[64];
				nc = a ? a - 1 : 0, nconn = b;
				if (hexfmt_claim(l, a + b, binary ? 4 : 2, "cell offsets and connectivity entries"))
					goto fail;
				free(off), free(conn), conn = NULL; /* a repeated CELLS replaces the first */
				if (!(off = malloc((nc + 1) * sizeof *off)) || !(conn = malloc((nconn + 1) * sizeof *conn))) {
					hexfmt_nomem(l);
					goto fail;
				}
				if (expect_word(l, w, sizeof w, "OFFSETS") || !eq(w, "OFFSETS") ||
				    expect_word(l, type, sizeof type, "a data type")) {
					if (!l->err->status)
						hexfmt_fail(l, "expected OFFSETS");
					goto fail;
				}
				hexfmt_line(l, NULL);
				int t = legacy_type(type);
				if (t < 0 || read_values(l, binary, t, a, NULL, off, "cell offsets"))
					goto fail;
				if (expect_word(l, w, sizeof w, "CONNECTIVITY") || !eq(w, "CONNECTIVITY") ||
				    expect_word(l, type, sizeof type, "a data type")) {
					if (!l->err->status)
						hexfmt_fail(l, "expected CONNECTIVITY");
					goto fail;
				}
				hexfmt_line(l, NULL);
				t = legacy_type(type);
				if (t < 0 || read_values(l, binary, t, nconn, NULL, conn, "cell connectivity"))
					goto fail;
				if (a == 0)
					off[0] = 0;
			} else {
				/* n records "k id ... id" in b integers. */
				nc = a;
				if (hexfmt_claim(l, b, binary ? 4 : 2, "cell list integers") ||
				    hexfmt_claim(l, a, binary ? 8 : 4, "cells"))
					goto fail;
				free(off), free(conn), conn = NULL;
				if (!(off = malloc((nc + 1) * sizeof *off)) || !(conn = malloc((b + 1) * sizeof *conn))) {
					hexfmt_nomem(l);
					goto fail;
				}
				if (read_values(l, binary, T_I32, b, NULL, conn, "cell list"))
					goto fail;
				/* Compact in place: drop the counts. */
				size_t r = 0, o = 0;
				for (size_t j = 0; j < nc; j++) {
					if (r >= b || conn[r] < 0 || conn[r] > 1000 || r + 1 + (size_t)conn[r] > b) {
						hexfmt_fail(l, "CELLS: cell %zu overruns the declared list size %zu", j + 1, b);
						goto fail;
					}
					size_t k = (size_t)conn[r++];
					off[j] = (long long)o;
					memmove(conn + o, conn + r, k * sizeof *conn);
					o += k, r += k;
				}
				if (r != b) {
					hexfmt_fail(l, "CELLS: the list has %zu integers, the cells use %zu", b, r);
					goto fail;
				}
				off[nc] = (long long)o;
				nconn = o;
			}
			have_cells = 1;
		} else if (eq(w, "CELL_TYPES")) {
			if (read_count(l, &ntypes, "cell count") || hexfmt_claim(l, ntypes, binary ? 4 : 2, "cell types"))
				goto fail;
			hexfmt_line(l, NULL);
			free(types);
			if (!(types = malloc((ntypes + 1) * sizeof *types)) ||
			    read_values(l, binary, T_I32, ntypes, NULL, types, "cell types")) {
				if (!types)
					hexfmt_nomem(l);
				goto fail;
			}
			have_types = 1;
		} else if (eq(w, "POINT_DATA") || eq(w, "CELL_DATA")) {
			point = w[0] == 'P' || w[0] == 'p';
			if (read_count(l, &want, "tuple count"))
				goto fail;
			if (want != (point ? np : nc)) {
				hexfmt_fail(l, "%s %zu does not match the %zu %s", w, want, point ? np : nc, point ? "points" : "cells");
				goto fail;
			}
			hexfmt_line(l, NULL);
		} else if (eq(w, "SCALARS") || eq(w, "VECTORS") || eq(w, "NORMALS") || eq(w, "TENSORS") ||
		           eq(w, "TENSORS6") || eq(w, "TEXTURE_COORDINATES") || eq(w, "GLOBAL_IDS") ||
		           eq(w, "PEDIGREE_IDS")) {
			if (point < 0) {
				hexfmt_fail(l, "%s outside POINT_DATA or CELL_DATA", w);
				goto fail;
			}
			if (read_attribute(l, binary, w, point, want, &as, &sk))
				goto fail;
		} else if (eq(w, "FIELD")) {
			if (read_field(l, binary, point, want, &as, point >= 0, &sk))
				goto fail;
		} else if (eq(w, "METADATA")) {
			/* Information keys and component names: skip to the blank line that ends the block. */
			skip_note(&sk, "METADATA", NULL);
			hexfmt_line(l, NULL); /* the rest of the METADATA line */
			for (;;) {
				size_t len;
				char *t = hexfmt_line(l, &len);
				if (!t || (len == 0 && l->line > 1))
					break;
			}
		} else if (eq(w, "LOOKUP_TABLE") || eq(w, "COLOR_SCALARS")) {
			/* COLOR_SCALARS name m: n*m colours; LOOKUP_TABLE name size: size RGBA entries.
			 * Floats in 0..1 in ASCII, unsigned chars in binary. */
			char name[256];
			size_t k = 0;
			int lut = w[0] == 'L' || w[0] == 'l';
			if (point < 0 && !lut) {
				hexfmt_fail(l, "%s outside POINT_DATA or CELL_DATA", w);
				goto fail;
			}
			if (expect_word(l, name, sizeof name, "an array name") ||
			    read_count(l, &k, lut ? "table size" : "component count"))
				goto fail;
			hexfmt_line(l, NULL);
			skip_note(&sk, lut ? "LOOKUP_TABLE" : "COLOR_SCALARS", name);
			size_t n = lut ? 4 * k : want * k;
			if (hexfmt_claim(l, n, binary ? 1 : 2, "colour values") ||
			    discard_values(l, binary, binary ? T_U8 : T_F32, n, name))
				goto fail;
		} else {
			hexfmt_fail(l, "unexpected keyword '%.40s'", w);
			goto fail;
		}
	}
	if (l->err->status)
		goto fail;
	if (!have_points || !have_cells || !have_types) {
		hexfmt_fail(l, "truncated: missing %s", !have_points ? "POINTS" : !have_cells ? "CELLS" : "CELL_TYPES");
		goto fail;
	}
	if (ntypes != nc) {
		hexfmt_fail(l, "CELL_TYPES has %zu entries for %zu cells", ntypes, nc);
		goto fail;
	}
	if (!(m = build_mesh(l, x, &xyz, np, conn, nconn, off, types, nc, &hexof, cells_line)))
		goto fail;
	if (attach_arrays(l, m, &as, hexof, nc))
		goto fail;
	if (sk.n)
		hexfmt_warn(l, "skipped what the native format cannot hold: %s", sk.list);

	free(xyz), free(conn), free(off), free(types), free(hexof);
	arrays_free(&as);
	return m;
fail:
	hex_mesh_free(m);
	free(xyz), free(conn), free(off), free(types), free(hexof);
	arrays_free(&as);
	return NULL;
}

/* ---------------------------------------------------------------- what the writers carry */

/* Point and cell arrays of m in writing order; the rest is announced as lost. */
struct outarray {
	const struct hex_section *s;
	int point;
	int kind; /* 0 field, 1 set, 2 geometry */
};

static size_t plan_arrays(const struct hex_mesh *m, struct outarray *out, struct hexfmt_loss *loss)
{
	size_t n = 0;
	for (size_t i = 0; i < m->nsections; i++) {
		const struct hex_section *s = &m->sections[i];
		char what[300];
		if (hexfmt_is_geometry(s) && s->count == m->nnodes)
			out[n++] = (struct outarray){s, 1, 2};
		else if (hexfmt_is_set(s, HEX_ATTACH_NODEID) || hexfmt_is_set(s, HEX_ATTACH_HEXID))
			out[n++] = (struct outarray){s, s->attach == HEX_ATTACH_NODEID, 1};
		else if (hexfmt_is_field(s, HEX_ATTACH_NODE) || hexfmt_is_field(s, HEX_ATTACH_HEX))
			out[n++] = (struct outarray){s, s->attach == HEX_ATTACH_NODE, 0};
		else {
			snprintf(what, sizeof what, "%s%s%s", s->keyword, strcmp(s->name, "-") ? " " : "",
			         strcmp(s->name, "-") ? s->name : "");
			hexfmt_lose(loss, what);
		}
	}
	return n;
}

/* Value k of array a for entity e (set membership computed from a mask). */
static double array_value(const struct outarray *a, const uint8_t *mask, size_t e, int c)
{
	if (a->kind == 1)
		return mask[e];
	if (a->kind == 2)
		return a->s->i32[2 * e + (size_t)c];
	return a->s->f64[e * (size_t)a->s->ncomp + (size_t)c];
}

static uint8_t *set_mask(const struct hex_section *s, size_t n)
{
	uint8_t *mask = calloc(n + 1, 1);
	if (mask)
		for (size_t i = 0; i < s->count; i++)
			if (s->i32[i] >= 0 && (size_t)s->i32[i] < n)
				mask[s->i32[i]] = 1;
	return mask;
}

static void array_name(const struct outarray *a, char *buf, size_t n)
{
	if (a->kind == 1)
		snprintf(buf, n, "set:%s", a->s->name);
	else if (a->kind == 2)
		snprintf(buf, n, "geometry");
	else
		snprintf(buf, n, "%s", a->s->name);
}

static int array_ncomp(const struct outarray *a) { return a->kind == 1 ? 1 : a->kind == 2 ? 2 : a->s->ncomp; }

/* ---------------------------------------------------------------- legacy writer */

static void put_be(struct hexfmt_out *o, uint64_t v, size_t n)
{
	unsigned char b[8];
	for (size_t i = 0; i < n; i++)
		b[i] = (unsigned char)(v >> (8 * (n - 1 - i)));
	hexfmt_out_bytes(o, b, n);
}

static void put_f64(struct hexfmt_out *o, int binary, double v)
{
	if (binary) {
		uint64_t u;
		memcpy(&u, &v, 8);
		put_be(o, u, 8);
	} else
		hexfmt_out_f64(o, v);
}

static void put_i32(struct hexfmt_out *o, int binary, long long v)
{
	if (binary)
		put_be(o, (uint32_t)(int32_t)v, 4);
	else
		hexfmt_out_i64(o, v);
}

int hexfmt_write_vtk(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "VTK", "", 0};
	struct outarray *arr = malloc((m->nsections + 1) * sizeof *arr);
	if (!arr)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	size_t na = plan_arrays(m, arr, &loss);
	int rc = hexfmt_loss_finish(&loss, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(arr);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	int bin = opts->binary;
	hexfmt_out_printf(&o, "# vtk DataFile Version 3.0\nhexkit %s\n%s\nDATASET UNSTRUCTURED_GRID\nPOINTS %zu double\n",
	                  HEX_VERSION, bin ? "BINARY" : "ASCII", m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		for (int c = 0; c < 3; c++) {
			put_f64(&o, bin, m->xyz[3 * i + (size_t)c]);
			if (!bin)
				hexfmt_out_char(&o, c == 2 ? '\n' : ' ');
		}
	hexfmt_out_printf(&o, "%sCELLS %zu %zu\n", bin ? "\n" : "", m->nhexes, 9 * m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++) {
		put_i32(&o, bin, 8);
		for (int k = 0; k < 8; k++) {
			if (!bin)
				hexfmt_out_char(&o, ' ');
			put_i32(&o, bin, m->hex[8 * h + (size_t)k]);
		}
		if (!bin)
			hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_printf(&o, "%sCELL_TYPES %zu\n", bin ? "\n" : "", m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++) {
		put_i32(&o, bin, 12);
		if (!bin)
			hexfmt_out_char(&o, '\n');
	}
	if (bin)
		hexfmt_out_char(&o, '\n');
	for (int pass = 1; pass >= 0; pass--) {
		int started = 0;
		for (size_t i = 0; i < na; i++) {
			const struct outarray *a = &arr[i];
			if (a->point != pass)
				continue;
			size_t n = pass ? m->nnodes : m->nhexes;
			if (!started)
				hexfmt_out_printf(&o, "%s %zu\n", pass ? "POINT_DATA" : "CELL_DATA", n);
			started = 1;
			char name[300];
			array_name(a, name, sizeof name);
			int nc = array_ncomp(a), integer = a->kind != 0;
			if (nc <= 4)
				hexfmt_out_printf(&o, "SCALARS %s %s %d\nLOOKUP_TABLE default\n", name, integer ? "int" : "double", nc);
			else
				hexfmt_out_printf(&o, "FIELD FieldData 1\n%s %d %zu double\n", name, nc, n);
			uint8_t *mask = a->kind == 1 ? set_mask(a->s, n) : NULL;
			if (a->kind == 1 && !mask) {
				free(arr);
				hexfmt_out_close(&o, err);
				return hex_err_set(err, HEX_ENOMEM, "out of memory");
			}
			for (size_t e = 0; e < n; e++) {
				for (int c = 0; c < nc; c++) {
					double v = array_value(a, mask, e, c);
					if (integer)
						put_i32(&o, bin, (long long)v);
					else
						put_f64(&o, bin, v);
					if (!bin)
						hexfmt_out_char(&o, c == nc - 1 ? '\n' : ' ');
				}
			}
			if (bin)
				hexfmt_out_char(&o, '\n');
			free(mask);
		}
	}
	free(arr);
	return hexfmt_out_close(&o, err);
}

/* ---------------------------------------------------------------- VTU writer */

static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/* Base64 of p[0..n) as one padded stream. */
static void put_base64(struct hexfmt_out *o, const unsigned char *p, size_t n)
{
	char q[4096];
	size_t k = 0;
	for (size_t i = 0; i < n; i += 3) {
		uint32_t v = (uint32_t)p[i] << 16 | (i + 1 < n ? (uint32_t)p[i + 1] << 8 : 0) | (i + 2 < n ? p[i + 2] : 0);
		q[k] = b64[v >> 18 & 63], q[k + 1] = b64[v >> 12 & 63];
		q[k + 2] = i + 1 < n ? b64[v >> 6 & 63] : '=';
		q[k + 3] = i + 2 < n ? b64[v & 63] : '=';
		if ((k += 4) == sizeof q)
			hexfmt_out_bytes(o, q, k), k = 0;
	}
	hexfmt_out_bytes(o, q, k);
}

static void put_le64(unsigned char *p, uint64_t v)
{
	for (int i = 0; i < 8; i++)
		p[i] = (unsigned char)(v >> (8 * i));
}

/* VTK's block size for compressed arrays (vtkDataCompressor's default). */
#define VTU_BLOCK 32768

/* Blocks compressed on all cores: block b is chunk b of a hexi_parallel_for over
 * nb * HEXI_CHUNK items, into its own slot, so the output does not depend on the threads. */
struct zjob {
	const unsigned char *p;
	size_t n, bound;
	int compress;
	unsigned char *z;
	size_t *zs;
};

static void compress_block(void *ctx, size_t begin, size_t end, size_t b)
{
	(void)begin, (void)end;
	const struct zjob *j = ctx;
	size_t k = (b + 1) * VTU_BLOCK <= j->n ? VTU_BLOCK : j->n - b * VTU_BLOCK;
	unsigned char *dst = j->z + b * j->bound;
	j->zs[b] = j->compress == HEX_COMPRESS_LZ4 ? hexz_lz4_compress(j->p + b * VTU_BLOCK, k, dst)
	                                           : hexz_deflate(j->p + b * VTU_BLOCK, k, dst, 6);
}

/* A binary DataArray's content, as VTK's "binary" format wants: uncompressed, one base64
 * stream of a UInt64 byte count and the bytes; compressed, the base64 of the compression
 * header (blocks, block size, last block size, compressed sizes; UInt64 each), then the base64
 * of the compressed blocks, each encoded apart as VTK does.  Level 6 zlib, as zlib's default. */
static void put_binary(struct hexfmt_out *o, int compress, const unsigned char *p, size_t n)
{
	if (compress == HEX_COMPRESS_NONE) {
		unsigned char *blk = malloc(n + 8);
		if (!blk) {
			o->failed = 1;
			return;
		}
		put_le64(blk, n);
		memcpy(blk + 8, p, n);
		put_base64(o, blk, n + 8);
		free(blk);
		return;
	}
	size_t nb = (n + VTU_BLOCK - 1) / VTU_BLOCK;
	struct zjob j = {p, n, compress == HEX_COMPRESS_LZ4 ? hexz_lz4_bound(VTU_BLOCK) : hexz_deflate_bound(VTU_BLOCK),
	                 compress, NULL, NULL};
	unsigned char *hdr = malloc(8 * (nb + 3));
	j.z = malloc(nb * j.bound + 1), j.zs = malloc((nb + 1) * sizeof *j.zs);
	if (!hdr || !j.z || !j.zs) {
		free(hdr), free(j.z), free(j.zs);
		o->failed = 1;
		return;
	}
	hexi_parallel_for(nb * (size_t)HEXI_CHUNK, compress_block, &j);
	put_le64(hdr, nb), put_le64(hdr + 8, VTU_BLOCK), put_le64(hdr + 16, n % VTU_BLOCK);
	size_t at = 0;
	for (size_t b = 0; b < nb; b++) {
		if (!j.zs[b]) {
			o->failed = 1;
			break;
		}
		put_le64(hdr + 8 * (3 + b), j.zs[b]);
		memmove(j.z + at, j.z + b * j.bound, j.zs[b]);
		at += j.zs[b];
	}
	put_base64(o, hdr, 8 * (nb + 3));
	put_base64(o, j.z, at);
	free(hdr), free(j.z), free(j.zs);
}

static void put_xml_name(struct hexfmt_out *o, const char *s)
{
	for (; *s; s++) {
		if (*s == '&')
			hexfmt_out_str(o, "&amp;");
		else if (*s == '<')
			hexfmt_out_str(o, "&lt;");
		else if (*s == '>')
			hexfmt_out_str(o, "&gt;");
		else if (*s == '"')
			hexfmt_out_str(o, "&quot;");
		else
			hexfmt_out_char(o, *s);
	}
}

/* One DataArray of n values produced by get(ctx, i); little-endian binary when bin. */
struct vtu_src {
	const struct hex_mesh *m;
	const struct outarray *a;
	const uint8_t *mask;
	int what; /* 0 points, 1 connectivity, 2 offsets, 3 types, 4 array */
};

static double vtu_get(const struct vtu_src *s, size_t i)
{
	switch (s->what) {
	case 0: return s->m->xyz[i];
	case 1: return s->m->hex[i];
	case 2: return (double)(8 * (i + 1));
	case 3: return 12;
	}
	int nc = array_ncomp(s->a);
	return array_value(s->a, s->mask, i / (size_t)nc, (int)(i % (size_t)nc));
}

static void put_dataarray(struct hexfmt_out *o, int bin, int compress, const char *type, const char *name, int ncomp,
                          size_t n, const struct vtu_src *src)
{
	hexfmt_out_printf(o, "        <DataArray type=\"%s\"", type);
	if (name) {
		hexfmt_out_str(o, " Name=\"");
		put_xml_name(o, name);
		hexfmt_out_char(o, '"');
	}
	if (ncomp > 1)
		hexfmt_out_printf(o, " NumberOfComponents=\"%d\"", ncomp);
	hexfmt_out_printf(o, " format=\"%s\">\n", bin ? "binary" : "ascii");
	int size = strcmp(type, "Float64") == 0 || strcmp(type, "Int64") == 0 ? 8 : strcmp(type, "Int32") == 0 ? 4 : 1;
	int isf = type[0] == 'F';
	if (bin) {
		unsigned char *buf = malloc(n * (size_t)size + 1);
		if (!buf) {
			o->failed = 1;
			return;
		}
		for (size_t i = 0; i < n; i++) {
			double v = vtu_get(src, i);
			uint64_t u;
			if (isf)
				memcpy(&u, &v, 8);
			else
				u = (uint64_t)(long long)v;
			for (int b = 0; b < size; b++)
				buf[i * (size_t)size + (size_t)b] = (unsigned char)(u >> (8 * b));
		}
		hexfmt_out_str(o, "          ");
		put_binary(o, compress, buf, n * (size_t)size);
		hexfmt_out_char(o, '\n');
		free(buf);
	} else {
		size_t per = src->what == 1 ? 8 : ncomp > 1 ? (size_t)ncomp : 1;
		for (size_t i = 0; i < n; i++) {
			double v = vtu_get(src, i);
			if (i % per == 0)
				hexfmt_out_str(o, "          ");
			if (isf)
				hexfmt_out_f64(o, v);
			else
				hexfmt_out_i64(o, (long long)v);
			hexfmt_out_char(o, i % per == per - 1 ? '\n' : ' ');
		}
	}
	hexfmt_out_str(o, "        </DataArray>\n");
}

int hexfmt_write_vtu(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "VTU", "", 0};
	struct outarray *arr = malloc((m->nsections + 1) * sizeof *arr);
	if (!arr)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	size_t na = plan_arrays(m, arr, &loss);
	int rc = hexfmt_loss_finish(&loss, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(arr);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	int comp = opts->compress, bin = opts->binary || comp != HEX_COMPRESS_NONE;
	hexfmt_out_printf(&o, "<?xml version=\"1.0\"?>\n<!-- hexkit %s -->\n"
	                      "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\"%s>\n"
	                      "  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"%zu\" NumberOfCells=\"%zu\">\n",
	                  HEX_VERSION,
	                  comp == HEX_COMPRESS_ZLIB  ? " compressor=\"vtkZLibDataCompressor\""
	                  : comp == HEX_COMPRESS_LZ4 ? " compressor=\"vtkLZ4DataCompressor\""
	                                             : "",
	                  m->nnodes, m->nhexes);
	for (int pass = 1; pass >= 0; pass--) {
		hexfmt_out_str(&o, pass ? "      <PointData>\n" : "      <CellData>\n");
		for (size_t i = 0; i < na; i++) {
			if (arr[i].point != pass)
				continue;
			size_t n = pass ? m->nnodes : m->nhexes;
			uint8_t *mask = arr[i].kind == 1 ? set_mask(arr[i].s, n) : NULL;
			char name[300];
			array_name(&arr[i], name, sizeof name);
			struct vtu_src src = {m, &arr[i], mask, 4};
			int nc = array_ncomp(&arr[i]);
			put_dataarray(&o, bin, comp, arr[i].kind ? "Int32" : "Float64", name, nc, n * (size_t)nc, &src);
			free(mask);
		}
		hexfmt_out_str(&o, pass ? "      </PointData>\n" : "      </CellData>\n");
	}
	struct vtu_src src = {m, NULL, NULL, 0};
	hexfmt_out_str(&o, "      <Points>\n");
	put_dataarray(&o, bin, comp, "Float64", "Points", 3, 3 * m->nnodes, &src);
	hexfmt_out_str(&o, "      </Points>\n      <Cells>\n");
	src.what = 1;
	put_dataarray(&o, bin, comp, "Int64", "connectivity", 1, 8 * m->nhexes, &src);
	src.what = 2;
	put_dataarray(&o, bin, comp, "Int64", "offsets", 1, m->nhexes, &src);
	src.what = 3;
	put_dataarray(&o, bin, comp, "UInt8", "types", 1, m->nhexes, &src);
	hexfmt_out_str(&o, "      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
	free(arr);
	return hexfmt_out_close(&o, err);
}

/* ---------------------------------------------------------------- VTU reader */

/* Next tag into buf (without '<' and '>'); comments and declarations skipped; -1 at end. */
static int next_tag(struct hexfmt_lex *l, char *buf, size_t cap)
{
	for (;;) {
		int c;
		while ((c = hexfmt_skip(l)) >= 0 && c != '<')
			l->pos++; /* character data between tags (outside DataArray) is ignored */
		if (c < 0)
			return -1;
		l->pos++;
		size_t n = 0;
		for (;;) {
			if (hexfmt_avail(l, 1) == 0)
				return hexfmt_fail(l, "truncated XML tag");
			char ch = l->buf[l->pos++];
			if (ch == '\n')
				l->line++;
			if (ch == '>')
				break;
			if (n + 1 >= cap)
				return hexfmt_fail(l, "XML tag too long");
			buf[n++] = ch;
		}
		buf[n] = 0;
		if (buf[0] == '?' || buf[0] == '!')
			continue;
		return 0;
	}
}

/* Attribute value of key in a tag, or NULL. */
static const char *attr(const char *tag, const char *key, char *out, size_t cap)
{
	size_t k = strlen(key);
	for (const char *p = tag; (p = strstr(p, key)); p++) {
		if ((p == tag || p[-1] == ' ' || p[-1] == '\t' || p[-1] == '\n' || p[-1] == '\r') && p[k] == '=' &&
		    (p[k + 1] == '"' || p[k + 1] == '\'')) {
			char q = p[k + 1];
			const char *v = p + k + 2, *e = strchr(v, q);
			if (!e)
				return NULL;
			size_t n = (size_t)(e - v) < cap - 1 ? (size_t)(e - v) : cap - 1;
			/* Undo the five XML escapes. */
			size_t j = 0;
			for (size_t i = 0; i < n; i++) {
				static const char *const ent[][2] = {{"&amp;", "&"}, {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&apos;", "'"}};
				int done = 0;
				for (int t = 0; t < 5 && !done; t++)
					if (strncmp(v + i, ent[t][0], strlen(ent[t][0])) == 0) {
						out[j++] = ent[t][1][0];
						i += strlen(ent[t][0]) - 1;
						done = 1;
					}
				if (!done)
					out[j++] = v[i];
			}
			out[j] = 0;
			return out;
		}
	}
	return NULL;
}

static int vtu_type(const char *s)
{
	static const struct {
		const char *name;
		int t;
	} types[] = {{"Float32", T_F32}, {"Float64", T_F64}, {"Int8", T_I8},   {"UInt8", T_U8},
	             {"Int16", T_I16},   {"UInt16", T_U16},  {"Int32", T_I32}, {"UInt32", T_U32},
	             {"Int64", T_I64},   {"UInt64", T_U64}};
	for (size_t i = 0; i < sizeof types / sizeof *types; i++)
		if (strcmp(s, types[i].name) == 0)
			return types[i].t;
	return -1;
}

/* Base64 digit values; 64 '=', 65 white space, -1 anything else. */
static const signed char b64_digit[256] = {
	-1, -1, -1, -1, -1, -1, -1, -1, -1, 65, 65, -1, -1, 65, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	65, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 62, -1, -1, -1, 63,
	52, 53, 54, 55, 56, 57, 58, 59, 60, 61, -1, -1, -1, 64, -1, -1,
	-1, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14,
	15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, -1, -1, -1, -1, -1,
	-1, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40,
	41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
	-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1,
};

/* Base64 decoded one 4-character group at a time, so that separately padded streams (VTK
 * encodes a compression header and its blocks apart) concatenate as they were written.  White
 * space is skipped; out needs n / 4 * 3 + 3 bytes. */
static const char *b64_decode(const char *s, size_t n, unsigned char *out, size_t *len)
{
	int q[4], k = 0;
	size_t o = 0;
	for (size_t i = 0; i < n; i++) {
		int v = b64_digit[(unsigned char)s[i]];
		if (v == 65)
			continue;
		if (v < 0)
			return "bad base64 character";
		q[k++] = v;
		if (k < 4)
			continue;
		k = 0;
		if (q[0] == 64 || q[1] == 64 || (q[2] == 64 && q[3] != 64))
			return "bad base64 padding";
		out[o++] = (unsigned char)(q[0] << 2 | q[1] >> 4);
		if (q[2] != 64)
			out[o++] = (unsigned char)((q[1] & 15) << 4 | q[2] >> 2);
		if (q[3] != 64)
			out[o++] = (unsigned char)((q[2] & 3) << 6 | q[3]);
	}
	if (k) { /* unpadded tail */
		if (k == 1 || q[0] == 64 || q[1] == 64 || (k == 3 && q[2] == 64))
			return "truncated base64";
		out[o++] = (unsigned char)(q[0] << 2 | q[1] >> 4);
		if (k == 3)
			out[o++] = (unsigned char)((q[1] & 15) << 4 | q[2] >> 2);
	}
	*len = o;
	return NULL;
}

/* ---------------------------------------------------------------- VTU binary blocks */

enum { VTU_NONE, VTU_ZLIB, VTU_LZ4, VTU_LZMA, VTU_UNKNOWN };

static int vtu_compressor(const char *s)
{
	return strcmp(s, "vtkZLibDataCompressor") == 0 ? VTU_ZLIB
	       : strcmp(s, "vtkLZ4DataCompressor") == 0 ? VTU_LZ4
	       : strcmp(s, "vtkLZMADataCompressor") == 0 ? VTU_LZMA
	                                                 : VTU_UNKNOWN;
}

static uint64_t load_le(const unsigned char *p, size_t n)
{
	uint64_t v = 0;
	while (n--)
		v = v << 8 | p[n];
	return v;
}

/* The most a block of c compressed bytes can hold: deflate's densest code is a 1-bit length
 * symbol plus a 1-bit distance per 258 bytes (1032:1); LZ4 adds 255 bytes per length byte. */
static uint64_t max_expansion(int comp, uint64_t c)
{
	return comp == VTU_ZLIB ? 1032 * c + 1032 : 256 * c + 64;
}

/* One array's bytes from its stored form p[0..n): a byte count and the data, or VTK's
 * compression header (number of blocks, block size, last block size or 0 when full, then the
 * compressed size of each block) and the blocks.  Every size is checked against n before
 * anything is allocated.  *data points into p or into *owned (the caller frees it). */
static int vtu_payload(struct hexfmt_lex *l, int hs, int comp, const char *compname, const char *name, size_t sz,
                       const unsigned char *p, size_t n, const unsigned char **data, unsigned char **owned,
                       size_t *len)
{
	size_t h = (size_t)hs;
	*owned = NULL;
	if (comp == VTU_NONE) {
		if (n < h)
			return hexfmt_fail(l, "truncated: DataArray %s has no byte-count header", name);
		uint64_t nb = load_le(p, h);
		if (nb > n - h)
			return hexfmt_fail(l, "truncated: header claims %llu values, the input holds at most %zu (DataArray %s)",
			                   (unsigned long long)(nb / sz), (n - h) / sz, name);
		*data = p + h, *len = (size_t)nb;
		return 0;
	}
	if (comp == VTU_LZMA)
		return hexfmt_fail(l, "LZMA-compressed VTU (vtkLZMADataCompressor) is not supported: save it with "
		                      "zlib or LZ4 compression, or none");
	if (comp == VTU_UNKNOWN)
		return hexfmt_fail(l, "VTU compressor '%s' is not supported (zlib and LZ4 are)", compname);
	if (n < 3 * h)
		return hexfmt_fail(l, "truncated: DataArray %s compression header cut short", name);
	uint64_t nblocks = load_le(p, h), bsize = load_le(p + h, h), last = load_le(p + 2 * h, h);
	if (nblocks > (n - 3 * h) / h)
		return hexfmt_fail(l, "truncated: DataArray %s claims %llu compressed blocks in %zu bytes", name,
		                   (unsigned long long)nblocks, n);
	if (last > bsize)
		return hexfmt_fail(l, "DataArray %s: last block size %llu exceeds the block size %llu", name,
		                   (unsigned long long)last, (unsigned long long)bsize);
	const unsigned char *sizes = p + 3 * h, *blk = sizes + nblocks * h;
	size_t avail = n - (size_t)(blk - p);
	uint64_t csum = 0, total = 0;
	for (uint64_t i = 0; i < nblocks; i++) {
		uint64_t c = load_le(sizes + i * h, h), u = i + 1 < nblocks || !last ? bsize : last;
		if (c > avail - csum)
			return hexfmt_fail(l, "truncated: DataArray %s block %llu claims %llu compressed bytes, %llu remain", name,
			                   (unsigned long long)i, (unsigned long long)c, (unsigned long long)(avail - csum));
		if (u > max_expansion(comp, c))
			return hexfmt_fail(l, "truncated: DataArray %s block %llu claims %llu bytes from %llu compressed", name,
			                   (unsigned long long)i, (unsigned long long)u, (unsigned long long)c);
		csum += c, total += u;
	}
	unsigned char *out = malloc(total ? (size_t)total : 1);
	if (!out)
		return hexfmt_nomem(l);
	const unsigned char *src = blk;
	size_t at = 0;
	for (uint64_t i = 0; i < nblocks; i++) {
		size_t c = (size_t)load_le(sizes + i * h, h), u = (size_t)(i + 1 < nblocks || !last ? bsize : last), got = 0;
		const char *why = NULL;
		int rc = comp == VTU_ZLIB ? hexz_inflate(src, c, out + at, u, &got, &why)
		                          : hexz_lz4_decompress(src, c, out + at, u, &got, &why);
		if (rc || got != u) {
			free(out);
			if (rc)
				return hexfmt_fail(l, "DataArray %s block %llu: %s", name, (unsigned long long)i, why);
			return hexfmt_fail(l, "DataArray %s block %llu holds %zu bytes, its header says %zu", name,
			                   (unsigned long long)i, got, u);
		}
		src += c, at += u;
	}
	*data = out, *owned = out, *len = (size_t)total;
	return 0;
}

/* ---------------------------------------------------------------- VTU reader */

/* Where a DataArray goes: the points, one of the three cell arrays, or a point/cell data array. */
enum { DST_POINTS, DST_CONN, DST_OFFSETS, DST_TYPES, DST_ARRAY };

struct vtu_pending { /* an appended array, decoded once the AppendedData section is read */
	int dst;
	size_t idx, want;
	int t;
	uint64_t offset;
	long line;
	char name[256];
};

struct vtu_reader {
	struct hexfmt_lex *l;
	int hs, comp;     /* header integer bytes (4 UInt32, 8 UInt64); VTU_* compressor */
	char compname[128];
	struct arrays as;
	double *xyz, *dconn, *doff, *dtypes;
	size_t np, nc, nconn;
	struct vtu_pending *pend;
	size_t npend, cappend;
	char skipped[700]; /* arrays the native format cannot hold, for one warning */
	int nskipped;
	int seen[DST_ARRAY]; /* Points and Cells arrays met, so a repeated one is refused */
};

static void vtu_skip(struct vtu_reader *r, const char *name, const char *why)
{
	size_t k = strlen(r->skipped);
	if (k + strlen(name) + strlen(why) + 8 < sizeof r->skipped)
		snprintf(r->skipped + k, sizeof r->skipped - k, "%s'%s' (%s)", r->nskipped ? ", " : "", name, why);
	else if (k + 6 < sizeof r->skipped && !strstr(r->skipped, "..."))
		snprintf(r->skipped + k, sizeof r->skipped - k, ", ...");
	r->nskipped++;
}

static double **vtu_slot(struct vtu_reader *r, int dst, size_t idx)
{
	switch (dst) {
	case DST_POINTS: return &r->xyz;
	case DST_CONN: return &r->dconn;
	case DST_OFFSETS: return &r->doff;
	case DST_TYPES: return &r->dtypes;
	}
	return &r->as.a[idx].v;
}

/* Values of type t from bytes into their destination: want values, or for connectivity (whose
 * length only its data tells) as many as the bytes hold. */
static int vtu_store(struct vtu_reader *r, int dst, size_t idx, size_t want, int t, const char *name,
                     const unsigned char *p, size_t len)
{
	size_t sz = type_size(t), n = dst == DST_CONN ? len / sz : want;
	if (len / sz < n)
		return hexfmt_fail(r->l, "truncated: DataArray %s holds %zu values, %zu expected", name, len / sz, n);
	double **slot = vtu_slot(r, dst, idx), *d = malloc((n + 1) * sizeof *d);
	if (!d)
		return hexfmt_nomem(r->l);
	if (t == T_F64) /* the common types without decode()'s generic byte loop */
		for (size_t i = 0; i < n; i++) {
			uint64_t u = load_le(p + 8 * i, 8);
			memcpy(&d[i], &u, 8);
		}
	else if (t == T_I64)
		for (size_t i = 0; i < n; i++)
			d[i] = (double)(int64_t)load_le(p + 8 * i, 8);
	else
		for (size_t i = 0; i < n; i++)
			d[i] = decode(p + i * sz, t, 0);
	free(*slot);
	*slot = d;
	if (dst == DST_CONN)
		r->nconn = n;
	return 0;
}

/* ascii content: up to want values (connectivity: all until the closing tag), grown as read so
 * a count claimed by the header costs memory only when the values are there. */
static int vtu_ascii(struct vtu_reader *r, int dst, size_t idx, size_t want, int t, const char *name)
{
	struct hexfmt_lex *l = r->l;
	size_t cap = 1024, k = 0;
	double *d = malloc(cap * sizeof *d);
	if (!d)
		return hexfmt_nomem(l);
	while (dst == DST_CONN || k < want) {
		int c = hexfmt_skip(l);
		if (c < 0 || c == '<') {
			if (dst == DST_CONN)
				break;
			free(d);
			return hexfmt_fail(l, "truncated: DataArray %s has %zu values, %zu expected", name, k, want);
		}
		if (k + 1 >= cap) {
			double *b = realloc(d, (cap *= 2) * sizeof *b);
			if (!b) {
				free(d);
				return hexfmt_nomem(l);
			}
			d = b;
		}
		if (hexfmt_f64(l, &d[k++], name)) {
			free(d);
			return -1;
		}
		if (t == T_F32) /* as VTK reads them: float32 values */
			d[k - 1] = (float)d[k - 1];
	}
	if (t == T_F32) /* as VTK reads them: float32 values */
		for (size_t i = 0; i < k; i++)
			d[i] = (float)d[i];
	double **slot = vtu_slot(r, dst, idx);
	free(*slot);
	*slot = d;
	if (dst == DST_CONN)
		r->nconn = k;
	return 0;
}

/* The character data up to the next '<' (inline base64), white space included. */
static int vtu_text(struct hexfmt_lex *l, char **out, size_t *n)
{
	size_t cap = 4096, k = 0;
	char *b = malloc(cap);
	if (!b)
		return hexfmt_nomem(l);
	for (;;) {
		size_t av = hexfmt_avail(l, 1 << 16);
		if (!av)
			break;
		const char *p = l->buf + l->pos, *lt = memchr(p, '<', av);
		size_t seg = lt ? (size_t)(lt - p) : av;
		if (k + seg + 1 > cap) {
			while (k + seg + 1 > cap)
				cap *= 2;
			char *nb = realloc(b, cap);
			if (!nb) {
				free(b);
				return hexfmt_nomem(l);
			}
			b = nb;
		}
		memcpy(b + k, p, seg);
		for (const char *q = p; (q = memchr(q, '\n', seg - (size_t)(q - p))); q++)
			l->line++;
		k += seg, l->pos += seg;
		if (lt)
			break;
	}
	*out = b, *n = k;
	return 0;
}

/* Base64 text (inline, or one appended array) to values. */
static int vtu_base64(struct vtu_reader *r, int dst, size_t idx, size_t want, int t, const char *name,
                      const char *text, size_t n)
{
	unsigned char *bytes = malloc(n / 4 * 3 + 3), *owned = NULL;
	const unsigned char *data;
	size_t nb = 0, len = 0;
	if (!bytes)
		return hexfmt_nomem(r->l);
	const char *why = b64_decode(text, n, bytes, &nb);
	int rc = why ? hexfmt_fail(r->l, "DataArray %s: %s", name, why)
	             : vtu_payload(r->l, r->hs, r->comp, r->compname, name, type_size(t), bytes, nb, &data, &owned, &len);
	if (!rc)
		rc = vtu_store(r, dst, idx, want, t, name, data, len);
	free(owned), free(bytes);
	return rc;
}

static int vtu_defer(struct vtu_reader *r, int dst, size_t idx, size_t want, int t, const char *name,
                     const char *tag)
{
	char val[64], *e;
	if (!attr(tag, "offset", val, sizeof val))
		return hexfmt_fail(r->l, "appended DataArray %s without an offset", name);
	unsigned long long off = strtoull(val, &e, 10);
	if (*e || val[0] == '-')
		return hexfmt_fail(r->l, "DataArray %s: bad offset '%s'", name, val);
	if (r->npend == r->cappend) {
		size_t cap = r->cappend ? 2 * r->cappend : 16;
		struct vtu_pending *p = realloc(r->pend, cap * sizeof *p);
		if (!p)
			return hexfmt_nomem(r->l);
		r->pend = p, r->cappend = cap;
	}
	struct vtu_pending *p = &r->pend[r->npend++];
	p->dst = dst, p->idx = idx, p->want = want, p->t = t, p->offset = off, p->line = r->l->line;
	snprintf(p->name, sizeof p->name, "%s", name);
	return 0;
}

/* The AppendedData section: everything after the '_' marker up to the closing tag, then each
 * deferred array at its offset (bytes for raw, base64 characters for base64). */
static int vtu_appended(struct vtu_reader *r, const char *tag)
{
	struct hexfmt_lex *l = r->l;
	char enc[32];
	if (!attr(tag, "encoding", enc, sizeof enc))
		snprintf(enc, sizeof enc, "raw");
	int raw = strcmp(enc, "raw") == 0;
	if (!raw && strcmp(enc, "base64"))
		return hexfmt_fail(l, "AppendedData encoding '%s' is not supported (want raw or base64)", enc);
	int c = hexfmt_skip(l);
	if (c != '_')
		return hexfmt_fail(l, "AppendedData without its '_' marker");
	l->pos++;
	long line = l->line;
	size_t cap = 1 << 16, n = 0, k;
	char *buf = malloc(cap);
	if (!buf)
		return hexfmt_nomem(l);
	while ((k = hexfmt_avail(l, 1 << 16)) > 0) {
		if (n + k > cap) {
			while (n + k > cap)
				cap *= 2;
			char *b = realloc(buf, cap);
			if (!b) {
				free(buf);
				return hexfmt_nomem(l);
			}
			buf = b;
		}
		memcpy(buf + n, l->buf + l->pos, k);
		n += k, l->pos += k;
	}
	/* The section ends at the last closing tag (raw bytes may hold '<'); base64 at the first '<'. */
	size_t end = n;
	if (raw) {
		for (size_t i = n; i-- > 0;)
			if (buf[i] == '<' && n - i >= 15 && memcmp(buf + i, "</AppendedData", 14) == 0) {
				end = i;
				break;
			}
	} else {
		char *lt = memchr(buf, '<', n);
		end = lt ? (size_t)(lt - buf) : n;
	}
	int rc = 0;
	for (size_t i = 0; i < r->npend && !rc; i++) {
		struct vtu_pending *p = &r->pend[i];
		l->line = p->line; /* messages name the DataArray's line */
		if (p->offset > end) {
			rc = hexfmt_fail(l, "truncated: DataArray %s at offset %llu, the appended data has %zu bytes", p->name,
			                 (unsigned long long)p->offset, end);
			break;
		}
		if (raw) {
			const unsigned char *data, *src = (const unsigned char *)buf + p->offset;
			unsigned char *owned = NULL;
			size_t len;
			rc = vtu_payload(l, r->hs, r->comp, r->compname, p->name, type_size(p->t), src, end - (size_t)p->offset, &data, &owned, &len);
			if (!rc)
				rc = vtu_store(r, p->dst, p->idx, p->want, p->t, p->name, data, len);
			free(owned);
		} else {
			/* This array's text runs to the next larger offset. */
			size_t stop = end;
			for (size_t j = 0; j < r->npend; j++)
				if (r->pend[j].offset > p->offset && r->pend[j].offset < stop)
					stop = (size_t)r->pend[j].offset;
			rc = vtu_base64(r, p->dst, p->idx, p->want, p->t, p->name, buf + p->offset, stop - (size_t)p->offset);
		}
	}
	l->line = line;
	free(buf);
	return rc;
}

/* One DataArray tag in context ctx (1 PointData 2 CellData 3 Points 4 Cells, else elsewhere). */
static int vtu_dataarray(struct vtu_reader *r, const char *tag, int ctx)
{
	struct hexfmt_lex *l = r->l;
	char val[64], name[256], fmt[32], type[32];
	if (!attr(tag, "Name", name, sizeof name))
		snprintf(name, sizeof name, "%s", ctx == 3 ? "Points" : "unnamed");
	if (ctx < 1 || ctx > 4) {
		vtu_skip(r, name, ctx == 5 ? "field data" : "outside point and cell data");
		return 0;
	}
	if (!attr(tag, "type", type, sizeof type))
		return hexfmt_fail(l, "DataArray %s without a type", name);
	int t = vtu_type(type);
	if (t < 0) {
		if (ctx == 3 || ctx == 4)
			return hexfmt_fail(l, "DataArray %s: type '%s' is not supported", name, type);
		vtu_skip(r, name, type);
		return 0;
	}
	if (!attr(tag, "format", fmt, sizeof fmt))
		snprintf(fmt, sizeof fmt, "ascii");
	int ncomp = 1;
	if (attr(tag, "NumberOfComponents", val, sizeof val))
		ncomp = atoi(val);
	if (ncomp < 1 || ncomp > 64)
		return hexfmt_fail(l, "DataArray %s: bad NumberOfComponents", name);
	int dst;
	size_t idx = 0, want = 0;
	if (ctx == 3) {
		if (ncomp != 3)
			return hexfmt_fail(l, "Points must have 3 components");
		dst = DST_POINTS, want = 3 * r->np;
	} else if (ctx == 4) {
		if (strcmp(name, "connectivity") == 0)
			dst = DST_CONN;
		else if (strcmp(name, "offsets") == 0)
			dst = DST_OFFSETS, want = r->nc;
		else if (strcmp(name, "types") == 0)
			dst = DST_TYPES, want = r->nc;
		else
			return hexfmt_fail(l, "unexpected Cells array '%s'", name);
	} else {
		struct array *a = arrays_add(&r->as);
		if (!a)
			return hexfmt_nomem(l);
		snprintf(a->name, sizeof a->name, "%s", name);
		a->ncomp = ncomp, a->point = ctx == 1, a->n = ctx == 1 ? r->np : r->nc;
		a->integer = t != T_F32 && t != T_F64;
		dst = DST_ARRAY, idx = r->as.n - 1, want = a->n * (size_t)ncomp;
	}
	if (dst != DST_ARRAY && r->seen[dst]++)
		return hexfmt_fail(l, "DataArray %s appears twice", name);
	/* Counts checked against the input where a value has a least size: 2 characters in ascii,
	 * its bytes in uncompressed base64 (compressed data are checked block by block). */
	int ascii = strcmp(fmt, "ascii") == 0;
	if (strcmp(fmt, "appended") && (ascii || r->comp == VTU_NONE) &&
	    hexfmt_claim(l, ctx == 3 ? r->np : want, (ascii ? 2 : type_size(t)) * (ctx == 3 ? 3 : 1),
	                 ctx == 3 ? "points" : "values"))
		return -1;
	if (strcmp(fmt, "appended") == 0)
		return vtu_defer(r, dst, idx, want, t, name, tag);
	size_t tl = strlen(tag);
	if (tl && tag[tl - 1] == '/') { /* <DataArray ... />: no content */
		if (dst == DST_CONN || want == 0)
			return vtu_store(r, dst, idx, want, t, name, (const unsigned char *)"", 0);
		return hexfmt_fail(l, "truncated: DataArray %s is empty, %zu values expected", name, want);
	}
	if (strcmp(fmt, "ascii") == 0)
		return vtu_ascii(r, dst, idx, want, t, name);
	if (strcmp(fmt, "binary") != 0)
		return hexfmt_fail(l, "DataArray %s: format '%s' is not supported (want ascii, binary or appended)", name, fmt);
	char *text = NULL;
	size_t n = 0;
	long tagline = l->line;
	if (vtu_text(l, &text, &n))
		return -1;
	long endline = l->line;
	l->line = tagline; /* messages about the content name the DataArray's line */
	int rc = vtu_base64(r, dst, idx, want, t, name, text, n);
	if (!rc)
		l->line = endline;
	free(text);
	return rc;
}

static int tag_is(const char *tag, const char *name)
{
	size_t k = strlen(name);
	return strncmp(tag, name, k) == 0 && (tag[k] == 0 || tag[k] == ' ' || tag[k] == '\t' || tag[k] == '\n' ||
	                                      tag[k] == '\r' || tag[k] == '/');
}

/* The VTKFile element: grid type, byte order, header integer size, compressor. */
static int vtu_header(struct vtu_reader *r, const char *tag)
{
	char val[128];
	if (!attr(tag, "type", val, sizeof val) || strcmp(val, "UnstructuredGrid"))
		return hexfmt_fail(r->l, "not a VTK UnstructuredGrid file");
	if (attr(tag, "byte_order", val, sizeof val) && strcmp(val, "LittleEndian"))
		return hexfmt_fail(r->l, "big-endian VTU is not supported");
	r->hs = attr(tag, "header_type", val, sizeof val) && strcmp(val, "UInt64") == 0 ? 8 : 4;
	if (attr(tag, "header_type", val, sizeof val) && strcmp(val, "UInt64") && strcmp(val, "UInt32"))
		return hexfmt_fail(r->l, "VTU header_type '%s' is not supported (want UInt32 or UInt64)", val);
	/* An ascii file may still name a compressor: it applies to binary data only. */
	if (attr(tag, "compressor", r->compname, sizeof r->compname))
		r->comp = vtu_compressor(r->compname);
	return 0;
}

struct hex_mesh *hexfmt_read_vtu(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	char *tag = malloc(1 << 16), val[512];
	struct vtu_reader r = {0};
	long long *conn = NULL, *off = NULL, *types = NULL;
	int32_t *hexof = NULL;
	struct hex_mesh *m = NULL;
	int ctx = 0, pieces = 0, appended = 0; /* ctx: 1 PointData 2 CellData 3 Points 4 Cells 5 FieldData */
	r.l = l, r.hs = 4;
	if (!tag) {
		hexfmt_nomem(l);
		return NULL;
	}
	while (next_tag(l, tag, 1 << 16) == 0) {
		if (tag_is(tag, "VTKFile")) {
			if (vtu_header(&r, tag))
				goto fail;
		} else if (tag_is(tag, "Piece")) {
			if (++pieces > 1) {
				hexfmt_fail(l, "VTU files with several pieces are not supported");
				goto fail;
			}
			char *e;
			if (!attr(tag, "NumberOfPoints", val, sizeof val) || (r.np = strtoull(val, &e, 10), *e) ||
			    !attr(tag, "NumberOfCells", val, sizeof val) || (r.nc = strtoull(val, &e, 10), *e) ||
			    r.np > 2000000000u || r.nc > 2000000000u) {
				hexfmt_fail(l, "Piece without valid NumberOfPoints and NumberOfCells");
				goto fail;
			}
		} else if (tag_is(tag, "PointData"))
			ctx = 1;
		else if (tag_is(tag, "CellData"))
			ctx = 2;
		else if (tag_is(tag, "Points"))
			ctx = 3;
		else if (tag_is(tag, "Cells"))
			ctx = 4;
		else if (tag_is(tag, "FieldData"))
			ctx = 5;
		else if (tag_is(tag, "/PointData") || tag_is(tag, "/CellData") || tag_is(tag, "/Points") ||
		         tag_is(tag, "/Cells") || tag_is(tag, "/FieldData"))
			ctx = 0;
		else if (tag_is(tag, "Array")) { /* field data strings (VTK writes them as Array) */
			char name[256];
			vtu_skip(&r, attr(tag, "Name", name, sizeof name) ? name : "unnamed", "field data");
		} else if (tag_is(tag, "DataArray")) {
			if (!pieces && ctx != 5) {
				hexfmt_fail(l, "DataArray outside a Piece");
				goto fail;
			}
			if (vtu_dataarray(&r, tag, ctx))
				goto fail;
		} else if (tag_is(tag, "AppendedData")) {
			if (vtu_appended(&r, tag))
				goto fail;
			appended = 1;
			break;
		}
	}
	if (l->err->status)
		goto fail;
	if (r.npend && !appended) {
		hexfmt_fail(l, "truncated VTU: appended arrays but no AppendedData section");
		goto fail;
	}
	if (!pieces || (r.np && !r.xyz) || (r.nc && (!r.dconn || !r.doff || !r.dtypes))) {
		hexfmt_fail(l, "truncated VTU: missing %s", !pieces ? "Piece" : r.np && !r.xyz ? "Points" : "Cells arrays");
		goto fail;
	}
	if (r.nskipped)
		hexfmt_warn(l, "%d VTU array%s skipped (the native format cannot hold them): %s", r.nskipped,
		            r.nskipped > 1 ? "s" : "", r.skipped);
	for (size_t i = 0; i < 3 * r.np; i++)
		if (!isfinite(r.xyz[i])) {
			hexfmt_fail(l, "point %zu has a non-finite coordinate", i / 3);
			goto fail;
		}
	conn = malloc((r.nconn + 1) * sizeof *conn), off = malloc((r.nc + 1) * sizeof *off);
	types = malloc((r.nc + 1) * sizeof *types);
	if (!conn || !off || !types) {
		hexfmt_nomem(l);
		goto fail;
	}
	for (size_t i = 0; i < r.nconn; i++)
		conn[i] = (long long)r.dconn[i];
	off[0] = 0;
	for (size_t j = 0; j < r.nc; j++)
		off[j + 1] = (long long)r.doff[j], types[j] = (long long)r.dtypes[j];
	if (!(m = build_mesh(l, x, &r.xyz, r.np, conn, r.nconn, off, types, r.nc, &hexof, 0)) ||
	    attach_arrays(l, m, &r.as, hexof, r.nc))
		goto fail;
	goto done;
fail:
	hex_mesh_free(m);
	m = NULL;
done:
	free(tag), free(r.xyz), free(r.dconn), free(r.doff), free(r.dtypes), free(conn), free(off), free(types);
	free(hexof), free(r.pend);
	arrays_free(&r.as);
	return m;
}
