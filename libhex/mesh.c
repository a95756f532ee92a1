/* The mesh container: nodes, hexes and an ordered list of typed sections. */
#include <stdlib.h>
#include <string.h>

#include "alloc_impl.h"
#include "hex.h"

const int hex_edge_nodes[12][2] = {
	{0, 1}, {1, 2}, {3, 2}, {0, 3}, {4, 5}, {5, 6}, {7, 6}, {4, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
/* Classes of parallel edges: 0 = along 0-1, 1 = along 0-3, 2 = along 0-4. */
const int hex_edge_class[12] = {0, 1, 0, 1, 0, 1, 0, 1, 2, 2, 2, 2};
/* Outward normals by the right-hand rule for a right-handed hex. */
const int hex_face_nodes[6][4] = {
	{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
const int hex_face_opposite[6] = {1, 0, 4, 5, 2, 3};

static char *dupstr(const char *s)
{
	size_t n = strlen(s) + 1;
	char *d = malloc(n);
	if (d)
		memcpy(d, s, n);
	return d;
}

struct hex_mesh *hex_mesh_new(void) { return calloc(1, sizeof(struct hex_mesh)); }

void hex_section_clear(struct hex_section *s)
{
	if (s->text)
		for (size_t i = 0; i < s->count; i++)
			free(s->text[i]);
	hexi_big_free(s->text);
	hexi_big_free(s->f64);
	hexi_big_free(s->i32);
	free(s->keyword);
	free(s->name);
	memset(s, 0, sizeof *s);
}

void hex_mesh_free(struct hex_mesh *m)
{
	if (!m)
		return;
	for (size_t i = 0; i < m->nsections; i++)
		hex_section_clear(&m->sections[i]);
	free(m->sections);
	hexi_big_free(m->xyz);
	hexi_big_free(m->hex);
	free(m);
}

int hex_mesh_reserve(struct hex_mesh *m, size_t nnodes, size_t nhexes)
{
	if (nnodes > m->capnodes) {
		double *x = hexi_big_realloc(m->xyz, 3 * nnodes * sizeof *x);
		if (!x)
			return HEX_ENOMEM;
		m->xyz = x;
		m->capnodes = nnodes;
	}
	if (nhexes > m->caphexes) {
		int32_t *h = hexi_big_realloc(m->hex, 8 * nhexes * sizeof *h);
		if (!h)
			return HEX_ENOMEM;
		m->hex = h;
		m->caphexes = nhexes;
	}
	return HEX_OK;
}

int32_t hex_mesh_add_node(struct hex_mesh *m, double x, double y, double z)
{
	if (m->nnodes == m->capnodes &&
	    hex_mesh_reserve(m, m->capnodes ? 2 * m->capnodes : 64, m->caphexes))
		return -1;
	double *p = m->xyz + 3 * m->nnodes;
	p[0] = x, p[1] = y, p[2] = z;
	return (int32_t)m->nnodes++;
}

int32_t hex_mesh_add_hex(struct hex_mesh *m, const int32_t nodes[8])
{
	if (m->nhexes == m->caphexes &&
	    hex_mesh_reserve(m, m->capnodes, m->caphexes ? 2 * m->caphexes : 64))
		return -1;
	memcpy(m->hex + 8 * m->nhexes, nodes, 8 * sizeof *nodes);
	return (int32_t)m->nhexes++;
}

static size_t type_size(int type)
{
	return type == HEX_F64 ? sizeof(double) : type == HEX_I32 ? sizeof(int32_t) : sizeof(char *);
}

int hex_section_resize(struct hex_section *s, size_t count)
{
	size_t per = s->type == HEX_TEXT ? 1 : (size_t)s->ncomp;
	size_t oldn = s->count * per, newn = count * per;
	void **slot = s->type == HEX_F64 ? (void **)&s->f64 : s->type == HEX_I32 ? (void **)&s->i32
	                                                                         : (void **)&s->text;
	if (s->type == HEX_TEXT)
		for (size_t i = count; i < s->count; i++)
			free(s->text[i]);
	void *p = hexi_big_realloc(*slot, (newn ? newn : 1) * type_size(s->type));
	if (!p)
		return HEX_ENOMEM;
	if (newn > oldn)
		memset((char *)p + oldn * type_size(s->type), 0, (newn - oldn) * type_size(s->type));
	*slot = p;
	s->count = count;
	return HEX_OK;
}

struct hex_section *hex_mesh_find(const struct hex_mesh *m, const char *keyword, const char *name)
{
	for (size_t i = 0; i < m->nsections; i++) {
		struct hex_section *s = &m->sections[i];
		if (strcmp(s->keyword, keyword) == 0 && (!name || strcmp(s->name, name) == 0))
			return s;
	}
	return NULL;
}

struct hex_section *hex_mesh_add_section(struct hex_mesh *m, const char *keyword, const char *name,
                                         int attach, int type, int ncomp, size_t count)
{
	if (m->nsections == m->capsections) {
		size_t cap = m->capsections ? 2 * m->capsections : 8;
		struct hex_section *p = realloc(m->sections, cap * sizeof *p);
		if (!p)
			return NULL;
		m->sections = p;
		m->capsections = cap;
	}
	struct hex_section *s = &m->sections[m->nsections];
	memset(s, 0, sizeof *s);
	s->keyword = dupstr(keyword);
	s->name = dupstr(name && *name ? name : "-");
	s->attach = attach;
	s->type = type;
	s->ncomp = type == HEX_TEXT ? 1 : ncomp;
	if (!s->keyword || !s->name || hex_section_resize(s, count)) {
		hex_section_clear(s);
		return NULL;
	}
	m->nsections++;
	return s;
}

void hex_mesh_remove_section(struct hex_mesh *m, struct hex_section *s)
{
	size_t i = (size_t)(s - m->sections);
	if (i >= m->nsections)
		return;
	hex_section_clear(s);
	memmove(s, s + 1, (m->nsections - i - 1) * sizeof *s);
	m->nsections--;
}

static int copy_section(struct hex_section *d, const struct hex_section *s)
{
	memset(d, 0, sizeof *d);
	d->keyword = dupstr(s->keyword);
	d->name = dupstr(s->name);
	d->attach = s->attach, d->type = s->type, d->ncomp = s->ncomp;
	if (!d->keyword || !d->name || hex_section_resize(d, s->count))
		return HEX_ENOMEM;
	size_t n = s->count * (size_t)s->ncomp;
	if (s->type == HEX_F64 && n)
		memcpy(d->f64, s->f64, n * sizeof *d->f64);
	else if (s->type == HEX_I32 && n)
		memcpy(d->i32, s->i32, n * sizeof *d->i32);
	else if (s->type == HEX_TEXT)
		for (size_t i = 0; i < s->count; i++)
			if (!(d->text[i] = dupstr(s->text[i] ? s->text[i] : "")))
				return HEX_ENOMEM;
	return HEX_OK;
}

struct hex_mesh *hex_mesh_clone(const struct hex_mesh *m)
{
	struct hex_mesh *c = hex_mesh_new();
	if (!c || hex_mesh_reserve(c, m->nnodes, m->nhexes))
		goto fail;
	if (m->nnodes)
		memcpy(c->xyz, m->xyz, 3 * m->nnodes * sizeof *c->xyz);
	if (m->nhexes)
		memcpy(c->hex, m->hex, 8 * m->nhexes * sizeof *c->hex);
	c->nnodes = m->nnodes, c->nhexes = m->nhexes;
	if (m->nsections) {
		c->sections = calloc(m->nsections, sizeof *c->sections);
		if (!c->sections)
			goto fail;
		c->capsections = m->nsections;
		for (size_t i = 0; i < m->nsections; i++) {
			c->nsections = i + 1;
			if (copy_section(&c->sections[i], &m->sections[i]))
				goto fail;
		}
	}
	return c;
fail:
	hex_mesh_free(c);
	return NULL;
}

uint8_t *hex_mesh_set_mask(const struct hex_mesh *m, const char *name, struct hex_err *err)
{
	const struct hex_section *s = NULL;
	for (size_t i = 0; i < m->nsections; i++)
		if (strcmp(m->sections[i].keyword, HEX_SEC_SET) == 0 &&
		    m->sections[i].attach == HEX_ATTACH_HEXID && strcmp(m->sections[i].name, name) == 0)
			s = &m->sections[i];
	if (!s) {
		hex_err_set(err, HEX_EARG, "no hex set named '%s' in the mesh", name);
		return NULL;
	}
	uint8_t *mask = calloc(m->nhexes ? m->nhexes : 1, 1);
	if (!mask) {
		hex_err_set(err, HEX_ENOMEM, "out of memory");
		return NULL;
	}
	for (size_t i = 0; i < s->count * (size_t)s->ncomp; i++)
		if (s->i32[i] >= 0 && (size_t)s->i32[i] < m->nhexes)
			mask[s->i32[i]] = 1;
	return mask;
}

int hex_mesh_set_from_mask(struct hex_mesh *m, const char *name, const uint8_t *mask)
{
	size_t n = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		n += mask[h] != 0;
	struct hex_section *s = NULL;
	for (size_t i = 0; i < m->nsections; i++)
		if (strcmp(m->sections[i].keyword, HEX_SEC_SET) == 0 &&
		    m->sections[i].attach == HEX_ATTACH_HEXID && strcmp(m->sections[i].name, name) == 0)
			s = &m->sections[i];
	if (s) {
		if (s->ncomp != 1 || hex_section_resize(s, n))
			return HEX_ENOMEM;
	} else if (!(s = hex_mesh_add_section(m, HEX_SEC_SET, name, HEX_ATTACH_HEXID, HEX_I32, 1, n)))
		return HEX_ENOMEM;
	n = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (mask[h])
			s->i32[n++] = (int32_t)h;
	return HEX_OK;
}

int hex_mesh_node_dim(const struct hex_mesh *m, int32_t n, int32_t *entity)
{
	const struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	if (!g || g->attach != HEX_ATTACH_NODE || g->type != HEX_I32 || g->ncomp < 2 ||
	    (size_t)n >= g->count) {
		if (entity)
			*entity = 0;
		return 3;
	}
	if (entity)
		*entity = g->i32[2 * (size_t)n + 1];
	return g->i32[2 * (size_t)n];
}

int hex_mesh_add_history(struct hex_mesh *m, const char *tool, int argc, char **argv)
{
	size_t len = strlen(tool) + strlen(HEX_VERSION) + 2;
	for (int i = 1; i < argc; i++)
		len += strlen(argv[i]) + 1;
	char *line = malloc(len + 1), *p = line;
	if (!line)
		return HEX_ENOMEM;
	p += sprintf(p, "%s %s", tool, HEX_VERSION);
	for (int i = 1; i < argc; i++) {
		*p++ = ' ';
		/* One record is one line: newlines in arguments become spaces. */
		for (const char *a = argv[i]; *a; a++)
			*p++ = (*a == '\n' || *a == '\r') ? ' ' : *a;
	}
	*p = 0;
	struct hex_section *s = NULL;
	for (size_t i = 0; i < m->nsections; i++)
		if (strcmp(m->sections[i].keyword, HEX_SEC_HISTORY) == 0 &&
		    m->sections[i].type == HEX_TEXT)
			s = &m->sections[i];
	if (!s && !(s = hex_mesh_add_section(m, HEX_SEC_HISTORY, "-", HEX_ATTACH_GLOBAL, HEX_TEXT, 1, 0))) {
		free(line);
		return HEX_ENOMEM;
	}
	if (hex_section_resize(s, s->count + 1)) {
		free(line);
		return HEX_ENOMEM;
	}
	s->text[s->count - 1] = line;
	return HEX_OK;
}

static int cmp_i32(const void *a, const void *b)
{
	int32_t x = *(const int32_t *)a, y = *(const int32_t *)b;
	return (x > y) - (x < y);
}

/* Move records of size rec from old id i to map[i] (first old id wins for merged ones), into
 * dst, which may be src itself when the map compacts (map[i] <= i: moving runs upwards in
 * order never overwrites a record still to be moved).  Consecutive ids going to
 * consecutive free ids move as one run: one memmove instead of one per record. */
static void move_records(char *dst, const char *src, size_t rec, const int32_t *map, size_t oldn,
                         size_t newn, uint8_t *seen)
{
	for (size_t i = 0; i < oldn;) {
		int32_t j = map[i];
		if (!(j >= 0 && (size_t)j < newn && !seen[j])) {
			i++;
			continue;
		}
		size_t r = 1;
		while (i + r < oldn && map[i + r] == j + (int32_t)r && (size_t)j + r < newn && !seen[(size_t)j + r])
			r++;
		if (dst + (size_t)j * rec != src + i * rec)
			memmove(dst + (size_t)j * rec, src + i * rec, r * rec);
		memset(seen + j, 1, r);
		i += r;
	}
}

/* move_records for the connectivity moved down in place (map[i] <= i), its node ids from
 * first on remapped on the way (node_map): one pass instead of a remapping pass and a move. */
static void move_hexes_mapped(int32_t *hx, const int32_t *map, size_t oldn, size_t newn, uint8_t *seen,
                              const int32_t *node_map, int32_t first)
{
	for (size_t i = 0; i < oldn; i++) {
		int32_t j = map[i];
		if (!(j >= 0 && (size_t)j < newn && !seen[j]))
			continue;
		seen[j] = 1;
		int32_t *d = hx + 8 * (size_t)j;
		const int32_t *s = hx + 8 * i;
		if (d == s) {
			for (int k = 0; k < 8; k++)
				if (d[k] >= first)
					d[k] = node_map[d[k]];
		} else
			for (int k = 0; k < 8; k++)
				d[k] = s[k] >= first ? node_map[s[k]] : s[k];
	}
}

/* Remap one section after renumbering. */
static int renumber_section(struct hex_section *s, const int32_t *node_map, size_t old_nn,
                            size_t new_nn, const int32_t *hex_map, size_t old_nh, size_t new_nh, int node_compacts,
                            int hex_compacts)
{
	size_t per = s->type == HEX_TEXT ? 1 : (size_t)s->ncomp;
	if ((s->attach == HEX_ATTACH_NODE && node_map) || (s->attach == HEX_ATTACH_HEX && hex_map)) {
		const int32_t *map = s->attach == HEX_ATTACH_NODE ? node_map : hex_map;
		size_t oldn = s->attach == HEX_ATTACH_NODE ? old_nn : old_nh;
		size_t newn = s->attach == HEX_ATTACH_NODE ? new_nn : new_nh;
		if (s->count != oldn)
			return HEX_EDATA;
		size_t sz = type_size(s->type);
		char *src = s->type == HEX_F64 ? (char *)s->f64 : s->type == HEX_I32 ? (char *)s->i32
		                                                                     : (char *)s->text;
		if (s->type != HEX_TEXT && (s->attach == HEX_ATTACH_NODE ? node_compacts : hex_compacts)) {
			/* A compacting map moves the records down in place, as the coordinates are (no
			 * new mesh-sized array and its first-touch faults); new ids no old one maps to
			 * read zero, as in a fresh array. */
			uint8_t *seen = hexi_big_calloc_whole(newn + 1, 1); /* filled whole */
			if (!seen)
				return HEX_ENOMEM;
			move_records(src, src, per * sz, map, oldn, newn, seen);
			for (size_t j = 0; j < newn; j++)
				if (!seen[j])
					memset(src + j * per * sz, 0, per * sz);
			hexi_big_free(seen);
			s->count = newn;
			return HEX_OK;
		}
		char *dst = hexi_big_calloc_whole(newn * per + 1, sz); /* filled whole */
		uint8_t *seen = hexi_big_calloc_whole(newn + 1, 1); /* filled whole */
		if (!dst || !seen) {
			hexi_big_free(dst);
			hexi_big_free(seen);
			return HEX_ENOMEM;
		}
		/* The lowest old id wins for merged entities (callers combine values first). */
		if (s->type != HEX_TEXT)
			move_records(dst, src, per * sz, map, oldn, newn, seen);
		else
			for (size_t i = 0; i < oldn; i++) {
				int32_t j = map[i];
				if (j >= 0 && (size_t)j < newn && !seen[j]) {
					memcpy(dst + (size_t)j * per * sz, src + i * per * sz, per * sz);
					seen[j] = 1;
					s->text[i] = NULL;
				}
			}
		if (s->type == HEX_TEXT) {
			for (size_t i = 0; i < oldn; i++)
				free(s->text[i]);
			for (size_t j = 0; j < newn; j++) /* entities with no old record */
				if (!((char **)dst)[j])
					((char **)dst)[j] = calloc(1, 1);
		}
		hexi_big_free(seen);
		hexi_big_free(src);
		if (s->type == HEX_F64)
			s->f64 = (double *)dst;
		else if (s->type == HEX_I32)
			s->i32 = (int32_t *)dst;
		else
			s->text = (char **)dst;
		s->count = newn;
		return HEX_OK;
	}
	if (s->attach == HEX_ATTACH_NODEID || s->attach == HEX_ATTACH_HEXID || s->attach == HEX_ATTACH_EDGE) {
		const int32_t *map = s->attach == HEX_ATTACH_HEXID ? hex_map : node_map;
		size_t oldn = s->attach == HEX_ATTACH_HEXID ? old_nh : old_nn;
		size_t nids = s->attach == HEX_ATTACH_EDGE ? 2 : per;
		if (!map || s->type != HEX_I32)
			return HEX_OK;
		/* A record survives when all its ids survive (and an edge keeps two ends). */
		size_t out = 0;
		for (size_t r = 0; r < s->count; r++) {
			int keep = 1;
			int32_t tmp[64] = {0};
			for (size_t c = 0; c < per && c < 64; c++) {
				int32_t v = s->i32[r * per + c];
				int32_t w = c >= nids ? v : (v >= 0 && (size_t)v < oldn) ? map[v] : -1;
				if (w < 0 && c < nids)
					keep = 0;
				tmp[c] = w;
			}
			if (s->attach == HEX_ATTACH_EDGE && tmp[0] == tmp[1])
				keep = 0;
			if (keep) {
				memcpy(s->i32 + out * per, tmp, per * sizeof *tmp);
				out++;
			}
		}
		s->count = out;
		/* Sets are sets: merging may repeat an id. */
		if (strcmp(s->keyword, HEX_SEC_SET) == 0 && per == 1 && s->count > 1) {
			qsort(s->i32, s->count, sizeof *s->i32, cmp_i32);
			size_t u = 1;
			for (size_t i = 1; i < s->count; i++)
				if (s->i32[i] != s->i32[u - 1])
					s->i32[u++] = s->i32[i];
			s->count = u;
		}
	}
	return HEX_OK;
}

/* A compaction never moves an entity to a higher id: then records can move down in place. */
static int compacts(const int32_t *map, size_t n)
{
	for (size_t i = 0; i < n; i++)
		if (map[i] >= 0 && (size_t)map[i] > i)
			return 0;
	return 1;
}

int hex_mesh_renumber(struct hex_mesh *m, const int32_t *node_map, size_t new_nnodes,
                      const int32_t *hex_map, size_t new_nhexes, struct hex_err *err)
{
	size_t old_nn = m->nnodes, old_nh = m->nhexes;
	/* Operations remove and merge in place, so the maps usually compact: then no second copy
	 * of the coordinates, the connectivity or a section is made (the peak stays at one mesh). */
	int node_compacts = node_map && compacts(node_map, old_nn), hex_compacts = hex_map && compacts(hex_map, old_nh);
	int32_t first = 0; /* the first node id node_map changes */
	if (node_map) {
		int inplace = node_compacts;
		double *x = inplace ? m->xyz : hexi_big_alloc_whole((new_nnodes ? 3 * new_nnodes : 1) * sizeof *x);
		uint8_t *seen = hexi_big_calloc_whole(new_nnodes + 1, 1); /* filled whole */
		if (!x || !seen) {
			if (!inplace)
				hexi_big_free(x);
			hexi_big_free(seen);
			return hex_err_set(err, HEX_ENOMEM, "out of memory");
		}
		move_records((char *)x, (const char *)m->xyz, 3 * sizeof *x, node_map, old_nn, new_nnodes, seen);
		hexi_big_free(seen);
		/* Ids below the first one the map moves stay: no gather, no write (the head of
		 * the connectivity is left untouched).  A compacting hex map remaps the ids as it
		 * moves the hexes (one pass over the connectivity, below). */
		while ((size_t)first < old_nn && node_map[first] == first)
			first++;
		if (!(hex_map && hex_compacts))
			for (size_t h = 0; h < 8 * old_nh; h++)
				if (m->hex[h] >= first)
					m->hex[h] = node_map[m->hex[h]];
		if (!inplace) {
			hexi_big_free(m->xyz);
			m->xyz = x;
			m->capnodes = new_nnodes;
		}
		m->nnodes = new_nnodes;
	}
	if (hex_map) {
		int inplace = hex_compacts;
		int32_t *hx = inplace ? m->hex : hexi_big_alloc_whole((new_nhexes ? 8 * new_nhexes : 1) * sizeof *hx);
		uint8_t *seen = hexi_big_calloc_whole(new_nhexes + 1, 1); /* filled whole */
		if (!hx || !seen) {
			if (!inplace)
				hexi_big_free(hx);
			hexi_big_free(seen);
			return hex_err_set(err, HEX_ENOMEM, "out of memory");
		}
		if (node_map && inplace)
			move_hexes_mapped(hx, hex_map, old_nh, new_nhexes, seen, node_map, first);
		else
			move_records((char *)hx, (const char *)m->hex, 8 * sizeof *hx, hex_map, old_nh, new_nhexes, seen);
		hexi_big_free(seen);
		if (!inplace) {
			hexi_big_free(m->hex);
			m->hex = hx;
			m->caphexes = new_nhexes;
		}
		m->nhexes = new_nhexes;
	}
	for (size_t i = 0; i < m->nsections; i++) {
		int rc = renumber_section(&m->sections[i], node_map, old_nn, m->nnodes, hex_map, old_nh,
		                          m->nhexes, node_compacts, hex_compacts);
		if (rc == HEX_ENOMEM)
			return hex_err_set(err, rc, "out of memory");
		if (rc)
			return hex_err_set(err, rc, "section %s %s has %zu records, expected one per %s",
			                   m->sections[i].keyword, m->sections[i].name, m->sections[i].count,
			                   m->sections[i].attach == HEX_ATTACH_NODE ? "node" : "hex");
	}
	return HEX_OK;
}
