/*
 * Gmsh MSH 2.2 and 4.1, ASCII.  Nodes in file order become nodes 1..N (tags are mapped), hex
 * elements (type 5) in file order hexes 1..M.  Quads (3), lines (1) and points (15) become the
 * geometry classification (dimension of the element, entity = its elementary entity tag).
 * Physical groups become sets: volume groups hex sets, lower-dimensional groups node sets (the
 * nodes of their elements), named from $PhysicalNames or "physical<TAG>".  Other element
 * types are non-hex cells.  Sections such as $NodeData are skipped with a warning.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

/* Nodes per element type (0 = unknown), and dimension. */
static int type_nodes(long t)
{
	static const int n[32] = {0, 2, 3, 4, 4, 8, 6, 5, 3, 6, 9, 10, 27, 18, 14, 1,
	                          8, 20, 15, 13, 9, 10, 12, 15, 15, 21, 4, 5, 6, 20, 35, 56};
	if (t >= 1 && t < 32)
		return n[t];
	return t == 92 ? 64 : t == 93 ? 125 : 0;
}

static const char *type_name(long t)
{
	switch (t) {
	case 2: return "triangle";
	case 4: return "tetrahedron";
	case 6: return "prism";
	case 7: return "pyramid";
	case 8: return "line3";
	case 9: return "triangle6";
	case 10: return "quad9";
	case 11: return "tetrahedron10";
	case 12: return "hexahedron27";
	case 16: return "quad8";
	case 17: return "hexahedron20";
	}
	return "high-order element";
}

struct phys {
	int32_t dim, tag, phys;
};
struct member {
	int32_t dim, phys, id; /* id: hex (dim 3) or node */
};

struct reader {
	struct hexfmt_lex *l;
	struct hexfmt_extra *x;
	struct hex_mesh *m;
	struct hexfmt_names names[4];
	struct phys *ent;  /* 4.1: physicals of entities */
	size_t nent, capent;
	struct member *mem;
	size_t nmem, capmem;
	struct hexfmt_idmap map;
	int have_map;
	int bin;    /* binary file: the payloads of $Entities, $Nodes and $Elements */
	int big;    /* binary: big-endian */
	int dsize;  /* binary 4.1: bytes of a size_t (4 or 8) */
};

static int add_member(struct reader *r, int32_t dim, int32_t phys, int32_t id)
{
	if (r->nmem == r->capmem) {
		size_t cap = r->capmem ? 2 * r->capmem : 1024;
		struct member *p = realloc(r->mem, cap * sizeof *p);
		if (!p)
			return hexfmt_nomem(r->l);
		r->mem = p, r->capmem = cap;
	}
	r->mem[r->nmem++] = (struct member){dim, phys, id};
	return 0;
}

/* Numbers as the file stores them: ASCII words, or in binary files 4-byte ints, size_t of the
 * declared data size (4.1; ints in 2.2) and 8-byte doubles, in the file's byte order. */
enum { N_INT, N_SIZE };

static int get_raw(struct reader *r, unsigned char *b, size_t n, const char *what)
{
	if (hexfmt_bytes(r->l, b, n) != n)
		return hexfmt_fail(r->l, "truncated binary MSH: expected %s", what);
	if (!r->big)
		for (size_t i = 0; i < n / 2; i++) {
			unsigned char t = b[i];
			b[i] = b[n - 1 - i], b[n - 1 - i] = t;
		}
	return 0; /* b is big-endian now */
}

static int get_num(struct reader *r, long long *v, int kind, int v41, const char *what)
{
	if (!r->bin)
		return hexfmt_i64(r->l, v, what);
	size_t n = kind == N_SIZE && v41 ? (size_t)r->dsize : 4;
	unsigned char b[8];
	if (get_raw(r, b, n, what))
		return -1;
	uint64_t u = 0;
	for (size_t i = 0; i < n; i++)
		u = u << 8 | b[i];
	if (n == 4)
		*v = kind == N_SIZE ? (long long)(uint32_t)u : (long long)(int32_t)(uint32_t)u;
	else if (u > (uint64_t)INT64_MAX)
		return hexfmt_fail(r->l, "%s %llu out of range", what, (unsigned long long)u);
	else
		*v = (long long)u;
	return 0;
}

static int get_f64(struct reader *r, double *v, const char *what)
{
	if (!r->bin)
		return hexfmt_f64(r->l, v, what);
	unsigned char b[8];
	if (get_raw(r, b, 8, what))
		return -1;
	uint64_t u = 0;
	for (int i = 0; i < 8; i++)
		u = u << 8 | b[i];
	memcpy(v, &u, sizeof *v);
	return 0;
}

static int get_count(struct reader *r, size_t *n, int v41, const char *what)
{
	long long v;
	if (get_num(r, &v, N_SIZE, v41, what))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(r->l, "bad %s %lld", what, v);
	*n = (size_t)v;
	return 0;
}

static int get_int(struct reader *r, long long *v, const char *what) { return get_num(r, v, N_INT, 1, what); }
static int get_size(struct reader *r, long long *v, int v41, const char *what) { return get_num(r, v, N_SIZE, v41, what); }

/* n numbers in a row: the fast ASCII path, value by value in binary. */
static int get_sizes(struct reader *r, long long *v, size_t n, int v41, const char *what)
{
	if (!r->bin)
		return hexfmt_i64s(r->l, v, n, what);
	for (size_t i = 0; i < n; i++)
		if (get_size(r, &v[i], v41, what))
			return -1;
	return 0;
}

static int get_f64s(struct reader *r, double *v, size_t n, const char *what)
{
	if (!r->bin)
		return hexfmt_f64s(r->l, v, n, what);
	for (size_t i = 0; i < n; i++)
		if (get_f64(r, &v[i], what))
			return -1;
	return 0;
}

static int expect_end(struct hexfmt_lex *l, const char *section)
{
	char w[128], want[128];
	snprintf(want, sizeof want, "$End%s", section);
	if (hexfmt_word(l, w, sizeof w) || strcmp(w, want) != 0) {
		if (!l->err->status)
			hexfmt_fail(l, "expected %s", want);
		return -1;
	}
	return 0;
}

static int read_physical_names(struct reader *r)
{
	struct hexfmt_lex *l = r->l;
	size_t n = 0;
	long long v;
	if (hexfmt_i64(l, &v, "physical name count")) /* ASCII in binary files too */
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "bad physical name count %lld", v);
	n = (size_t)v;
	for (size_t i = 0; i < n; i++) {
		long long dim, tag;
		if (hexfmt_i64(l, &dim, "a dimension") || hexfmt_i64(l, &tag, "a physical tag"))
			return -1;
		if (dim < 0 || dim > 3)
			return hexfmt_fail(l, "physical name: bad dimension %lld", dim);
		char *s = hexfmt_line(l, NULL), *a = s ? strchr(s, '"') : NULL, *b = a ? strrchr(s, '"') : NULL;
		if (!a || b == a)
			return hexfmt_fail(l, "physical name: expected a quoted name");
		*b = 0;
		if (hexfmt_names_add(&r->names[dim], (int32_t)tag, a + 1))
			return hexfmt_nomem(l);
	}
	return expect_end(l, "PhysicalNames");
}

static int read_entities(struct reader *r)
{
	struct hexfmt_lex *l = r->l;
	size_t cnt[4] = {0, 0, 0, 0};
	for (int d = 0; d < 4; d++)
		if (get_count(r, &cnt[d], 1, "entity count"))
			return -1;
	for (int d = 0; d < 4; d++)
		for (size_t i = 0; i < cnt[d]; i++) {
			long long tag, np, nb, v;
			double box;
			if (get_int(r, &tag, "an entity tag"))
				return -1;
			for (int k = 0; k < (d == 0 ? 3 : 6); k++)
				if (get_f64(r, &box, "a bounding box value"))
					return -1;
			if (get_size(r, &np, 1, "a physical count"))
				return -1;
			if (np < 0 || np > 100000)
				return hexfmt_fail(l, "entity %lld: bad physical count", tag);
			for (long long k = 0; k < np; k++) {
				if (get_int(r, &v, "a physical tag"))
					return -1;
				if (r->nent == r->capent) {
					size_t cap = r->capent ? 2 * r->capent : 64;
					struct phys *p = realloc(r->ent, cap * sizeof *p);
					if (!p)
						return hexfmt_nomem(l);
					r->ent = p, r->capent = cap;
				}
				r->ent[r->nent++] = (struct phys){d, (int32_t)tag, (int32_t)(v < 0 ? -v : v)};
			}
			if (d > 0) {
				if (get_size(r, &nb, 1, "a bounding entity count"))
					return -1;
				if (nb < 0 || nb > 10000000)
					return hexfmt_fail(l, "entity %lld: bad bounding count", tag);
				for (long long k = 0; k < nb; k++)
					if (get_int(r, &v, "a bounding entity tag"))
						return -1;
			}
		}
	return expect_end(l, "Entities");
}

static int read_nodes(struct reader *r, int v41)
{
	struct hexfmt_lex *l = r->l;
	struct hex_mesh *m = r->m;
	size_t nblocks = 1, n = 0;
	long long t;
	if (m->nnodes)
		return hexfmt_fail(l, "a second $Nodes section");
	if (v41) {
		if (get_count(r, &nblocks, 1, "entity block count") || get_count(r, &n, 1, "node count") ||
		    get_size(r, &t, 1, "min tag") || get_size(r, &t, 1, "max tag"))
			return -1;
	} else {
		int bin = r->bin;
		r->bin = 0; /* 2.2: the count is ASCII in binary files too */
		int rc = get_count(r, &n, 0, "node count");
		r->bin = bin;
		if (rc)
			return -1;
		hexfmt_line(l, NULL);
	}
	if (hexfmt_claim(l, n, r->bin ? 28 : 8, "nodes")) /* a tag and 3 coordinates */
		return -1;
	long long *tags = malloc((n + 1) * sizeof *tags);
	if (!tags || hex_mesh_reserve(m, n, 0)) {
		free(tags);
		return hexfmt_nomem(l);
	}
	size_t done = 0;
	for (size_t b = 0; b < nblocks; b++) {
		long long edim = 0, etag, param = 0;
		size_t nb = n;
		if (v41 && (get_int(r, &edim, "entity dimension") || get_int(r, &etag, "entity tag") ||
		            get_int(r, &param, "parametric flag") || get_count(r, &nb, 1, "block node count")))
			goto fail;
		if (done + nb > n) {
			hexfmt_fail(l, "node blocks hold more than the %zu nodes declared", n);
			goto fail;
		}
		if (v41 && get_sizes(r, &tags[done], nb, 1, "a node tag"))
			goto fail;
		if (v41 && !param) {
			/* The common case in one sweep. */
			if (get_f64s(r, m->xyz + 3 * done, 3 * nb, "a coordinate"))
				goto fail;
			for (size_t i = 0; i < 3 * nb; i++)
				if (!isfinite(m->xyz[3 * done + i])) {
					hexfmt_fail(l, "node %lld has a non-finite coordinate", tags[done + i / 3]);
					goto fail;
				}
			done += nb;
			continue;
		}
		for (size_t i = 0; i < nb; i++) {
			if (!v41 && get_size(r, &tags[done + i], 0, "a node tag"))
				goto fail;
			double *p = m->xyz + 3 * (done + i), u;
			if (get_f64s(r, p, 3, "a coordinate"))
				goto fail;
			if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
				hexfmt_fail(l, "node %lld has a non-finite coordinate", tags[done + i]);
				goto fail;
			}
			for (long long k = 0; param && k < edim; k++)
				if (get_f64(r, &u, "a parametric coordinate"))
					goto fail;
		}
		done += nb;
	}
	if (done != n) {
		hexfmt_fail(l, "node blocks hold %zu of the %zu nodes declared", done, n);
		goto fail;
	}
	m->nnodes = n;
	long long dup;
	int rc = hexfmt_idmap_build(&r->map, tags, n, &dup);
	free(tags);
	if (rc == -2)
		return hexfmt_nomem(l);
	if (rc == -1)
		return hexfmt_fail(l, "node tag %lld appears twice", dup);
	r->have_map = 1;
	return expect_end(l, "Nodes");
fail:
	free(tags);
	return -1;
}

/* One element: type, entity (dim, tag), physicals (2.2: at most one), node tags in v. */
static int add_element(struct reader *r, long type, int edim, int32_t etag, const int32_t *phys, int nphys,
                       const long long *vt, int nv)
{
	struct hexfmt_lex *l = r->l;
	int32_t v[8];
	int dim = type == 5 ? 3 : type == 3 ? 2 : type == 1 ? 1 : type == 15 ? 0 : -1;
	if (dim < 0) {
		hexfmt_nonhex(r->x, type_name(type));
		return 0;
	}
	for (int i = 0; i < nv; i++) {
		int32_t id = hexfmt_idmap_get(&r->map, vt[i]);
		if (id < 0)
			return hexfmt_fail(l, "element refers to node tag %lld, which is not in $Nodes", vt[i]);
		v[i] = id;
	}
	(void)edim;
	if (dim == 3) {
		int32_t h = hex_mesh_add_hex(r->m, v);
		if (h < 0)
			return hexfmt_nomem(l);
		for (int k = 0; k < nphys; k++)
			if (add_member(r, 3, phys[k], h))
				return -1;
		return 0;
	}
	if (hexfmt_low(r->x, dim, etag, v, nv))
		return hexfmt_nomem(l);
	for (int k = 0; k < nphys; k++)
		for (int i = 0; i < nv; i++)
			if (add_member(r, dim, phys[k], v[i]))
				return -1;
	return 0;
}

/* MSH 2.2 binary elements: blocks of a header (type, count, tag count) and count records
 * (number, tags, nodes), 4-byte ints. */
static int read_elements22_binary(struct reader *r, size_t n)
{
	struct hexfmt_lex *l = r->l;
	long long vt[128];
	int32_t phys[1];
	for (size_t done = 0; done < n;) {
		long long type, follow, ntags, t;
		if (get_int(r, &type, "element type") || get_int(r, &follow, "element count") ||
		    get_int(r, &ntags, "tag count"))
			return -1;
		int nv = type_nodes(type);
		if (!nv)
			return hexfmt_fail(l, "unknown element type %lld", type);
		if (follow < 1 || (size_t)follow > n - done || ntags < 0 || ntags > 64)
			return hexfmt_fail(l, "bad element block header (%lld elements, %lld tags)", follow, ntags);
		for (long long e = 0; e < follow; e++) {
			int nphys = 0;
			long long etag = 0;
			if (get_int(r, &t, "an element number"))
				return -1;
			for (long long k = 0; k < ntags; k++) {
				if (get_int(r, &t, "an element tag value"))
					return -1;
				if (k == 0 && t != 0)
					phys[nphys++] = (int32_t)(t < 0 ? -t : t);
				if (k == 1)
					etag = t;
			}
			if (get_sizes(r, vt, (size_t)nv, 0, "a node tag") ||
			    add_element(r, (long)type, 0, (int32_t)etag, phys, nphys, vt, nv))
				return -1;
		}
		done += (size_t)follow;
	}
	return expect_end(l, "Elements");
}

static int read_elements(struct reader *r, int v41)
{
	struct hexfmt_lex *l = r->l;
	if (!r->have_map)
		return hexfmt_fail(l, "$Elements before $Nodes");
	size_t nblocks = 1, n = 0;
	long long t, vt[128];
	int32_t phys[64];
	if (v41) {
		if (get_count(r, &nblocks, 1, "entity block count") || get_count(r, &n, 1, "element count") ||
		    get_size(r, &t, 1, "min tag") || get_size(r, &t, 1, "max tag"))
			return -1;
	} else {
		int bin = r->bin;
		r->bin = 0; /* 2.2: the count is ASCII in binary files too */
		int rc = get_count(r, &n, 0, "element count");
		r->bin = bin;
		if (rc)
			return -1;
		hexfmt_line(l, NULL);
		if (bin)
			return read_elements22_binary(r, n);
	}
	size_t done = 0;
	for (size_t b = 0; b < nblocks; b++) {
		long long edim = 0, etag = 0, type = 0;
		size_t nb = n;
		int nphys = 0;
		if (v41) {
			if (get_int(r, &edim, "entity dimension") || get_int(r, &etag, "entity tag") ||
			    get_int(r, &type, "element type") || get_count(r, &nb, 1, "block element count"))
				return -1;
			if (!type_nodes(type))
				return hexfmt_fail(l, "unknown element type %lld", type);
			for (size_t i = 0; i < r->nent && nphys < 64; i++)
				if (r->ent[i].dim == edim && r->ent[i].tag == etag)
					phys[nphys++] = r->ent[i].phys;
		}
		if (done + nb > n)
			return hexfmt_fail(l, "element blocks hold more than the %zu elements declared", n);
		for (size_t i = 0; i < nb; i++) {
			if (v41) {
				/* Tag and nodes in one sweep. */
				if (get_sizes(r, vt, (size_t)type_nodes(type) + 1, 1, "an element tag or node tag"))
					return -1;
				if (add_element(r, (long)type, (int)edim, (int32_t)etag, phys, nphys, vt + 1, type_nodes(type)))
					return -1;
				continue;
			}
			if (get_int(r, &t, "an element tag"))
				return -1;
			if (!v41) {
				long long ntags, tg;
				if (get_int(r, &type, "element type") || get_int(r, &ntags, "tag count"))
					return -1;
				if (!type_nodes(type))
					return hexfmt_fail(l, "unknown element type %lld", type);
				if (ntags < 0 || ntags > 64)
					return hexfmt_fail(l, "bad tag count %lld", ntags);
				nphys = 0, etag = 0;
				for (long long k = 0; k < ntags; k++) {
					if (get_int(r, &tg, "an element tag value"))
						return -1;
					if (k == 0 && tg != 0)
						phys[nphys++] = (int32_t)(tg < 0 ? -tg : tg);
					if (k == 1)
						etag = tg;
				}
			}
			int nv = type_nodes(type);
			if (get_sizes(r, vt, (size_t)nv, 0, "a node tag"))
				return -1;
			if (add_element(r, (long)type, (int)edim, (int32_t)etag, phys, nphys, vt, nv))
				return -1;
		}
		done += nb;
	}
	if (done != n)
		return hexfmt_fail(l, "element blocks hold %zu of the %zu elements declared", done, n);
	return expect_end(l, "Elements");
}

static int cmp_member(const void *a, const void *b)
{
	const struct member *x = a, *y = b;
	if (x->dim != y->dim)
		return y->dim - x->dim; /* volumes first */
	if (x->phys != y->phys)
		return (x->phys > y->phys) - (x->phys < y->phys);
	return (x->id > y->id) - (x->id < y->id);
}

static int make_sets(struct reader *r)
{
	if (r->nmem)
		qsort(r->mem, r->nmem, sizeof *r->mem, cmp_member);
	for (size_t i = 0; i < r->nmem;) {
		size_t j = i, u = 0;
		while (j < r->nmem && r->mem[j].dim == r->mem[i].dim && r->mem[j].phys == r->mem[i].phys)
			j++;
		for (size_t k = i; k < j; k++)
			u += k == i || r->mem[k].id != r->mem[k - 1].id;
		const char *given = hexfmt_names_get(&r->names[r->mem[i].dim], r->mem[i].phys);
		char want[300], name[300];
		if (given)
			snprintf(want, sizeof want, "%s", given);
		else
			snprintf(want, sizeof want, "physical%ld", (long)r->mem[i].phys);
		hexfmt_unique_name(r->m, HEX_SEC_SET, want, name, sizeof name);
		struct hex_section *s = hex_mesh_add_section(r->m, HEX_SEC_SET, name,
		                                             r->mem[i].dim == 3 ? HEX_ATTACH_HEXID : HEX_ATTACH_NODEID, HEX_I32, 1, u);
		if (!s)
			return hexfmt_nomem(r->l);
		u = 0;
		for (size_t k = i; k < j; k++)
			if (k == i || r->mem[k].id != r->mem[k - 1].id)
				s->i32[u++] = r->mem[k].id;
		i = j;
	}
	return 0;
}

struct hex_mesh *hexfmt_read_msh(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct reader r;
	memset(&r, 0, sizeof r);
	r.l = l, r.x = x, r.m = hex_mesh_new();
	char w[256], skipped[300] = "";
	int v41 = 0, have_format = 0, have_elements = 0;
	if (!r.m) {
		hexfmt_nomem(l);
		return NULL;
	}
	while (hexfmt_word(l, w, sizeof w) == 0) {
		if (strcmp(w, "$MeshFormat") == 0) {
			double version;
			long long ft, ds;
			if (hexfmt_f64(l, &version, "a version") || hexfmt_i64(l, &ft, "a file type") || hexfmt_i64(l, &ds, "a data size"))
				goto fail;
			if (ft != 0 && ft != 1) {
				hexfmt_fail(l, "file type %lld (want 0 ASCII or 1 binary)", ft);
				goto fail;
			}
			if (version >= 4.1 && version < 5)
				v41 = 1;
			else if (!(version >= 2 && version < 3)) {
				hexfmt_fail(l, "MSH version %g is not supported (want 2.2 or 4.1)", version);
				goto fail;
			}
			hexfmt_line(l, NULL);
			if (ft == 1) {
				/* Binary: the int 1 in the writer's byte order, then the payloads. */
				unsigned char one[4];
				if (hexfmt_bytes(l, one, 4) != 4) {
					hexfmt_fail(l, "truncated binary MSH header");
					goto fail;
				}
				if (ds != 8 && !(ds == 4 && v41)) {
					hexfmt_fail(l, "binary MSH data size %lld (want 8%s)", ds, v41 ? " or 4" : "");
					goto fail;
				}
				if ((one[0] == 1) + (one[3] == 1) != 1 || one[1] || one[2]) {
					hexfmt_fail(l, "binary MSH: bad byte-order mark");
					goto fail;
				}
				r.bin = 1, r.big = one[3] == 1, r.dsize = (int)ds;
			}
			if (expect_end(l, "MeshFormat"))
				goto fail;
			have_format = 1;
		} else if (!have_format) {
			hexfmt_fail(l, "expected $MeshFormat");
			goto fail;
		} else if (strcmp(w, "$PhysicalNames") == 0) {
			if (read_physical_names(&r))
				goto fail;
		} else if (strcmp(w, "$Entities") == 0 && v41) {
			if (r.bin)
				hexfmt_line(l, NULL); /* the payload starts after the newline */
			if (read_entities(&r))
				goto fail;
		} else if (strcmp(w, "$Nodes") == 0) {
			if (r.bin)
				hexfmt_line(l, NULL);
			if (read_nodes(&r, v41))
				goto fail;
		} else if (strcmp(w, "$Elements") == 0) {
			if (have_elements) {
				hexfmt_fail(l, "a second $Elements section");
				goto fail;
			}
			if (r.bin)
				hexfmt_line(l, NULL);
			if (read_elements(&r, v41))
				goto fail;
			have_elements = 1;
		} else if (w[0] == '$' && strncmp(w, "$End", 4) != 0) {
			/* Skip an unknown section up to its end marker. */
			char end[300];
			snprintf(end, sizeof end, "$End%s", w + 1);
			long start = l->line;
			for (;;) {
				char *s = hexfmt_line(l, NULL);
				if (!s) {
					l->line = start;
					hexfmt_fail(l, "section %s has no %s", w, end);
					goto fail;
				}
				while (*s == ' ' || *s == '\t')
					s++;
				if (strncmp(s, end, strlen(end)) == 0)
					break;
			}
			size_t len = strlen(skipped);
			if (len + strlen(w) + 4 < sizeof skipped)
				snprintf(skipped + len, sizeof skipped - len, "%s%s", len ? ", " : "", w);
		} else {
			hexfmt_fail(l, "unexpected '%.40s'", w);
			goto fail;
		}
	}
	if (l->err->status)
		goto fail;
	if (!have_format || !have_elements) {
		hexfmt_fail(l, "truncated: no %s section", !have_format ? "$MeshFormat" : "$Elements");
		goto fail;
	}
	if (skipped[0])
		hexfmt_warn(l, "skipped sections %s", skipped);
	if (make_sets(&r))
		goto fail;
	goto done;
fail:
	hex_mesh_free(r.m);
	r.m = NULL;
done:
	for (int d = 0; d < 4; d++)
		hexfmt_names_free(&r.names[d]);
	free(r.ent);
	free(r.mem);
	hexfmt_idmap_free(&r.map);
	return r.m;
}

/* ---------------------------------------------------------------- writer */

static int msh_handled(const struct hex_section *s) { return hexfmt_is_set(s, HEX_ATTACH_HEXID) || hexfmt_is_geometry(s); }

static void put_ids(struct hexfmt_out *o, const int32_t *v, int n)
{
	for (int k = 0; k < n; k++) {
		hexfmt_out_char(o, ' ');
		hexfmt_out_i64(o, v[k] + 1);
	}
	hexfmt_out_char(o, '\n');
}

static int cmp_i32(const void *a, const void *b)
{
	int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
	return (x > y) - (x < y);
}

/* The distinct values of v[0..n) (only the positive ones when positive) into out, ascending. */
static size_t distinct(const int32_t *v, size_t n, int32_t *out, int positive)
{
	size_t k = 0;
	for (size_t i = 0; i < n; i++)
		if (!positive || v[i] > 0)
			out[k++] = v[i];
	qsort(out, k, sizeof *out, cmp_i32);
	size_t u = 0;
	for (size_t i = 0; i < k; i++)
		if (!u || out[i] != out[u - 1])
			out[u++] = out[i];
	return u;
}

/* Volume entity of reference r: r + 1 (0 is "no physical group"), except that 2^31-1 takes the
 * first tag no other reference uses (spare). */
static long volume_entity(int32_t r, long spare) { return r < INT32_MAX ? (long)r + 1 : spare; }

static long spare_volume_tag(const int32_t *vols, size_t n)
{
	for (int32_t t = 1;; t++) {
		int32_t r = t - 1;
		if (!bsearch(&r, vols, n, sizeof *vols, cmp_i32))
			return t;
	}
}

/* Binary payloads: little-endian 4-byte ints, 8-byte size_t and doubles (data size 8). */
static void bin_le(struct hexfmt_out *o, uint64_t v, int n)
{
	unsigned char b[8];
	for (int i = 0; i < n; i++)
		b[i] = (unsigned char)(v >> (8 * i));
	hexfmt_out_bytes(o, b, (size_t)n);
}
static void bin_int(struct hexfmt_out *o, long long v) { bin_le(o, (uint32_t)(int32_t)v, 4); }
static void bin_size(struct hexfmt_out *o, unsigned long long v) { bin_le(o, v, 8); }
static void bin_f64(struct hexfmt_out *o, double v)
{
	uint64_t u;
	memcpy(&u, &v, 8);
	bin_le(o, u, 8);
}

int hexfmt_write_msh(FILE *f, const struct hex_mesh *m, int v41, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, v41 ? "MSH 4.1" : "MSH 2.2", "", 0};
	struct hexfmt_names names = {0};
	int32_t *ref = NULL, *quads = NULL, *qref = NULL;
	size_t nq = 0;
	hexfmt_lose_others(m, &loss, msh_handled);
	if (hexfmt_geometry_has_curves(m))
		hexfmt_lose(&loss, "geometry curve and vertex classification (boundary quads keep surfaces)");
	if (hexfmt_hex_refs(m, "physical", &ref, &names, &loss, err))
		return err->status;
	int rc = hexfmt_loss_finish(&loss, err);
	const struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	if (!rc && g && hexfmt_is_geometry(g))
		rc = hexfmt_boundary_quads(m, &quads, &qref, &nq, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(ref), free(quads), free(qref);
		hexfmt_names_free(&names);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	/* Tags are kept sparse: sorted lists of the distinct references, never arrays indexed by
	 * a tag (a physical id of 2e9 or an entity id of 2^31-1 costs nothing). */
	int32_t *vols = malloc((m->nhexes + 1) * sizeof *vols), *surfs = malloc((nq + 1) * sizeof *surfs);
	if (!vols || !surfs) {
		free(vols), free(surfs), free(ref), free(quads), free(qref);
		hexfmt_names_free(&names);
		hexfmt_out_close(&o, err);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	/* Surface entity tags: the classification entity; 0 (none known) gets a free tag, past
	 * the largest when there is room, else the first unused. */
	size_t nsurf = distinct(qref, nq, surfs, 1), nvol = distinct(ref, m->nhexes, vols, 0);
	int32_t free_tag = nsurf ? surfs[nsurf - 1] : 0;
	if (free_tag < INT32_MAX)
		free_tag++;
	else
		for (size_t i = 0, t = 1; i <= nsurf; i++, t++)
			if (i == nsurf || surfs[i] != (int32_t)t) {
				free_tag = (int32_t)t;
				break;
			}
	int unknown = 0;
	for (size_t q = 0; q < nq; q++)
		if (qref[q] <= 0)
			qref[q] = free_tag, unknown = 1;
	if (unknown)
		nsurf = distinct(qref, nq, surfs, 1);
	int bin = opts->binary;
	hexfmt_out_printf(&o, "$MeshFormat\n%s %d 8\n", v41 ? "4.1" : "2.2", bin);
	if (bin) {
		bin_int(&o, 1); /* the byte-order mark */
		hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_str(&o, "$EndMeshFormat\n");
	/* With physical volumes, every block needs a physical group (meshio insists): surfaces get
	 * "boundary<N>", which reads back as a node set. */
	int tag_surfaces = names.n > 0;
	if (names.n) {
		hexfmt_out_printf(&o, "$PhysicalNames\n%zu\n", names.n + (tag_surfaces ? nsurf : 0));
		for (size_t i = 0; tag_surfaces && i < nsurf; i++)
			hexfmt_out_printf(&o, "2 %ld \"boundary%ld\"\n", (long)surfs[i], (long)surfs[i]);
		for (size_t i = 0; i < names.n; i++)
			hexfmt_out_printf(&o, "3 %ld \"%s\"\n", (long)names.ref[i], names.name[i]);
		hexfmt_out_str(&o, "$EndPhysicalNames\n");
	}
	size_t nblocks = 0;
	double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
	for (size_t i = 0; i < m->nnodes; i++)
		for (int c = 0; c < 3; c++) {
			double v = m->xyz[3 * i + (size_t)c];
			if (i == 0 || v < lo[c])
				lo[c] = v;
			if (i == 0 || v > hi[c])
				hi[c] = v;
		}
	for (size_t h = 0; h < m->nhexes; h++)
		nblocks += h == 0 || ref[h] != ref[h - 1];
	for (size_t q = 0; q < nq; q++)
		nblocks += q == 0 || qref[q] != qref[q - 1];
	long spare = spare_volume_tag(vols, nvol);
	long first_vol = m->nhexes ? volume_entity(ref[0], spare) : 1;
	if (bin) {
		/* The same sections, binary payloads between the ASCII markers. */
		if (v41) {
			hexfmt_out_str(&o, "$Entities\n");
			bin_size(&o, 0), bin_size(&o, 0), bin_size(&o, nsurf), bin_size(&o, nvol);
			for (int pass = 0; pass < 2; pass++)
				for (size_t i = 0; i < (pass ? nvol : nsurf); i++) {
					int32_t r = pass ? vols[i] : surfs[i];
					bin_int(&o, pass ? volume_entity(r, spare) : r);
					for (int c = 0; c < 6; c++)
						bin_f64(&o, c < 3 ? lo[c] : hi[c - 3]);
					int phys = (pass && r > 0) || (!pass && tag_surfaces);
					bin_size(&o, (unsigned long long)phys);
					if (phys)
						bin_int(&o, r);
					bin_size(&o, 0);
				}
			hexfmt_out_str(&o, "\n$EndEntities\n$Nodes\n");
			bin_size(&o, 1), bin_size(&o, m->nnodes), bin_size(&o, 1), bin_size(&o, m->nnodes);
			bin_int(&o, 3), bin_int(&o, first_vol), bin_int(&o, 0), bin_size(&o, m->nnodes);
			for (size_t i = 0; i < m->nnodes; i++)
				bin_size(&o, i + 1);
			for (size_t i = 0; i < 3 * m->nnodes; i++)
				bin_f64(&o, m->xyz[i]);
		} else {
			hexfmt_out_printf(&o, "$Nodes\n%zu\n", m->nnodes);
			for (size_t i = 0; i < m->nnodes; i++) {
				bin_int(&o, (long long)i + 1);
				for (int c = 0; c < 3; c++)
					bin_f64(&o, m->xyz[3 * i + (size_t)c]);
			}
		}
		size_t total = m->nhexes + nq, id = 1;
		hexfmt_out_str(&o, "\n$EndNodes\n$Elements\n");
		if (v41) {
			bin_size(&o, nblocks), bin_size(&o, total), bin_size(&o, 1), bin_size(&o, total);
		} else {
			hexfmt_out_printf(&o, "%zu\n", total);
			if (m->nhexes)
				bin_int(&o, 5), bin_int(&o, (long long)m->nhexes), bin_int(&o, 2);
		}
		for (size_t h = 0; h < m->nhexes; h++, id++) {
			long ent = volume_entity(ref[h], spare);
			if (v41 && (h == 0 || ref[h] != ref[h - 1])) {
				size_t run = 1;
				while (h + run < m->nhexes && ref[h + run] == ref[h])
					run++;
				bin_int(&o, 3), bin_int(&o, ent), bin_int(&o, 5), bin_size(&o, run);
			}
			if (v41)
				bin_size(&o, id);
			else
				bin_int(&o, (long long)id), bin_int(&o, ref[h]), bin_int(&o, ent);
			for (int k = 0; k < 8; k++)
				v41 ? bin_size(&o, (unsigned long long)m->hex[8 * h + (size_t)k] + 1)
				    : bin_int(&o, (long long)m->hex[8 * h + (size_t)k] + 1);
		}
		if (!v41 && nq)
			bin_int(&o, 3), bin_int(&o, (long long)nq), bin_int(&o, 2);
		for (size_t q = 0; q < nq; q++, id++) {
			if (v41 && (q == 0 || qref[q] != qref[q - 1])) {
				size_t run = 1;
				while (q + run < nq && qref[q + run] == qref[q])
					run++;
				bin_int(&o, 2), bin_int(&o, qref[q]), bin_int(&o, 3), bin_size(&o, run);
			}
			if (v41)
				bin_size(&o, id);
			else
				bin_int(&o, (long long)id), bin_int(&o, tag_surfaces ? qref[q] : 0), bin_int(&o, qref[q]);
			for (int k = 0; k < 4; k++)
				v41 ? bin_size(&o, (unsigned long long)quads[4 * q + (size_t)k] + 1)
				    : bin_int(&o, (long long)quads[4 * q + (size_t)k] + 1);
		}
		hexfmt_out_str(&o, "\n$EndElements\n");
		free(vols), free(surfs), free(ref), free(quads), free(qref);
		hexfmt_names_free(&names);
		return hexfmt_out_close(&o, err);
	}
	if (v41) {
		hexfmt_out_printf(&o, "$Entities\n0 0 %zu %zu\n", nsurf, nvol);
		for (int pass = 0; pass < 2; pass++)
			for (size_t i = 0; i < (pass ? nvol : nsurf); i++) {
				int32_t r = pass ? vols[i] : surfs[i];
				hexfmt_out_i64(&o, pass ? volume_entity(r, spare) : r);
				for (int c = 0; c < 6; c++) {
					hexfmt_out_char(&o, ' ');
					hexfmt_out_f64(&o, c < 3 ? lo[c] : hi[c - 3]);
				}
				if ((pass && r > 0) || (!pass && tag_surfaces))
					hexfmt_out_printf(&o, " 1 %ld 0\n", (long)r);
				else
					hexfmt_out_str(&o, " 0 0\n");
			}
		hexfmt_out_str(&o, "$EndEntities\n");
		hexfmt_out_printf(&o, "$Nodes\n1 %zu 1 %zu\n3 %ld 0 %zu\n", m->nnodes, m->nnodes, first_vol, m->nnodes);
		for (size_t i = 0; i < m->nnodes; i++) {
			hexfmt_out_i64(&o, (long long)i + 1);
			hexfmt_out_char(&o, '\n');
		}
	} else
		hexfmt_out_printf(&o, "$Nodes\n%zu\n", m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++) {
		if (!v41) {
			hexfmt_out_i64(&o, (long long)i + 1);
			hexfmt_out_char(&o, ' ');
		}
		for (int c = 0; c < 3; c++) {
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
			hexfmt_out_char(&o, c == 2 ? '\n' : ' ');
		}
	}
	hexfmt_out_str(&o, "$EndNodes\n");
	size_t total = m->nhexes + nq;
	if (v41)
		hexfmt_out_printf(&o, "$Elements\n%zu %zu 1 %zu\n", nblocks, total, total);
	else
		hexfmt_out_printf(&o, "$Elements\n%zu\n", total);
	size_t id = 1;
	long ent = 0;
	for (size_t h = 0; h < m->nhexes; h++, id++) {
		if (h == 0 || ref[h] != ref[h - 1])
			ent = volume_entity(ref[h], spare);
		if (v41) {
			if (h == 0 || ref[h] != ref[h - 1]) {
				size_t run = 1;
				while (h + run < m->nhexes && ref[h + run] == ref[h])
					run++;
				hexfmt_out_printf(&o, "3 %ld 5 %zu\n", ent, run);
			}
			hexfmt_out_i64(&o, (long long)id);
		} else
			hexfmt_out_printf(&o, "%zu 5 2 %ld %ld", id, (long)ref[h], ent);
		put_ids(&o, m->hex + 8 * h, 8);
	}
	for (size_t q = 0; q < nq; q++, id++) {
		if (v41) {
			if (q == 0 || qref[q] != qref[q - 1]) {
				size_t run = 1;
				while (q + run < nq && qref[q + run] == qref[q])
					run++;
				hexfmt_out_printf(&o, "2 %ld 3 %zu\n", (long)qref[q], run);
			}
			hexfmt_out_i64(&o, (long long)id);
		} else
			hexfmt_out_printf(&o, "%zu 3 2 %ld %ld", id, tag_surfaces ? (long)qref[q] : 0L, (long)qref[q]);
		put_ids(&o, quads + 4 * q, 4);
	}
	hexfmt_out_str(&o, "$EndElements\n");
	free(vols), free(surfs), free(ref), free(quads), free(qref);
	hexfmt_names_free(&names);
	return hexfmt_out_close(&o, err);
}
