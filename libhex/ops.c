/* Column collapse and sheet extraction on a virtual mesh overlay (see ops_impl.h), the
 * layout sections of the stream, and carrying a layout out.  Everything but the final
 * renumbering costs time proportional to the touched region. */
#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "alloc_impl.h"
#include "ops_impl.h"
#include "region_impl.h"
#include "surface_impl.h"

/* ---------------------------------------------------------------- small containers */

int hexi_vec_push(struct hexi_vec *v, int32_t x)
{
	if (v->n == v->cap) {
		size_t cap = v->cap ? 2 * v->cap : 32;
		int32_t *p = realloc(v->v, cap * sizeof *p);
		if (!p)
			return -1;
		v->v = p, v->cap = cap;
	}
	v->v[v->n++] = x;
	return 0;
}

void hexi_vec_free(struct hexi_vec *v)
{
	free(v->v);
	memset(v, 0, sizeof *v);
}

void hexi_step_free(struct hexi_step *s)
{
	hexi_vec_free(&s->pair);
	hexi_vec_free(&s->remove);
}

static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

/* Local tables: the edge between two corners and the class of each face's edges. */
static int8_t corner_edge[8][8];
/* The three corners joined to each corner by an edge, and for the edge of corners i and j the
 * other two corners of each face through it, in the order hexi_edge_face_keys meets them. */
static int8_t corner_nbr[8][3], edge_face_other[8][8][2][2];
static void build_tables(void)
{
	memset(corner_edge, -1, sizeof corner_edge);
	memset(corner_nbr, -1, sizeof corner_nbr);
	memset(edge_face_other, -1, sizeof edge_face_other);
	for (int e = 0; e < 12; e++) {
		int i = hex_edge_nodes[e][0], j = hex_edge_nodes[e][1];
		corner_edge[i][j] = corner_edge[j][i] = (int8_t)e;
	}
	for (int i = 0; i < 8; i++)
		for (int j = 0, k = 0; j < 8; j++) {
			if (corner_edge[i][j] < 0)
				continue;
			corner_nbr[i][k++] = (int8_t)j;
			int n = 0;
			for (int f = 0; f < 6; f++) {
				int hit = 0, o = 0;
				int8_t other[4];
				for (int c = 0; c < 4; c++) {
					int l = hex_face_nodes[f][c];
					if (l == i || l == j)
						hit++;
					else
						other[o++] = (int8_t)l;
				}
				if (hit == 2 && n < 2)
					edge_face_other[i][j][n][0] = other[0], edge_face_other[i][j][n++][1] = other[1];
			}
		}
}

/* Built once, whichever thread calls first: libhex may be called from several threads. */
static pthread_once_t tables_once = PTHREAD_ONCE_INIT;
static void init_tables(void) { pthread_once(&tables_once, build_tables); }

/* Does local face f contain an edge of class cls? */
static int face_has_class(int f, int cls)
{
	for (int i = 0; i < 4; i++) {
		int e = corner_edge[hex_face_nodes[f][i]][hex_face_nodes[f][(i + 1) % 4]];
		if (e >= 0 && hex_edge_class[e] == cls)
			return 1;
	}
	return 0;
}

static void check_problem(struct hexi_check *c, size_t *counter, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 3, 4)))
#endif
	;
static void check_problem(struct hexi_check *c, size_t *counter, const char *fmt, ...)
{
	(*counter)++;
	if (!c->problem) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(c->msg, sizeof c->msg, fmt, ap);
		va_end(ap);
	}
	c->problem = 1;
}

/* ---------------------------------------------------------------- the overlay */

/* huge: the per-node and per-hex arrays on huge pages (hexi_sparse_calloc_huge), for the one
 * overlay of a layout's steps (hexpredict keeps several: small pages there). */
static int vm_init(struct hexi_vmesh *vm, const struct hex_mesh *m, const struct hex_adj *a, int huge,
                   struct hex_err *err)
{
	memset(vm, 0, sizeof *vm);
	vm->m = m, vm->a = a, vm->huge = huge;
	init_tables();
	/* One lazily zeroed mapping for recof and rmask: each mapping's first extent is faulted
	 * by its head, whatever the region. */
	size_t nh = m->nhexes + 1, nn = m->nnodes + 1;
	if (nn > SIZE_MAX / 8 - nh)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	vm->recof = (huge ? hexi_sparse_calloc_huge : hexi_sparse_calloc)(nn * sizeof *vm->recof + nh, 1);
	if (!vm->recof)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	vm->rmask = (uint8_t *)(vm->recof + nn);
	return HEX_OK;
}

int hexi_vm_init(struct hexi_vmesh *vm, const struct hex_mesh *m, const struct hex_adj *a,
                struct hex_err *err)
{
	return vm_init(vm, m, a, 0, err);
}

void hexi_vm_free(struct hexi_vmesh *vm)
{
	hexi_big_free(vm->recof); /* rmask with it */
	if (vm->hc.own)
		hexi_big_free(vm->hc.e);
	if (vm->nc.own)
		hexi_big_free(vm->nc.e);
	if (vm->fown)
		hexi_big_free(vm->ftab);
	hexi_big_free(vm->cblock);
	hexi_vec_free(&vm->removed);
	free(vm->id);
	free(vm->parent);
	free(vm->next);
	free(vm->pos);
	free(vm->dim);
	free(vm->ent);
	free(vm->size);
	hexi_vec_free(&vm->touched);
	hexi_vec_free(&vm->tmp);
	for (int i = 0; i < 3; i++)
		hexi_kmap_free(&vm->apply_maps[i]);
	for (int i = 0; i < 7; i++)
		hexi_vec_free(&vm->apply_vecs[i]);
	hexi_vec_free(&vm->img);
	hexi_vec_free(&vm->lists);
	memset(vm, 0, sizeof *vm);
}

static int32_t root_rec(struct hexi_vmesh *vm, int32_t r)
{
	int32_t x = r;
	while (vm->parent[x] != x)
		x = vm->parent[x];
	while (vm->parent[r] != x) { /* path compression */
		int32_t p = vm->parent[r];
		vm->parent[r] = x;
		r = p;
	}
	return x;
}

int32_t hexi_vm_find(struct hexi_vmesh *vm, int32_t n)
{
	int32_t r = vm->recof[n];
	return r ? vm->id[root_rec(vm, r - 1)] : n;
}

int hexi_vm_is_removed(const struct hexi_vmesh *vm, int32_t h)
{
	return vm->rmask[h];
}

int hexi_vm_dim(struct hexi_vmesh *vm, int32_t n, int32_t *ent)
{
	if (vm->recof[n]) {
		int32_t x = root_rec(vm, vm->recof[n] - 1);
		*ent = vm->ent[x];
		return vm->dim[x];
	}
	return hex_mesh_node_dim(vm->m, n, ent);
}

/* The record of node n, created (as its own class) when missing. */
static int32_t get_rec(struct hexi_vmesh *vm, int32_t n)
{
	if (vm->recof[n])
		return vm->recof[n] - 1;
	if (vm->n == vm->cap) {
		size_t cap = vm->cap ? 2 * vm->cap : 64;
		int32_t *id = realloc(vm->id, cap * sizeof *id);
		if (id)
			vm->id = id;
		int32_t *pa = realloc(vm->parent, cap * sizeof *pa);
		if (pa)
			vm->parent = pa;
		int32_t *nx = realloc(vm->next, cap * sizeof *nx);
		if (nx)
			vm->next = nx;
		double *pos = realloc(vm->pos, 3 * cap * sizeof *pos);
		if (pos)
			vm->pos = pos;
		int32_t *dim = realloc(vm->dim, cap * sizeof *dim);
		if (dim)
			vm->dim = dim;
		int32_t *ent = realloc(vm->ent, cap * sizeof *ent);
		if (ent)
			vm->ent = ent;
		int32_t *sz = realloc(vm->size, cap * sizeof *sz);
		if (sz)
			vm->size = sz;
		if (!id || !pa || !nx || !pos || !dim || !ent || !sz)
			return -1;
		vm->cap = cap;
	}
	int32_t k = (int32_t)vm->n++;
	vm->recof[n] = k + 1;
	vm->id[k] = n, vm->parent[k] = k, vm->next[k] = k, vm->size[k] = 1;
	memcpy(vm->pos + 3 * (size_t)k, vm->m->xyz + 3 * (size_t)n, 3 * sizeof(double));
	vm->dim[k] = hex_mesh_node_dim(vm->m, n, &vm->ent[k]);
	if (hexi_vec_push(&vm->touched, k))
		return -1;
	return k;
}

/* Merge the classes of image nodes x and y by the geometric-ownership rule. */
static int vm_union(struct hexi_vmesh *vm, int32_t x, int32_t y, int project)
{
	int32_t rx = get_rec(vm, x), ry = get_rec(vm, y);
	if (rx < 0 || ry < 0)
		return -1;
	rx = root_rec(vm, rx), ry = root_rec(vm, ry);
	if (rx == ry)
		return 0;
	if (vm->id[ry] < vm->id[rx]) { /* the lowest original id represents the class */
		int32_t t = rx;
		rx = ry, ry = t;
	}
	double *p = vm->pos + 3 * (size_t)rx, *q = vm->pos + 3 * (size_t)ry;
	if (vm->dim[ry] < vm->dim[rx]) {
		memcpy(p, q, 3 * sizeof *p);
		vm->dim[rx] = vm->dim[ry], vm->ent[rx] = vm->ent[ry];
	} else if (vm->dim[ry] == vm->dim[rx]) {
		for (int c = 0; c < 3; c++)
			p[c] = 0.5 * (p[c] + q[c]);
		/* Two nodes of one surface or curve merged by a column collapse: the midpoint cuts
		 * the chord, so it goes onto the smooth reconstruction of the input's boundary
		 * around the merged nodes (surface_impl.h); a plane or straight curve keeps it
		 * exactly.  Only collapses: they always see the input's own boundary (collapses
		 * come first in a layout), so one overlay of a whole layout (hexlayout's
		 * look-ahead) and hexcollapse then hexextract place every node alike; sheet
		 * extraction keeps the midpoint, and hexsmooth moves such nodes onto the surface. */
		if (project && (vm->dim[rx] == 1 || vm->dim[rx] == 2) && vm->ent[rx] == vm->ent[ry]) {
			int32_t ids[32];
			int k = 0;
			int32_t j = rx;
			do
				ids[k++] = vm->id[j], j = vm->next[j];
			while (j != rx && k < 16);
			j = ry;
			do
				ids[k++] = vm->id[j], j = vm->next[j];
			while (j != ry && k < 32);
			/* The projection reads the lists of the nodes, of their faces' nodes and of
			 * those faces' corners' neighbours: three rings inside the region. */
			for (int i = 0; i < k && vm->level; i++)
				if (vm->level[ids[i]] + 3 > vm->rings)
					vm->miss = 1;
			if (hexi_bnd_project_near(vm->m, vm->a, vm->dim[rx], vm->ent[rx], ids, k, p))
				return -1;
		}
	}
	vm->parent[ry] = rx;
	int32_t t = vm->next[rx];
	vm->next[rx] = vm->next[ry], vm->next[ry] = t;
	vm->size[rx] += vm->size[ry];
	return 0;
}

int hexi_vm_hex(struct hexi_vmesh *vm, int32_t h, int32_t out[8])
{
	const int32_t *hn = vm->m->hex + 8 * (size_t)h;
	int distinct = 0;
	for (int i = 0; i < 8; i++) {
		out[i] = vm->n ? hexi_vm_find(vm, hn[i]) : hn[i];
		int dup = 0;
		for (int j = 0; j < i; j++)
			dup |= out[j] == out[i];
		distinct += !dup;
	}
	return distinct;
}

static int push_node_list(struct hexi_vmesh *vm, int32_t n, struct hexi_vec *out)
{
	const struct hex_adj *a = vm->a;
	if (vm->level && vm->level[n] > vm->rings)
		vm->miss = 1; /* the list is not there: the answer is void, the steps run again wider */
	for (int32_t i = a->off[n]; i < a->off[n + 1]; i++)
		if (!hexi_vm_is_removed(vm, a->list[i]) && hexi_vec_push(out, a->list[i]))
			return -1;
	return 0;
}

int hexi_vm_node_hexes(struct hexi_vmesh *vm, int32_t n, struct hexi_vec *out)
{
	out->n = 0;
	if (!vm->recof[n])
		return push_node_list(vm, n, out);
	int32_t k0 = root_rec(vm, vm->recof[n] - 1), k = k0;
	do {
		if (push_node_list(vm, vm->id[k], out))
			return -1;
		k = vm->next[k];
	} while (k != k0);
	if (out->n > 1)
		qsort(out->v, out->n, sizeof *out->v, cmp_i32);
	size_t u = 0;
	for (size_t i = 0; i < out->n; i++)
		if (!u || out->v[i] != out->v[u - 1])
			out->v[u++] = out->v[i];
	out->n = u;
	return 0;
}

/* Whether image node n keeps a surviving hex: hexi_vm_node_hexes(n) is not empty (and the
 * same region misses noted), without gathering and sorting the lists. */
static int vm_node_kept(struct hexi_vmesh *vm, int32_t n)
{
	const struct hex_adj *a = vm->a;
	int kept = 0;
	int32_t k0 = vm->recof[n] ? root_rec(vm, vm->recof[n] - 1) : -1, k = k0;
	do {
		int32_t v = k0 < 0 ? n : vm->id[k];
		if (vm->level && vm->level[v] > vm->rings)
			vm->miss = 1;
		for (int32_t i = a->off[v]; i < a->off[v + 1] && !kept; i++)
			kept = !hexi_vm_is_removed(vm, a->list[i]);
		if (k0 >= 0)
			k = vm->next[k];
	} while (k0 >= 0 && k != k0);
	return kept;
}

int hexi_vm_edge_hexes(struct hexi_vmesh *vm, int32_t x, int32_t y, struct hexi_vec *out)
{
	if (hexi_vm_node_hexes(vm, x, out))
		return -1;
	size_t u = 0;
	for (size_t i = 0; i < out->n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, out->v[i], hn);
		if (hex_local_edge(hn, x, y) >= 0)
			out->v[u++] = out->v[i];
	}
	out->n = u;
	return 0;
}

int hexi_vm_face_hexes(struct hexi_vmesh *vm, const int32_t q[4], struct hexi_vec *out)
{
	if (hexi_vm_node_hexes(vm, q[0], out))
		return -1;
	size_t u = 0;
	for (size_t i = 0; i < out->n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, out->v[i], hn);
		if (hex_local_face(hn, q) >= 0)
			out->v[u++] = out->v[i];
	}
	out->n = u;
	return 0;
}

int hexi_vm_edge_valence(struct hexi_vmesh *vm, int32_t x, int32_t y, int *nhex, int *bnd)
{
	/* Every hex on a face through the edge contains the edge: among the hexes around it, a
	 * face seen once is a boundary face, twice an interior one, more often non-manifold.
	 * One pass over the hexes at x (the scratch vector, no allocation once grown); a face
	 * through the edge is named by its two other nodes. */
	struct hexi_vec *hs = &vm->tmp;
	uint64_t faces[2 * 64];
	int seen[2 * 64];
	int nf = 0, nb = 0, nh = 0;
	if (hexi_vm_node_hexes(vm, x, hs)) {
		*nhex = 0, *bnd = 0;
		return -1;
	}
	for (size_t i = 0; i < hs->n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, hs->v[i], hn);
		if (hex_local_edge(hn, x, y) < 0 || nh++ >= 64)
			continue;
		uint64_t keys[2];
		int nk = hexi_edge_face_keys(hn, hex_local_node(hn, x), hex_local_node(hn, y), keys);
		for (int f = 0; f < nk; f++) {
			uint64_t key = keys[f];
			int j = 0;
			while (j < nf && faces[j] != key)
				j++;
			if (j == nf) {
				faces[nf] = key;
				seen[nf++] = 0;
			}
			seen[j]++;
		}
	}
	for (int j = 0; j < nf; j++)
		nb += seen[j] == 1 ? 1 : seen[j] > 2 ? 3 : 0; /* a non-manifold face makes nb odd or > 2 */
	*nhex = nh, *bnd = nb;
	return nf;
}

/* ---------------------------------------------------------------- caches
 *
 * Within one call of a step's finding or of hexi_vm_apply after its unions the overlay does
 * not change, and the same hexes are imaged and the same nodes' hex lists gathered again and
 * again (a hex around a step's edges at each of its corners, a node's list for its faces and
 * for its edges).  cache_begin starts a call; cimg and clist give hexi_vm_hex's and
 * hexi_vm_node_hexes's answers, computed once per call.  Marks (per hex, per node) are flags
 * of the same entries' stamps: sets of one call without another hash map. */

enum { C_IMG = 1, C_THEX = 2, C_DONE = 4 };                 /* per hex */
enum { C_LIST = 1, C_QDONE = 2, C_ROOT = 4, C_GROUP = 8 };  /* per node */
#define GEN_MAX (UINT32_MAX >> 4)

/* A face of the face index (see face_query): the sorted quad, how many hexes have it and the
 * first two of them; gen: the call it belongs to (an older one: an empty slot). */
struct fent {
	int32_t q[4];
	int32_t n, h[2];
	uint32_t gen;
};

static int vec_reserve(struct hexi_vec *v, size_t more)
{
	if (v->n + more <= v->cap)
		return 0;
	size_t cap = v->cap ? 2 * v->cap : 256;
	while (cap < v->n + more)
		cap *= 2;
	int32_t *p = realloc(v->v, cap * sizeof *p);
	if (!p)
		return -1;
	v->v = p, v->cap = cap;
	return 0;
}

/* The tables (hexi_big blocks: a layout's overlay starts at 32768 entries, 512 KB on one huge
 * page; hexpredict's small overlays at 1024). */
static int ctab_alloc(struct hexi_ctab *t, size_t cap)
{
	struct hexi_vslot *e = hexi_big_calloc_whole(cap, sizeof *e); /* stamp 0: empty */
	if (!e)
		return -1;
	t->e = e, t->cap = cap, t->n = 0, t->own = 1;
	int b = 0;
	while (((size_t)1 << b) < cap)
		b++;
	t->shift = 32 - b;
	return 0;
}

/* The entry of id in the call, or the empty one where it goes. */
static size_t ctab_pos(const struct hexi_ctab *t, int32_t id, uint32_t gen)
{
	size_t j = (size_t)(((uint32_t)id * 2654435761u) >> t->shift), mask = t->cap - 1;
	while (t->e[j].stamp >> 4 == gen && t->e[j].key != id)
		j = (j + 1) & mask;
	return j;
}

static int ctab_grow(struct hexi_ctab *t, uint32_t gen)
{
	struct hexi_ctab o = *t;
	if (ctab_alloc(t, 2 * o.cap)) {
		*t = o;
		return -1;
	}
	for (size_t i = 0; i < o.cap; i++)
		if (o.e[i].stamp >> 4 == gen) {
			t->e[ctab_pos(t, o.e[i].key, gen)] = o.e[i];
			t->n++;
		}
	if (o.own)
		hexi_big_free(o.e);
	return 0;
}

/* The slot of id in the call, created empty; when the table cannot grow, a scratch slot that
 * holds nothing (the answers are computed afresh) and the call fails (coom). */
static struct hexi_vslot *cslot(struct hexi_vmesh *vm, struct hexi_ctab *t, int32_t id)
{
	if (2 * (t->n + 1) > t->cap && ctab_grow(t, vm->gen)) {
		vm->coom = 1;
		vm->cnone = (struct hexi_vslot){id, vm->gen << 4, 0, -1};
		return &vm->cnone;
	}
	struct hexi_vslot *e = &t->e[ctab_pos(t, id, vm->gen)];
	if (e->stamp >> 4 != vm->gen) {
		*e = (struct hexi_vslot){id, vm->gen << 4, 0, -1};
		t->n++;
	}
	return e;
}

static int cache_begin(struct hexi_vmesh *vm)
{
	if (vm->gen == GEN_MAX) { /* after 2^28 calls: every stamp reset */
		if (vm->hc.e)
			memset(vm->hc.e, 0, vm->hc.cap * sizeof *vm->hc.e);
		if (vm->nc.e)
			memset(vm->nc.e, 0, vm->nc.cap * sizeof *vm->nc.e);
		if (vm->ftab)
			memset(vm->ftab, 0, vm->fcap * sizeof(struct fent));
		vm->gen = 0;
	}
	if (!vm->hc.e && vm->huge) {
		/* 2 MB: the two tables of 32768 entries (512 KB each) and the face index of 32768
		 * faces (1 MB), zeroed (empty), on one huge page */
		enum { CAP = 32768 };
		char *b = hexi_big_calloc_whole(2 * CAP * sizeof(struct hexi_vslot) + CAP * sizeof(struct fent), 1);
		if (!b)
			return -1;
		vm->cblock = b;
		struct hexi_ctab t = {(struct hexi_vslot *)(void *)b, CAP, 0, 32 - 15, 0};
		vm->hc = t;
		t.e += CAP;
		vm->nc = t;
		vm->ftab = b + 2 * CAP * sizeof(struct hexi_vslot), vm->fcap = CAP, vm->fown = 0;
	}
	if (!vm->hc.e) {
		if (ctab_alloc(&vm->hc, 1024) || ctab_alloc(&vm->nc, 1024)) {
			hexi_big_free(vm->hc.e);
			memset(&vm->hc, 0, sizeof vm->hc);
			return -1;
		}
	}
	vm->gen++;
	vm->hc.n = vm->nc.n = 0;
	vm->img.n = vm->lists.n = 0;
	vm->fn = 0;
	vm->coom = 0;
	return 0;
}

static inline unsigned cflags(const struct hexi_vslot *s, uint32_t gen)
{
	return s->stamp >> 4 == gen ? s->stamp & 15 : 0;
}

/* Sets flag f of the call; 1 when it was not set. */
static inline int cmark(struct hexi_vslot *s, uint32_t gen, unsigned f)
{
	uint32_t cur = s->stamp >> 4 == gen ? s->stamp : gen << 4;
	if (cur & f)
		return 0;
	s->stamp = cur | f;
	return 1;
}

/* hexi_vm_hex(h) of the call. */
static int cimg(struct hexi_vmesh *vm, int32_t h, int32_t out[8])
{
	struct hexi_vslot *s = cslot(vm, &vm->hc, h);
	if (cflags(s, vm->gen) & C_IMG) {
		const int32_t *p = vm->img.v + s->slot;
		memcpy(out, p + 1, 8 * sizeof *out);
		return p[0];
	}
	int d = hexi_vm_hex(vm, h, out);
	size_t k = vm->img.n;
	if (k <= INT32_MAX - 9 && !vec_reserve(&vm->img, 9)) { /* else uncached: the same answer */
		vm->img.v[k] = d;
		memcpy(vm->img.v + k + 1, out, 8 * sizeof *out);
		vm->img.n = k + 9;
		cmark(s, vm->gen, C_IMG);
		s->slot = (int32_t)k;
	}
	return d;
}

static void sort_small(int32_t *v, size_t n)
{
	if (n > 32) {
		qsort(v, n, sizeof *v, cmp_i32);
		return;
	}
	for (size_t i = 1; i < n; i++) {
		int32_t t = v[i];
		size_t j = i;
		for (; j > 0 && v[j - 1] > t; j--)
			v[j] = v[j - 1];
		v[j] = t;
	}
}

/* hexi_vm_node_hexes(n) of the call: vm->lists.v[*off] hexes at vm->lists.v + *off + 1
 * (valid until the next clist: the pool may move).  -1 when out of memory. */
static int clist(struct hexi_vmesh *vm, int32_t n, size_t *off)
{
	struct hexi_vslot *s = cslot(vm, &vm->nc, n);
	if (cflags(s, vm->gen) & C_LIST) {
		*off = (size_t)s->slot;
		return 0;
	}
	struct hexi_vec *L = &vm->lists;
	size_t k = L->n;
	if (hexi_vec_push(L, 0))
		return -1;
	if (!vm->recof[n]) {
		if (push_node_list(vm, n, L))
			return -1;
	} else {
		int32_t k0 = root_rec(vm, vm->recof[n] - 1), r = k0;
		do {
			if (push_node_list(vm, vm->id[r], L))
				return -1;
			r = vm->next[r];
		} while (r != k0);
		int32_t *v = L->v + k + 1;
		size_t c = L->n - k - 1, u = 0;
		sort_small(v, c);
		for (size_t i = 0; i < c; i++)
			if (!u || v[i] != v[u - 1])
				v[u++] = v[i];
		L->n = k + 1 + u;
	}
	L->v[k] = (int32_t)(L->n - k - 1);
	*off = k;
	if (k <= INT32_MAX) {
		cmark(s, vm->gen, C_LIST);
		s->slot = (int32_t)k;
	}
	return 0;
}

/* hexi_vm_edge_hexes and hexi_vm_face_hexes of the call. */
static int cedge_hexes(struct hexi_vmesh *vm, int32_t x, int32_t y, struct hexi_vec *out)
{
	size_t off;
	out->n = 0;
	if (clist(vm, x, &off))
		return -1;
	for (size_t j = 0, n = (size_t)vm->lists.v[off]; j < n; j++) {
		int32_t h = vm->lists.v[off + 1 + j], hn[8];
		cimg(vm, h, hn);
		int has = 0; /* a hex without y has no edge (x,y): 8 compares instead of 24 */
		for (int c = 0; c < 8; c++)
			has |= hn[c] == y;
		if (has && hex_local_edge(hn, x, y) >= 0 && hexi_vec_push(out, h))
			return -1;
	}
	return 0;
}

static int cface_hexes(struct hexi_vmesh *vm, const int32_t q[4], struct hexi_vec *out)
{
	size_t off;
	out->n = 0;
	if (clist(vm, q[0], &off))
		return -1;
	for (size_t j = 0, n = (size_t)vm->lists.v[off]; j < n; j++) {
		int32_t h = vm->lists.v[off + 1 + j], hn[8];
		/* A hex of 8 distinct nodes without q[2] has no face q: 8 compares, not 96 (with a
		 * repeated node hex_local_face's count can reach 4 otherwise: no shortcut). */
		int has = cimg(vm, h, hn) != 8;
		for (int c = 0; c < 8; c++)
			has |= hn[c] == q[2];
		if (has && hex_local_face(hn, q) >= 0 && hexi_vec_push(out, h))
			return -1;
	}
	return 0;
}

/* ---------------------------------------------------------------- steps */

#define ID(x) ((long)(x) + 1)

int hexi_vm_column_step(struct hexi_vmesh *vm, const int32_t q[4], struct hexi_step *st,
                       struct hexi_check *c, struct hex_err *err)
{
	memset(st, 0, sizeof *st);
	st->kind = 'c';
	const struct hex_mesh *m = vm->m;
	for (int i = 0; i < 4; i++)
		if (q[i] < 0 || (size_t)q[i] >= m->nnodes)
			return hex_err_set(err, HEX_EARG, "quad node id %ld out of range", ID(q[i]));
	struct hexi_vec hs = {0}, sec = {0}, hex = {0};
	struct hexi_kmap seen = {0}, nodes = {0};
	int rc = HEX_OK, added;
	if (cache_begin(vm) || cface_hexes(vm, q, &hs))
		goto nomem;
	if (hs.n == 0) {
		rc = hex_err_set(err, HEX_EARG, "nodes %ld,%ld,%ld,%ld are not a quad of the mesh", ID(q[0]),
		                 ID(q[1]), ID(q[2]), ID(q[3]));
		goto done;
	}
	if (hs.n > 2) {
		rc = hex_err_set(err, HEX_EARG, "quad %ld,%ld,%ld,%ld is non-manifold (%zu hexes)", ID(q[0]),
		                 ID(q[1]), ID(q[2]), ID(q[3]), hs.n);
		goto done;
	}
	int32_t h0[8];
	cimg(vm, hs.v[0], h0);
	for (int i = 0; i < 4; i++)
		if (hex_local_edge(h0, q[i], q[(i + 1) % 4]) < 0) {
			rc = hex_err_set(err, HEX_EARG, "quad %ld,%ld,%ld,%ld: nodes are not in cyclic order",
			                 ID(q[0]), ID(q[1]), ID(q[2]), ID(q[3]));
			goto done;
		}
	int32_t start[2] = {hs.v[0], hs.n == 2 ? hs.v[1] : -1};
	for (int i = 0; i < 4; i++)
		if (hexi_vec_push(&sec, q[i]))
			goto nomem;
	int ring = 0, selfx = 0;
	for (int dir = 0; dir < 2 && !ring && !selfx && start[dir] >= 0; dir++) {
		int32_t cur[4], nxt[4], h = start[dir];
		memcpy(cur, q, sizeof cur);
		for (;;) {
			if (!hexi_kmap_put(&seen, (uint64_t)h, 0, &added))
				goto nomem;
			if (!added) {
				selfx = 1;
				check_problem(c, &c->self, "column through quad %ld,%ld,%ld,%ld is self-intersecting (hex %ld visited twice)",
				              ID(q[0]), ID(q[1]), ID(q[2]), ID(q[3]), ID(h));
				break;
			}
			int32_t hn[8];
			cimg(vm, h, hn);
			if (hexi_vec_push(&hex, h) || hex_opposite_quad(hn, cur, nxt))
				goto nomem;
			if (hex_same_quad(nxt, q)) {
				ring = 1;
				break;
			}
			for (int i = 0; i < 4; i++)
				if (hexi_vec_push(&sec, nxt[i]))
					goto nomem;
			if (cface_hexes(vm, nxt, &hs))
				goto nomem;
			if (hs.n != 2)
				break;
			h = hs.v[0] == h ? hs.v[1] : hs.v[0];
			memcpy(cur, nxt, sizeof cur);
		}
	}
	/* Self-touching: a node in two sections. */
	for (size_t i = 0; i < sec.n; i++) {
		if (!hexi_kmap_put(&nodes, (uint64_t)sec.v[i], 0, &added))
			goto nomem;
		if (!added && !selfx) {
			check_problem(c, &c->self, "column through quad %ld,%ld,%ld,%ld is self-touching (node %ld in two cross-sections)",
			              ID(q[0]), ID(q[1]), ID(q[2]), ID(q[3]), ID(sec.v[i]));
			break;
		}
	}
	for (size_t k = 0; k + 3 < sec.n; k += 4)
		if (hexi_vec_push(&st->pair, sec.v[k]) || hexi_vec_push(&st->pair, sec.v[k + 2]))
			goto nomem;
	st->remove = hex, hex.v = NULL;
	if (vm->coom)
		goto nomem;
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory finding a column");
done:
	hexi_vec_free(&hs);
	hexi_vec_free(&sec);
	hexi_vec_free(&hex);
	hexi_kmap_free(&seen);
	hexi_kmap_free(&nodes);
	if (rc)
		hexi_step_free(st);
	return rc;
}

int hexi_vm_sheet_step(struct hexi_vmesh *vm, int32_t x, int32_t y, struct hexi_step *st,
                      struct hexi_check *c, struct hex_err *err)
{
	memset(st, 0, sizeof *st);
	st->kind = 'e';
	const struct hex_mesh *m = vm->m;
	if (x < 0 || y < 0 || (size_t)x >= m->nnodes || (size_t)y >= m->nnodes)
		return hex_err_set(err, HEX_EARG, "edge %ld,%ld: node id out of range", ID(x), ID(y));
	struct hexi_vec hs = {0}, fh = {0}, cls = {0};
	struct hexi_kmap edges = {0}, hexes = {0}, nodes = {0};
	int rc = HEX_OK, added, selfx = 0;
	if (cache_begin(vm) || cedge_hexes(vm, x, y, &hs))
		goto nomem;
	if (x == y || hs.n == 0) {
		rc = hex_err_set(err, HEX_EARG, "nodes %ld and %ld are not joined by a hex edge", ID(x), ID(y));
		goto done;
	}
	if (!hexi_kmap_put(&edges, hexi_edge_key(x, y), 0, &added) || hexi_vec_push(&st->pair, x) ||
	    hexi_vec_push(&st->pair, y))
		goto nomem;
	for (size_t qi = 0; qi < st->pair.n / 2; qi++) {
		int32_t u = st->pair.v[2 * qi], v = st->pair.v[2 * qi + 1];
		if (cedge_hexes(vm, u, v, &hs))
			goto nomem;
		for (size_t i = 0; i < hs.n; i++) {
			int32_t hn[8];
			cimg(vm, hs.v[i], hn);
			int k = hex_edge_class[hex_local_edge(hn, u, v)];
			int32_t *hv = hexi_kmap_put(&hexes, (uint64_t)hs.v[i], k, &added);
			if (!hv)
				goto nomem;
			if (!added) {
				if (*hv != k && !selfx) {
					selfx = 1;
					check_problem(c, &c->self, "sheet through edge %ld,%ld is self-intersecting (hex %ld crossed twice)",
					              ID(x), ID(y), ID(hs.v[i]));
				}
				continue;
			}
			if (hexi_vec_push(&st->remove, hs.v[i]) || hexi_vec_push(&cls, k))
				goto nomem;
			for (int e = 0; e < 12; e++) {
				if (hex_edge_class[e] != k)
					continue;
				int32_t p = hn[hex_edge_nodes[e][0]], r = hn[hex_edge_nodes[e][1]];
				if (!hexi_kmap_put(&edges, hexi_edge_key(p, r), 0, &added))
					goto nomem;
				if (added && (hexi_vec_push(&st->pair, p < r ? p : r) || hexi_vec_push(&st->pair, p < r ? r : p)))
					goto nomem;
			}
		}
	}
	for (size_t i = 0; i < st->pair.n && !selfx; i++) {
		int32_t *cnt = hexi_kmap_put(&nodes, (uint64_t)st->pair.v[i], 0, &added);
		if (!cnt)
			goto nomem;
		if (++*cnt == 2)
			check_problem(c, &c->self, "sheet through edge %ld,%ld is self-touching (node %ld on two sheet edges)",
			              ID(x), ID(y), ID(st->pair.v[i]));
	}
	/* Pinch: a sheet hex whose two side faces (those without a sheet edge) are both on the
	 * boundary would merge two boundary surfaces. */
	for (size_t i = 0; i < st->remove.n; i++) {
		int32_t hn[8];
		cimg(vm, st->remove.v[i], hn);
		int nb = 0;
		for (int f = 0; f < 6; f++) {
			if (face_has_class(f, cls.v[i]))
				continue;
			int32_t q[4];
			for (int j = 0; j < 4; j++)
				q[j] = hn[hex_face_nodes[f][j]];
			if (cface_hexes(vm, q, &fh))
				goto nomem;
			nb += fh.n == 1;
		}
		if (nb == 2)
			check_problem(c, &c->pinches, "sheet through edge %ld,%ld pinches: hex %ld has both side faces on the boundary",
			              ID(x), ID(y), ID(st->remove.v[i]));
	}
	if (vm->coom)
		goto nomem;
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory finding a sheet");
done:
	hexi_vec_free(&hs);
	hexi_vec_free(&fh);
	hexi_vec_free(&cls);
	hexi_kmap_free(&edges);
	hexi_kmap_free(&hexes);
	hexi_kmap_free(&nodes);
	if (rc)
		hexi_step_free(st);
	return rc;
}

static const char *dim_name(int d)
{
	return d == 0 ? "vertex" : d == 1 ? "curve" : d == 2 ? "surface" : "volume";
}

/* Hash of a sorted 8-tuple. */
static uint64_t key8(const int32_t s[8])
{
	uint64_t h = 0x9e3779b97f4a7c15ULL;
	for (int i = 0; i < 8; i++)
		h = hexi_hash64(h ^ (uint32_t)s[i]) + 0x9e3779b97f4a7c15ULL;
	return h;
}

/* Batcher's odd-even merge sort of 8 (19 min/max pairs, branch-free: see sort4). */
static void sort8(int32_t s[8])
{
	static const int8_t net[19][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {1, 2}, {5, 6},
	                                  {0, 4}, {1, 5}, {2, 6}, {3, 7}, {2, 4}, {3, 5}, {1, 2}, {3, 4}, {5, 6}};
	for (int i = 0; i < 19; i++) {
		int32_t a = s[net[i][0]], b = s[net[i][1]];
		s[net[i][0]] = a < b ? a : b, s[net[i][1]] = a < b ? b : a;
	}
}

/* The face checks of a step, batched: the hexes around every node that is the first node of a
 * face of a surviving touched hex (the queries hexi_vm_face_hexes would make) are imaged once,
 * and the faces of those with 8 distinct nodes indexed by their node sets (vm->ftab, struct
 * fent); a hex with fewer is kept apart (deg: id, then 8 image nodes) and tested as
 * hexi_vm_face_hexes tests it (hex_local_face), when it holds the query's first node.
 * face_query then gives, for a quad q of 4 distinct nodes, the number of surviving hexes
 * hexi_vm_face_hexes(q) finds and one of them other than h: the same answers. */
/* A sorting network of min/max pairs: no data-dependent branch (the insertion sort's
 * mispredictions were half of indexing a face). */
#define CSWAP(a, b)                                                                               \
	do {                                                                                      \
		int32_t lo_ = (a) < (b) ? (a) : (b), hi_ = (a) < (b) ? (b) : (a);                 \
		(a) = lo_, (b) = hi_;                                                             \
	} while (0)
static void sort4(int32_t s[4])
{
	CSWAP(s[0], s[1]);
	CSWAP(s[2], s[3]);
	CSWAP(s[0], s[2]);
	CSWAP(s[1], s[3]);
	CSWAP(s[1], s[2]);
}

static size_t quad_slot(const struct hexi_vmesh *vm, const int32_t s[4])
{
	uint64_t a = (uint64_t)(uint32_t)s[0] << 32 | (uint32_t)s[1];
	uint64_t b = (uint64_t)(uint32_t)s[2] << 32 | (uint32_t)s[3];
	size_t mask = vm->fcap - 1, j = (size_t)hexi_hash64(a ^ hexi_hash64(b) * 0x9e3779b97f4a7c15ULL) & mask;
	const struct fent *t = vm->ftab;
	while (t[j].gen == vm->gen && (t[j].q[0] != s[0] || t[j].q[1] != s[1] || t[j].q[2] != s[2] || t[j].q[3] != s[3]))
		j = (j + 1) & mask;
	return j;
}

static int ftab_grow(struct hexi_vmesh *vm)
{
	size_t ocap = vm->fcap, cap = ocap ? 2 * ocap : 4096;
	struct fent *old = vm->ftab, *t = hexi_big_calloc_whole(cap, sizeof *t); /* gen 0: empty */
	if (!t)
		return -1;
	vm->ftab = t, vm->fcap = cap;
	for (size_t i = 0; i < ocap; i++)
		if (old[i].gen == vm->gen)
			t[quad_slot(vm, old[i].q)] = old[i];
	if (vm->fown)
		hexi_big_free(old);
	vm->fown = 1;
	return 0;
}

static int fidx_add_face(struct hexi_vmesh *vm, const int32_t q[4], int32_t hex)
{
	if (2 * (vm->fn + 1) > vm->fcap && ftab_grow(vm))
		return -1;
	int32_t s[4] = {q[0], q[1], q[2], q[3]};
	sort4(s);
	struct fent *e = (struct fent *)vm->ftab + quad_slot(vm, s);
	if (e->gen == vm->gen) {
		if (e->n < 2)
			e->h[e->n] = hex;
		e->n++;
		return 0;
	}
	memcpy(e->q, s, sizeof s);
	e->n = 1, e->h[0] = hex, e->h[1] = -1, e->gen = vm->gen;
	vm->fn++;
	return 0;
}

static int fidx_node(struct hexi_vmesh *vm, struct hexi_vec *deg, int32_t v)
{
	size_t off;
	if (clist(vm, v, &off))
		return -1;
	for (size_t j = 0, n = (size_t)vm->lists.v[off]; j < n; j++) {
		int32_t h = vm->lists.v[off + 1 + j], hn[8];
		if (!cmark(cslot(vm, &vm->hc, h), vm->gen, C_DONE))
			continue;
		if (cimg(vm, h, hn) != 8) {
			if (vec_reserve(deg, 9))
				return -1;
			deg->v[deg->n++] = h;
			for (int c = 0; c < 8; c++)
				deg->v[deg->n++] = hn[c];
			continue;
		}
		for (int f = 0; f < 6; f++) {
			int32_t q[4];
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[f][c]];
			if (fidx_add_face(vm, q, h))
				return -1;
		}
	}
	return 0;
}

/* Surviving hexes with face q (4 distinct nodes): their number, and in *other one that is not
 * h (-1 when none). */
static size_t face_query(const struct hexi_vmesh *vm, const struct hexi_vec *deg, const int32_t q[4], int32_t h,
                         int32_t *other)
{
	int32_t s[4] = {q[0], q[1], q[2], q[3]};
	sort4(s);
	size_t n = 0;
	*other = -1;
	if (vm->fcap) {
		const struct fent *e = (const struct fent *)vm->ftab + quad_slot(vm, s);
		if (e->gen == vm->gen) {
			n = (size_t)e->n;
			for (int i = 0; i < 2 && i < e->n; i++)
				if (e->h[i] != h && *other < 0)
					*other = e->h[i];
		}
	}
	for (size_t i = 0; i < deg->n; i += 9) {
		const int32_t *hn = deg->v + i + 1;
		int has = 0;
		for (int c = 0; c < 8; c++)
			has |= hn[c] == q[0];
		if (has && hex_local_face(hn, q) >= 0) {
			n++;
			if (deg->v[i] != h && *other < 0)
				*other = deg->v[i];
		}
	}
	return n;
}

/* The edge checks of a step, batched: the edges are grouped by their first node x, the hexes
 * around x listed and imaged once (the call's caches) for all of x's edges; each edge then
 * counts its hexes and faces as hexi_vm_edge_valence does (ascending hexes, the same 64-hex
 * limit): the same answers. */
struct eacc {
	int nh, nf;
	uint64_t faces[2 * 64];
	int seen[2 * 64];
};

static void eacc_key(struct eacc *a, uint64_t key)
{
	int j = 0;
	while (j < a->nf && a->faces[j] != key)
		j++;
	if (j == a->nf) {
		a->faces[a->nf] = key;
		a->seen[a->nf++] = 0;
	}
	a->seen[j]++;
}

/* Any hex (repeated image nodes too), as hexi_vm_edge_valence counts it. */
static void eacc_hex(struct eacc *a, const int32_t hn[8], int32_t x, int32_t y)
{
	if (hex_local_edge(hn, x, y) < 0 || a->nh++ >= 64)
		return;
	uint64_t keys[2];
	int nk = hexi_edge_face_keys(hn, hex_local_node(hn, x), hex_local_node(hn, y), keys);
	for (int f = 0; f < nk; f++)
		eacc_key(a, keys[f]);
}

/* A hex of 8 distinct image nodes, x its corner lx: the edge (x,y) is a hex edge when y is a
 * neighbour corner, and its two faces' other corners come from the table (as
 * hexi_edge_face_keys keys them). */
static void eacc_hex8(struct eacc *a, const int32_t hn[8], int lx, int32_t y)
{
	int ly = -1;
	for (int c = 0; c < 3; c++)
		if (hn[corner_nbr[lx][c]] == y)
			ly = corner_nbr[lx][c];
	if (ly < 0 || a->nh++ >= 64)
		return;
	for (int f = 0; f < 2; f++) {
		int32_t o0 = hn[edge_face_other[lx][ly][f][0]], o1 = hn[edge_face_other[lx][ly][f][1]];
		eacc_key(a, o0 < o1 ? (uint64_t)(uint32_t)o0 << 32 | (uint32_t)o1 : (uint64_t)(uint32_t)o1 << 32 | (uint32_t)o0);
	}
}

/* For edges e[2i], e[2i+1] (i < n): out[3i..3i+2] = faces, hexes, boundary count as
 * hexi_vm_edge_valence returns them.  link, xs, grp: scratch. */
static int edge_valences(struct hexi_vmesh *vm, const int32_t *e, size_t n, int *out, struct hexi_vec *link,
                         struct hexi_vec *xs, struct hexi_vec *grp)
{
	struct eacc *acc = NULL;
	size_t cacc = 0;
	int rc = -1;
	/* the edges of each first node, linked through the node's slot */
	link->n = xs->n = 0;
	if (vec_reserve(link, n))
		return -1;
	for (size_t i = 0; i < n; i++) {
		struct hexi_vslot *s = cslot(vm, &vm->nc, e[2 * i]);
		if (cmark(s, vm->gen, C_GROUP)) {
			s->link = -1;
			if (hexi_vec_push(xs, e[2 * i]))
				return -1;
		}
		link->v[i] = s->link, s->link = (int32_t)i;
	}
	for (size_t b = 0; b < xs->n; b++) {
		int32_t x = xs->v[b];
		grp->n = 0;
		for (int32_t i = cslot(vm, &vm->nc, x)->link; i >= 0; i = link->v[i])
			if (hexi_vec_push(grp, i))
				goto out;
		size_t k = grp->n;
		if (k > cacc) {
			free(acc);
			cacc = 2 * k;
			if (!(acc = malloc(cacc * sizeof *acc)))
				goto out;
		}
		for (size_t g = 0; g < k; g++)
			acc[g].nh = acc[g].nf = 0;
		size_t off;
		if (clist(vm, x, &off))
			goto out;
		for (size_t j = 0, nl = (size_t)vm->lists.v[off]; j < nl; j++) {
			int32_t hn[8];
			int lx = -1;
			if (cimg(vm, vm->lists.v[off + 1 + j], hn) == 8)
				for (int c = 0; c < 8; c++)
					if (hn[c] == x)
						lx = c;
			for (size_t g = 0; g < k; g++) {
				int32_t y = e[2 * (size_t)grp->v[g] + 1];
				if (lx >= 0)
					eacc_hex8(&acc[g], hn, lx, y);
				else
					eacc_hex(&acc[g], hn, x, y);
			}
		}
		for (size_t g = 0; g < k; g++) {
			int nb = 0;
			for (int j = 0; j < acc[g].nf; j++)
				nb += acc[g].seen[j] == 1 ? 1 : acc[g].seen[j] > 2 ? 3 : 0;
			int *o = out + 3 * (size_t)grp->v[g];
			o[0] = acc[g].nf, o[1] = acc[g].nh, o[2] = nb;
		}
	}
	rc = 0;
out:
	free(acc);
	return rc;
}

int hexi_vm_apply(struct hexi_vmesh *vm, const struct hexi_step *st, struct hexi_check *c,
                 struct hex_err *err)
{
	/* Maps and vectors live in the overlay from step to step, emptied here: grown afresh at
	 * every step they were most of a stage's first-touch page faults. */
	for (int i = 0; i < 3; i++)
		hexi_kmap_clear(&vm->apply_maps[i]);
	for (int i = 0; i < 7; i++)
		vm->apply_vecs[i].n = 0;
	struct hexi_kmap cnt = vm->apply_maps[0], tedge = vm->apply_maps[1], dup = vm->apply_maps[2];
	struct hexi_vec hl = vm->apply_vecs[0], xs = vm->apply_vecs[1], grp = vm->apply_vecs[2],
	                roots = vm->apply_vecs[3], edges = vm->apply_vecs[4], deg = vm->apply_vecs[5],
	                link = vm->apply_vecs[6];
	int *ev = NULL;
	int added, rc = HEX_OK;
	/* Merge groups of more than two nodes, and the geometric tests of every pair. */
	for (size_t i = 0; i < st->pair.n; i += 2) {
		int32_t x = st->pair.v[i], y = st->pair.v[i + 1];
		if (x == y) {
			check_problem(c, &c->degenerate, "nodes of a merged pair are already the same node %ld", ID(x));
			continue;
		}
		for (int j = 0; j < 2; j++) {
			int32_t *k = hexi_kmap_put(&cnt, (uint64_t)st->pair.v[i + j], 0, &added);
			if (!k)
				goto nomem;
			if (++*k == 2)
				check_problem(c, &c->groups, "node %ld would merge with more than one node", ID(st->pair.v[i + j]));
		}
		int32_t ex, ey;
		int dx = hexi_vm_dim(vm, x, &ex), dy = hexi_vm_dim(vm, y, &ey);
		if (dx == 0 && dy == 0)
			check_problem(c, &c->geometry, "nodes %ld and %ld would merge two vertices", ID(x), ID(y));
		else if (dx == dy && (dx == 1 || dx == 2) && ex != ey)
			check_problem(c, &c->geometry, "nodes %ld and %ld would merge two different %ss (%ld and %ld)",
			              ID(x), ID(y), dim_name(dx), (long)ex, (long)ey);
	}
	for (size_t i = 0; i < st->remove.n; i++)
		if (!vm->rmask[st->remove.v[i]]) {
			vm->rmask[st->remove.v[i]] = 1;
			if (hexi_vec_push(&vm->removed, st->remove.v[i]))
				goto nomem;
		}
	for (size_t i = 0; i < st->pair.n; i += 2)
		if (st->pair.v[i] != st->pair.v[i + 1] && vm_union(vm, st->pair.v[i], st->pair.v[i + 1], st->kind == 'c'))
			goto nomem;
	/* The overlay is the step's result from here on: the call's caches. */
	if (cache_begin(vm))
		goto nomem;
	/* The touched region: surviving hexes on merged nodes; edges of those and of the
	 * removed hexes. */
	for (size_t i = 0; i < st->pair.n; i++) {
		int32_t r = hexi_vm_find(vm, st->pair.v[i]);
		size_t off;
		if (!cmark(cslot(vm, &vm->nc, r), vm->gen, C_ROOT))
			continue;
		if (clist(vm, r, &off))
			goto nomem;
		for (size_t j = 0, n = (size_t)vm->lists.v[off]; j < n; j++) {
			int32_t h = vm->lists.v[off + 1 + j];
			if (cmark(cslot(vm, &vm->hc, h), vm->gen, C_THEX) && hexi_vec_push(&hl, h))
				goto nomem;
		}
	}
	if (hl.n > 1)
		qsort(hl.v, hl.n, sizeof *hl.v, cmp_i32);
	size_t nsurv = hl.n;
	/* the face checks' queries, batched (the face index) */
	for (size_t i = 0; i < nsurv; i++) {
		int32_t hn[8];
		if (cimg(vm, hl.v[i], hn) != 8)
			continue;
		for (int f = 0; f < 6; f++) {
			int32_t v = hn[hex_face_nodes[f][0]];
			if (cmark(cslot(vm, &vm->nc, v), vm->gen, C_QDONE) && fidx_node(vm, &deg, v))
				goto nomem;
		}
	}
	for (size_t i = 0; i < st->remove.n; i++)
		if (hexi_vec_push(&hl, st->remove.v[i]))
			goto nomem;
	for (size_t i = 0; i < hl.n; i++) {
		int32_t hn[8];
		int nd = cimg(vm, hl.v[i], hn);
		for (int e = 0; e < 12; e++) {
			int32_t p = hn[hex_edge_nodes[e][0]], r = hn[hex_edge_nodes[e][1]];
			if (p == r)
				continue;
			if (!hexi_kmap_put(&tedge, hexi_edge_key(p, r), 0, &added))
				goto nomem;
			if (added && (hexi_vec_push(&edges, p) || hexi_vec_push(&edges, r)))
				goto nomem;
		}
		if (i >= nsurv)
			continue;
		if (nd != 8) {
			check_problem(c, &c->degenerate, "hex %ld would have only %d distinct nodes", ID(hl.v[i]), nd);
			continue;
		}
		int32_t s[8];
		memcpy(s, hn, sizeof s);
		sort8(s);
		int32_t *d = hexi_kmap_put(&dup, key8(s), hl.v[i], &added);
		if (!d)
			goto nomem;
		if (!added) {
			int32_t o[8];
			cimg(vm, *d, o);
			sort8(o);
			if (memcmp(o, s, sizeof s) == 0)
				check_problem(c, &c->duplicates, "hexes %ld and %ld would have the same nodes", ID(*d), ID(hl.v[i]));
		}
		int32_t nb[6];
		for (int f = 0; f < 6; f++) {
			int32_t q[4], other;
			for (int j = 0; j < 4; j++)
				q[j] = hn[hex_face_nodes[f][j]];
			size_t nfh = face_query(vm, &deg, q, hl.v[i], &other);
			nb[f] = -1;
			if (nfh > 2)
				check_problem(c, &c->nonmanifold_faces, "face %ld,%ld,%ld,%ld would be shared by %zu hexes",
				              ID(q[0]), ID(q[1]), ID(q[2]), ID(q[3]), nfh);
			else if (nfh == 2)
				nb[f] = other;
			for (int g = 0; g < f; g++)
				if (nb[f] >= 0 && nb[g] == nb[f] && hl.v[i] < nb[f])
					check_problem(c, &c->face_doublets, "hexes %ld and %ld would share two faces (face doublet)",
					              ID(hl.v[i]), ID(nb[f]));
		}
	}
	ev = malloc((3 * (edges.n / 2) + 1) * sizeof *ev);
	if (!ev || edge_valences(vm, edges.v, edges.n / 2, ev, &link, &xs, &grp) || vm->coom)
		goto nomem;
	for (size_t i = 0; i < edges.n; i += 2) {
		int nf = ev[3 * (i / 2)], nh = ev[3 * (i / 2) + 1], nb = ev[3 * (i / 2) + 2];
		if (nh == 0)
			continue;
		if (nb != 0 && nb != 2)
			check_problem(c, &c->nonmanifold_edges, "edge %ld,%ld would be non-manifold (%d faces, %d hexes)",
			              ID(edges.v[i]), ID(edges.v[i + 1]), nf, nh);
		else if (nb == 0 && nh < 3)
			check_problem(c, &c->edge_doublets, "interior edge %ld,%ld would have %d faces (doublet)",
			              ID(edges.v[i]), ID(edges.v[i + 1]), nf);
	}
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory applying a step");
done:
	vm->apply_maps[0] = cnt, vm->apply_maps[1] = tedge, vm->apply_maps[2] = dup;
	vm->apply_vecs[0] = hl, vm->apply_vecs[1] = xs, vm->apply_vecs[2] = grp, vm->apply_vecs[3] = roots;
	vm->apply_vecs[4] = edges, vm->apply_vecs[5] = deg, vm->apply_vecs[6] = link;
	free(ev);
	return rc;
}

int hexi_vm_commit(struct hexi_vmesh *vm, struct hex_mesh *m, struct hexi_vm_maps *maps, int32_t **spare,
                   struct hex_err *err)
{
	size_t nn = m->nnodes, nh = m->nhexes;
	/* Filled whole: huge pages (hexi_big_alloc_whole); the caller frees them with hexi_big_free. */
	int32_t *nmap = NULL, *hmap = hexi_big_alloc_whole((nh + 1) * sizeof *hmap);
	memset(maps, 0, sizeof *maps);
	struct hexi_kmap orphan = {0};
	struct hexi_vec hs = {0};
	int added, rc = HEX_OK;
	if (!hmap)
		goto nomem;
	/* Nodes left without any hex (every hex around them removed) are dropped. */
	for (size_t i = 0; i < vm->removed.n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, vm->removed.v[i], hn);
		for (int k = 0; k < 8; k++)
			if (!vm_node_kept(vm, hn[k]) && !hexi_kmap_put(&orphan, (uint64_t)hn[k], 0, &added))
				goto nomem;
	}
	if (vm->miss) { /* an answer above came from past the region: nothing written yet */
		rc = HEX_VM_MISS;
		goto done;
	}
	/* The node map in the caller's spare block when it gives one (the adjacency's offsets,
	 * no longer needed: no second mesh-sized array and its first-touch faults). */
	if (spare && *spare)
		nmap = *spare, *spare = NULL;
	else if (!(nmap = hexi_big_alloc_whole((nn + 1) * sizeof *nmap)))
		goto nomem;
	/* Merged classes: position and classification of the root, node fields averaged. */
	struct hex_section *geo = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	for (size_t t = 0; t < vm->touched.n; t++) {
		int32_t k = vm->touched.v[t];
		if (vm->parent[k] != k || vm->size[k] < 2)
			continue;
		int32_t r = vm->id[k];
		memcpy(m->xyz + 3 * (size_t)r, vm->pos + 3 * (size_t)k, 3 * sizeof(double));
		if (geo && geo->attach == HEX_ATTACH_NODE && geo->type == HEX_I32 && geo->ncomp >= 2 &&
		    geo->count == nn) {
			geo->i32[(size_t)geo->ncomp * r] = vm->dim[k];
			geo->i32[(size_t)geo->ncomp * r + 1] = vm->ent[k];
		}
		for (size_t s = 0; s < m->nsections; s++) {
			struct hex_section *sec = &m->sections[s];
			if (sec->attach != HEX_ATTACH_NODE || sec->type != HEX_F64 || sec->count != nn)
				continue;
			size_t nc = (size_t)sec->ncomp;
			for (size_t cpt = 0; cpt < nc; cpt++) {
				double sum = 0;
				int32_t j = k;
				do {
					sum += sec->f64[nc * (size_t)vm->id[j] + cpt];
					j = vm->next[j];
				} while (j != k);
				sec->f64[nc * (size_t)r + cpt] = sum / vm->size[k];
			}
		}
	}
	for (size_t i = 0; i < nn; i++)
		nmap[i] = (int32_t)i;
	for (size_t t = 0; t < vm->touched.n; t++) {
		int32_t k = vm->touched.v[t];
		nmap[vm->id[k]] = vm->id[root_rec(vm, k)];
	}
	/* The orphans ascending, met in node order by a cursor (a hash lookup for every node of
	 * the mesh cost more than the rest of the commit). */
	hs.n = 0;
	for (size_t i = 0; i < orphan.cap; i++)
		if (orphan.key[i] != UINT64_MAX && hexi_vec_push(&hs, (int32_t)orphan.key[i]))
			goto nomem;
	size_t nor = hs.n;
	if (nor > 1)
		qsort(hs.v, nor, sizeof *hs.v, cmp_i32);
	int32_t cnt = 0;
	for (size_t i = 0, o = 0; i < nn; i++) {
		if (nmap[i] == (int32_t)i) {
			while (o < nor && hs.v[o] < (int32_t)i)
				o++;
			nmap[i] = o < nor && hs.v[o] == (int32_t)i ? -1 : cnt++;
		} else
			nmap[i] = nmap[nmap[i]];
	}
	/* The removed hexes ascending, met by a cursor: the per-hex mask stays untouched (lazily
	 * zeroed pages) away from the region. */
	hs.n = 0;
	for (size_t i = 0; i < vm->removed.n; i++)
		if (hexi_vec_push(&hs, vm->removed.v[i]))
			goto nomem;
	if (hs.n > 1)
		qsort(hs.v, hs.n, sizeof *hs.v, cmp_i32);
	int32_t hc = 0;
	for (size_t h = 0, o = 0; h < nh; h++) {
		while (o < hs.n && hs.v[o] < (int32_t)h)
			o++;
		hmap[h] = o < hs.n && hs.v[o] == (int32_t)h ? -1 : hc++;
	}
	*maps = (struct hexi_vm_maps){nmap, (size_t)cnt, hmap, (size_t)hc};
	nmap = hmap = NULL;
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory carrying out the operation");
done:
	hexi_big_free(nmap);
	hexi_big_free(hmap);
	hexi_kmap_free(&orphan);
	hexi_vec_free(&hs);
	return rc;
}

/* ---------------------------------------------------------------- public operations */

/* Run the requested steps on one overlay over adjacency a (level: region mode), refusing at
 * the first problem, then commit into m and return the renumbering in maps.  HEX_VM_MISS
 * (m unchanged) when a query reached past the region. */
static int try_steps(struct hex_mesh *m, const struct hex_layout *l, unsigned which, int single,
                     struct hex_adj *a, const uint8_t *level, int rings, struct hexi_vm_maps *maps,
                     struct hexi_vec *touched, struct hex_err *err)
{
	struct hexi_vmesh vm;
	int rc = vm_init(&vm, m, a, 1, err);
	if (rc)
		return rc;
	vm.level = level, vm.rings = rings;
	size_t nc = which & HEX_LAYOUT_COLLAPSE ? l->ncollapse : 0;
	size_t ne = which & HEX_LAYOUT_EXTRACT ? l->nextract : 0;
	for (size_t i = 0; i < nc + ne && !rc && !vm.miss; i++) {
		struct hexi_step st;
		struct hexi_check c = {0};
		char where[64] = "";
		if (i < nc) {
			int32_t q[4];
			for (int j = 0; j < 4; j++)
				q[j] = hexi_vm_find(&vm, l->collapse[4 * i + j]);
			if (!single)
				snprintf(where, sizeof where, "collapse record %zu: ", i + 1);
			rc = hexi_vm_column_step(&vm, q, &st, &c, err);
		} else {
			size_t k = i - nc;
			if (!single)
				snprintf(where, sizeof where, "extract record %zu: ", k + 1);
			rc = hexi_vm_sheet_step(&vm, hexi_vm_find(&vm, l->extract[2 * k]),
			                       hexi_vm_find(&vm, l->extract[2 * k + 1]), &st, &c, err);
		}
		if (rc) {
			if (rc == HEX_EARG && !single)
				rc = HEX_EDATA; /* a stale record is bad data in the stream, not bad usage */
			if (*where) {
				char msg[sizeof err->msg];
				snprintf(msg, sizeof msg, "%s", err->msg);
				hex_err_set(err, rc, "%s%s", where, msg);
			}
			break;
		}
		if (!c.problem)
			rc = hexi_vm_apply(&vm, &st, &c, err);
		hexi_step_free(&st);
		if (!rc && c.problem)
			rc = hex_err_set(err, HEX_EREFUSED, "%s%s", where, c.msg);
	}
	if (vm.miss) /* whatever the steps found, they found it on a partial view */
		rc = HEX_VM_MISS;
	/* The adjacency's offsets (one per node and one more, a big block) become the node map:
	 * the commit asks nothing of the adjacency after its orphan search. */
	if (!rc)
		rc = hexi_vm_commit(&vm, m, maps, &a->off, err);
	/* The result's changed nodes, in the input's ids (mapped after the renumbering): the
	 * merged nodes and the nodes of removed hexes. */
	for (size_t t = 0; !rc && touched && t < vm.touched.n; t++)
		if (hexi_vec_push(touched, vm.id[vm.touched.v[t]]))
			rc = hex_err_set(err, HEX_ENOMEM, "out of memory carrying out the operation");
	for (size_t i = 0; !rc && touched && i < vm.removed.n; i++)
		for (int k = 0; k < 8 && !rc; k++)
			if (hexi_vec_push(touched, m->hex[8 * (size_t)vm.removed.v[i] + k]))
				rc = hex_err_set(err, HEX_ENOMEM, "out of memory carrying out the operation");
	hexi_vm_free(&vm);
	return rc;
}

/* The seeds of the region: the layout's nodes and the nodes of the hexes of the sets that
 * name the region the pipeline works on (hexpillow's "region" and "pillow"), when present. */
static void seed_region(const struct hex_mesh *m, const struct hex_layout *l, unsigned which, uint8_t *level)
{
	memset(level, 0xff, m->nnodes + 1);
	if (which & HEX_LAYOUT_COLLAPSE)
		for (size_t i = 0; i < 4 * l->ncollapse; i++)
			if (l->collapse[i] >= 0 && (size_t)l->collapse[i] < m->nnodes)
				level[l->collapse[i]] = 0;
	if (which & HEX_LAYOUT_EXTRACT)
		for (size_t i = 0; i < 2 * l->nextract; i++)
			if (l->extract[i] >= 0 && (size_t)l->extract[i] < m->nnodes)
				level[l->extract[i]] = 0;
	static const char *const sets[] = {"region", "pillow"};
	for (int k = 0; k < 2; k++) {
		const struct hex_section *s = hex_mesh_find(m, HEX_SEC_SET, sets[k]);
		if (!s || s->attach != HEX_ATTACH_HEXID || s->type != HEX_I32 || s->ncomp != 1)
			continue;
		for (size_t i = 0; i < s->count; i++)
			if (s->i32[i] >= 0 && (size_t)s->i32[i] < m->nhexes)
				for (int c = 0; c < 8; c++)
					level[m->hex[8 * (size_t)s->i32[i] + c]] = 0;
	}
}

static int cmp_i32v(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

/* The region grows (3 rings around the seeds, then 12) when a step reaches past it, and
 * becomes the whole mesh last: the answer is always the whole-mesh one, its cost that of
 * the region when the layout stays inside it (the pipeline's case). */
static int run_steps(struct hex_mesh *m, const struct hex_layout *l, unsigned which, int single,
                     int32_t **touched, size_t *ntouched, struct hex_err *err)
{
	if (touched)
		*touched = NULL, *ntouched = 0;
	/* hex_layout_apply_touched's caller has run hex_mesh_check_basic (hex.h). */
	int rc = touched ? HEX_OK : hex_mesh_check_basic(m, "mesh", err);
	size_t nsteps = (which & HEX_LAYOUT_COLLAPSE ? l->ncollapse : 0) + (which & HEX_LAYOUT_EXTRACT ? l->nextract : 0);
	if (!rc && nsteps == 0 && touched && !(*touched = malloc(sizeof **touched)))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory carrying out the operation");
	if (rc || nsteps == 0) /* nothing to do: no adjacency, no renumbering; nothing touched */
		return rc;
	static const int rings[] = {3, 12, 0};
	uint8_t *level = hexi_big_alloc_whole(m->nnodes + 1); /* set whole (seed_region) */
	if (!level)
		return hex_err_set(err, HEX_ENOMEM, "out of memory carrying out the operation");
	struct hexi_vm_maps maps = {0};
	struct hexi_vec tv = {0};
	/* The blocks' node ranges, for the region passes (NULL ranges when out of memory: whole
	 * passes, the same result). */
	struct hexi_blocks blk = {0, NULL};
	(void)hexi_blocks_build(m, &blk);
	rc = HEX_VM_MISS;
	for (int t = 0; rc == HEX_VM_MISS; t++) {
		struct hex_adj a;
		int region = rings[t] > 0;
		if (region) {
			seed_region(m, l, which, level);
			hexi_region_levels(m, &blk, level, rings[t]);
			rc = hexi_adj_build_local(&a, m, &blk, level, rings[t], err);
		} else
			rc = hex_adj_build(&a, m, err);
		if (rc)
			break;
		tv.n = 0;
		rc = try_steps(m, l, which, single, &a, region ? level : NULL, rings[t], &maps, touched ? &tv : NULL, err);
		/* The overlay and the adjacency go before the renumbering copies the connectivity:
		 * they are never needed at the same time. */
		hex_adj_free(&a);
	}
	hexi_big_free(level);
	hexi_blocks_free(&blk);
	if (!rc)
		rc = hex_mesh_renumber(m, maps.node, maps.nnodes, maps.hex, maps.nhexes, err);
	if (!rc && touched) {
		size_t u = 0;
		for (size_t i = 0; i < tv.n; i++)
			if (maps.node[tv.v[i]] >= 0)
				tv.v[u++] = maps.node[tv.v[i]];
		qsort(tv.v, u, sizeof *tv.v, cmp_i32v);
		size_t w = 0;
		for (size_t i = 0; i < u; i++)
			if (!w || tv.v[i] != tv.v[w - 1])
				tv.v[w++] = tv.v[i];
		*touched = tv.v, *ntouched = w;
		tv.v = NULL;
	}
	hexi_vec_free(&tv);
	hexi_big_free(maps.node);
	hexi_big_free(maps.hex);
	return rc;
}

int hex_layout_apply_touched(struct hex_mesh *m, const struct hex_layout *l, unsigned which, int single,
                             int32_t **touched, size_t *ntouched, struct hex_err *err)
{
	return run_steps(m, l, which, single, touched, ntouched, err);
}

int hex_layout_apply(struct hex_mesh *m, const struct hex_layout *l, unsigned which,
                     struct hex_err *err)
{
	return run_steps(m, l, which, 0, NULL, NULL, err);
}

int hex_collapse_column(struct hex_mesh *m, const int32_t q[4], struct hex_err *err)
{
	int32_t c[4] = {q[0], q[1], q[2], q[3]};
	struct hex_layout l = {1, 0, c, NULL};
	return run_steps(m, &l, HEX_LAYOUT_COLLAPSE, 1, NULL, NULL, err);
}

int hex_extract_sheet(struct hex_mesh *m, int32_t n0, int32_t n1, struct hex_err *err)
{
	int32_t e[2] = {n0, n1};
	struct hex_layout l = {0, 1, NULL, e};
	return run_steps(m, &l, HEX_LAYOUT_EXTRACT, 1, NULL, NULL, err);
}

/* ---------------------------------------------------------------- layout sections */

static int read_part(const struct hex_mesh *m, const char *kw, int ncomp, int32_t **out,
                     size_t *n, struct hex_err *err)
{
	*out = NULL, *n = 0;
	const struct hex_section *s = hex_mesh_find(m, kw, NULL);
	if (!s)
		return HEX_OK;
	if (s->attach != HEX_ATTACH_NODEID || s->type != HEX_I32 || s->ncomp != ncomp)
		return hex_err_set(err, HEX_EDATA, "section %s: want nodeid i32x%d records", kw, ncomp);
	*out = malloc((s->count * (size_t)ncomp + 1) * sizeof **out);
	if (!*out)
		return hex_err_set(err, HEX_ENOMEM, "out of memory reading the layout");
	for (size_t i = 0; i < s->count * (size_t)ncomp; i++) {
		if (s->i32[i] < 0 || (size_t)s->i32[i] >= m->nnodes) {
			free(*out);
			*out = NULL;
			return hex_err_set(err, HEX_EDATA, "section %s record %zu: node id %ld out of range", kw,
			                   i / (size_t)ncomp + 1, ID(s->i32[i]));
		}
		(*out)[i] = s->i32[i];
	}
	*n = s->count;
	return HEX_OK;
}

int hex_layout_from_mesh(const struct hex_mesh *m, struct hex_layout *l, struct hex_err *err)
{
	memset(l, 0, sizeof *l);
	int rc = read_part(m, HEX_SEC_COLLAPSE, 4, &l->collapse, &l->ncollapse, err);
	if (!rc)
		rc = read_part(m, HEX_SEC_EXTRACT, 2, &l->extract, &l->nextract, err);
	if (rc)
		hex_layout_free(l);
	return rc;
}

static int write_part(struct hex_mesh *m, const char *kw, int ncomp, const int32_t *v, size_t n,
                      struct hex_err *err)
{
	struct hex_section *s;
	while ((s = hex_mesh_find(m, kw, NULL)))
		hex_mesh_remove_section(m, s);
	if (!n)
		return HEX_OK;
	s = hex_mesh_add_section(m, kw, "-", HEX_ATTACH_NODEID, HEX_I32, ncomp, n);
	if (!s)
		return hex_err_set(err, HEX_ENOMEM, "out of memory writing the layout");
	memcpy(s->i32, v, n * (size_t)ncomp * sizeof *v);
	return HEX_OK;
}

int hex_layout_to_mesh(struct hex_mesh *m, const struct hex_layout *l, struct hex_err *err)
{
	int rc = write_part(m, HEX_SEC_COLLAPSE, 4, l->collapse, l->ncollapse, err);
	if (!rc)
		rc = write_part(m, HEX_SEC_EXTRACT, 2, l->extract, l->nextract, err);
	return rc;
}

void hex_layout_free(struct hex_layout *l)
{
	free(l->collapse);
	free(l->extract);
	memset(l, 0, sizeof *l);
}
