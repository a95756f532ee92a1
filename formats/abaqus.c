/*
 * Abaqus .inp.  *Node and *Element (type C3D8, C3D8R, C3D8I, C3D8H, ... every 8-node brick)
 * anywhere: at the top level, in *Part, in *Instance.  When the file has instances, the mesh
 * is the instances (a part's mesh is copied into each *Instance part=NAME, moved by the
 * instance's translation and rotation lines) plus top-level nodes and elements; otherwise it
 * is everything defined.  *Nset / *Elset (with GENERATE, set names inside lists, instance=)
 * and *Element elset= become node and hex sets; labels are local to their part or instance.
 * Nodes and hexes keep file order.  Other element types are non-hex cells; keywords that carry
 * no mesh (*Surface, *Material, *Step ...) are skipped and named in one warning.
 */
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

struct scope {
	char name[128];
	int kind;        /* 0 top level, 1 part, 2 instance */
	int part;        /* instance: scope index of its part, -1 when none */
	int instances;   /* part: how many instances copy it */
	struct hexfmt_idmap nodes, elems;
};

struct aset {
	char name[128];
	int elem;        /* 1 elset, 0 nset */
	int scope;
	long long *labels;
	size_t n, cap;
	char **refs;     /* names of other sets in the list */
	size_t nrefs;
};

struct node {
	long long label;
	int scope;
	double x[3];
};

struct elem {
	long long label;
	long line;
	int scope;
	int hex;
	long long v[8];
};

struct ab {
	struct hexfmt_lex *l;
	struct hexfmt_extra *x;
	struct scope *sc;
	size_t nsc, capsc;
	struct node *nodes;
	size_t nnodes, capnodes;
	struct elem *elems;
	size_t nelems, capelems;
	struct aset *sets;
	size_t nsets, capsets;
	char skipped[400];
};

static void *grow(void *p, size_t *cap, size_t need, size_t size)
{
	if (need <= *cap)
		return p;
	size_t c = *cap ? *cap : 64;
	while (c < need)
		c *= 2;
	void *q = realloc(p, c * size);
	if (q)
		*cap = c;
	return q;
}

/* Case-insensitive compare of a keyword. */
static int kweq(const char *a, const char *b)
{
	for (; *a && *b; a++, b++)
		if (tolower((unsigned char)*a) != tolower((unsigned char)*b))
			return 0;
	return *a == *b;
}

/* Split a line at commas into trimmed fields (in place). */
static int fields(char *s, char **f, int max)
{
	int n = 0;
	for (;;) {
		while (*s == ' ' || *s == '\t')
			s++;
		char *start = s;
		while (*s && *s != ',')
			s++;
		char *end = s;
		while (end > start && (end[-1] == ' ' || end[-1] == '\t' || end[-1] == '\r'))
			end--;
		int last = *s == 0;
		*end = 0;
		if (n < max)
			f[n++] = start;
		if (last)
			return n;
		s++;
	}
}

/* Parameter value of key in the fields of a keyword line, or NULL. */
static const char *param(char **f, int n, const char *key)
{
	for (int i = 1; i < n; i++) {
		char *eq = strchr(f[i], '=');
		size_t k = eq ? (size_t)(eq - f[i]) : strlen(f[i]);
		char buf[64];
		if (k >= sizeof buf)
			continue;
		memcpy(buf, f[i], k);
		while (k && (buf[k - 1] == ' ' || buf[k - 1] == '\t'))
			k--;
		buf[k] = 0;
		if (kweq(buf, key)) {
			if (!eq)
				return "";
			eq++;
			while (*eq == ' ' || *eq == '\t')
				eq++;
			if (*eq == '"') {
				eq++;
				char *q = strchr(eq, '"');
				if (q)
					*q = 0;
			}
			return eq;
		}
	}
	return NULL;
}

static int parse_int(const char *s, long long *v)
{
	char *e;
	if (!*s)
		return -1;
	*v = strtoll(s, &e, 10);
	return *e ? -1 : 0;
}

static int parse_real(const char *s, double *v)
{
	const char *e = hexfmt_parse_f64(s, v);
	return !e || *e ? -1 : 0;
}

static int add_scope(struct ab *a, const char *name, int kind)
{
	struct scope *p = grow(a->sc, &a->capsc, a->nsc + 1, sizeof *p);
	if (!p)
		return -1;
	a->sc = p;
	struct scope *s = &a->sc[a->nsc];
	memset(s, 0, sizeof *s);
	snprintf(s->name, sizeof s->name, "%s", name);
	s->kind = kind, s->part = -1;
	return (int)a->nsc++;
}

static int find_scope(const struct ab *a, const char *name, int kind)
{
	for (size_t i = 0; i < a->nsc; i++)
		if (a->sc[i].kind == kind && kweq(a->sc[i].name, name))
			return (int)i;
	return -1;
}

static struct aset *add_set(struct ab *a, const char *name, int elem, int scope)
{
	struct aset *p = grow(a->sets, &a->capsets, a->nsets + 1, sizeof *p);
	if (!p)
		return NULL;
	a->sets = p;
	/* A set named twice in one scope accumulates. */
	for (size_t i = 0; i < a->nsets; i++)
		if (a->sets[i].elem == elem && a->sets[i].scope == scope && kweq(a->sets[i].name, name))
			return &a->sets[i];
	struct aset *s = &a->sets[a->nsets++];
	memset(s, 0, sizeof *s);
	snprintf(s->name, sizeof s->name, "%s", name);
	s->elem = elem, s->scope = scope;
	return s;
}

static int set_label(struct aset *s, long long v)
{
	long long *p = grow(s->labels, &s->cap, s->n + 1, sizeof *p);
	if (!p)
		return -1;
	s->labels = p;
	s->labels[s->n++] = v;
	return 0;
}

static void note_skipped(struct ab *a, const char *kw)
{
	if (strstr(a->skipped, kw))
		return;
	size_t len = strlen(a->skipped);
	if (len + strlen(kw) + 4 < sizeof a->skipped)
		snprintf(a->skipped + len, sizeof a->skipped - len, "%s*%s", len ? ", " : "", kw);
}

/* Copy the nodes, elements and sets of part p into instance scope s, moved by tr/rot. */
static int instantiate(struct ab *a, int p, int s, const double tr[3], const double rot[7], int have_rot)
{
	size_t nn = a->nnodes, ne = a->nelems, ns = a->nsets;
	for (size_t i = 0; i < nn; i++) {
		if (a->nodes[i].scope != p)
			continue;
		struct node *q = grow(a->nodes, &a->capnodes, a->nnodes + 1, sizeof *q);
		if (!q)
			return -1;
		a->nodes = q;
		struct node n = a->nodes[i];
		n.scope = s;
		for (int c = 0; c < 3; c++)
			n.x[c] += tr[c];
		if (have_rot) {
			double ax[3] = {rot[3] - rot[0], rot[4] - rot[1], rot[5] - rot[2]};
			double len = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
			if (len > 0) {
				for (int c = 0; c < 3; c++)
					ax[c] /= len;
				double th = rot[6] * 3.14159265358979323846 / 180, co = cos(th), si = sin(th);
				double v[3] = {n.x[0] - rot[0], n.x[1] - rot[1], n.x[2] - rot[2]};
				double d = ax[0] * v[0] + ax[1] * v[1] + ax[2] * v[2];
				double cr[3] = {ax[1] * v[2] - ax[2] * v[1], ax[2] * v[0] - ax[0] * v[2], ax[0] * v[1] - ax[1] * v[0]};
				for (int c = 0; c < 3; c++)
					n.x[c] = rot[c] + v[c] * co + cr[c] * si + ax[c] * d * (1 - co);
			}
		}
		a->nodes[a->nnodes++] = n;
	}
	for (size_t i = 0; i < ne; i++) {
		if (a->elems[i].scope != p)
			continue;
		struct elem *q = grow(a->elems, &a->capelems, a->nelems + 1, sizeof *q);
		if (!q)
			return -1;
		a->elems = q;
		a->elems[a->nelems] = a->elems[i];
		a->elems[a->nelems++].scope = s;
	}
	for (size_t i = 0; i < ns; i++) {
		if (a->sets[i].scope != p)
			continue;
		struct aset copy = a->sets[i];
		struct aset *d = add_set(a, copy.name, copy.elem, s);
		if (!d)
			return -1;
		for (size_t k = 0; k < copy.n; k++)
			if (set_label(d, copy.labels[k]))
				return -1;
		/* Set references are resolved by name in the same scope: copy the names. */
		if (copy.nrefs) {
			d->refs = malloc(copy.nrefs * sizeof *d->refs);
			if (!d->refs)
				return -1;
			for (size_t k = 0; k < copy.nrefs; k++) {
				size_t len = strlen(copy.refs[k]) + 1;
				if (!(d->refs[k] = malloc(len)))
					return -1;
				memcpy(d->refs[k], copy.refs[k], len);
				d->nrefs = k + 1;
			}
		}
	}
	a->sc[p].instances++;
	return 0;
}

/* Nodes per element of an Abaqus/CalculiX type name, from its family and the digits after it
 * (C3D20R 20, S4R 4, CPE8 8, T3D2 2, B31 2, B32 3 ...); -1 when unknown (then a record ends
 * on a line without a trailing comma).  hex: 1 for the 8-node bricks (C3D8, C3D8R, C3D8I,
 * C3D8H ...), 2 for the 20- and 27-node ones (C3D20, C3D20R, C3D27: the corners make the hex). */
static int elem_nodes(const char *type, int *hex)
{
	static const char *const family[] = {"DC3D", "C3D", "SFM3D", "M3D", "R3D", "CPEG", "CPS", "CPE", "CAX",
	                                     "CGAX", "DC2D", "SC", "S", "T3D", "T2D", "COH3D", "SPRINGA", "DASHPOTA"};
	char t[32];
	size_t n = 0;
	for (; type[n] && n + 1 < sizeof t; n++)
		t[n] = (char)toupper((unsigned char)type[n]);
	t[n] = 0;
	*hex = 0;
	if (strncmp(t, "C3D8", 4) == 0 && !isdigit((unsigned char)t[4]))
		*hex = 1;
	if ((strncmp(t, "C3D20", 5) == 0 || strncmp(t, "C3D27", 5) == 0) && !isdigit((unsigned char)t[5]))
		*hex = 2;
	if (t[0] == 'B' && (t[1] == '2' || t[1] == '3') && t[2] >= '1' && t[2] <= '3')
		return t[2] == '2' ? 3 : 2; /* beams: B31 2 nodes, B32 3, B33 2 */
	if (strcmp(t, "SPRINGA") == 0 || strcmp(t, "DASHPOTA") == 0)
		return 2;
	if (strcmp(t, "MASS") == 0 || strcmp(t, "ROTARYI") == 0)
		return 1;
	for (size_t i = 0; i < sizeof family / sizeof *family; i++) {
		size_t k = strlen(family[i]);
		if (strncmp(t, family[i], k) == 0 && isdigit((unsigned char)t[k])) {
			int v = atoi(t + k);
			return v >= 1 && v <= 27 ? v : -1;
		}
	}
	return -1;
}

static void ab_free(struct ab *a)
{
	for (size_t i = 0; i < a->nsc; i++) {
		hexfmt_idmap_free(&a->sc[i].nodes);
		hexfmt_idmap_free(&a->sc[i].elems);
	}
	for (size_t i = 0; i < a->nsets; i++) {
		free(a->sets[i].labels);
		for (size_t k = 0; k < a->sets[i].nrefs; k++)
			free(a->sets[i].refs[k]);
		free(a->sets[i].refs);
	}
	free(a->sc), free(a->nodes), free(a->elems), free(a->sets);
}

/* Mark the members of set s (recursively through referenced sets, depth-limited). */
static int mark_set(struct ab *a, const struct aset *s, uint8_t *mask, size_t limit, const int32_t *index_of,
                    int depth)
{
	const struct hexfmt_idmap *map = s->elem ? &a->sc[s->scope].elems : &a->sc[s->scope].nodes;
	for (size_t k = 0; k < s->n; k++) {
		int32_t i = hexfmt_idmap_get(map, s->labels[k]);
		if (i < 0)
			return hexfmt_fail(a->l, "%s %s refers to %s label %lld, which is not defined", s->elem ? "*Elset" : "*Nset",
			                   s->name, s->elem ? "element" : "node", s->labels[k]);
		int32_t j = index_of[i];
		if (j >= 0 && (size_t)j < limit)
			mask[j] = 1;
	}
	for (size_t r = 0; r < s->nrefs; r++) {
		const struct aset *t = NULL;
		for (size_t i = 0; i < a->nsets && !t; i++)
			if (a->sets[i].elem == s->elem && a->sets[i].scope == s->scope && kweq(a->sets[i].name, s->refs[r]))
				t = &a->sets[i];
		if (!t)
			return hexfmt_fail(a->l, "set %s refers to an undefined set %s", s->name, s->refs[r]);
		if (depth > 32)
			return hexfmt_fail(a->l, "set %s: references nest too deeply", s->name);
		if (mark_set(a, t, mask, limit, index_of, depth + 1))
			return -1;
	}
	return 0;
}

struct hex_mesh *hexfmt_read_abaqus(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct ab a;
	memset(&a, 0, sizeof a);
	a.l = l, a.x = x;
	struct hex_mesh *m = NULL;
	int32_t *node_index = NULL, *elem_index = NULL;
	uint8_t *mask = NULL;
	char *f[64], kwline[4096];
	int top = add_scope(&a, "", 0), cur = top, part = -1, inst = -1;
	int mode = 0; /* 0 skip data, 1 nodes, 2 elements, 3 set, 4 instance transform */
	int nper = 8, hextype = 0, generate = 0, transform_lines = 0, any_instance = 0;
	size_t midside = 0; /* 20-node bricks read as their corner hexes */
	char etype[64] = "";
	struct aset *set = NULL, *eset = NULL;
	double tr[3] = {0, 0, 0}, rot[7] = {0};
	int have_rot = 0, pending_part = -1;
	long long rec[128];
	int nrec = 0;
	long rec_line = 0;
	if (top < 0)
		goto nomem;
	for (;;) {
		char *s = hexfmt_line(l, NULL);
		if (!s) {
			if (l->err->status)
				goto fail;
			break;
		}
		long line = l->line - 1;
		while (*s == ' ' || *s == '\t')
			s++;
		if (!*s || (s[0] == '*' && s[1] == '*'))
			continue;
		if (s[0] == '*') {
			/* A keyword line ending with a comma continues on the next line. */
			size_t klen = strlen(s);
			if (klen >= sizeof kwline) {
				l->line = line;
				hexfmt_fail(l, "keyword line too long");
				goto fail;
			}
			memcpy(kwline, s, klen + 1);
			s = kwline;
			for (;;) {
				while (klen && (s[klen - 1] == ' ' || s[klen - 1] == '\t' || s[klen - 1] == '\r'))
					s[--klen] = 0;
				if (!klen || s[klen - 1] != ',')
					break;
				char *more = hexfmt_line(l, NULL);
				if (!more)
					break;
				size_t mlen = strlen(more);
				if (klen + mlen + 1 >= sizeof kwline) {
					l->line = line;
					hexfmt_fail(l, "keyword line too long");
					goto fail;
				}
				memcpy(s + klen, more, mlen + 1);
				klen += mlen;
			}
			if (mode == 2 && nrec) {
				l->line = rec_line;
				hexfmt_fail(l, "element record ends after %d values", nrec);
				goto fail;
			}
			if (mode == 4 && pending_part >= 0 && instantiate(&a, pending_part, inst, tr, rot, have_rot))
				goto nomem;
			pending_part = -1;
			mode = 0;
			int n = fields(s + 1, f, 64);
			const char *kw = f[0];
			if (kweq(kw, "Part")) {
				const char *nm = param(f, n, "name");
				if (!nm) {
					l->line = line;
					hexfmt_fail(l, "*Part without name=");
					goto fail;
				}
				if ((part = add_scope(&a, nm, 1)) < 0)
					goto nomem;
				cur = part;
			} else if (kweq(kw, "End Part")) {
				cur = top, part = -1;
			} else if (kweq(kw, "Assembly") || kweq(kw, "End Assembly")) {
				cur = top;
			} else if (kweq(kw, "Instance")) {
				const char *nm = param(f, n, "name"), *pt = param(f, n, "part");
				if (!nm) {
					l->line = line;
					hexfmt_fail(l, "*Instance without name=");
					goto fail;
				}
				if ((inst = add_scope(&a, nm, 2)) < 0)
					goto nomem;
				any_instance = 1;
				a.sc[inst].part = pt ? find_scope(&a, pt, 1) : -1;
				if (pt && a.sc[inst].part < 0) {
					l->line = line;
					hexfmt_fail(l, "*Instance %s: part %s is not defined", nm, pt);
					goto fail;
				}
				cur = inst;
				mode = 4, transform_lines = 0, have_rot = 0;
				tr[0] = tr[1] = tr[2] = 0;
				pending_part = a.sc[inst].part;
			} else if (kweq(kw, "End Instance")) {
				cur = top, inst = -1;
			} else if (kweq(kw, "Node")) {
				mode = 1;
				const char *ns = param(f, n, "nset");
				set = ns ? add_set(&a, ns, 0, cur) : NULL;
				if (ns && !set)
					goto nomem;
			} else if (kweq(kw, "Element")) {
				const char *t = param(f, n, "type"), *es = param(f, n, "elset");
				if (!t) {
					l->line = line;
					hexfmt_fail(l, "*Element without type=");
					goto fail;
				}
				snprintf(etype, sizeof etype, "%s", t);
				nper = elem_nodes(t, &hextype);
				mode = 2, nrec = 0;
				eset = es ? add_set(&a, es, 1, cur) : NULL;
				if (es && !eset)
					goto nomem;
			} else if (kweq(kw, "Nset") || kweq(kw, "Elset")) {
				int elem = kweq(kw, "Elset");
				const char *nm = param(f, n, elem ? "elset" : "nset"), *in = param(f, n, "instance");
				if (!nm) {
					l->line = line;
					hexfmt_fail(l, "*%s without %s=", elem ? "Elset" : "Nset", elem ? "elset" : "nset");
					goto fail;
				}
				int sc = cur;
				if (in && (sc = find_scope(&a, in, 2)) < 0) {
					l->line = line;
					hexfmt_fail(l, "*%s %s: instance %s is not defined", elem ? "Elset" : "Nset", nm, in);
					goto fail;
				}
				generate = param(f, n, "generate") != NULL;
				if (!(set = add_set(&a, nm, elem, sc)))
					goto nomem;
				mode = 3;
			} else if (kweq(kw, "Include")) {
				const char *in = param(f, n, "input");
				l->line = line;
				hexfmt_fail(l, "*Include%s%s is not supported: merge the included file into the deck", in ? ", input=" : "",
				            in ? in : "");
				goto fail;
			} else if (!kweq(kw, "Heading") && !kweq(kw, "Preprint")) {
				note_skipped(&a, kw);
			}
			continue;
		}
		/* A data line. */
		size_t slen = strlen(s);
		while (slen && (s[slen - 1] == ' ' || s[slen - 1] == '\t' || s[slen - 1] == '\r'))
			slen--;
		int trailing_comma = slen && s[slen - 1] == ',';
		int n = fields(s, f, 64);
		if (n && !*f[n - 1])
			n--; /* trailing comma */
		if (mode == 1) {
			long long lab;
			struct node nd = {0, cur, {0, 0, 0}};
			if (n < 3 || n > 4 || parse_int(f[0], &lab)) {
				l->line = line;
				hexfmt_fail(l, "*Node: expected 'label, x, y[, z]'");
				goto fail;
			}
			for (int c = 0; c + 1 < n; c++)
				if (parse_real(f[c + 1], &nd.x[c]) || !isfinite(nd.x[c])) {
					l->line = line;
					hexfmt_fail(l, "*Node %lld: bad coordinate '%.30s'", lab, f[c + 1]);
					goto fail;
				}
			nd.label = lab;
			struct node *p = grow(a.nodes, &a.capnodes, a.nnodes + 1, sizeof *p);
			if (!p)
				goto nomem;
			a.nodes = p;
			a.nodes[a.nnodes++] = nd;
			if (set && set_label(set, lab))
				goto nomem;
		} else if (mode == 2) {
			if (!nrec)
				rec_line = line;
			for (int i = 0; i < n; i++) {
				if (nrec >= 128 || parse_int(f[i], &rec[nrec])) {
					l->line = line;
					hexfmt_fail(l, "*Element: bad value '%.30s'", f[i]);
					goto fail;
				}
				nrec++;
			}
			/* A record of a known size ends at its last node, whatever the commas (CalculiX
			 * ends lines with one); of an unknown size at a line without a trailing comma. */
			int continued = trailing_comma && nper < 0;
			if ((nper > 0 && nrec < nper + 1) || continued)
				continue;
			if (nper > 0 && nrec > nper + 1) {
				l->line = line;
				hexfmt_fail(l, "*Element type %s: %d node labels (want %d)", etype, nrec - 1, nper);
				goto fail;
			}
			if (!hextype) {
				/* Kept by label only, so sets that list it stay valid (it is dropped). */
				hexfmt_nonhex(x, etype);
				struct elem *p = grow(a.elems, &a.capelems, a.nelems + 1, sizeof *p);
				if (!p)
					goto nomem;
				a.elems = p;
				a.elems[a.nelems++] = (struct elem){rec[0], rec_line, cur, 0, {0}};
			} else {
				struct elem *p = grow(a.elems, &a.capelems, a.nelems + 1, sizeof *p);
				if (!p)
					goto nomem;
				a.elems = p;
				struct elem *e = &a.elems[a.nelems++];
				e->label = rec[0], e->scope = cur, e->hex = 1, e->line = rec_line;
				memcpy(e->v, rec + 1, 8 * sizeof *rec); /* C3D20: the 8 corners come first */
				midside += hextype == 2;
				if (eset && set_label(eset, rec[0]))
					goto nomem;
			}
			nrec = 0;
		} else if (mode == 3) {
			if (generate) {
				long long g[3] = {0, 0, 1};
				if (n < 2 || n > 3 || parse_int(f[0], &g[0]) || parse_int(f[1], &g[1]) || (n == 3 && parse_int(f[2], &g[2])) ||
				    g[2] < 1 || g[1] < g[0] || (g[1] - g[0]) / g[2] > 100000000) {
					l->line = line;
					hexfmt_fail(l, "set %s: GENERATE wants 'first, last[, step]'", set->name);
					goto fail;
				}
				for (long long v = g[0]; v <= g[1]; v += g[2])
					if (set_label(set, v))
						goto nomem;
			} else
				for (int i = 0; i < n; i++) {
					long long v;
					if (parse_int(f[i], &v) == 0) {
						if (set_label(set, v))
							goto nomem;
					} else if (*f[i]) {
						char **r = realloc(set->refs, (set->nrefs + 1) * sizeof *r);
						if (!r)
							goto nomem;
						set->refs = r;
						size_t len = strlen(f[i]) + 1;
						if (!(set->refs[set->nrefs] = malloc(len)))
							goto nomem;
						memcpy(set->refs[set->nrefs++], f[i], len);
					}
				}
		} else if (mode == 4 && transform_lines < 2) {
			double v[7];
			for (int i = 0; i < n && i < 7; i++)
				if (parse_real(f[i], &v[i])) {
					l->line = line;
					hexfmt_fail(l, "*Instance: bad transform value '%.30s'", f[i]);
					goto fail;
				}
			if (transform_lines == 0 && n == 3)
				memcpy(tr, v, sizeof tr);
			else if (transform_lines == 1 && n == 7)
				memcpy(rot, v, sizeof rot), have_rot = 1;
			else {
				l->line = line;
				hexfmt_fail(l, "*Instance: expected a translation (3 values) then a rotation (7 values)");
				goto fail;
			}
			transform_lines++;
		}
	}
	if (mode == 4 && pending_part >= 0 && instantiate(&a, pending_part, inst, tr, rot, have_rot))
		goto nomem;
	if (mode == 2 && nrec) {
		hexfmt_fail(l, "truncated: element record ends after %d values", nrec);
		goto fail;
	}
	/* Live scopes: instances and the top level when there are instances, else everything. */
	uint8_t live[1024];
	if (a.nsc > sizeof live) {
		hexfmt_fail(l, "more than %zu parts and instances", sizeof live);
		goto fail;
	}
	for (size_t i = 0; i < a.nsc; i++)
		live[i] = !any_instance || a.sc[i].kind != 1;
	/* Label maps per scope. */
	long long *labels = malloc((a.nnodes + a.nelems + 1) * sizeof *labels);
	int32_t *pos = malloc((a.nnodes + a.nelems + 1) * sizeof *pos);
	node_index = malloc((a.nnodes + 1) * sizeof *node_index);
	elem_index = malloc((a.nelems + 1) * sizeof *elem_index);
	if (!labels || !pos || !node_index || !elem_index) {
		free(labels), free(pos);
		goto nomem;
	}
	for (size_t sc = 0; sc < a.nsc; sc++)
		for (int kind = 0; kind < 2; kind++) {
			size_t k = 0;
			size_t total = kind ? a.nelems : a.nnodes;
			for (size_t i = 0; i < total; i++)
				if ((kind ? a.elems[i].scope : a.nodes[i].scope) == (int)sc) {
					labels[k] = kind ? a.elems[i].label : a.nodes[i].label;
					pos[k++] = (int32_t)i;
				}
			long long dup;
			struct hexfmt_idmap *map = kind ? &a.sc[sc].elems : &a.sc[sc].nodes;
			int rc = hexfmt_idmap_build(map, labels, k, &dup);
			if (rc == -2) {
				free(labels), free(pos);
				goto nomem;
			}
			if (rc == -1) {
				free(labels), free(pos);
				hexfmt_fail(l, "%s label %lld defined twice%s%s", kind ? "element" : "node", dup,
				            a.sc[sc].name[0] ? " in " : "", a.sc[sc].name);
				goto fail;
			}
			/* Turn the map's values into global indices. */
			if (map->dense) {
				for (long long i = 0; i < map->span; i++)
					if (map->index[i] >= 0)
						map->index[i] = pos[map->index[i]];
			} else
				for (size_t i = 0; i < map->n; i++)
					map->vals[i] = pos[map->vals[i]];
		}
	free(labels), free(pos);
	if (!(m = hex_mesh_new()))
		goto nomem;
	size_t nn = 0, nh = 0;
	for (size_t i = 0; i < a.nnodes; i++)
		nn += live[a.nodes[i].scope];
	for (size_t i = 0; i < a.nelems; i++)
		nh += live[a.elems[i].scope] && a.elems[i].hex;
	if (hex_mesh_reserve(m, nn, nh))
		goto nomem;
	for (size_t i = 0; i < a.nnodes; i++) {
		node_index[i] = -1;
		if (live[a.nodes[i].scope]) {
			node_index[i] = (int32_t)m->nnodes;
			memcpy(m->xyz + 3 * m->nnodes++, a.nodes[i].x, sizeof a.nodes[i].x);
		}
	}
	for (size_t i = 0; i < a.nelems; i++) {
		elem_index[i] = -1;
		const struct elem *e = &a.elems[i];
		if (!live[e->scope] || !e->hex)
			continue;
		int32_t v[8];
		for (int k = 0; k < 8; k++) {
			int32_t j = hexfmt_idmap_get(&a.sc[e->scope].nodes, e->v[k]);
			if (j < 0 || node_index[j] < 0) {
				l->line = e->line;
				hexfmt_fail(l, "element %lld%s%s refers to node %lld, which is not defined", e->label,
				            a.sc[e->scope].name[0] ? " of " : "", a.sc[e->scope].name, e->v[k]);
				goto fail;
			}
			v[k] = node_index[j];
		}
		elem_index[i] = (int32_t)m->nhexes;
		hex_mesh_add_hex(m, v);
	}
	/* Sets of live scopes; names qualified by the instance when a part is instanced twice. */
	if (!(mask = malloc((nn > nh ? nn : nh) + 1)))
		goto nomem;
	for (size_t i = 0; i < a.nsets; i++) {
		const struct aset *s = &a.sets[i];
		if (!live[s->scope])
			continue;
		size_t limit = s->elem ? m->nhexes : m->nnodes;
		memset(mask, 0, limit + 1);
		if (mark_set(&a, s, mask, limit, s->elem ? elem_index : node_index, 0))
			goto fail;
		const struct scope *sc = &a.sc[s->scope];
		char want[300], name[300];
		if (sc->kind == 2 && sc->part >= 0 && a.sc[sc->part].instances > 1)
			snprintf(want, sizeof want, "%s.%s", sc->name, s->name);
		else
			snprintf(want, sizeof want, "%s", s->name);
		hexfmt_unique_name(m, HEX_SEC_SET, want, name, sizeof name);
		size_t cnt = 0;
		for (size_t k = 0; k < limit; k++)
			cnt += mask[k];
		struct hex_section *sec = hex_mesh_add_section(m, HEX_SEC_SET, name, s->elem ? HEX_ATTACH_HEXID : HEX_ATTACH_NODEID,
		                                               HEX_I32, 1, cnt);
		if (!sec)
			goto nomem;
		cnt = 0;
		for (size_t k = 0; k < limit; k++)
			if (mask[k])
				sec->i32[cnt++] = (int32_t)k;
	}
	if (a.skipped[0])
		hexfmt_warn(l, "skipped keywords without mesh data: %s", a.skipped);
	if (midside)
		hexfmt_warn(l, "%zu quadratic bricks (C3D20, C3D27) read as the hexes of their 8 corners (other nodes kept unconnected)",
		            midside);
	goto done;
nomem:
	hexfmt_nomem(l);
fail:
	hex_mesh_free(m);
	m = NULL;
done:
	free(node_index), free(elem_index), free(mask);
	ab_free(&a);
	return m;
}

static int abaqus_handled(const struct hex_section *s)
{
	return hexfmt_is_set(s, HEX_ATTACH_HEXID) || hexfmt_is_set(s, HEX_ATTACH_NODEID);
}

int hexfmt_write_abaqus(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "Abaqus", "", 0};
	hexfmt_lose_others(m, &loss, abaqus_handled);
	int rc = hexfmt_loss_finish(&loss, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f))
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	hexfmt_out_printf(&o, "*Heading\n written by hexkit %s\n*Node\n", HEX_VERSION);
	for (size_t i = 0; i < m->nnodes; i++) {
		hexfmt_out_i64(&o, (long long)i + 1);
		for (int c = 0; c < 3; c++) {
			hexfmt_out_str(&o, ", ");
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
		}
		hexfmt_out_char(&o, '\n');
	}
	hexfmt_out_str(&o, "*Element, type=C3D8\n");
	for (size_t h = 0; h < m->nhexes; h++) {
		hexfmt_out_i64(&o, (long long)h + 1);
		for (int k = 0; k < 8; k++) {
			hexfmt_out_str(&o, ", ");
			hexfmt_out_i64(&o, m->hex[8 * h + (size_t)k] + 1);
		}
		hexfmt_out_char(&o, '\n');
	}
	for (size_t i = 0; i < m->nsections; i++) {
		const struct hex_section *s = &m->sections[i];
		if (!abaqus_handled(s))
			continue;
		int elem = s->attach == HEX_ATTACH_HEXID;
		hexfmt_out_printf(&o, "*%s, %s=%s\n", elem ? "Elset" : "Nset", elem ? "elset" : "nset", s->name);
		for (size_t k = 0; k < s->count; k++) {
			hexfmt_out_i64(&o, s->i32[k] + 1);
			hexfmt_out_str(&o, k + 1 == s->count || k % 16 == 15 ? "\n" : ", ");
		}
	}
	return hexfmt_out_close(&o, err);
}
