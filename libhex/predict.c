/* Edge-valence prediction of a coarsening layout: the thesis equations 3-1..3-3 applied in
 * sequence, and the exact merge-map predictor of ALGORITHMS.md 3.5, both on the virtual
 * overlay of ops_impl.h.  The mesh is never changed. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ops_impl.h"
#include "predict_impl.h"
#include "core_impl.h"

/* Slots per image edge in the prediction's source list (src below). */
enum { SRC_STRIDE = 5 };

#define ID(x) ((long)(x) + 1)

void hex_predict_defaults(struct hex_predict_opts *o)
{
	o->interior_lo = 3, o->interior_hi = 5;
	o->band_lo = HEX_BAND_LO_DEFAULT, o->band_hi = HEX_BAND_HI_DEFAULT;
	o->lenient_boundary = 1;
}

void hex_prediction_free(struct hex_prediction *p)
{
	free(p->edges);
	p->edges = NULL, p->nedges = 0;
}

static void note(struct hex_prediction *p, const char *msg)
{
	if (!p->msg[0])
		snprintf(p->msg, sizeof p->msg, "%s", msg);
}

static void vm_pos(struct hexi_vmesh *vm, int32_t n, double out[3])
{
	if (vm->recof[n]) {
		int32_t k = vm->recof[n] - 1;
		while (vm->parent[k] != k)
			k = vm->parent[k];
		memcpy(out, vm->pos + 3 * (size_t)k, 3 * sizeof *out);
	} else
		memcpy(out, vm->m->xyz + 3 * (size_t)n, 3 * sizeof *out);
}

/* The material angle at image edge (x,y): the sum of the hexes' dihedral angles there. */
static double edge_angle(struct hexi_vmesh *vm, int32_t x, int32_t y, const struct hexi_vec *hs)
{
	double px[3], py[3], t[3], len = 0, sum = 0;
	vm_pos(vm, x, px);
	vm_pos(vm, y, py);
	for (int c = 0; c < 3; c++)
		t[c] = py[c] - px[c], len += t[c] * t[c];
	len = sqrt(len);
	if (!(len > 0))
		return 0;
	for (int c = 0; c < 3; c++)
		t[c] /= len;
	for (size_t i = 0; i < hs->n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, hs->v[i], hn);
		int lx = hex_local_node(hn, x);
		double w[2][3];
		int k = 0;
		for (int e = 0; e < 12 && k < 2; e++) {
			int c0 = hex_edge_nodes[e][0], c1 = hex_edge_nodes[e][1];
			if (c0 != lx && c1 != lx)
				continue;
			int32_t o = hn[c0 == lx ? c1 : c0];
			if (o == y)
				continue;
			double po[3], d = 0;
			vm_pos(vm, o, po);
			for (int c = 0; c < 3; c++)
				w[k][c] = po[c] - px[c], d += w[k][c] * t[c];
			for (int c = 0; c < 3; c++)
				w[k][c] -= d * t[c];
			k++;
		}
		if (k < 2)
			continue;
		double dot = 0, n0 = 0, n1 = 0;
		for (int c = 0; c < 3; c++)
			dot += w[0][c] * w[1][c], n0 += w[0][c] * w[0][c], n1 += w[1][c] * w[1][c];
		if (n0 > 0 && n1 > 0) {
			double cs = dot / sqrt(n0 * n1);
			sum += acos(cs > 1 ? 1 : cs < -1 ? -1 : cs) * (180.0 / 3.14159265358979323846);
		}
	}
	return sum;
}

static void hist_add(struct hex_valence *v, int nhex, int bnd, int sign)
{
	size_t s = sign > 0 ? 1 : (size_t)-1;
	if (bnd == 0) {
		v->interior[nhex < HEX_VALENCE_MAX ? nhex : HEX_VALENCE_MAX - 1] += s;
		v->interior_edges += s;
	} else {
		int f = nhex + 1;
		v->boundary[f < HEX_VALENCE_MAX ? f : HEX_VALENCE_MAX - 1] += s;
		v->boundary_edges += s;
		if (bnd == 2) /* 0 interior, 1 manifold boundary, 2 non-manifold */
			v->nonmanifold += s;
	}
}

/* Thesis bookkeeping of one step: the image edges of the removed hexes before the step. */
struct pre_edge {
	int32_t x, y;
	int m, bnd, defined;
	int nrem;
	int32_t rem[8];
};

struct thesis {
	struct hexi_kmap at; /* image edge key -> index */
	int32_t *hexes;     /* carried hex count, -1 undefined */
	uint8_t *bnd;
	uint64_t *keys;     /* the key of each entry */
	size_t n, cap;
};

static int thesis_set(struct thesis *t, uint64_t key, int32_t hexes, int bnd)
{
	int added;
	int32_t *i = hexi_kmap_put(&t->at, key, (int32_t)t->n, &added);
	if (!i)
		return -1;
	if (added) {
		if (t->n == t->cap) {
			size_t cap = t->cap ? 2 * t->cap : 64;
			int32_t *h = realloc(t->hexes, cap * sizeof *h);
			if (h)
				t->hexes = h;
			uint8_t *b = realloc(t->bnd, cap);
			if (b)
				t->bnd = b;
			uint64_t *k = realloc(t->keys, cap * sizeof *k);
			if (k)
				t->keys = k;
			if (!h || !b || !k)
				return -1;
			t->cap = cap;
		}
		t->keys[t->n++] = key;
	}
	t->hexes[*i] = hexes, t->bnd[*i] = (uint8_t)bnd;
	return 0;
}

/* Equations 3-1..3-3 for one step, carrying hex counts from earlier steps. */
static int thesis_step(struct hexi_vmesh *vm, struct thesis *t, const struct hexi_step *st,
                       struct pre_edge **pre, size_t *npre, struct hexi_kmap *pk)
{
	struct pre_edge *pe = NULL;
	size_t n = 0, cap = 0;
	int added;
	for (size_t i = 0; i < st->remove.n; i++) {
		int32_t hn[8];
		hexi_vm_hex(vm, st->remove.v[i], hn);
		for (int e = 0; e < 12; e++) {
			int32_t x = hn[hex_edge_nodes[e][0]], y = hn[hex_edge_nodes[e][1]];
			if (x == y)
				continue;
			int32_t *j = hexi_kmap_put(pk, hexi_edge_key(x, y), (int32_t)n, &added);
			if (!j)
				goto nomem;
			if (added) {
				if (n == cap) {
					cap = cap ? 2 * cap : 64;
					struct pre_edge *p = realloc(pe, cap * sizeof *p);
					if (!p)
						goto nomem;
					pe = p;
				}
				struct pre_edge *q = &pe[n++];
				memset(q, 0, sizeof *q);
				q->x = x, q->y = y, q->defined = 1;
				int32_t *c = hexi_kmap_get(&t->at, hexi_edge_key(x, y));
				if (c) {
					q->m = t->hexes[*c], q->bnd = t->bnd[*c];
					q->defined = q->m >= 0;
				} else {
					int nb;
					hexi_vm_edge_valence(vm, x, y, &q->m, &nb);
					q->bnd = nb != 0;
				}
			}
			struct pre_edge *q = &pe[*j];
			if (q->nrem < 8)
				q->rem[q->nrem] = st->remove.v[i];
			q->nrem++;
		}
	}
	*pre = pe, *npre = n;
	return 0;
nomem:
	free(pe);
	return -1;
}

static int thesis_finish(struct hexi_vmesh *vm, struct thesis *t, struct pre_edge *pe, size_t n)
{
	struct hexi_kmap groups = {0};
	struct hexi_vec members = {0}; /* per group: up to 3 indices + count, 4 slots */
	int added, rc = 0;
	for (size_t i = 0; i < n; i++) {
		int32_t X = hexi_vm_find(vm, pe[i].x), Y = hexi_vm_find(vm, pe[i].y);
		if (X == Y)
			continue;
		int32_t *g = hexi_kmap_put(&groups, hexi_edge_key(X, Y), (int32_t)(members.n / 4), &added);
		if (!g)
			goto nomem;
		if (added)
			for (int k = 0; k < 4; k++)
				if (hexi_vec_push(&members, k == 3 ? 0 : -1))
					goto nomem;
		int32_t *slot = members.v + 4 * (size_t)*g;
		if (slot[3] < 3)
			slot[slot[3]] = (int32_t)i;
		slot[3]++;
	}
	for (size_t i = 0; i < groups.cap; i++) {
		if (groups.key[i] == UINT64_MAX)
			continue;
		int32_t *slot = members.v + 4 * (size_t)groups.val[i];
		int32_t hexes = -1;
		int bnd = 0;
		if (slot[3] == 1) { /* eq. 3-2: m - 1 + beta (generally: minus the removed hexes) */
			struct pre_edge *a = &pe[slot[0]];
			if (a->defined)
				hexes = a->m - a->nrem;
			bnd = a->bnd;
		} else if (slot[3] == 2) { /* eqs. 3-1, 3-3: m1 + m2 - 2 m3 + alpha */
			struct pre_edge *a = &pe[slot[0]], *b = &pe[slot[1]];
			int m3 = 0;
			for (int p = 0; p < a->nrem && p < 8; p++)
				for (int q = 0; q < b->nrem && q < 8; q++)
					m3 += a->rem[p] == b->rem[q];
			if (a->defined && b->defined)
				hexes = a->m + b->m - 2 * m3;
			bnd = a->bnd || b->bnd;
		}
		if (thesis_set(t, groups.key[i], hexes, bnd))
			goto nomem;
	}
	/* Carried counts follow their edge when a merge renames its end nodes.
	 * Newest entries first, so a count set by this step wins over an older one; a renamed
	 * entry is stale from then on. */
	for (size_t i = t->n; i-- > 0;) {
		uint64_t k = t->keys[i];
		if (k == UINT64_MAX)
			continue;
		int32_t X = hexi_vm_find(vm, (int32_t)(k >> 32)), Y = hexi_vm_find(vm, (int32_t)(k & 0xffffffffu));
		if (hexi_edge_key(X, Y) == k)
			continue;
		t->keys[i] = UINT64_MAX;
		if (X == Y || hexi_kmap_get(&t->at, hexi_edge_key(X, Y)))
			continue;
		if (thesis_set(t, hexi_edge_key(X, Y), t->hexes[i], t->bnd[i]))
			goto nomem;
	}
	goto done;
nomem:
	rc = -1;
done:
	hexi_kmap_free(&groups);
	hexi_vec_free(&members);
	return rc;
}

static int cmp_edge(const void *x, const void *y)
{
	const struct hex_pred_edge *p = x, *q = y;
	if (p->a != q->a)
		return (p->a > q->a) - (p->a < q->a);
	return (p->b > q->b) - (p->b < q->b);
}

/* ---------------------------------------------------------------- the kept predictor */

struct hexi_pred_snap {
	size_t k;     /* collapse records covered */
	int32_t *rec; /* their 4 k node ids, as the layout gave them */
	size_t used;  /* tick of the last use */
	/* the overlay after them */
	size_t n;
	int32_t *id, *parent, *next, *dim, *ent, *size;
	double *pos;
	struct hexi_vec removed, touched;
	/* the thesis bookkeeping */
	struct hexi_kmap at;
	int32_t *hexes;
	uint8_t *bnd;
	uint64_t *keys;
	size_t tn;
	/* what the steps counted and said */
	size_t doublets, pinches, groups, invalid;
	char msg[sizeof ((struct hex_prediction *)0)->msg];
};

static void snap_free(struct hexi_pred_snap *s)
{
	free(s->rec);
	free(s->id), free(s->parent), free(s->next), free(s->dim), free(s->ent), free(s->size), free(s->pos);
	hexi_vec_free(&s->removed);
	hexi_vec_free(&s->touched);
	hexi_kmap_free(&s->at);
	free(s->hexes), free(s->bnd), free(s->keys);
	memset(s, 0, sizeof *s);
}

/* A copy of n elements of size z (NULL when n is 0); *bad set when out of memory. */
static void *dup_n(const void *src, size_t n, size_t z, int *bad)
{
	if (!n)
		return NULL;
	void *d = malloc(n * z);
	if (!d)
		*bad = 1;
	else
		memcpy(d, src, n * z);
	return d;
}

static int vec_copy(struct hexi_vec *d, const struct hexi_vec *s)
{
	int bad = 0;
	d->v = dup_n(s->v, s->n, sizeof *s->v, &bad);
	d->n = d->cap = bad ? 0 : s->n;
	return bad ? -1 : 0;
}

static int kmap_copy(struct hexi_kmap *d, const struct hexi_kmap *s)
{
	int bad = 0;
	memset(d, 0, sizeof *d);
	d->key = dup_n(s->key, s->cap, sizeof *s->key, &bad);
	d->val = dup_n(s->val, s->cap, sizeof *s->val, &bad);
	if (bad) {
		hexi_kmap_free(d);
		return -1;
	}
	d->cap = s->cap, d->n = s->n;
	return 0;
}

/* Keep the overlay after the k collapse records of l (least recently used one replaced). */
static int snap_take(struct hexi_predictor *P, const struct hexi_vmesh *vm, const struct thesis *th,
                     const struct hex_prediction *p, const struct hex_layout *l, size_t k)
{
	size_t slot = P->nsnap;
	if (P->nsnap == (size_t)P->keep) {
		slot = 0;
		for (size_t i = 1; i < P->nsnap; i++)
			if (P->snap[i].used < P->snap[slot].used)
				slot = i;
		snap_free(&P->snap[slot]);
	} else {
		struct hexi_pred_snap *ns = realloc(P->snap, (P->nsnap + 1) * sizeof *ns);
		if (!ns)
			return -1;
		P->snap = ns;
		memset(&P->snap[P->nsnap++], 0, sizeof *ns);
	}
	struct hexi_pred_snap *s = &P->snap[slot];
	int bad = 0;
	s->k = k, s->used = ++P->tick, s->n = vm->n;
	s->rec = dup_n(l->collapse, 4 * k, sizeof *l->collapse, &bad);
	s->id = dup_n(vm->id, vm->n, sizeof *vm->id, &bad);
	s->parent = dup_n(vm->parent, vm->n, sizeof *vm->parent, &bad);
	s->next = dup_n(vm->next, vm->n, sizeof *vm->next, &bad);
	s->dim = dup_n(vm->dim, vm->n, sizeof *vm->dim, &bad);
	s->ent = dup_n(vm->ent, vm->n, sizeof *vm->ent, &bad);
	s->size = dup_n(vm->size, vm->n, sizeof *vm->size, &bad);
	s->pos = dup_n(vm->pos, 3 * vm->n, sizeof *vm->pos, &bad);
	s->tn = th->n;
	s->hexes = dup_n(th->hexes, th->n, sizeof *th->hexes, &bad);
	s->bnd = dup_n(th->bnd, th->n, sizeof *th->bnd, &bad);
	s->keys = dup_n(th->keys, th->n, sizeof *th->keys, &bad);
	if (bad || vec_copy(&s->removed, &vm->removed) || vec_copy(&s->touched, &vm->touched) ||
	    kmap_copy(&s->at, &th->at)) {
		snap_free(s);
		P->snap[slot] = P->snap[--P->nsnap];
		return -1;
	}
	s->doublets = p->doublets, s->pinches = p->pinches, s->groups = p->groups, s->invalid = p->invalid;
	memcpy(s->msg, p->msg, sizeof s->msg);
	return 0;
}

/* The kept overlay covering the most leading collapse records of l, or NULL. */
static struct hexi_pred_snap *snap_find(struct hexi_predictor *P, const struct hex_layout *l)
{
	struct hexi_pred_snap *best = NULL;
	for (size_t i = 0; i < P->nsnap; i++) {
		struct hexi_pred_snap *s = &P->snap[i];
		if (s->k <= l->ncollapse && (!best || s->k > best->k) &&
		    !memcmp(s->rec, l->collapse, 4 * s->k * sizeof *s->rec))
			best = s;
	}
	return best;
}

/* The overlay of a fresh hexi_vm_init'ed vm and an empty thesis set to the kept one. */
static int snap_restore(struct hexi_pred_snap *s, struct hexi_vmesh *vm, struct thesis *th, struct hex_prediction *p)
{
	int bad = 0;
	vm->id = dup_n(s->id, s->n, sizeof *s->id, &bad);
	vm->parent = dup_n(s->parent, s->n, sizeof *s->parent, &bad);
	vm->next = dup_n(s->next, s->n, sizeof *s->next, &bad);
	vm->dim = dup_n(s->dim, s->n, sizeof *s->dim, &bad);
	vm->ent = dup_n(s->ent, s->n, sizeof *s->ent, &bad);
	vm->size = dup_n(s->size, s->n, sizeof *s->size, &bad);
	vm->pos = dup_n(s->pos, 3 * s->n, sizeof *s->pos, &bad);
	vm->n = vm->cap = s->n;
	th->hexes = dup_n(s->hexes, s->tn, sizeof *s->hexes, &bad);
	th->bnd = dup_n(s->bnd, s->tn, sizeof *s->bnd, &bad);
	th->keys = dup_n(s->keys, s->tn, sizeof *s->keys, &bad);
	th->n = th->cap = s->tn;
	if (bad || vec_copy(&vm->removed, &s->removed) || vec_copy(&vm->touched, &s->touched) ||
	    kmap_copy(&th->at, &s->at))
		return -1;
	for (size_t r = 0; r < s->n; r++)
		vm->recof[s->id[r]] = (int32_t)r + 1;
	for (size_t i = 0; i < s->removed.n; i++)
		vm->rmask[s->removed.v[i]] = 1;
	p->doublets = s->doublets, p->pinches = s->pinches, p->groups = s->groups, p->invalid = s->invalid;
	memcpy(p->msg, s->msg, sizeof p->msg);
	return 0;
}

int hexi_predictor_init(struct hexi_predictor *P, const struct hex_mesh *m, int keep, struct hex_err *err)
{
	memset(P, 0, sizeof *P);
	P->m = m, P->keep = keep > 0 ? keep : 0;
	int rc = hex_adj_build(&P->a, m, err);
	if (rc)
		return rc;
	if ((rc = hex_valence_count(m, &P->a, NULL, &P->before, err)))
		hex_adj_free(&P->a);
	return rc;
}

/* A part of a layout predicted alone (hexi_predictor_run_parts). */
struct hexi_pred_part {
	uint64_t hash;
	size_t nc, ne;
	int32_t *rec;             /* 4 nc collapse then 2 ne extract ids */
	struct hex_prediction p;  /* alone */
	struct hexi_vec foot;     /* nodes merged, nodes of removed hexes */
	int broke;
};

static void part_free(struct hexi_pred_part *x)
{
	free(x->rec);
	hex_prediction_free(&x->p);
	hexi_vec_free(&x->foot);
}

void hexi_predictor_free(struct hexi_predictor *P)
{
	for (size_t i = 0; i < P->nsnap; i++)
		snap_free(&P->snap[i]);
	free(P->snap);
	for (size_t i = 0; i < P->npart; i++)
		part_free(&P->part[i]);
	free(P->part);
	free(P->stamp);
	free(P->seen);
	free(P->hseen);
	hexi_vec_free(&P->ring);
	hexi_kmap_free(&P->ev);
	hexi_vec_free(&P->ev3);
	hex_adj_free(&P->a);
	memset(P, 0, sizeof *P);
}

/* Faces, hexes and boundary of original edge (x,y) (hex_edge_valence), kept once met. */
static const int32_t *orig_edge(struct hexi_predictor *P, int32_t x, int32_t y)
{
	int added;
	int32_t *i = hexi_kmap_put(&P->ev, hexi_edge_key(x, y), (int32_t)(P->ev3.n / 3), &added);
	if (!i)
		return NULL;
	if (added) {
		int nh, bnd, f = hex_edge_valence(&P->a, x, y, &nh, &bnd);
		if (hexi_vec_push(&P->ev3, f) || hexi_vec_push(&P->ev3, nh) || hexi_vec_push(&P->ev3, bnd))
			return NULL;
	}
	return P->ev3.v + 3 * (size_t)*i;
}

/* hex_predict's whole-mesh count (the histogram before the layout) on a thread of its own while
 * the layout is predicted: the prediction reads the histogram only to start its own from it and
 * then adds and takes one per changed edge (hist_add, modulo 2^64), so it runs from an empty
 * histogram and the count is added after: the same sums. */
struct count_job {
	const struct hex_mesh *m;
	const struct hex_adj *a;
	struct hex_valence v;
	struct hex_err err;
	int rc, nt;
};

static void *count_job_run(void *arg)
{
	struct count_job *j = arg;
	j->rc = hexi_valence_count_at(j->m, j->a, NULL, &j->v, &j->err, j->nt);
	return NULL;
}

static void hist_plus(struct hex_valence *to, const struct hex_valence *add)
{
	for (int k = 0; k < HEX_VALENCE_MAX; k++) {
		to->interior[k] += add->interior[k];
		to->boundary[k] += add->boundary[k];
	}
	to->nonmanifold += add->nonmanifold;
	to->interior_edges += add->interior_edges;
	to->boundary_edges += add->boundary_edges;
}

int hex_predict(const struct hex_mesh *m, const struct hex_layout *l, const struct hex_predict_opts *o,
                struct hex_prediction *p, struct hex_err *err)
{
	memset(p, 0, sizeof *p);
	int rc = hex_mesh_check_basic(m, "mesh", err);
	if (rc)
		return rc;
	/* hexi_predictor_init, with the count beside the prediction (P.before stays empty) */
	struct hexi_predictor P;
	memset(&P, 0, sizeof P);
	P.m = m;
	if ((rc = hex_adj_build(&P.a, m, err)))
		return rc;
	/* the prediction is one thread: the count takes the others (same chunks, same sums) */
	int nt = hexi_threads();
	struct count_job j = {m, &P.a, {{0}, {0}, 0, 0, 0}, {0}, 0, nt > 1 ? nt - 1 : 1};
	pthread_t tid;
	int threaded = nt >= 2 && pthread_create(&tid, NULL, count_job_run, &j) == 0;
	if (!threaded)
		count_job_run(&j);
	if (!threaded && j.rc) { /* as hexi_predictor_init's failure */
		*err = j.err;
		hexi_predictor_free(&P);
		return j.rc;
	}
	rc = hexi_predictor_run(&P, l, o, p, err);
	if (threaded)
		pthread_join(tid, NULL);
	hexi_predictor_free(&P);
	if (j.rc) { /* the count's error first, as when it ran before the prediction */
		if (!rc)
			hex_prediction_free(p);
		*err = j.err;
		return j.rc;
	}
	if (rc)
		return rc;
	p->before = j.v;
	hist_plus(&p->after, &j.v);
	return HEX_OK;
}

/* The valences of the image edges in ie (value: index < ie.n), all at once: each surviving
 * hex at a node of a hex at a touched node (every hex holding one of those edges, as every
 * node of their classes is touched or is such a node) is imaged once, ascending, and adds its
 * faces to the edges it holds.  Edge by edge the same as hexi_vm_edge_valence, which images
 * every hex around an edge's first node for each edge (the 64-hex limit included). */
static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

struct edge_acc {
	int nh, nf;
	int32_t head; /* its faces: a list in fl */
};
struct face_ent {
	uint64_t key;
	int seen;
	int32_t next;
};

/* A new generation of the per-node and per-hex marks (seen, hseen), made on first use. */
static int next_gen(struct hexi_predictor *P)
{
	const struct hex_mesh *m = P->m;
	if (!P->seen && !(P->seen = calloc(m->nnodes + 1, sizeof *P->seen)))
		return -1;
	if (!P->hseen && !(P->hseen = calloc(m->nhexes + 1, sizeof *P->hseen)))
		return -1;
	if (++P->gen == 0) {
		memset(P->seen, 0, (m->nnodes + 1) * sizeof *P->seen);
		memset(P->hseen, 0, (m->nhexes + 1) * sizeof *P->hseen);
		P->gen = 1;
	}
	return 0;
}

static int batch_valences(struct hexi_predictor *P, struct hexi_vmesh *vm, const struct hexi_kmap *ie,
                          struct edge_acc *acc, struct face_ent **flp, size_t *nfl)
{
	const struct hex_mesh *m = P->m;
	const struct hex_adj *A = &P->a;
	struct hexi_vec nodes = {0}, hexes = {0};
	struct face_ent *fl = NULL;
	size_t nf = 0, capf = 0;
	int rc = -1;
	if (next_gen(P))
		return -1;
	uint32_t gen = P->gen;
	for (size_t t = 0; t < vm->touched.n; t++) {
		int32_t n = vm->id[vm->touched.v[t]];
		for (int32_t j = A->off[n]; j < A->off[n + 1]; j++)
			for (int c = 0; c < 8; c++) {
				int32_t v = m->hex[8 * (size_t)A->list[j] + c];
				if (P->seen[v] != gen) {
					P->seen[v] = gen;
					if (hexi_vec_push(&nodes, v))
						goto out;
				}
			}
	}
	for (size_t i = 0; i < nodes.n; i++)
		for (int32_t j = A->off[nodes.v[i]]; j < A->off[nodes.v[i] + 1]; j++) {
			int32_t h = A->list[j];
			if (P->hseen[h] != gen && !vm->rmask[h]) {
				P->hseen[h] = gen;
				if (hexi_vec_push(&hexes, h))
					goto out;
			}
		}
	if (hexes.n > 1)
		qsort(hexes.v, hexes.n, sizeof *hexes.v, cmp_i32);
	for (size_t i = 0; i < hexes.n; i++) {
		int32_t hn[8];
		uint64_t done[12];
		int nd = 0;
		hexi_vm_hex(vm, hexes.v[i], hn);
		for (int e = 0; e < 12; e++) {
			int32_t p = hn[hex_edge_nodes[e][0]], r = hn[hex_edge_nodes[e][1]];
			if (p == r)
				continue;
			uint64_t key = hexi_edge_key(p, r);
			int dup = 0;
			for (int d = 0; d < nd; d++)
				dup |= done[d] == key;
			if (dup)
				continue;
			done[nd++] = key;
			int32_t *ix = hexi_kmap_get(ie, key);
			if (!ix)
				continue;
			struct edge_acc *a = &acc[*ix];
			if (a->nh++ >= 64)
				continue;
			int32_t x = (int32_t)(key >> 32), y = (int32_t)(key & 0xffffffffu);
			uint64_t keys[2];
			int nk = hexi_edge_face_keys(hn, hex_local_node(hn, x), hex_local_node(hn, y), keys);
			for (int f = 0; f < nk; f++) {
				uint64_t fk = keys[f];
				int32_t q = a->head;
				while (q >= 0 && fl[q].key != fk)
					q = fl[q].next;
				if (q >= 0) {
					fl[q].seen++;
					continue;
				}
				if (nf == capf) {
					capf = capf ? 2 * capf : 1024;
					struct face_ent *nfp = realloc(fl, capf * sizeof *nfp);
					if (!nfp)
						goto out;
					fl = nfp;
				}
				/* appended at the tail: the faces in the order the edge meets them */
				fl[nf] = (struct face_ent){fk, 1, -1};
				if (a->head < 0)
					a->head = (int32_t)nf;
				else {
					q = a->head;
					while (fl[q].next >= 0)
						q = fl[q].next;
					fl[q].next = (int32_t)nf;
				}
				nf++;
				a->nf++;
			}
		}
	}
	rc = 0;
out:
	hexi_vec_free(&nodes);
	hexi_vec_free(&hexes);
	*flp = fl, *nfl = nf;
	return rc;
}

/* The prediction of l; with foot, also what the layout changes on the overlay (the nodes it
 * merges and the nodes of the hexes it removes), and *broke set when a record does not exist
 * on the image mesh (the run stops there). */
static int run_layout(struct hexi_predictor *P, const struct hex_layout *l, const struct hex_predict_opts *o,
                      struct hex_prediction *p, struct hex_err *err, struct hexi_vec *foot, int *broke)
{
	memset(p, 0, sizeof *p);
	struct hex_predict_opts def;
	if (!o) {
		hex_predict_defaults(&def);
		o = &def;
	}
	const struct hex_mesh *m = P->m;
	const struct hex_adj *A = &P->a;
	int rc;
	p->before = P->before;
	P->runs++;
	struct hexi_vmesh vm;
	if ((rc = hexi_vm_init(&vm, m, A, err)))
		return rc;
	struct thesis th = {0};
	struct hexi_kmap oe = {0}, ie = {0};
	struct hexi_vec hs = {0}, src = {0}; /* per image edge: sources, first source's valence, renamed,
	                                        * fewest and most hexes of a boundary source */
	size_t ecap = 0, start = 0;
	int added;
	struct hexi_pred_snap *resume = P->keep ? snap_find(P, l) : NULL;
	if (resume) {
		if (snap_restore(resume, &vm, &th, p))
			goto nomem;
		resume->used = ++P->tick;
		start = resume->k;
		P->steps_reused += start;
	}
	for (size_t i = start; i < l->ncollapse + l->nextract; i++) {
		struct hexi_step st;
		struct hexi_check c = {0};
		struct hex_err serr = {0};
		char where[64];
		int r;
		if (i < l->ncollapse) {
			int32_t q[4];
			for (int j = 0; j < 4; j++)
				q[j] = hexi_vm_find(&vm, l->collapse[4 * i + j]);
			snprintf(where, sizeof where, "collapse record %zu", i + 1);
			r = hexi_vm_column_step(&vm, q, &st, &c, &serr);
		} else {
			size_t k = i - l->ncollapse;
			snprintf(where, sizeof where, "extract record %zu", k + 1);
			r = hexi_vm_sheet_step(&vm, hexi_vm_find(&vm, l->extract[2 * k]),
			                      hexi_vm_find(&vm, l->extract[2 * k + 1]), &st, &c, &serr);
		}
		if (r == HEX_ENOMEM)
			goto nomem;
		char msg[sizeof p->msg];
		if (r) { /* the step does not exist on the image mesh: the layout is broken there */
			p->invalid++;
			snprintf(msg, sizeof msg, "%.60s: %.400s", where, serr.msg);
			note(p, msg);
			if (broke)
				*broke = 1;
			break;
		}
		struct pre_edge *pe = NULL;
		size_t npre = 0;
		struct hexi_kmap pk = {0};
		if (thesis_step(&vm, &th, &st, &pe, &npre, &pk)) {
			hexi_kmap_free(&pk);
			hexi_step_free(&st);
			goto nomem;
		}
		r = hexi_vm_apply(&vm, &st, &c, err);
		if (!r && thesis_finish(&vm, &th, pe, npre))
			r = HEX_ENOMEM;
		free(pe);
		hexi_kmap_free(&pk);
		hexi_step_free(&st);
		if (r)
			goto fail;
		p->doublets += c.face_doublets + c.edge_doublets;
		p->pinches += c.pinches;
		p->groups += c.groups;
		p->invalid += c.degenerate + c.duplicates + c.nonmanifold_faces + c.nonmanifold_edges +
		              c.geometry + c.self;
		if (c.problem) {
			snprintf(msg, sizeof msg, "%.60s: %.400s", where, c.msg);
			note(p, msg);
		}
		if (P->keep && i + 1 == l->ncollapse && i >= start && snap_take(P, &vm, &th, p, l, l->ncollapse))
			goto nomem;
	}
	/* Original edges of the touched region: hexes around every touched node, each once (an
	 * edge is first met at a hex's first visit, so the edges go into oe and ie in the same
	 * order as visiting every hex at each of its touched nodes). */
	p->after = p->before;
	if (next_gen(P))
		goto nomem;
	for (size_t t = 0; t < vm.touched.n; t++) {
		int32_t n = vm.id[vm.touched.v[t]];
		for (int32_t j = A->off[n]; j < A->off[n + 1]; j++) {
			if (P->hseen[A->list[j]] == P->gen)
				continue;
			P->hseen[A->list[j]] = P->gen;
			const int32_t *hn = m->hex + 8 * (size_t)A->list[j];
			for (int e = 0; e < 12; e++) {
				int32_t x = hn[hex_edge_nodes[e][0]], y = hn[hex_edge_nodes[e][1]];
				int32_t *v = hexi_kmap_put(&oe, hexi_edge_key(x, y), 0, &added);
				if (!v)
					goto nomem;
				if (!added)
					continue;
				const int32_t *ov = orig_edge(P, x, y);
				if (!ov)
					goto nomem;
				int f = ov[0], nh = ov[1], bnd = ov[2];
				*v = f | nh << 8 | bnd << 16; /* faces and hexes stay well below 256 */
				hist_add(&p->after, nh, bnd, -1);
				int32_t X = hexi_vm_find(&vm, x), Y = hexi_vm_find(&vm, y);
				if (X == Y)
					continue;
				int32_t *w = hexi_kmap_put(&ie, hexi_edge_key(X, Y), (int32_t)(src.n / SRC_STRIDE), &added);
				if (!w)
					goto nomem;
				if (added && (hexi_vec_push(&src, 0) || hexi_vec_push(&src, *v) ||
				              hexi_vec_push(&src, (int32_t)(hexi_edge_key(x, y) != hexi_edge_key(X, Y))) ||
				              hexi_vec_push(&src, INT32_MAX) || hexi_vec_push(&src, 0)))
					goto nomem;
				int32_t *sw = src.v + SRC_STRIDE * (size_t)*w;
				sw[0]++;
				if (bnd && nh < sw[3])
					sw[3] = nh;
				if (bnd && nh > sw[4])
					sw[4] = nh;
			}
		}
	}
	/* Image edges: the exact prediction. */
	uint64_t *keys = malloc((ie.n + 1) * sizeof *keys);
	if (!keys)
		goto nomem;
	size_t nk = 0;
	for (size_t i = 0; i < ie.cap; i++)
		if (ie.key[i] != UINT64_MAX)
			keys[nk++] = ie.key[i];
	struct edge_acc *acc = malloc((ie.n + 1) * sizeof *acc);
	struct face_ent *fl = NULL;
	size_t nfl = 0;
	if (!acc) {
		free(keys);
		goto nomem;
	}
	for (size_t i = 0; i < ie.n; i++)
		acc[i] = (struct edge_acc){0, 0, -1};
	if (batch_valences(P, &vm, &ie, acc, &fl, &nfl)) {
		free(keys), free(acc), free(fl);
		goto nomem;
	}
	for (size_t i = 0; i < nk; i++) {
		int32_t x = (int32_t)(keys[i] >> 32), y = (int32_t)(keys[i] & 0xffffffffu);
		const struct edge_acc *ea = &acc[*hexi_kmap_get(&ie, keys[i])];
		int nh = ea->nh, nb = 0, nf = ea->nf;
		for (int32_t q = ea->head; q >= 0; q = fl[q].next)
			nb += fl[q].seen == 1 ? 1 : fl[q].seen > 2 ? 3 : 0;
		if (nh == 0)
			continue; /* the edge vanished with the removed hexes */
		hist_add(&p->after, nh, nb == 0 ? 0 : nb == 2 ? 1 : 2, +1);
		const int32_t *sv = src.v + SRC_STRIDE * (size_t)*hexi_kmap_get(&ie, keys[i]);
		struct hex_pred_edge pe = {x, y, nf, nh, nb != 0, -1, -1, -1, sv[0] > 1, 0, 0};
		if (sv[0] == 1) /* one source edge: its valence before */
			pe.before_faces = sv[1] & 0xff, pe.before_hexes = (sv[1] >> 8) & 0xff;
		int32_t *tc = hexi_kmap_get(&th.at, keys[i]);
		if (tc) {
			if (th.hexes[*tc] >= 0)
				pe.thesis_faces = th.hexes[*tc] + th.bnd[*tc];
		} else
			pe.thesis_faces = pe.before_faces; /* the thesis leaves it unchanged */
		if (pe.thesis_faces < 0)
			p->thesis_undefined++;
		else if (pe.thesis_faces != nf)
			p->disagreements++;
		char msg[160];
		/* An edge the layout leaves as it was (same hexes and faces, not merged, ends not
		 * renamed) is judged by what it was: a valence outside the band that the input already
		 * had is not the layout's doing and does not reject it. */
		int changed = pe.merged || sv[2] || pe.before_faces != pe.faces || pe.before_hexes != pe.hexes;
		if (!changed) {
			/* not judged */
		} else if (nb == 0) {
			if (nf < o->interior_lo || nf > o->interior_hi) {
				pe.bad = 1;
				snprintf(msg, sizeof msg, "interior edge %ld,%ld: predicted valence %d (accepted %d..%d)",
				         ID(x), ID(y), nf, o->interior_lo, o->interior_hi);
				note(p, msg);
			}
		} else if (nb == 2) {
			if (hexi_vm_edge_hexes(&vm, x, y, &hs)) {
				free(keys), free(acc), free(fl);
				goto nomem;
			}
			pe.angle = edge_angle(&vm, x, y, &hs);
			double per = pe.angle / nh;
			/* A boundary edge out of the band before the layout may stay out by no more
			 * than it was (a free-form surface has creases the band does not fit). */
			double was = pe.before_hexes > 0 ? pe.angle / pe.before_hexes : -1;
			double dnow = fmax(fmax(o->band_lo - per, per - o->band_hi), 0);
			double dwas = was < 0 ? 0 : fmax(fmax(o->band_lo - was, was - o->band_hi), 0);
			/* Edges merged into one: as far out as the nearest of their boundary sources'
			 * hex counts would leave them (the per-hex angle is monotone in the count, so
			 * the fewest and the most hexes bound it).  An edge whose boundary sources all
			 * had its hex count is judged as an unmerged edge with an unchanged count: its
			 * angle is the merge's geometry, which smoothing moves; one with more or fewer
			 * hexes than a source is judged strictly where that count fits the band. */
			if (pe.merged && sv[4] > 0) {
				double w0 = pe.angle / sv[3], w1 = pe.angle / sv[4];
				dwas = fmin(fmax(fmax(o->band_lo - w0, w0 - o->band_hi), 0),
				            fmax(fmax(o->band_lo - w1, w1 - o->band_hi), 0));
			}
			int lenient = o->lenient_boundary && dwas > 0 && dnow <= dwas + 1e-9;
			if (!(per >= o->band_lo && per <= o->band_hi) && !lenient) {
				pe.bad = 1;
				snprintf(msg, sizeof msg,
				         "boundary edge %ld,%ld: %d hexes over %.0f degrees = %.0f per hex (accepted %g..%g)",
				         ID(x), ID(y), nh, pe.angle, per, o->band_lo, o->band_hi);
				note(p, msg);
			}
		} else {
			pe.bad = 1;
			snprintf(msg, sizeof msg, "edge %ld,%ld: predicted non-manifold (%d faces, %d hexes)", ID(x),
			         ID(y), nf, nh);
			note(p, msg);
		}
		p->rejected += pe.bad;
		if (!(pe.merged || sv[2] || pe.before_faces != pe.faces || pe.before_hexes != pe.hexes))
			continue;
		if (p->nedges == ecap) {
			ecap = ecap ? 2 * ecap : 64;
			struct hex_pred_edge *ne = realloc(p->edges, ecap * sizeof *ne);
			if (!ne) {
				free(keys), free(acc), free(fl);
				goto nomem;
			}
			p->edges = ne;
		}
		p->edges[p->nedges++] = pe;
	}
	free(keys), free(acc), free(fl);
	if (p->nedges > 1)
		qsort(p->edges, p->nedges, sizeof *p->edges, cmp_edge);
	p->accepted = p->rejected == 0 && p->doublets + p->pinches + p->groups + p->invalid == 0;
	if (foot) {
		foot->n = 0;
		for (size_t t = 0; t < vm.touched.n; t++)
			if (hexi_vec_push(foot, vm.id[vm.touched.v[t]]))
				goto nomem;
		for (size_t t = 0; t < vm.removed.n; t++)
			for (int c = 0; c < 8; c++)
				if (hexi_vec_push(foot, m->hex[8 * (size_t)vm.removed.v[t] + c]))
					goto nomem;
	}
	rc = HEX_OK;
	goto done;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory predicting edge valences");
fail:
	hex_prediction_free(p);
done:
	hexi_vm_free(&vm);
	hexi_kmap_free(&th.at);
	free(th.hexes);
	free(th.bnd);
	free(th.keys);
	hexi_kmap_free(&oe);
	hexi_kmap_free(&ie);
	hexi_vec_free(&hs);
	hexi_vec_free(&src);
	return rc;
}

int hexi_predictor_run(struct hexi_predictor *P, const struct hex_layout *l, const struct hex_predict_opts *o,
                      struct hex_prediction *p, struct hex_err *err)
{
	return run_layout(P, l, o, p, err, NULL, NULL);
}

/* ---------------------------------------------------------------- prediction by parts
 *
 * A part's steps read the overlay within two rings of what they change (the column or sheet
 * walks and the checks read the hexes on changed nodes and the faces and edges of those; the
 * final pass reads the hexes around the nodes of those hexes), and change only their own
 * nodes and hexes.  So when no part changes a node within two rings of what another part
 * changes, every step of a part sees what it sees when its part runs alone, and the layout's
 * prediction is the union of the parts' (each edge belongs to one part; the counts and the
 * histogram's changes add).  That is checked on each call from the parts' own runs, which are
 * kept; otherwise the layout is predicted whole. */
static uint64_t rec_hash(const int32_t *r, size_t n, size_t nc)
{
	uint64_t h = hexi_hash64(0x9e3779b97f4a7c15ULL ^ nc);
	for (size_t i = 0; i < n; i++)
		h = hexi_hash64(h ^ (uint32_t)r[i]) + 0x9e3779b97f4a7c15ULL;
	return h;
}

static int same_opts(const struct hex_predict_opts *a, const struct hex_predict_opts *b)
{
	return a->interior_lo == b->interior_lo && a->interior_hi == b->interior_hi && a->band_lo == b->band_lo &&
	       a->band_hi == b->band_hi && a->lenient_boundary == b->lenient_boundary;
}

/* The index of the kept run of the part with these records (nc collapse, ne extract), run
 * alone if new; -1 on an error (*rc). */
static long part_get(struct hexi_predictor *P, const int32_t *rec, size_t nc, size_t ne,
                                       const struct hex_predict_opts *o, struct hex_err *err, int *rc)
{
	size_t n = 4 * nc + 2 * ne;
	uint64_t h = rec_hash(rec, n, nc);
	for (size_t i = 0; i < P->npart; i++) {
		struct hexi_pred_part *x = &P->part[i];
		if (x->hash == h && x->nc == nc && x->ne == ne && !memcmp(x->rec, rec, n * sizeof *rec)) {
			P->parts_reused++;
			return (long)i;
		}
	}
	if (P->npart == P->cappart) {
		size_t cap = P->cappart ? 2 * P->cappart : 16;
		struct hexi_pred_part *np = realloc(P->part, cap * sizeof *np);
		if (!np)
			goto nomem;
		P->part = np, P->cappart = cap;
	}
	struct hexi_pred_part *x = &P->part[P->npart];
	memset(x, 0, sizeof *x);
	x->hash = h, x->nc = nc, x->ne = ne;
	if (!(x->rec = malloc((n + 1) * sizeof *x->rec)))
		goto nomem;
	memcpy(x->rec, rec, n * sizeof *rec);
	struct hex_layout sub = {nc, ne, x->rec, x->rec + 4 * nc};
	int keep = P->keep;
	P->keep = 0; /* a part's collapse records are no prefix of the whole layout's */
	*rc = run_layout(P, &sub, o, &x->p, err, &x->foot, &x->broke);
	P->keep = keep;
	P->parts_run++;
	if (*rc) {
		part_free(x);
		return -1;
	}
	return (long)P->npart++;
nomem:
	*rc = hex_err_set(err, HEX_ENOMEM, "out of memory predicting a layout");
	return -1;
}

/* Whether the parts leave two rings between what each changes (see above). */
static int parts_apart(struct hexi_predictor *P, struct hexi_pred_part **x, size_t nx)
{
	const struct hex_mesh *m = P->m;
	const struct hex_adj *A = &P->a;
	int apart = 1;
	for (size_t g = 0; g < nx && apart; g++)
		for (size_t i = 0; i < x[g]->foot.n; i++) {
			int32_t n = x[g]->foot.v[i];
			if (P->stamp[n] && P->stamp[n] != (int32_t)g + 1) {
				apart = 0;
				break;
			}
			P->stamp[n] = (int32_t)g + 1;
		}
	for (size_t g = 0; g < nx && apart > 0; g++) {
		/* two rings: the nodes of the hexes on the changed nodes, then of the hexes on those */
		if (++P->gen == 0) {
			memset(P->seen, 0, (m->nnodes + 1) * sizeof *P->seen);
			P->gen = 1;
		}
		P->ring.n = 0;
		for (size_t i = 0; i < x[g]->foot.n; i++)
			P->seen[x[g]->foot.v[i]] = P->gen;
		for (int r = 0; r < 2 && apart > 0; r++) {
			const int32_t *src = r ? P->ring.v : x[g]->foot.v;
			size_t ns = r ? P->ring.n : x[g]->foot.n;
			for (size_t i = 0; i < ns && apart > 0; i++) {
				int32_t n = src[i];
				for (int32_t j = A->off[n]; j < A->off[n + 1] && apart > 0; j++)
					for (int c = 0; c < 8; c++) {
						int32_t v = m->hex[8 * (size_t)A->list[j] + c];
						if (P->seen[v] == P->gen)
							continue;
						P->seen[v] = P->gen;
						if (P->stamp[v] && P->stamp[v] != (int32_t)g + 1) {
							apart = 0;
							break;
						}
						if (!r && hexi_vec_push(&P->ring, v)) {
							apart = -1;
							break;
						}
					}
			}
		}
	}
	for (size_t g = 0; g < nx; g++)
		for (size_t i = 0; i < x[g]->foot.n; i++)
			P->stamp[x[g]->foot.v[i]] = 0;
	return apart;
}

static void hist_shift(struct hex_valence *to, const struct hex_valence *now, const struct hex_valence *was)
{
	for (int k = 0; k < HEX_VALENCE_MAX; k++) {
		to->interior[k] += now->interior[k] - was->interior[k];
		to->boundary[k] += now->boundary[k] - was->boundary[k];
	}
	to->nonmanifold += now->nonmanifold - was->nonmanifold;
	to->interior_edges += now->interior_edges - was->interior_edges;
	to->boundary_edges += now->boundary_edges - was->boundary_edges;
}

int hexi_predictor_run_parts(struct hexi_predictor *P, const struct hex_layout *l, const int32_t *part,
                             const struct hex_predict_opts *o, struct hex_prediction *p, struct hex_err *err)
{
	struct hex_predict_opts def;
	if (!o) {
		hex_predict_defaults(&def);
		o = &def;
	}
	size_t nr = l->ncollapse + l->nextract, ng = 0;
	if (!part || nr < 2)
		return hexi_predictor_run(P, l, o, p, err);
	/* kept parts: dropped when the options change or when full (the search moves on) */
	if (P->npart && (!same_opts(&P->popts, o) || P->npart + nr > HEXI_PRED_PARTS_KEPT)) {
		for (size_t i = 0; i < P->npart; i++)
			part_free(&P->part[i]);
		P->npart = 0;
	}
	P->popts = *o;
	int32_t *gid = malloc((nr + 1) * sizeof *gid), *val = malloc((nr + 1) * sizeof *val);
	int32_t *rec = malloc((4 * l->ncollapse + 2 * l->nextract + 1) * sizeof *rec);
	struct hexi_pred_part **x = malloc((nr + 1) * sizeof *x);
	long *xi = malloc((nr + 1) * sizeof *xi);
	int rc = HEX_OK;
	if (!gid || !val || !rec || !x || !xi)
		goto nomem;
	for (size_t i = 0; i < nr; i++) {
		size_t g = 0;
		while (g < ng && val[g] != part[i])
			g++;
		if (g == ng)
			val[ng++] = part[i];
		gid[i] = (int32_t)g;
	}
	if (ng < 2) {
		free(gid), free(val), free(rec), free(x), free(xi);
		return hexi_predictor_run(P, l, o, p, err);
	}
	if (!P->stamp && !(P->stamp = calloc(P->m->nnodes + 1, sizeof *P->stamp)))
		goto nomem;
	if (!P->seen && !(P->seen = calloc(P->m->nnodes + 1, sizeof *P->seen)))
		goto nomem;
	int whole = 0;
	for (size_t g = 0; g < ng && !whole; g++) {
		size_t nc = 0, ne = 0, k = 0;
		for (size_t i = 0; i < l->ncollapse; i++)
			if (gid[i] == (int32_t)g)
				memcpy(rec + 4 * nc++, l->collapse + 4 * i, 4 * sizeof *rec);
		k = 4 * nc;
		for (size_t i = 0; i < l->nextract; i++)
			if (gid[l->ncollapse + i] == (int32_t)g)
				memcpy(rec + k + 2 * ne++, l->extract + 2 * i, 2 * sizeof *rec);
		if ((xi[g] = part_get(P, rec, nc, ne, o, err, &rc)) < 0)
			goto out;
		whole |= P->part[xi[g]].broke; /* the whole run stops at the first broken record */
	}
	for (size_t g = 0; g < ng && !whole; g++) /* the kept array may have moved meanwhile */
		x[g] = &P->part[xi[g]];
	int apart = whole ? 0 : parts_apart(P, x, ng);
	if (apart < 0)
		goto nomem;
	if (!apart) {
		P->parts_whole++;
		free(gid), free(val), free(rec), free(x), free(xi);
		return hexi_predictor_run(P, l, o, p, err);
	}
	/* The union: each part's edges, counts and histogram changes. */
	memset(p, 0, sizeof *p);
	p->before = p->after = P->before;
	size_t ne = 0;
	for (size_t g = 0; g < ng; g++)
		ne += x[g]->p.nedges;
	if (!(p->edges = malloc((ne + 1) * sizeof *p->edges)))
		goto nomem;
	for (size_t g = 0; g < ng; g++) {
		const struct hex_prediction *q = &x[g]->p;
		memcpy(p->edges + p->nedges, q->edges, q->nedges * sizeof *q->edges);
		p->nedges += q->nedges;
		hist_shift(&p->after, &q->after, &q->before);
		p->rejected += q->rejected, p->disagreements += q->disagreements;
		p->thesis_undefined += q->thesis_undefined;
		p->doublets += q->doublets, p->pinches += q->pinches, p->groups += q->groups, p->invalid += q->invalid;
		if (!p->msg[0])
			memcpy(p->msg, q->msg, sizeof p->msg);
	}
	if (p->nedges > 1)
		qsort(p->edges, p->nedges, sizeof *p->edges, cmp_edge);
	p->accepted = p->rejected == 0 && p->doublets + p->pinches + p->groups + p->invalid == 0;
	P->parts_united++;
	P->runs++;
	goto out;
nomem:
	rc = hex_err_set(err, HEX_ENOMEM, "out of memory predicting a layout");
out:
	free(gid), free(val), free(rec), free(x), free(xi);
	return rc;
}

int hex_prediction_to_mesh(struct hex_mesh *m, const struct hex_prediction *p, struct hex_err *err)
{
	struct hex_section *s;
	while ((s = hex_mesh_find(m, HEX_SEC_PREDICTION, NULL)))
		hex_mesh_remove_section(m, s);
	while ((s = hex_mesh_find(m, HEX_SEC_PREDICTED_VALENCE, NULL)))
		hex_mesh_remove_section(m, s);
	s = hex_mesh_add_section(m, HEX_SEC_PREDICTION, "-", HEX_ATTACH_EDGE, HEX_I32, 5, p->nedges);
	if (!s)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	for (size_t i = 0; i < p->nedges; i++) {
		int32_t *v = s->i32 + 5 * i;
		v[0] = p->edges[i].a, v[1] = p->edges[i].b, v[2] = p->edges[i].faces;
		v[3] = p->edges[i].hexes, v[4] = p->edges[i].boundary;
	}
	size_t nbins = 0;
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		nbins += (p->after.interior[k] != 0) + (p->after.boundary[k] != 0);
	s = hex_mesh_add_section(m, HEX_SEC_PREDICTED_VALENCE, "-", HEX_ATTACH_GLOBAL, HEX_I32, 3, nbins);
	if (!s)
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	size_t r = 0;
	for (int c = 0; c < 2; c++)
		for (int k = 0; k < HEX_VALENCE_MAX; k++) {
			size_t n = c ? p->after.boundary[k] : p->after.interior[k];
			if (!n)
				continue;
			s->i32[3 * r] = c, s->i32[3 * r + 1] = k, s->i32[3 * r + 2] = (int32_t)n;
			r++;
		}
	return HEX_OK;
}
