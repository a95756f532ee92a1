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

static int get_count(struct hexfmt_lex *l, size_t *n, const char *what)
{
	long long v;
	if (hexfmt_i64(l, &v, what))
		return -1;
	if (v < 0 || v > 2000000000)
		return hexfmt_fail(l, "bad %s %lld", what, v);
	*n = (size_t)v;
	return 0;
}

static int get_int(struct hexfmt_lex *l, long long *v, const char *what) { return hexfmt_i64(l, v, what); }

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
	if (get_count(l, &n, "physical name count"))
		return -1;
	for (size_t i = 0; i < n; i++) {
		long long dim, tag;
		if (get_int(l, &dim, "a dimension") || get_int(l, &tag, "a physical tag"))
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
		if (get_count(l, &cnt[d], "entity count"))
			return -1;
	for (int d = 0; d < 4; d++)
		for (size_t i = 0; i < cnt[d]; i++) {
			long long tag, np, nb, v;
			double box;
			if (get_int(l, &tag, "an entity tag"))
				return -1;
			for (int k = 0; k < (d == 0 ? 3 : 6); k++)
				if (hexfmt_f64(l, &box, "a bounding box value"))
					return -1;
			if (get_int(l, &np, "a physical count"))
				return -1;
			if (np < 0 || np > 100000)
				return hexfmt_fail(l, "entity %lld: bad physical count", tag);
			for (long long k = 0; k < np; k++) {
				if (get_int(l, &v, "a physical tag"))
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
				if (get_int(l, &nb, "a bounding entity count"))
					return -1;
				if (nb < 0 || nb > 10000000)
					return hexfmt_fail(l, "entity %lld: bad bounding count", tag);
				for (long long k = 0; k < nb; k++)
					if (get_int(l, &v, "a bounding entity tag"))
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
		if (get_count(l, &nblocks, "entity block count") || get_count(l, &n, "node count") ||
		    get_int(l, &t, "min tag") || get_int(l, &t, "max tag"))
			return -1;
	} else if (get_count(l, &n, "node count"))
		return -1;
	if (hexfmt_claim(l, n, 8, "nodes")) /* a tag and 3 coordinates */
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
		if (v41 && (get_int(l, &edim, "entity dimension") || get_int(l, &etag, "entity tag") ||
		            get_int(l, &param, "parametric flag") || get_count(l, &nb, "block node count")))
			goto fail;
		if (done + nb > n) {
			hexfmt_fail(l, "node blocks hold more than the %zu nodes declared", n);
			goto fail;
		}
		if (v41 && hexfmt_i64s(l, &tags[done], nb, "a node tag"))
			goto fail;
		if (v41 && !param) {
			/* The common case in one sweep. */
			if (hexfmt_f64s(l, m->xyz + 3 * done, 3 * nb, "a coordinate"))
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
			if (!v41 && get_int(l, &tags[done + i], "a node tag"))
				goto fail;
			double *p = m->xyz + 3 * (done + i), u;
			if (hexfmt_f64s(l, p, 3, "a coordinate"))
				goto fail;
			if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
				hexfmt_fail(l, "node %lld has a non-finite coordinate", tags[done + i]);
				goto fail;
			}
			for (long long k = 0; param && k < edim; k++)
				if (hexfmt_f64(l, &u, "a parametric coordinate"))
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

static int read_elements(struct reader *r, int v41)
{
	struct hexfmt_lex *l = r->l;
	if (!r->have_map)
		return hexfmt_fail(l, "$Elements before $Nodes");
	size_t nblocks = 1, n = 0;
	long long t, vt[128];
	int32_t phys[64];
	if (v41) {
		if (get_count(l, &nblocks, "entity block count") || get_count(l, &n, "element count") ||
		    get_int(l, &t, "min tag") || get_int(l, &t, "max tag"))
			return -1;
	} else if (get_count(l, &n, "element count"))
		return -1;
	size_t done = 0;
	for (size_t b = 0; b < nblocks; b++) {
		long long edim = 0, etag = 0, type = 0;
		size_t nb = n;
		int nphys = 0;
		if (v41) {
			if (get_int(l, &edim, "entity dimension") || get_int(l, &etag, "entity tag") ||
			    get_int(l, &type, "element type") || get_count(l, &nb, "block element count"))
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
				if (hexfmt_i64s(l, vt, (size_t)type_nodes(type) + 1, "an element tag or node tag"))
					return -1;
				if (add_element(r, (long)type, (int)edim, (int32_t)etag, phys, nphys, vt + 1, type_nodes(type)))
					return -1;
				continue;
			}
			if (get_int(l, &t, "an element tag"))
				return -1;
			if (!v41) {
				long long ntags, tg;
				if (get_int(l, &type, "element type") || get_int(l, &ntags, "tag count"))
					return -1;
				if (!type_nodes(type))
					return hexfmt_fail(l, "unknown element type %lld", type);
				if (ntags < 0 || ntags > 64)
					return hexfmt_fail(l, "bad tag count %lld", ntags);
				nphys = 0, etag = 0;
				for (long long k = 0; k < ntags; k++) {
					if (get_int(l, &tg, "an element tag value"))
						return -1;
					if (k == 0 && tg != 0)
						phys[nphys++] = (int32_t)(tg < 0 ? -tg : tg);
					if (k == 1)
						etag = tg;
				}
			}
			int nv = type_nodes(type);
			if (hexfmt_i64s(l, vt, (size_t)nv, "a node tag"))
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
			if (hexfmt_f64(l, &version, "a version") || get_int(l, &ft, "a file type") || get_int(l, &ds, "a data size"))
				goto fail;
			if (ft != 0) {
				hexfmt_fail(l, "binary MSH is not supported (write ASCII: gmsh -save -format msh41 with Mesh.Binary=0)");
				goto fail;
			}
			if (version >= 4.1 && version < 5)
				v41 = 1;
			else if (!(version >= 2 && version < 3)) {
				hexfmt_fail(l, "MSH version %g is not supported (want 2.2 or 4.1)", version);
				goto fail;
			}
			hexfmt_line(l, NULL);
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
			if (read_entities(&r))
				goto fail;
		} else if (strcmp(w, "$Nodes") == 0) {
			if (read_nodes(&r, v41))
				goto fail;
		} else if (strcmp(w, "$Elements") == 0) {
			if (have_elements) {
				hexfmt_fail(l, "a second $Elements section");
				goto fail;
			}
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
	hexfmt_out_printf(&o, "$MeshFormat\n%s 0 8\n$EndMeshFormat\n", v41 ? "4.1" : "2.2");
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
