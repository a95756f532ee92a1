/* Woodbury's localized coarsening layout for a pillowed region (ALGORITHMS.md 1.2-1.3, US
 * patent 8,194,068 claim 1), with an exhaustive scored search on top of the greedy one.
 *
 * Vocabulary.  R is the region (hex set "region"), P the pillow around it (set "pillow").
 * An internal sheet S crosses R; S ∩ P is one column of pillow hexes (a ring, or an open U
 * where R touches the boundary).  Sheets that never share a hex inside R form a family (one
 * "direction"), ordered by face adjacency into a path: positions 0..m-1.  A layout selects
 * sheets of one family in groups:
 *   pair (lo, hi):  lo's column collapses toward lo+1, hi's toward hi-1; the extraction sheet
 *                   E = lo_inner + hi_inner + the pillow band between the two columns;
 *   cap  (-s / +s): s's column collapses toward the pillow cap at its end of the family;
 *                   E = s_inner + the pillow between s and the cap (one sheet, or more, of
 *                   band must lie between s and the cap).
 * At least one unselected sheet separates any two selected ones.  Collapse quad labels
 * (ALGORITHMS.md 1.2): a = inner, away from the partner; b = inner, toward it; c = outer,
 * toward it; d = outer, away.  Merging a with c joins S_inner to the pillow on the partner's
 * side, which is what makes E local.  Everything here is local: cost grows with R and P and
 * the sheets through them, never with a mesh-sized loop beyond the masks. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"
#include "uf_impl.h"
#include "kmap_impl.h"
#include "predict_impl.h"

/* Developer traces of the chord search: build with -DLAYOUT_DEBUG, set LAYDBG=1. */
#ifdef LAYOUT_DEBUG
#define DBG(x) getenv(x)
#else
#define DBG(x) 0
#endif

/* ---------------------------------------------------------------- small containers */

/* Keys in this file are non-negative int64 (ids or packed pairs). */
static int32_t *kput(struct hexi_kmap *s, int64_t key, int32_t val, int *added)
{
	return hexi_kmap_put(s, (uint64_t)key, val, added);
}

static int32_t kfind(const struct hexi_kmap *s, int64_t key) { return hexi_kmap_find(s, (uint64_t)key); }

static int64_t ekey(int32_t a, int32_t b)
{
	if (a > b) {
		int32_t t = a;
		a = b, b = t;
	}
	return (int64_t)a << 31 | b;
}

struct ivec {
	int32_t *v;
	size_t n, cap;
};

static int ivec_push(struct ivec *x, int32_t v)
{
	if (x->n == x->cap) {
		size_t cap = x->cap ? 2 * x->cap : 16;
		int32_t *p = realloc(x->v, cap * sizeof *p);
		if (!p)
			return -1;
		x->v = p, x->cap = cap;
	}
	x->v[x->n++] = v;
	return 0;
}

/* ---------------------------------------------------------------- the search state */

struct lsheet {
	struct ivec local; /* hexes of the sheet in R or P, ascending */
	size_t ninner, ncol;
	int usable;
	const char *why;       /* why not usable */
	struct ivec cols;      /* a cross-section per column: q0-q1 inner S-edge, q3-q2 outer */
	struct ivec toward[2]; /* the labelled collapse quads toward the previous / next sheet */
	int tvalid[2];
	int32_t seed[2];
	double fmin;           /* min f_shape over its region hexes */
	int color, family, pos;
};

struct lfamily {
	struct ivec sheet; /* sheet ids by position */
	int usable;
	int chain;         /* a chain cut out of a family that is not a path */
};

enum { G_PAIR = 0, G_CAPLO = 1, G_CAPHI = 2 };
struct group {
	int type, lo, hi; /* positions; a cap uses lo == hi */
};

struct cand {
	int family;       /* -1: a chord candidate (groups: type = polarity, lo = piece id) */
	struct hex_layout lay; /* chord candidates: the layout itself */
	int ngroups;
	struct group *g;
	size_t region_removed, mesh_removed;
	double rc, net, q;
	int valid; /* locality and labels check out */
	int predicted;
	struct hex_layout_prediction pred;
	int simulated;
	double sim_min; /* min scaled Jacobian after carrying out and smoothing (look-ahead) */
};

struct state {
	const struct hex_mesh *m;
	struct hex_adj a;
	uint8_t *rmask, *pmask; /* per hex */
	uint8_t *nr, *np;       /* per node: on a region hex / on a pillow hex */
	uint8_t *mark;          /* per node scratch, kept zero between uses */
	struct ivec rh;         /* region hexes ascending */
	struct hexi_kmap rindex;     /* region hex -> index into rh */
	int32_t *rsheet;        /* 3 per region hex: sheet of each edge class */
	size_t nsheets, capsheets;
	struct lsheet *sh;
	size_t nfam;
	struct lfamily *fam;
	struct hexi_kmap colpos;     /* (pillow hex, family) -> sheet id whose column holds it */
	struct ivec ph;         /* pillow hexes ascending */
	struct hexi_kmap pindex;     /* pillow hex -> index into ph */
	int32_t *pnb;           /* 6 per pillow hex: index into ph of the face neighbour, -1 when
	                           that is no pillow hex (or the boundary) */
	int32_t *pcol;          /* nfam per pillow hex: colpos of (hex, family), -1 when none */
	struct hex_err *err;
};

static int face_perp[6]; /* the edge class with no edge on each local face */

static void build_face_perp(void)
{
	for (int f = 0; f < 6; f++) {
		int seen[3] = {0, 0, 0};
		for (int e = 0; e < 12; e++) {
			int in = 0;
			for (int c = 0; c < 4; c++)
				in += hex_face_nodes[f][c] == hex_edge_nodes[e][0] || hex_face_nodes[f][c] == hex_edge_nodes[e][1];
			if (in == 2)
				seen[hex_edge_class[e]] = 1;
		}
		for (int c = 0; c < 3; c++)
			if (!seen[c])
				face_perp[f] = c;
	}
}
/* Built once, whichever thread calls first: libhex may be called from several threads. */
static pthread_once_t face_perp_once = PTHREAD_ONCE_INIT;
static void init_face_perp(void) { pthread_once(&face_perp_once, build_face_perp); }

static int nomem(struct state *st)
{
	return hex_err_set(st->err, HEX_ENOMEM, "out of memory searching a coarsening layout");
}

/* The class of hex h whose edges belong to the sheet with edge set es; -1 none, -2 two. */
static int sheet_class(const struct hex_mesh *m, int32_t h, const struct hexi_kmap *es)
{
	const int32_t *hn = m->hex + 8 * (size_t)h;
	int found = -1;
	for (int c = 0; c < 3; c++)
		for (int e = 0; e < 12; e++) {
			if (hex_edge_class[e] != c)
				continue;
			if (kfind(es, ekey(hn[hex_edge_nodes[e][0]], hn[hex_edge_nodes[e][1]])) >= 0) {
				if (found >= 0)
					return -2;
				found = c;
			}
			break; /* the first edge of the class decides */
		}
	return found;
}

static int cmp_i32v(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

/* The sheet through edge (n0,n1), as hex_sheet_find walks it: its hexes in the region or the
 * pillow (ascending: hex_sheet_find's sorted hexes less the others), its edges in
 * hex_sheet_find's order (the queue) and es = its edge set (ekey).  What hex_sheet_find adds
 * and the search does not read is not computed: the sorted list of every hex (a sheet of a
 * box crosses the whole mesh: 10,000 hexes for 30 in the region) and the closed and
 * self-touching flags (a face search around every edge of the sheet).  hcls (per hex, kept
 * zero between calls): the class a hex was reached by + 1, as hex_sheet_find's hex map. */
static int sheet_walk(struct state *st, int32_t n0, int32_t n1, uint8_t *hcls, struct ivec *local,
                      struct ivec *edges, struct ivec *all, struct hexi_kmap *es)
{
	const struct hex_mesh *m = st->m;
	int32_t hs[64];
	local->n = edges->n = all->n = 0;
	if (es->cap)
		hexi_kmap_clear(es);
	if (hex_adj_edge_hexes(&st->a, n0, n1, hs, 64) == 0)
		return hex_err_set(st->err, HEX_EARG, "nodes %ld and %ld are not joined by a hex edge", (long)n0 + 1,
		                   (long)n1 + 1);
	int added, rc = HEX_OK;
	if (!kput(es, ekey(n0, n1), 0, &added) || ivec_push(edges, n0 < n1 ? n0 : n1) ||
	    ivec_push(edges, n0 < n1 ? n1 : n0))
		goto nomem;
	const struct hex_adj *A = &st->a;
	for (size_t qi = 0; qi < edges->n / 2; qi++) {
		int32_t x = edges->v[2 * qi], y = edges->v[2 * qi + 1];
		/* The first 64 hexes at the edge, ascending, with their local edge: hex_adj_edge_hexes'
		 * merge of the two lists, the local edge it tests kept for the class. */
		const int32_t *p = A->list + A->off[x], *pe = A->list + A->off[x + 1];
		const int32_t *q = A->list + A->off[y], *qe = A->list + A->off[y + 1];
		int8_t le[64];
		int k = 0;
		while (p < pe && q < qe && k < 64) {
			if (*p < *q)
				p++;
			else if (*q < *p)
				q++;
			else {
				int l = hex_local_edge(m->hex + 8 * (size_t)*p, x, y);
				if (l >= 0)
					hs[k] = *p, le[k++] = (int8_t)l;
				p++, q++;
			}
		}
		for (int i = 0; i < k; i++) {
			const int32_t *hn = m->hex + 8 * (size_t)hs[i];
			int cls = hex_edge_class[le[i]];
			if (hcls[hs[i]])
				continue;
			hcls[hs[i]] = (uint8_t)(cls + 1);
			if (ivec_push(all, hs[i]) || ((st->rmask[hs[i]] || st->pmask[hs[i]]) && ivec_push(local, hs[i])))
				goto nomem;
			for (int e = 0; e < 12; e++) {
				if (hex_edge_class[e] != cls)
					continue;
				int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
				if (!kput(es, ekey(u, v), 0, &added))
					goto nomem;
				if (added && (ivec_push(edges, u < v ? u : v) || ivec_push(edges, u < v ? v : u)))
					goto nomem;
			}
		}
	}
	qsort(local->v, local->n, sizeof *local->v, cmp_i32v);
	goto done;
nomem:
	rc = nomem(st);
done:
	for (size_t i = 0; i < all->n; i++)
		hcls[all->v[i]] = 0;
	return rc;
}

/* Find every sheet through a region edge; fill rsheet, local hexes, columns and seeds. */
static int find_sheets(struct state *st)
{
	const struct hex_mesh *m = st->m;
	struct hexi_kmap es = {0}, cov = {0};
	struct ivec sloc = {0}, sedge = {0}, sall = {0};
	uint8_t *hcls = calloc(m->nhexes + 1, 1);
	int rc = HEX_OK;
	if (!hcls)
		return nomem(st);
	for (size_t ri = 0; ri < st->rh.n; ri++) {
		int32_t h = st->rh.v[ri];
		const int32_t *hn = m->hex + 8 * (size_t)h;
		for (int c = 0; c < 3; c++) {
			if (st->rsheet[3 * ri + c] >= 0)
				continue;
			int e = 0;
			while (hex_edge_class[e] != c)
				e++;
			if ((rc = sheet_walk(st, hn[hex_edge_nodes[e][0]], hn[hex_edge_nodes[e][1]], hcls, &sloc, &sedge, &sall,
			                     &es)))
				goto out;
			const int32_t *sed = sedge.v;
			size_t nsed = sedge.n / 2;
			if (st->nsheets == st->capsheets) {
				size_t cap = st->capsheets ? 2 * st->capsheets : 64;
				struct lsheet *p = realloc(st->sh, cap * sizeof *p);
				if (!p) {
					rc = nomem(st);
					goto out;
				}
				st->sh = p, st->capsheets = cap;
			}
			int32_t id = (int32_t)st->nsheets++;
			struct lsheet *L = &st->sh[id];
			memset(L, 0, sizeof *L);
			L->usable = 1, L->family = -1, L->pos = -1, L->fmin = 1.0;
			L->seed[0] = L->seed[1] = -1;
			for (size_t i = 0; i < sloc.n; i++) {
				int32_t x = sloc.v[i];
				int cls = sheet_class(m, x, &es);
				if (cls < 0) {
					L->usable = 0, L->why = "self-intersecting in the region";
					continue;
				}
				if (ivec_push(&L->local, x)) {
					rc = nomem(st);
					goto out;
				}
				if (st->rmask[x]) {
					L->ninner++;
					int32_t xi = kfind(&st->rindex, x);
					if (st->rsheet[3 * (size_t)xi + cls] >= 0 && st->rsheet[3 * (size_t)xi + cls] != id)
						L->usable = 0, L->why = "ambiguous";
					st->rsheet[3 * (size_t)xi + cls] = id;
				} else {
					L->ncol++;
				}
			}
			/* Seed: the first sheet edge inside R that no collapse touches. */
			for (size_t i = 0; i < nsed && L->seed[0] < 0; i++) {
				int32_t u = sed[2 * i], v = sed[2 * i + 1];
				if (st->nr[u] && st->nr[v] && !st->np[u] && !st->np[v])
					L->seed[0] = u, L->seed[1] = v;
			}
			for (size_t i = 0; i < nsed && L->seed[0] < 0; i++) {
				int32_t u = sed[2 * i], v = sed[2 * i + 1];
				if (st->nr[u] && st->nr[v])
					L->seed[0] = u, L->seed[1] = v;
			}
			if (!L->ncol) {
				L->usable = 0, L->why = "does not cross the pillow";
				continue;
			}
			/* Its columns on the pillow (one, or more where R meets the pillow on several
			 * sides, as a slab does): from each pillow hex not yet covered, a cross-section is
			 * a lateral face (2 nodes inside, 2 outside) whose inside edge is a sheet edge. */
			hexi_kmap_clear(&cov);
			for (size_t i = 0; i < L->local.n && L->usable; i++) {
				int32_t x = L->local.v[i];
				if (!st->pmask[x] || kfind(&cov, x) >= 0)
					continue;
				int cls = sheet_class(m, x, &es);
				const int32_t *cn = m->hex + 8 * (size_t)x;
				int32_t quad[4];
				int got = 0;
				for (int f = 0; f < 6 && !got; f++) {
					int32_t q[4];
					int in = 0;
					for (int k = 0; k < 4; k++)
						q[k] = cn[hex_face_nodes[f][k]], in += st->nr[q[k]] != 0;
					if (in != 2)
						continue;
					for (int k = 0; k < 4 && !got; k++) {
						int32_t u = q[k], v = q[(k + 1) % 4];
						if (!st->nr[u] || !st->nr[v])
							continue;
						int le = hex_local_edge(cn, u, v);
						if (le < 0 || hex_edge_class[le] != cls)
							break;
						for (int j = 0; j < 4; j++)
							quad[j] = q[(k + j) % 4];
						got = 1;
					}
				}
				if (!got) {
					L->usable = 0, L->why = "no column cross-section on the pillow";
					break;
				}
				struct hex_column col;
				rc = hex_column_find(m, &st->a, quad, &col, st->err);
				if (rc)
					goto out;
				if (col.self_intersecting || col.self_touching)
					L->usable = 0, L->why = "its pillow column is not simple";
				for (size_t j = 0; j < col.nhexes && L->usable; j++) {
					int added;
					if (!st->pmask[col.hexes[j]])
						L->usable = 0, L->why = "its column leaves the pillow";
					else if (!kput(&cov, col.hexes[j], 0, &added)) {
						hex_column_free(&col);
						rc = nomem(st);
						goto out;
					}
				}
				/* A column running along the mesh boundary (boundary faces besides the two
				 * end sections of an open column) would merge interior nodes onto the surface
				 * and flatten the hexes outside it: found by experiment, see hexlayout(1). */
				size_t nb = 0;
				for (size_t j = 0; j < col.nhexes && L->usable; j++)
					for (int f = 0; f < 6; f++)
						nb += hex_adj_neighbor(&st->a, col.hexes[j], f) == -1;
				if (L->usable && nb > (col.ring ? 0u : 2u))
					L->usable = 0, L->why = "its pillow column runs along the mesh boundary";
				hex_column_free(&col);
				for (int j = 0; j < 4; j++)
					if (ivec_push(&L->cols, quad[j])) {
						rc = nomem(st);
						goto out;
					}
			}
			if (L->usable && cov.n != L->ncol)
				L->usable = 0, L->why = "its pillow hexes are not whole columns";
		}
	}
out:
	hexi_kmap_free(&es);
	hexi_kmap_free(&cov);
	free(sloc.v), free(sedge.v), free(sall.v);
	free(hcls);
	return rc;
}

static int cmp_pair(const void *x, const void *y)
{
	const int32_t *p = x, *q = y;
	if (p[0] != q[0])
		return (p[0] > q[0]) - (p[0] < q[0]);
	return (p[1] > q[1]) - (p[1] < q[1]);
}

/* CSR of unique sorted pairs (both directions). */
struct graph {
	int32_t *off, *adj;
};

static int graph_build(struct graph *g, struct ivec *pairs, size_t n)
{
	size_t np = pairs->n / 2;
	qsort(pairs->v, np, 2 * sizeof(int32_t), cmp_pair);
	g->off = calloc(n + 1, sizeof *g->off);
	g->adj = malloc((np + 1) * sizeof *g->adj);
	if (!g->off || !g->adj)
		return -1;
	size_t k = 0;
	for (size_t i = 0; i < np; i++) {
		if (i && pairs->v[2 * i] == pairs->v[2 * i - 2] && pairs->v[2 * i + 1] == pairs->v[2 * i - 1])
			continue;
		g->off[pairs->v[2 * i] + 1]++;
		g->adj[k++] = pairs->v[2 * i + 1];
	}
	for (size_t i = 0; i < n; i++)
		g->off[i + 1] += g->off[i];
	return 0;
}

static void graph_free(struct graph *g)
{
	free(g->off);
	free(g->adj);
}

/* Colour sheets into mutually non-intersecting classes, then split each class into paths of
 * face-adjacent sheets: the families. */
static int build_families(struct state *st)
{
	size_t n = st->nsheets;
	struct ivec ip = {0}, ap = {0};
	struct graph gi = {0}, ga = {0};
	int rc = HEX_OK;
	int32_t *queue = NULL;
	for (size_t ri = 0; ri < st->rh.n; ri++)
		for (int c = 0; c < 3; c++)
			for (int d = 0; d < 3; d++) {
				int32_t s = st->rsheet[3 * ri + c], t = st->rsheet[3 * ri + d];
				if (c != d && s >= 0 && t >= 0 && s != t && (ivec_push(&ip, s) || ivec_push(&ip, t)))
					goto oom;
			}
	if (graph_build(&gi, &ip, n))
		goto oom;
	int ncolors = 0;
	uint8_t *forbid = calloc(n + 1, 1);
	if (!forbid)
		goto oom;
	for (size_t s = 0; s < n; s++) {
		memset(forbid, 0, (size_t)ncolors + 1);
		for (int32_t k = gi.off[s]; k < gi.off[s + 1]; k++)
			if ((size_t)gi.adj[k] < s)
				forbid[st->sh[gi.adj[k]].color] = 1;
		int c = 0;
		while (forbid[c])
			c++;
		st->sh[s].color = c;
		if (c == ncolors)
			ncolors++;
	}
	free(forbid);
	/* Adjacency: across the two faces of a region hex perpendicular to a sheet's class. */
	for (size_t ri = 0; ri < st->rh.n; ri++) {
		int32_t h = st->rh.v[ri];
		for (int c = 0; c < 3; c++) {
			int32_t s = st->rsheet[3 * ri + c];
			if (s < 0)
				continue;
			for (int f = 0; f < 6; f++) {
				if (face_perp[f] != c)
					continue;
				int32_t h2 = hex_adj_neighbor(&st->a, h, f);
				if (h2 < 0 || !st->rmask[h2])
					continue;
				int32_t q[4];
				for (int k = 0; k < 4; k++)
					q[k] = st->m->hex[8 * (size_t)h + hex_face_nodes[f][k]];
				int f2 = hex_local_face(st->m->hex + 8 * (size_t)h2, q);
				int32_t i2 = kfind(&st->rindex, h2);
				int32_t t = st->rsheet[3 * (size_t)i2 + face_perp[f2]];
				if (t >= 0 && t != s && st->sh[t].color == st->sh[s].color &&
				    (ivec_push(&ap, s) || ivec_push(&ap, t)))
					goto oom;
			}
		}
	}
	if (graph_build(&ga, &ap, n))
		goto oom;
	queue = malloc((n + 1) * sizeof *queue);
	if (!queue)
		goto oom;
	for (size_t s0 = 0; s0 < n; s0++) {
		if (st->sh[s0].family >= 0)
			continue;
		/* The component of s0; a path has two ends of degree 1 (or one sheet). */
		size_t qn = 0;
		queue[qn++] = (int32_t)s0;
		st->sh[s0].family = (int)st->nfam;
		int path = 1;
		for (size_t qi = 0; qi < qn; qi++) {
			int32_t s = queue[qi];
			int32_t deg = ga.off[s + 1] - ga.off[s];
			if (deg > 2)
				path = 0;
			for (int32_t k = ga.off[s]; k < ga.off[s + 1]; k++)
				if (st->sh[ga.adj[k]].family < 0) {
					st->sh[ga.adj[k]].family = (int)st->nfam;
					queue[qn++] = ga.adj[k];
				}
		}
		size_t nedge = 0;
		for (size_t qi = 0; qi < qn; qi++)
			nedge += (size_t)(ga.off[queue[qi] + 1] - ga.off[queue[qi]]);
		if (nedge / 2 != qn - 1)
			path = 0; /* a cycle */
		struct lfamily *p = realloc(st->fam, (st->nfam + 1) * sizeof *p);
		if (!p)
			goto oom;
		st->fam = p;
		struct lfamily *F = &st->fam[st->nfam++];
		memset(F, 0, sizeof *F);
		F->usable = path;
		/* Order: walk from the lowest-numbered end. */
		int32_t start = -1;
		for (size_t qi = 0; qi < qn; qi++) {
			int32_t s = queue[qi];
			if (ga.off[s + 1] - ga.off[s] <= 1 && (start < 0 || s < start))
				start = s;
		}
		if (!path || start < 0) {
			/* Not a path (branches or a cycle, as around a hole's O-grid): split it into
			 * chains, each walked from the free sheet with the fewest free neighbours (then
			 * the lowest number) through the lowest-numbered free neighbour. */
			size_t fid = st->nfam - 1;
			st->fam[fid].chain = 1;
			for (size_t qi = 0; qi < qn; qi++)
				st->sh[queue[qi]].pos = -2;
			for (int first = 1;; first = 0) {
				int32_t best = -1, bd = 0;
				for (size_t qi = 0; qi < qn; qi++) {
					int32_t x = queue[qi], d = 0;
					if (st->sh[x].pos != -2)
						continue;
					for (int32_t k = ga.off[x]; k < ga.off[x + 1]; k++)
						d += st->sh[ga.adj[k]].pos == -2;
					if (best < 0 || d < bd || (d == bd && x < best))
						best = x, bd = d;
				}
				if (best < 0)
					break;
				if (!first) {
					struct lfamily *q = realloc(st->fam, (st->nfam + 1) * sizeof *q);
					if (!q)
						goto oom;
					st->fam = q;
					fid = st->nfam++;
					memset(&st->fam[fid], 0, sizeof st->fam[fid]);
					st->fam[fid].usable = 1, st->fam[fid].chain = 1;
				}
				st->fam[fid].usable = 1;
				for (int32_t cur = best; cur >= 0;) {
					st->sh[cur].pos = (int)st->fam[fid].sheet.n;
					st->sh[cur].family = (int)fid;
					if (ivec_push(&st->fam[fid].sheet, cur))
						goto oom;
					int32_t next = -1;
					for (int32_t k = ga.off[cur]; k < ga.off[cur + 1]; k++)
						if (st->sh[ga.adj[k]].pos == -2 && (next < 0 || ga.adj[k] < next))
							next = ga.adj[k];
					cur = next;
				}
			}
			continue;
		}
		int32_t prev = -1, cur = start;
		while (cur >= 0) {
			st->sh[cur].pos = (int)F->sheet.n;
			if (ivec_push(&F->sheet, cur))
				goto oom;
			int32_t next = -1;
			for (int32_t k = ga.off[cur]; k < ga.off[cur + 1]; k++)
				if (ga.adj[k] != prev)
					next = ga.adj[k];
			prev = cur, cur = next;
		}
	}
	goto done;
oom:
	rc = nomem(st);
done:
	free(queue);
	free(ip.v);
	free(ap.v);
	graph_free(&gi);
	graph_free(&ga);
	return rc;
}

/* Label s's cross-sections toward neighbour t: a = inner away, b = inner toward, c = outer
 * toward, d = outer away (cyclic), so that merging a with c joins s_inner to t's side. */
static int label_toward(struct state *st, struct lsheet *s, const struct lsheet *t, struct ivec *out)
{
	const struct hex_mesh *m = st->m;
	for (size_t i = 0; i < t->local.n; i++)
		for (int k = 0; k < 8; k++)
			st->mark[m->hex[8 * (size_t)t->local.v[i] + k]] = 1;
	int ok = s->cols.n > 0;
	out->n = 0;
	for (size_t c = 0; c < s->cols.n && ok; c += 4) {
		const int32_t *q = s->cols.v + c; /* q0-q1 inner, q1-q2 radial, q2-q3 outer, q3-q0 radial */
		int32_t o[4];
		if (st->mark[q[1]] && st->mark[q[2]] && !st->mark[q[0]] && !st->mark[q[3]])
			o[0] = q[0], o[1] = q[1], o[2] = q[2], o[3] = q[3];
		else if (st->mark[q[0]] && st->mark[q[3]] && !st->mark[q[1]] && !st->mark[q[2]])
			o[0] = q[1], o[1] = q[0], o[2] = q[3], o[3] = q[2];
		else
			ok = 0;
		for (int k = 0; k < 4 && ok; k++)
			if (ivec_push(out, o[k]))
				ok = -1;
	}
	for (size_t i = 0; i < t->local.n; i++)
		for (int k = 0; k < 8; k++)
			st->mark[m->hex[8 * (size_t)t->local.v[i] + k]] = 0;
	return ok;
}

static int prepare_sheets(struct state *st)
{
	for (size_t f = 0; f < st->nfam; f++) {
		struct lfamily *F = &st->fam[f];
		if (!F->usable)
			continue;
		for (size_t p = 0; p < F->sheet.n; p++) {
			struct lsheet *s = &st->sh[F->sheet.v[p]];
			if (!s->usable)
				continue;
			if (p > 0)
				s->tvalid[0] = label_toward(st, s, &st->sh[F->sheet.v[p - 1]], &s->toward[0]);
			if (p + 1 < F->sheet.n)
				s->tvalid[1] = label_toward(st, s, &st->sh[F->sheet.v[p + 1]], &s->toward[1]);
			if (s->tvalid[0] < 0 || s->tvalid[1] < 0)
				return -1;
			if (s->seed[0] < 0)
				s->usable = 0, s->why = "no seed edge inside the region";
		}
	}
	return 0;
}

/* ---------------------------------------------------------------- candidates */

/* Woodbury's sheet quality: min f_shape over the sheets bordering position p. */
static double bordering_q(const struct state *st, const struct lfamily *F, int p)
{
	double q = 2.0;
	if (p > 0)
		q = fmin(q, st->sh[F->sheet.v[p - 1]].fmin);
	if ((size_t)p + 1 < F->sheet.n)
		q = fmin(q, st->sh[F->sheet.v[p + 1]].fmin);
	return q > 1.0 ? st->sh[F->sheet.v[p]].fmin : q;
}

static int64_t colkey(const struct state *st, int32_t h, int family)
{
	return (int64_t)h * (int64_t)(st->nfam + 1) + family;
}

/* Components of the pillow without the selected columns of family F: label per pillow hex
 * (index in st->ph), and per component its size and the lowest and highest family position
 * of the columns it holds (-1 when none). */
struct comps {
	int32_t *label;
	struct ivec size, lo, hi, queue;
};

static int label_components(struct state *st, int family, const uint8_t *sel, struct comps *c)
{
	size_t n = st->ph.n;
	for (size_t i = 0; i < n; i++)
		c->label[i] = -1;
	c->size.n = c->lo.n = c->hi.n = 0;
	for (size_t i0 = 0; i0 < n; i0++) {
		int32_t o0 = st->pcol[i0 * st->nfam + (size_t)family];
		if (c->label[i0] >= 0 || (o0 >= 0 && sel[st->sh[o0].pos]))
			continue;
		int32_t id = (int32_t)c->size.n;
		if (ivec_push(&c->size, 0) || ivec_push(&c->lo, -1) || ivec_push(&c->hi, -1))
			return -1;
		c->queue.n = 0;
		c->label[i0] = id;
		if (ivec_push(&c->queue, (int32_t)i0))
			return -1;
		for (size_t qi = 0; qi < c->queue.n; qi++) {
			int32_t xi = c->queue.v[qi]; /* queued by index into ph */
			c->size.v[id]++;
			int32_t ox = st->pcol[(size_t)xi * st->nfam + (size_t)family];
			if (ox >= 0) {
				int p = st->sh[ox].pos;
				if (c->lo.v[id] < 0 || p < c->lo.v[id])
					c->lo.v[id] = p;
				if (p > c->hi.v[id])
					c->hi.v[id] = p;
			}
			for (int f = 0; f < 6; f++) {
				int32_t yi = st->pnb[6 * (size_t)xi + f];
				if (yi < 0)
					continue;
				int32_t oy = st->pcol[(size_t)yi * st->nfam + (size_t)family];
				if (c->label[yi] >= 0 || (oy >= 0 && sel[st->sh[oy].pos]))
					continue;
				c->label[yi] = id;
				if (ivec_push(&c->queue, yi))
					return -1;
			}
		}
	}
	return 0;
}

/* The pillow hexes extracted with a group whose inner-joined side covers positions
 * [ilo, ihi]: every component holding a column there; -1 when such a component also holds
 * a column outside (the extraction sheet would leave the region). */
static long group_band(const struct comps *c, int ilo, int ihi)
{
	long total = 0;
	for (size_t k = 0; k < c->size.n; k++) {
		if (c->lo.v[k] < 0 || c->hi.v[k] < ilo || c->lo.v[k] > ihi)
			continue;
		if (c->lo.v[k] < ilo || c->hi.v[k] > ihi)
			return -1;
		total += c->size.v[k];
	}
	return total;
}

/* Mark the pillow components on either side of the columns of the sheet at position p of
 * F collapsing toward position t: toward[k] / away[k] |= bit for component k.  A neighbour
 * of a column hex across a lateral face lies toward t when it has a node of t's hexes. */
static void side_labels(struct state *st, const struct lfamily *F, int p, int t, const struct comps *cc,
                        uint8_t *toward, uint8_t *away, uint8_t bit)
{
	const struct hex_mesh *m = st->m;
	const struct lsheet *S = &st->sh[F->sheet.v[p]], *T = &st->sh[F->sheet.v[t]];
	for (size_t i = 0; i < T->local.n; i++)
		for (int k = 0; k < 8; k++)
			st->mark[m->hex[8 * (size_t)T->local.v[i] + k]] = 1;
	int32_t sid = F->sheet.v[p];
	for (size_t i = 0; i < S->local.n; i++) {
		int32_t x = S->local.v[i];
		if (!st->pmask[x])
			continue;
		size_t xi = (size_t)kfind(&st->pindex, x);
		for (int f = 0; f < 6; f++) {
			int32_t yi = st->pnb[6 * xi + f];
			if (yi < 0 || st->pcol[(size_t)yi * st->nfam + (size_t)S->family] == sid)
				continue;
			int32_t y = st->ph.v[yi];
			int32_t lab = cc->label[yi];
			if (lab < 0)
				continue;
			int tw = 0;
			for (int k = 0; k < 8; k++)
				tw |= st->mark[m->hex[8 * (size_t)y + k]];
			if (tw)
				toward[lab] |= bit;
			else
				away[lab] |= bit;
		}
	}
	for (size_t i = 0; i < T->local.n; i++)
		for (int k = 0; k < 8; k++)
			st->mark[m->hex[8 * (size_t)T->local.v[i] + k]] = 0;
}

/* Check and count a candidate: locality of every extraction sheet, labels, removed hexes. */
static int eval_cand(struct state *st, struct cand *c, const struct hex_layout_report *r, struct comps *cc)
{
	if (c->family < 0)
		return 0;
	const struct lfamily *F = &st->fam[c->family];
	int m = (int)F->sheet.n;
	uint8_t *sel = calloc((size_t)m + 1, 1);
	if (!sel)
		return -2;
	c->valid = 1, c->region_removed = 0, c->mesh_removed = 0, c->q = 2.0;
	for (int i = 0; i < c->ngroups; i++) {
		if (sel[c->g[i].lo] || sel[c->g[i].hi])
			c->valid = 0; /* a sheet in two groups */
		sel[c->g[i].lo] = 1;
		sel[c->g[i].hi] = 1;
	}
	for (int i = 0; i + 1 < m; i++)
		if (sel[i] && sel[i + 1])
			c->valid = 0; /* no band between two joined columns: doublets (ALGORITHMS.md 1.2) */
	if (c->valid && label_components(st, c->family, sel, cc)) {
		free(sel);
		return -2;
	}
	size_t ncomp = cc->size.n + 1;
	uint8_t *tw = calloc(ncomp, 1), *aw = calloc(ncomp, 1), *awall = calloc(ncomp, 1);
	if (!tw || !aw || !awall) {
		free(sel);
		free(tw);
		free(aw);
		free(awall);
		return -2;
	}
	/* The far sides of every selected column, over all groups. */
	for (int i = 0; i < c->ngroups && c->valid; i++) {
		const struct group *g = &c->g[i];
		if (g->type == G_PAIR) {
			if (g->hi - g->lo < 2 || !st->sh[F->sheet.v[g->lo]].tvalid[1] || !st->sh[F->sheet.v[g->hi]].tvalid[0])
				continue; /* invalid anyway, found below */
			side_labels(st, F, g->lo, g->lo + 1, cc, tw, awall, 1);
			side_labels(st, F, g->hi, g->hi - 1, cc, tw, awall, 1);
		} else {
			int t = g->type == G_CAPLO ? g->lo - 1 : g->lo + 1;
			if (t < 0 || t >= m || !st->sh[F->sheet.v[g->lo]].tvalid[g->type == G_CAPLO ? 0 : 1])
				continue;
			side_labels(st, F, g->lo, t, cc, tw, awall, 1);
		}
	}
	for (int i = 0; i < c->ngroups && c->valid; i++) {
		const struct group *g = &c->g[i];
		const struct lsheet *lo = &st->sh[F->sheet.v[g->lo]], *hi = &st->sh[F->sheet.v[g->hi]];
		long seg;
		if (g->type == G_PAIR) {
			if (g->hi - g->lo < 2 || !lo->usable || !hi->usable || !lo->tvalid[1] || !hi->tvalid[0]) {
				c->valid = 0;
				break;
			}
			seg = group_band(cc, g->lo + 1, g->hi - 1);
			c->region_removed += lo->ninner + hi->ninner;
			c->mesh_removed += lo->ninner + hi->ninner + lo->ncol + hi->ncol;
			c->q = fmin(c->q, fmin(bordering_q(st, F, g->lo), bordering_q(st, F, g->hi)));
		} else {
			int lop = g->type == G_CAPLO;
			if (!lo->usable || (lop ? g->lo < 1 || !lo->tvalid[0] : g->lo > m - 2 || !lo->tvalid[1])) {
				c->valid = 0;
				break;
			}
			seg = lop ? group_band(cc, 0, g->lo - 1) : group_band(cc, g->lo + 1, m - 1);
			c->region_removed += lo->ninner;
			c->mesh_removed += lo->ninner + lo->ncol;
			c->q = fmin(c->q, bordering_q(st, F, g->lo));
		}
		if (seg <= 0) {
			c->valid = 0;
			break;
		}
		/* The sides themselves: the inner-joined side of every column of the group must be
		 * the same components (one extraction sheet), and none of them may be the other side
		 * of any selected column (the sheet would run out through an outer part). */
		size_t nc = cc->size.n;
		memset(tw, 0, nc), memset(aw, 0, nc);
		if (g->type == G_PAIR) {
			side_labels(st, F, g->lo, g->lo + 1, cc, tw, aw, 1);
			side_labels(st, F, g->hi, g->hi - 1, cc, tw, aw, 2);
		} else {
			int t = g->type == G_CAPLO ? g->lo - 1 : g->lo + 1;
			side_labels(st, F, g->lo, t, cc, tw, aw, 3);
		}
		long band = 0;
		for (size_t k = 0; k < nc && c->valid; k++) {
			if (tw[k] && (tw[k] != 3 || awall[k]))
				c->valid = 0;
			if (tw[k])
				band += cc->size.v[k];
		}
		if (band != seg)
			c->valid = 0;
		c->mesh_removed += (size_t)seg;
	}
	free(sel);
	free(tw);
	free(aw);
	free(awall);
	double r0 = (double)r->region_before;
	c->rc = 1.0 - ((double)r->region_now - (double)c->region_removed) / r0;
	c->net = ((double)r->mesh_before - ((double)r->mesh_now - (double)c->mesh_removed)) / r0;
	return 0;
}

static int to_layout(const struct state *st, const struct cand *c, struct hex_layout *l)
{
	memset(l, 0, sizeof *l);
	if (c->family < 0) {
		l->collapse = malloc((4 * c->lay.ncollapse + 1) * sizeof *l->collapse);
		l->extract = malloc((2 * c->lay.nextract + 1) * sizeof *l->extract);
		if (!l->collapse || !l->extract) {
			hex_layout_free(l);
			return -1;
		}
		memcpy(l->collapse, c->lay.collapse, 4 * c->lay.ncollapse * sizeof *l->collapse);
		memcpy(l->extract, c->lay.extract, 2 * c->lay.nextract * sizeof *l->extract);
		l->ncollapse = c->lay.ncollapse, l->nextract = c->lay.nextract;
		return 0;
	}
	const struct lfamily *F = &st->fam[c->family];
	size_t nc = 0, ne = 0;
	for (int i = 0; i < c->ngroups; i++) {
		const struct group *g = &c->g[i];
		nc += st->sh[F->sheet.v[g->lo]].cols.n / 4;
		if (g->type == G_PAIR)
			nc += st->sh[F->sheet.v[g->hi]].cols.n / 4;
		ne++;
	}
	l->collapse = malloc((4 * nc + 1) * sizeof *l->collapse);
	l->extract = malloc((2 * ne + 1) * sizeof *l->extract);
	if (!l->collapse || !l->extract) {
		free(l->collapse);
		free(l->extract);
		memset(l, 0, sizeof *l);
		return -1;
	}
	for (int i = 0; i < c->ngroups; i++) {
		const struct group *g = &c->g[i];
		const struct lsheet *lo = &st->sh[F->sheet.v[g->lo]], *hi = &st->sh[F->sheet.v[g->hi]];
		const struct ivec *q1 = &lo->toward[g->type == G_CAPLO ? 0 : 1], *q2 = g->type == G_PAIR ? &hi->toward[0] : NULL;
		memcpy(l->collapse + 4 * l->ncollapse, q1->v, q1->n * sizeof(int32_t));
		l->ncollapse += q1->n / 4;
		if (q2) {
			memcpy(l->collapse + 4 * l->ncollapse, q2->v, q2->n * sizeof(int32_t));
			l->ncollapse += q2->n / 4;
		}
		memcpy(l->extract + 2 * l->nextract++, lo->seed, 2 * sizeof(int32_t));
	}
	return 0;
}

/* Candidate patterns of one family: start offset, gap inside a pair, gap between groups,
 * optional cap groups at either end; then the prefix (or suffix) of groups whose removal
 * comes closest to the target.  Returns the number of groups written to g. */
static int pattern(int m, int start, int gin, int gout, int caplo, int caphi, struct group *g)
{
	int n = 0, pos = start;
	if (caplo) {
		int s = pos < 1 ? 1 : pos;
		if (s > m - 1)
			return 0;
		g[n++] = (struct group){G_CAPLO, s, s};
		pos = s + 1 + gout;
	}
	while (pos + 1 + gin <= m - 1) {
		g[n++] = (struct group){G_PAIR, pos, pos + 1 + gin};
		pos += 2 + gin + gout;
	}
	if (caphi && pos <= m - 2)
		g[n++] = (struct group){G_CAPHI, pos, pos};
	return n;
}

static size_t group_removal(const struct state *st, const struct lfamily *F, const struct group *g)
{
	size_t w = st->sh[F->sheet.v[g->lo]].ninner;
	if (g->type == G_PAIR)
		w += st->sh[F->sheet.v[g->hi]].ninner;
	return w;
}

/* The run of groups [from, to) to keep: starting at one end, as many as bring the region
 * coarsening closest to the target (ties: fewer). */
static int best_run(const struct state *st, const struct lfamily *F, const struct group *g, int n,
                    double budget, int from_end, int *first)
{
	double best = fabs(budget);
	int bestk = 0;
	double w = 0;
	for (int k = 1; k <= n; k++) {
		const struct group *x = from_end ? &g[n - k] : &g[k - 1];
		w += (double)group_removal(st, F, x);
		if (fabs(budget - w) < best - 1e-9)
			best = fabs(budget - w), bestk = k;
	}
	*first = from_end ? n - bestk : 0;
	return bestk;
}

static int same_groups(const struct cand *a, const struct cand *b)
{
	if (a->family != b->family || a->ngroups != b->ngroups)
		return 0;
	for (int i = 0; i < a->ngroups; i++)
		if (a->g[i].type != b->g[i].type || a->g[i].lo != b->g[i].lo || a->g[i].hi != b->g[i].hi)
			return 0;
	return 1;
}

struct candlist {
	struct cand *c;
	size_t n, cap;
};

static int add_cand(struct candlist *cl, int family, const struct group *g, int n)
{
	if (n <= 0)
		return 0;
	struct cand c = {0};
	c.family = family, c.ngroups = n;
	c.g = malloc((size_t)n * sizeof *c.g);
	if (!c.g)
		return -1;
	memcpy(c.g, g, (size_t)n * sizeof *g);
	for (size_t i = 0; i < cl->n; i++)
		if (same_groups(&cl->c[i], &c)) {
			free(c.g);
			return 0;
		}
	if (cl->n == cl->cap) {
		size_t cap = cl->cap ? 2 * cl->cap : 64;
		struct cand *p = realloc(cl->c, cap * sizeof *p);
		if (!p) {
			free(c.g);
			return -1;
		}
		cl->c = p, cl->cap = cap;
	}
	cl->c[cl->n++] = c;
	return 0;
}

/* Woodbury's greedy loop (ALGORITHMS.md 1.3): repeatedly take the sheet whose bordering
 * sheets have the largest minimum f_shape, within the family of the first choice, while the
 * removal stays within the target; drop it and its neighbours from the pool; pair in order. */
static int woodbury(struct state *st, double budget, int only_family, struct candlist *cl)
{
	size_t n = st->nsheets;
	uint8_t *avail = calloc(n + 1, 1);
	int32_t *chosen = malloc((n + 1) * sizeof *chosen);
	struct group *g = malloc((n + 1) * sizeof *g);
	if (!avail || !chosen || !g) {
		free(avail);
		free(chosen);
		free(g);
		return -1;
	}
	for (size_t s = 0; s < n; s++) {
		const struct lsheet *L = &st->sh[s];
		avail[s] = L->usable && L->family >= 0 && st->fam[L->family].usable &&
		           (only_family < 0 || L->family == only_family) && (L->tvalid[0] || L->tvalid[1]);
	}
	int fam = -1, nchosen = 0;
	double removed = 0;
	for (;;) {
		int32_t best = -1;
		double bq = -1;
		for (size_t s = 0; s < n; s++) {
			if (!avail[s] || (fam >= 0 && st->sh[s].family != fam))
				continue;
			double q = bordering_q(st, &st->fam[st->sh[s].family], st->sh[s].pos);
			if (q > bq)
				bq = q, best = (int32_t)s;
		}
		if (best < 0 || removed + (double)st->sh[best].ninner > budget + 1e-9)
			break;
		removed += (double)st->sh[best].ninner;
		fam = st->sh[best].family;
		const struct lfamily *F = &st->fam[fam];
		int p = st->sh[best].pos;
		chosen[nchosen++] = p;
		avail[best] = 0;
		if (p > 0)
			avail[F->sheet.v[p - 1]] = 0;
		if ((size_t)p + 1 < F->sheet.n)
			avail[F->sheet.v[p + 1]] = 0;
	}
	int ng = 0, rc = 0;
	if (nchosen) {
		/* Sort positions, pair in order; an odd one out goes to a cap when a band is left
		 * between it and the cap, else it is dropped (the worst-bordered end). */
		for (int i = 1; i < nchosen; i++)
			for (int j = i; j > 0 && chosen[j - 1] > chosen[j]; j--) {
				int32_t t = chosen[j];
				chosen[j] = chosen[j - 1], chosen[j - 1] = t;
			}
		const struct lfamily *F = &st->fam[fam];
		int mlast = (int)F->sheet.n - 1, i0 = 0, i1 = nchosen;
		if (nchosen % 2) {
			if (chosen[nchosen - 1] <= mlast - 1 && st->sh[F->sheet.v[chosen[nchosen - 1]]].tvalid[1]) {
				i1 = nchosen - 1;
			} else if (chosen[0] >= 1 && st->sh[F->sheet.v[chosen[0]]].tvalid[0]) {
				g[ng++] = (struct group){G_CAPLO, chosen[0], chosen[0]};
				i0 = 1;
			} else {
				i1 = nchosen - 1;
			}
		}
		for (int i = i0; i + 1 < i1; i += 2)
			g[ng++] = (struct group){G_PAIR, chosen[i], chosen[i + 1]};
		if (nchosen % 2 && i1 == nchosen - 1 && chosen[nchosen - 1] <= mlast - 1 &&
		    st->sh[F->sheet.v[chosen[nchosen - 1]]].tvalid[1])
			g[ng++] = (struct group){G_CAPHI, chosen[nchosen - 1], chosen[nchosen - 1]};
		rc = add_cand(cl, fam, g, ng);
	}
	free(avail);
	free(chosen);
	free(g);
	return rc;
}

static int enumerate(struct state *st, double budget, int only_family, struct candlist *cl)
{
	for (size_t f = 0; f < st->nfam; f++) {
		const struct lfamily *F = &st->fam[f];
		if (!F->usable || (only_family >= 0 && (int)f != only_family))
			continue;
		int m = (int)F->sheet.n;
		struct group *g = malloc(((size_t)m + 2) * sizeof *g);
		if (!g)
			return -1;
		for (int start = 0; start <= 2; start++)
			for (int gin = 1; gin <= 2; gin++)
				for (int gout = 1; gout <= 2; gout++)
					for (int caps = 0; caps < 4; caps++) {
						int n = pattern(m, start, gin, gout, caps & 1, caps >> 1, g);
						for (int end = 0; end < 2; end++) {
							int first, k = best_run(st, F, g, n, budget, end, &first);
							if (add_cand(cl, (int)f, g + first, k)) {
								free(g);
								return -1;
							}
						}
					}
		free(g);
	}
	return 0;
}

/* The fallback when every candidate is rejected by the prediction: every contiguous run of
 * groups of the same patterns (not only the run closest to the target), so a layout that
 * removes less but keeps every valence in band can still be found.  At most `cap`
 * candidates in all. */
static int enumerate_runs(struct state *st, int only_family, struct candlist *cl, size_t cap)
{
	for (size_t f = 0; f < st->nfam; f++) {
		const struct lfamily *F = &st->fam[f];
		if (!F->usable || (only_family >= 0 && (int)f != only_family))
			continue;
		int m = (int)F->sheet.n;
		struct group *g = malloc(((size_t)m + 2) * sizeof *g);
		if (!g)
			return -1;
		for (int start = 0; start <= 2; start++)
			for (int gin = 1; gin <= 2; gin++)
				for (int gout = 1; gout <= 2; gout++)
					for (int caps = 0; caps < 4; caps++) {
						int n = pattern(m, start, gin, gout, caps & 1, caps >> 1, g);
						for (int len = n - 1; len >= 1; len--)
							for (int first = 0; first + len <= n && cl->n < cap; first++)
								if (add_cand(cl, (int)f, g + first, len)) {
									free(g);
									return -1;
								}
					}
		free(g);
	}
	return 0;
}

/* Lexicographic order of the --all criteria; returns <0 when a is better. */
static int cand_cmp(const struct cand *a, const struct cand *b, double ratio, int use_pred, double min_quality)
{
	if (use_pred && a->pred.accepted != b->pred.accepted)
		return a->pred.accepted ? -1 : 1;
	int pa = a->net > 0, pb = b->net > 0;
	if (pa != pb)
		return pa ? -1 : 1;
	if (min_quality > 0) {
		int qa = a->simulated && a->sim_min >= min_quality, qb = b->simulated && b->sim_min >= min_quality;
		if (qa != qb)
			return qa ? -1 : 1;
	}
	long da = lround(100.0 * fabs(a->rc - ratio)), db = lround(100.0 * fabs(b->rc - ratio));
	if (da != db)
		return da < db ? -1 : 1;
	/* At the same distance a family layout (the structured rules) ranks before a chord one:
	 * on structured regions the choice is then what it was before the chord search. */
	if ((a->family < 0) != (b->family < 0))
		return a->family < 0 ? 1 : -1;
	if (a->simulated != b->simulated)
		return a->simulated ? -1 : 1;
	if (a->simulated) {
		long sa = lround(100.0 * a->sim_min), sb = lround(100.0 * b->sim_min);
		if (sa != sb)
			return sa > sb ? -1 : 1;
	}
	if (use_pred && a->pred.irregular_interior != b->pred.irregular_interior)
		return a->pred.irregular_interior < b->pred.irregular_interior ? -1 : 1;
	if (fabs(a->q - b->q) > 1e-12)
		return a->q > b->q ? -1 : 1;
	if (fabs(a->net - b->net) > 1e-12)
		return a->net > b->net ? -1 : 1;
	return 0;
}

static void describe(const struct cand *c, char *buf, size_t len)
{
	size_t k = 0;
	buf[0] = 0;
	for (int i = 0; i < c->ngroups && k + 24 < len; i++) {
		const struct group *g = &c->g[i];
		int w;
		if (c->family < 0) { /* pieces, then the colouring */
			w = snprintf(buf + k, len - k, "%sp%d%s", i ? "+" : "", g->lo + 1,
			             i + 1 == c->ngroups ? (g->type ? "/b" : "/a") : "");
			if (w < 0)
				break;
			k += (size_t)w;
			continue;
		}
		if (g->type == G_PAIR)
			w = snprintf(buf + k, len - k, "%s%d-%d", i ? " " : "", g->lo + 1, g->hi + 1);
		else
			w = snprintf(buf + k, len - k, "%s%c%d", i ? " " : "", g->type == G_CAPLO ? '-' : '+', g->lo + 1);
		if (w < 0)
			break;
		k += (size_t)w;
	}
}

/* ---------------------------------------------------------------- local prediction */

/* The predictor works on a copy of R, P and two rings of hexes around them: every edge a
 * layout touches has all its hexes and faces in the first ring (merged nodes lie on R or P
 * hexes), and every edge of those hexes has all of its in the second, so hex and face counts
 * and boundary status are the mesh's own.  Built once; each candidate then costs its
 * touched edges, not the mesh. */
struct local {
	struct hex_mesh *m;
	struct hexi_kmap node; /* global node -> local */
	int layers;           /* look-ahead smoothing rings (the copy has layers + 3 rings, so the
	                         smoothed hexes' free nodes are the mesh's own and so is the
	                         boundary hex_smooth reconstructs around them: the normals at the
	                         corners of the boundary quads at their boundary neighbours) */
	struct hexi_predictor *pred; /* kept over the candidates (local_prediction), NULL until used */
	/* one more predictor for each further thread predicting a bucket (predict_bucket) */
	struct hexi_predictor *more[63];
	int nmore;
};

static int local_build(struct state *st, struct local *L, int layers)
{
	const struct hex_mesh *m = st->m;
	struct hexi_kmap hx = {0};
	struct ivec hv = {0}, nv = {0};
	int added, rc = -1;
	memset(L, 0, sizeof *L);
	L->layers = layers;
	for (size_t h = 0; h < m->nhexes; h++) /* the masks are mesh-sized already */
		if ((st->rmask[h] || st->pmask[h]) && (!kput(&hx, (int64_t)h, 0, &added) || ivec_push(&hv, (int32_t)h)))
			goto out;
	size_t from = 0;
	for (int ring = 0; ring < layers + 3; ring++) {
		size_t n0 = hv.n;
		for (size_t i = from; i < n0; i++)
			for (int k = 0; k < 8; k++) {
				int32_t v = m->hex[8 * (size_t)hv.v[i] + k];
				for (int32_t j = st->a.off[v]; j < st->a.off[v + 1]; j++) {
					int32_t h = st->a.list[j];
					if (!kput(&hx, h, 0, &added))
						goto out;
					if (added && ivec_push(&hv, h))
						goto out;
				}
			}
		from = n0;
	}
	qsort(hv.v, hv.n, sizeof *hv.v, cmp_i32v);
	for (size_t i = 0; i < hv.n; i++)
		for (int k = 0; k < 8; k++) {
			int32_t v = m->hex[8 * (size_t)hv.v[i] + k];
			if (!kput(&L->node, v, 0, &added))
				goto out;
			if (added && ivec_push(&nv, v))
				goto out;
		}
	qsort(nv.v, nv.n, sizeof *nv.v, cmp_i32v);
	if (!(L->m = hex_mesh_new()) || hex_mesh_reserve(L->m, nv.n, hv.n))
		goto out;
	for (size_t i = 0; i < nv.n; i++) {
		*kput(&L->node, nv.v[i], 0, &added) = (int32_t)i;
		const double *x = m->xyz + 3 * (size_t)nv.v[i];
		if (hex_mesh_add_node(L->m, x[0], x[1], x[2]) < 0)
			goto out;
	}
	for (size_t i = 0; i < hv.n; i++) {
		int32_t q[8];
		for (int k = 0; k < 8; k++)
			q[k] = kfind(&L->node, m->hex[8 * (size_t)hv.v[i] + k]);
		if (hex_mesh_add_hex(L->m, q) < 0)
			goto out;
	}
	{ /* the region and pillow sets, for the smoothing look-ahead */
		uint8_t *rm = calloc(hv.n + 1, 1), *pm = calloc(hv.n + 1, 1);
		if (!rm || !pm) {
			free(rm);
			free(pm);
			goto out;
		}
		for (size_t i = 0; i < hv.n; i++)
			rm[i] = st->rmask[hv.v[i]], pm[i] = st->pmask[hv.v[i]];
		int bad = hex_mesh_set_from_mask(L->m, "region", rm) || hex_mesh_set_from_mask(L->m, "pillow", pm);
		free(rm);
		free(pm);
		if (bad)
			goto out;
	}
	const struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	if (g && g->attach == HEX_ATTACH_NODE && g->type == HEX_I32 && g->count == m->nnodes) {
		struct hex_section *lg = hex_mesh_add_section(L->m, HEX_SEC_GEOMETRY, g->name, HEX_ATTACH_NODE, HEX_I32,
		                                              g->ncomp, nv.n);
		if (!lg)
			goto out;
		for (size_t i = 0; i < nv.n; i++)
			memcpy(lg->i32 + (size_t)g->ncomp * i, g->i32 + (size_t)g->ncomp * (size_t)nv.v[i],
			       (size_t)g->ncomp * sizeof(int32_t));
	}
	rc = 0;
out:
	hexi_kmap_free(&hx);
	free(hv.v);
	free(nv.v);
	return rc;
}

/* Carry the layout out on a copy of the local mesh and smooth it as hexsmooth --layers
 * L->layers does (the region and pillow sets plus that many rings); *minsj = the minimum scaled Jacobian
 * of the smoothed hexes.  A refused step gives -1. */
static int local_simulate(const struct local *L, const struct hex_layout *gl, double *minsj, struct hex_err *err)
{
	struct hex_layout l = *gl;
	struct hex_mesh *c = hex_mesh_clone(L->m);
	int32_t *q = malloc((4 * l.ncollapse + 1) * sizeof *q), *e = malloc((2 * l.nextract + 1) * sizeof *e);
	int rc = HEX_OK;
	uint8_t *rm = NULL, *pm = NULL;
	if (!c || !q || !e) {
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory simulating a layout");
		goto out;
	}
	for (size_t i = 0; i < 4 * l.ncollapse; i++)
		q[i] = kfind(&L->node, gl->collapse[i]);
	for (size_t i = 0; i < 2 * l.nextract; i++)
		e[i] = kfind(&L->node, gl->extract[i]);
	l.collapse = q, l.extract = e;
	struct hex_err quiet;
	*minsj = -1;
	if (hex_layout_apply(c, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &quiet) != HEX_OK)
		goto out;
	rm = hex_mesh_set_mask(c, "region", &quiet);
	pm = hex_mesh_set_mask(c, "pillow", &quiet);
	if (!rm || !pm)
		goto out;
	for (size_t h = 0; h < c->nhexes; h++)
		rm[h] |= pm[h];
	struct hex_smooth_opts so;
	struct hex_smooth_stats ss;
	hex_smooth_defaults(&so);
	so.layers = L->layers;
	if ((rc = hex_smooth(c, rm, &so, &ss, err)))
		goto out;
	*minsj = ss.min_after;
out:
	free(rm);
	free(pm);
	free(q);
	free(e);
	hex_mesh_free(c);
	return rc;
}

/* The look-ahead's smoothings of several candidates at once, one thread each (hexi_threads):
 * each works on its own copy of the local mesh, so the results are the ones of one at a time,
 * whatever the thread count; the first failure in the jobs' order is the one reported. */
struct sim_job {
	const struct local *L;
	struct hex_layout l;
	double minsj;
	int rc;
	struct hex_err err;
};

static void *sim_worker(void *arg)
{
	struct sim_job *j = arg;
	j->rc = local_simulate(j->L, &j->l, &j->minsj, &j->err);
	return NULL;
}

static void simulate_jobs(struct sim_job *jobs, int n)
{
	pthread_t tid[64];
	int started[64] = {0};
	for (int i = 1; i < n && i < 64; i++)
		started[i] = pthread_create(&tid[i], NULL, sim_worker, &jobs[i]) == 0;
	for (int i = 0; i < n; i++)
		if (i == 0 || i >= 64 || !started[i])
			sim_worker(&jobs[i]); /* the caller's share, and any thread that did not start */
	for (int i = 1; i < n && i < 64; i++)
		if (started[i])
			pthread_join(tid[i], NULL);
}

/* The candidates' predictions: one predictor kept over all of them on the local copy, so what
 * does not depend on the candidate is built once and a candidate resumes after the collapse
 * records it shares with an earlier one (predict_impl.h); the same result as hex_predict. */
enum { LOCAL_KEPT_OVERLAYS = 4 };

/* Predictor `which` of the local copy (0: L->pred, k > 0: L->more[k - 1]), made on first use. */
static int local_predictor(const struct local *L, int which, struct hexi_predictor **out, struct hex_err *err)
{
	struct local *W = (struct local *)L; /* the kept predictors are a cache of the const copy */
	struct hexi_predictor **slot = which ? &W->more[which - 1] : &W->pred;
	if (!*slot) {
		int rc = hex_mesh_check_basic(L->m, "mesh", err);
		if (rc)
			return rc;
		if (!(*slot = malloc(sizeof **slot)))
			return hex_err_set(err, HEX_ENOMEM, "out of memory predicting a layout");
		if ((rc = hexi_predictor_init(*slot, L->m, LOCAL_KEPT_OVERLAYS, err))) {
			free(*slot);
			*slot = NULL;
			return rc;
		}
		if (which > W->nmore)
			W->nmore = which;
	}
	*out = *slot;
	return HEX_OK;
}

static int local_prediction_on(const struct local *L, int which, const struct hex_layout *l,
                               const struct hex_predict_opts *po, struct hex_prediction *p, struct hex_err *err)
{
	struct hexi_predictor *P;
	memset(p, 0, sizeof *p);
	int rc = local_predictor(L, which, &P, err);
	return rc ? rc : hexi_predictor_run(P, l, po, p, err);
}

static int local_prediction(const struct local *L, const struct hex_layout *l, const struct hex_predict_opts *po,
                            struct hex_prediction *p, struct hex_err *err)
{
	return local_prediction_on(L, 0, l, po, p, err);
}

static void local_free(struct local *L)
{
	if (L->pred)
		hexi_predictor_free(L->pred);
	free(L->pred);
	for (int i = 0; i < L->nmore; i++)
		if (L->more[i]) {
			hexi_predictor_free(L->more[i]);
			free(L->more[i]);
		}
	hex_mesh_free(L->m);
	hexi_kmap_free(&L->node);
}

static int local_predict_must(const struct local *L, const struct hex_layout *gl, const struct hex_predict_opts *po,
                              struct hex_layout_prediction *out, const int32_t *must, size_t nmust,
                              const uint8_t *must_gone, struct hex_err *err);

static int local_predict_on(const struct local *L, int which, const struct hex_layout *gl,
                            const struct hex_predict_opts *po, struct hex_layout_prediction *out,
                            const int32_t *must, size_t nmust, const uint8_t *must_gone, struct hex_err *err);

/* As hex_predict on the local copy; with must (nmust global edges, 2 ids each): an edge the
 * pillow left outside the band must be touched by the layout (must_gone[i]: then the
 * predictor judges it) or be changed (listed), else the layout keeps it: rejected. */
static int local_predict_must(const struct local *L, const struct hex_layout *gl, const struct hex_predict_opts *po,
                              struct hex_layout_prediction *out, const int32_t *must, size_t nmust,
                              const uint8_t *must_gone, struct hex_err *err)
{
	return local_predict_on(L, 0, gl, po, out, must, nmust, must_gone, err);
}

/* The same with predictor `which` (local_predictor): the result is the same with any. */
static int local_predict_on(const struct local *L, int which, const struct hex_layout *gl,
                            const struct hex_predict_opts *po, struct hex_layout_prediction *out,
                            const int32_t *must, size_t nmust, const uint8_t *must_gone, struct hex_err *err)
{
	struct hex_layout l = *gl;
	int32_t *c = malloc((4 * l.ncollapse + 1) * sizeof *c), *e = malloc((2 * l.nextract + 1) * sizeof *e);
	if (!c || !e) {
		free(c);
		free(e);
		return hex_err_set(err, HEX_ENOMEM, "out of memory predicting a layout");
	}
	for (size_t i = 0; i < 4 * l.ncollapse; i++)
		c[i] = kfind(&L->node, gl->collapse[i]);
	for (size_t i = 0; i < 2 * l.nextract; i++)
		e[i] = kfind(&L->node, gl->extract[i]);
	l.collapse = c, l.extract = e;
	struct hex_prediction p;
	int rc = local_prediction_on(L, which, &l, po, &p, err);
	free(c);
	free(e);
	if (rc)
		return rc;
	memset(out, 0, sizeof *out);
	out->accepted = p.accepted;
	out->rejected_edges = p.rejected;
	out->problems = p.doublets + p.pinches + p.groups + p.invalid;
	for (size_t i = 0; i < p.nedges; i++)
		out->irregular_interior += !p.edges[i].boundary && p.edges[i].faces != 4;
	for (size_t i = 0; i < nmust; i++) {
		if (must_gone[i])
			continue;
		int32_t a = kfind(&L->node, must[2 * i]), b = kfind(&L->node, must[2 * i + 1]);
		if (a > b) {
			int32_t t = a;
			a = b, b = t;
		}
		size_t lo = 0, hi = p.nedges;
		while (lo < hi) {
			size_t mid = (lo + hi) / 2;
			const struct hex_pred_edge *e = &p.edges[mid];
			if (e->a < a || (e->a == a && e->b < b))
				lo = mid + 1;
			else
				hi = mid;
		}
		if (!(lo < p.nedges && p.edges[lo].a == a && p.edges[lo].b == b)) {
			out->accepted = 0;
			out->rejected_edges++;
		}
	}
	if (DBG("LAYDBG3")) {
		fprintf(stderr, "   msg: %s\n", p.msg);
		int hist[2][12] = {{0}};
		for (size_t i = 0; i < p.nedges; i++)
			if (p.edges[i].bad) hist[p.edges[i].boundary ? 1 : 0][p.edges[i].faces < 11 ? p.edges[i].faces : 11]++;
		for (int b = 0; b < 2; b++) { fprintf(stderr, "   bad %s:", b ? "bnd" : "int"); for (int k = 0; k < 12; k++) if (hist[b][k]) fprintf(stderr, " %d:%d", k, hist[b][k]); fprintf(stderr, "\n"); }
	}
	hex_prediction_free(&p);
	return HEX_OK;
}

/* One bucket of family candidates (idx, n of them), predicted by up to hexi_threads() threads
 * at once, each with its own predictor on a contiguous share (neighbours in the list share
 * leading records, which a predictor reuses): every prediction is the one of hex_predict, so
 * the results do not depend on the thread count.  Returns 0, -1 out of memory, or the status
 * of the first failure in the list's order (err says it). */
struct pred_job {
	const struct local *L;
	int which;
	const struct hex_predict_opts *po;
	struct candlist *cl;
	const size_t *idx;
	struct hex_layout *lay;
	size_t from, to, failed; /* failed: the first index that failed, to if none */
	int rc;
	struct hex_err err;
};

static void *pred_worker(void *arg)
{
	struct pred_job *j = arg;
	j->failed = j->to, j->rc = HEX_OK;
	for (size_t i = j->from; i < j->to; i++)
		if ((j->rc = local_predict_on(j->L, j->which, &j->lay[i], j->po, &j->cl->c[j->idx[i]].pred, NULL, 0, NULL,
		                              &j->err))) {
			j->failed = i;
			break;
		}
	return NULL;
}

static int predict_bucket(const struct state *st, const struct local *L, struct candlist *cl, const size_t *idx,
                          size_t n, const struct hex_predict_opts *po, struct hex_err *err)
{
	int nt = hexi_threads(), rc = 0;
	nt = nt > 64 ? 64 : nt;
	if ((size_t)nt > n)
		nt = (int)n;
	struct hex_layout *lay = calloc(n + 1, sizeof *lay);
	struct pred_job job[64];
	pthread_t tid[64];
	int started[64] = {0};
	size_t made = 0;
	if (!lay)
		return -1;
	for (; made < n; made++)
		if (to_layout(st, &cl->c[idx[made]], &lay[made])) {
			rc = -1;
			goto out;
		}
	for (int t = 1; t < nt; t++) { /* the further predictors, made here: not in the threads */
		struct hexi_predictor *P;
		if ((rc = local_predictor(L, t, &P, err)))
			goto out;
	}
	for (int t = 0; t < nt; t++) {
		struct pred_job *j = &job[t];
		memset(j, 0, sizeof *j);
		j->L = L, j->which = t, j->po = po, j->cl = cl, j->idx = idx, j->lay = lay;
		j->from = n * (size_t)t / (size_t)nt, j->to = n * (size_t)(t + 1) / (size_t)nt;
	}
	for (int t = 1; t < nt; t++)
		started[t] = pthread_create(&tid[t], NULL, pred_worker, &job[t]) == 0;
	for (int t = 0; t < nt; t++)
		if (t == 0 || !started[t])
			pred_worker(&job[t]);
	for (int t = 1; t < nt; t++)
		if (started[t])
			pthread_join(tid[t], NULL);
	for (int t = 0; t < nt && !rc; t++)
		if (job[t].rc) {
			rc = job[t].rc;
			*err = job[t].err;
		}
out:
	for (size_t i = 0; i < made; i++)
		hex_layout_free(&lay[i]);
	free(lay);
	return rc;
}

/* ---------------------------------------------------------------- chords of the pillow
 *
 * The general search, without parallel families (ALGORITHMS.md 1.3b).  The pillow P is one hex
 * per quad of R's boundary surface Q; walking P hexes through opposite lateral faces gives the
 * chords of Q (rings, or open where the pillow passes through the mesh boundary).  The inner
 * edges of a chord's cross-sections lie on Q and belong to one sheet piece inside R, its
 * piece; a piece meets Q in one or more chords.  A layout selects pieces whose chords are
 * disjoint and simple; the selected chords cut Q into regions whose adjacency is a forest
 * (one tree per pillow component).  Two-colouring it, every chord collapses toward its sink
 * side (merging a with c joins the piece to the sink, ALGORITHMS.md 1.2), so each connected
 * union of sinks and pieces is a sheet bounded by collapsed chords only: local, extracted.
 * The structured pair (band between two sheets is a sink) and cap rules are special cases;
 * the valence prediction decides which selections are carried out. */

struct chord {
	size_t off, n;  /* its hexes: chx.v[off .. off + n) (indices into st->ph) */
	int ring, ok;
	int32_t q[4];   /* a cross-section: q0-q1 inner edge, q1-q2 radial (side A), q2-q3 outer */
	int32_t piece;  /* -1 when none */
	const char *why;
	/* Collapsing toward a side whose pillow neighbour sits on the same region hex (a convex
	 * edge of R) glues that hex to it twice: a face doublet.  Likewise the side away from
	 * the sink must not share an outside hex with the chord (a concave edge). */
	uint8_t convex[2], concave[2]; /* side A, B */
};

struct piece {
	struct ivec hexes;  /* region hexes, in discovery order */
	struct ivec chords; /* ascending */
	struct ivec partners; /* pieces beside it at two or three strips (chords_partners) */
	int ok;
	const char *why;
	int32_t seed[2];
};

struct chordset {
	size_t n, np;
	struct chord *c;
	struct piece *p;
	struct ivec chx, sa, sb; /* per chord hex: pillow index of its neighbour on side A / B */
	int32_t *pch;            /* 2 per pillow hex: the chords through it, -1 unset */
	int32_t *plat;           /* 4 per pillow hex: pillow index across each lateral face, -1 */
	struct hexi_kmap qedge;   /* Q edge -> chord */
	/* per-candidate scratch */
	int32_t *lab;            /* per pillow hex: region label, -2 selected chord hex */
	struct ivec rsize, queue, uf, col, rmark_list;
	int32_t *rmark;          /* per region hex index: E component holding it + 1, 0 none */
	size_t ncomp0;           /* components of P with nothing selected */
	size_t nok_chords, nok_pieces;
	struct ivec bad;      /* interior edges of pillow hexes with a valence outside 3..5 (2 ids) */
	struct ivec badhex;   /* their hexes, badoff[i] .. badoff[i+1] */
	struct ivec badoff;
	uint8_t *gone;        /* per bad edge scratch */
};

static void chordset_free(struct chordset *cs)
{
	free(cs->c);
	for (size_t i = 0; i < cs->np; i++) {
		free(cs->p[i].hexes.v);
		free(cs->p[i].chords.v);
		free(cs->p[i].partners.v);
	}
	free(cs->p);
	free(cs->chx.v), free(cs->sa.v), free(cs->sb.v);
	free(cs->pch), free(cs->plat), free(cs->lab), free(cs->rmark);
	hexi_kmap_free(&cs->qedge);
	free(cs->rsize.v), free(cs->queue.v), free(cs->uf.v), free(cs->col.v), free(cs->rmark_list.v);
	free(cs->bad.v), free(cs->badhex.v), free(cs->badoff.v), free(cs->gone);
	memset(cs, 0, sizeof *cs);
}

static int face_opposite(int f)
{
	for (int g = 0; g < 6; g++) {
		int shared = 0;
		for (int i = 0; i < 4; i++)
			for (int j = 0; j < 4; j++)
				shared += hex_face_nodes[f][i] == hex_face_nodes[g][j];
		if (g != f && !shared)
			return g;
	}
	return -1;
}

/* The inner face of pillow hex h: the one face shared with a region hex; -1 none or several. */
static int inner_face(const struct state *st, int32_t h)
{
	int fi = -1;
	for (int f = 0; f < 6; f++) {
		int32_t y = hex_adj_neighbor(&st->a, h, f);
		if (y >= 0 && st->rmask[y]) {
			if (fi >= 0)
				return -1;
			fi = f;
		}
	}
	return fi;
}

/* Chords, their side neighbours and pieces.  Cost: the pillow plus the pieces. */
static int chords_build(struct state *st, struct chordset *cs)
{
	const struct hex_mesh *m = st->m;
	size_t np = st->ph.n;
	int rc = HEX_OK, added;
	struct hexi_kmap eseen = {0}, hseen = {0};
	struct ivec eq = {0};
	cs->pch = malloc((2 * np + 1) * sizeof *cs->pch);
	cs->plat = malloc((4 * np + 1) * sizeof *cs->plat);
	cs->lab = malloc((np + 1) * sizeof *cs->lab);
	cs->rmark = calloc(st->rh.n + 1, sizeof *cs->rmark);
	int8_t *pair_of = malloc(6 * np + 1); /* per pillow hex and face: lateral pair 0/1, -1 */
	if (!cs->pch || !cs->plat || !cs->lab || !cs->rmark || !pair_of)
		goto oom;
	for (size_t i = 0; i < np; i++) {
		int32_t h = st->ph.v[i];
		int fi = inner_face(st, h), fo = fi >= 0 ? face_opposite(fi) : -1;
		cs->pch[2 * i] = cs->pch[2 * i + 1] = -1;
		/* lateral slots 2p and 2p+1: the two opposite faces of pair p (slot s ^ 1 is
		 * across the hex from slot s) */
		int first = -1, second = -1;
		for (int f = 0; f < 6; f++) {
			pair_of[6 * i + f] = -1;
			if (fi < 0 || f == fi || f == fo)
				continue;
			if (first < 0)
				first = f;
			else if (second < 0 && f != face_opposite(first))
				second = f;
		}
		for (int k = 0; k < 4; k++)
			cs->plat[4 * i + k] = -1;
		if (fi >= 0) {
			int fs[4] = {first, face_opposite(first), second, face_opposite(second)};
			for (int k = 0; k < 4; k++) {
				pair_of[6 * i + fs[k]] = (int8_t)(k / 2);
				cs->plat[4 * i + k] = st->pnb[6 * i + fs[k]];
			}
		}
		if (fi < 0)
			cs->pch[2 * i] = cs->pch[2 * i + 1] = -3; /* not a pillow hex of the usual shape */
	}
	for (size_t i0 = 0; i0 < np; i0++) {
		int32_t h0 = st->ph.v[i0];
		const int32_t *hn0 = m->hex + 8 * (size_t)h0;
		for (int slot = 0; slot < 2; slot++) {
			if (cs->pch[2 * i0 + slot] != -1)
				continue;
			int f0 = -1;
			for (int f = 0; f < 6 && f0 < 0; f++)
				if (pair_of[6 * i0 + f] == slot)
					f0 = f;
			int fi = inner_face(st, h0);
			int32_t q[4], quad[4];
			int inner[4];
			for (int j = 0; j < 4; j++) {
				q[j] = hn0[hex_face_nodes[f0][j]], inner[j] = 0;
				for (int t = 0; t < 4; t++)
					inner[j] |= q[j] == hn0[hex_face_nodes[fi][t]];
			}
			int r = -1;
			for (int j = 0; j < 4; j++)
				if (inner[j] && inner[(j + 1) % 4])
					r = j;
			for (int j = 0; j < 4; j++)
				quad[j] = q[(r + j) % 4];
			struct hex_column col;
			if ((rc = hex_column_find(m, &st->a, quad, &col, st->err)))
				goto out;
			struct chord *p = realloc(cs->c, (cs->n + 1) * sizeof *p);
			if (!p) {
				hex_column_free(&col);
				goto oom;
			}
			cs->c = p;
			int32_t id = (int32_t)cs->n++;
			struct chord *C = &cs->c[id];
			memset(C, 0, sizeof *C);
			C->off = cs->chx.n, C->n = col.nhexes, C->ring = col.ring, C->ok = 1, C->piece = -1;
			memcpy(C->q, quad, sizeof quad);
			if (col.self_intersecting || col.self_touching)
				C->ok = 0, C->why = "crosses itself";
			for (size_t s = 0; s < col.nsections; s++)
				if (!kput(&cs->qedge, ekey(col.quad[4 * s], col.quad[4 * s + 1]), id, &added)) {
					hex_column_free(&col);
					goto oom;
				}
			for (size_t k = 0; k < col.nhexes; k++) {
				int32_t h = col.hexes[k];
				int32_t pi = st->pmask[h] ? kfind(&st->pindex, h) : -1;
				int32_t sa = -1, sb = -1;
				if (pi < 0) {
					C->ok = 0, C->why = "leaves the pillow";
				} else {
					const int32_t *s0 = col.quad + 4 * k, *s1 = col.quad + 4 * ((k + 1) % col.nsections);
					const int32_t *hn = m->hex + 8 * (size_t)h;
					int32_t fa[4] = {s0[1], s0[2], s1[2], s1[1]}, fb[4] = {s0[3], s0[0], s1[0], s1[3]};
					int ga = hex_local_face(hn, fa), gb = hex_local_face(hn, fb), g0 = hex_local_face(hn, s0);
					if (ga < 0 || gb < 0 || g0 < 0 || pair_of[6 * (size_t)pi + g0] < 0) {
						C->ok = 0, C->why = "is not a pillow column";
					} else {
						sa = st->pnb[6 * (size_t)pi + ga], sb = st->pnb[6 * (size_t)pi + gb];
						int fi = inner_face(st, h), fo = fi >= 0 ? face_opposite(fi) : -1;
						int32_t rin = fi >= 0 ? hex_adj_neighbor(&st->a, h, fi) : -1;
						int32_t rout = fo >= 0 ? hex_adj_neighbor(&st->a, h, fo) : -1;
						for (int sd = 0; sd < 2 && fi >= 0; sd++) {
							int32_t y = sd ? sb : sa;
							if (y < 0)
								continue;
							int32_t hy = st->ph.v[y];
							int gi = inner_face(st, hy), go = gi >= 0 ? face_opposite(gi) : -1;
							if (gi >= 0 && hex_adj_neighbor(&st->a, hy, gi) == rin)
								C->convex[sd] = 1;
							if (go >= 0 && rout >= 0 && hex_adj_neighbor(&st->a, hy, go) == rout)
								C->concave[sd] = 1;
						}
						int sl = pair_of[6 * (size_t)pi + g0];
						if (cs->pch[2 * (size_t)pi + sl] >= 0)
							C->ok = 0, C->why = "crosses itself";
						else
							cs->pch[2 * (size_t)pi + sl] = id;
						if (cs->pch[2 * (size_t)pi + 1 - sl] == id)
							C->ok = 0, C->why = "crosses itself";
					}
				}
				if (ivec_push(&cs->chx, pi) || ivec_push(&cs->sa, sa) || ivec_push(&cs->sb, sb)) {
					hex_column_free(&col);
					goto oom;
				}
			}
			/* A chord running along the mesh boundary flattens the hexes outside it (the
			 * family rule of find_sheets, found by experiment). */
			size_t nb = 0;
			for (size_t k = 0; k < col.nhexes; k++)
				for (int f = 0; f < 6; f++)
					nb += hex_adj_neighbor(&st->a, col.hexes[k], f) == -1;
			if (C->ok && nb > (col.ring ? 0u : 2u))
				C->ok = 0, C->why = "runs along the mesh boundary";
			hex_column_free(&col);
		}
	}
	/* Pieces: the sheet walk from a chord's inner edge, restricted to region hexes. */
	for (size_t ci = 0; ci < cs->n; ci++) {
		if (cs->c[ci].piece >= 0)
			continue;
		struct piece *pp = realloc(cs->p, (cs->np + 1) * sizeof *pp);
		if (!pp)
			goto oom;
		cs->p = pp;
		int32_t pid = (int32_t)cs->np++;
		struct piece *P = &cs->p[pid];
		memset(P, 0, sizeof *P);
		P->ok = 1, P->seed[0] = P->seed[1] = -1;
		hexi_kmap_clear(&eseen), hexi_kmap_clear(&hseen);
		eq.n = 0;
		int32_t u0 = cs->c[ci].q[0], v0 = cs->c[ci].q[1];
		if (!kput(&eseen, ekey(u0, v0), 0, &added) || ivec_push(&eq, u0) || ivec_push(&eq, v0))
			goto oom;
		for (size_t qi = 0; qi < eq.n / 2; qi++) {
			int32_t x = eq.v[2 * qi], y = eq.v[2 * qi + 1];
			int32_t c = kfind(&cs->qedge, ekey(x, y));
			if (c >= 0) {
				if (cs->c[c].piece < 0) {
					cs->c[c].piece = pid;
					if (ivec_push(&P->chords, c))
						goto oom;
				} else if (cs->c[c].piece != pid) {
					P->ok = 0, P->why = "meets a chord of another piece";
				}
			} else if (P->seed[0] < 0 && !st->np[x] && !st->np[y]) {
				P->seed[0] = x, P->seed[1] = y;
			}
			int32_t hs[64];
			int k = hex_adj_edge_hexes(&st->a, x, y, hs, 64);
			for (int i = 0; i < k && i < 64; i++) {
				if (!st->rmask[hs[i]])
					continue;
				const int32_t *hn = m->hex + 8 * (size_t)hs[i];
				int cls = hex_edge_class[hex_local_edge(hn, x, y)];
				int32_t *hv = kput(&hseen, hs[i], cls, &added);
				if (!hv)
					goto oom;
				if (!added) {
					if (*hv != cls)
						P->ok = 0, P->why = "crosses itself inside the region";
					continue;
				}
				if (ivec_push(&P->hexes, hs[i]))
					goto oom;
				for (int e = 0; e < 12; e++) {
					if (hex_edge_class[e] != cls)
						continue;
					int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
					if (!kput(&eseen, ekey(u, v), 0, &added))
						goto oom;
					if (added && (ivec_push(&eq, u) || ivec_push(&eq, v)))
						goto oom;
				}
			}
		}
		if (P->seed[0] < 0)
			P->seed[0] = u0, P->seed[1] = v0;
		for (size_t i = 1; i < P->chords.n; i++) /* ascending: insertion sort, few chords */
			for (size_t j = i; j > 0 && P->chords.v[j - 1] > P->chords.v[j]; j--) {
				int32_t t = P->chords.v[j];
				P->chords.v[j] = P->chords.v[j - 1], P->chords.v[j - 1] = t;
			}
		for (size_t i = 0; i < P->chords.n && P->ok; i++)
			if (!cs->c[P->chords.v[i]].ok)
				P->ok = 0, P->why = cs->c[P->chords.v[i]].why;
		if (!P->hexes.n)
			P->ok = 0, P->why = "has no region hex";
	}
	for (size_t i = 0; i < cs->n; i++)
		cs->nok_chords += cs->c[i].ok;
	for (size_t i = 0; i < cs->np; i++)
		cs->nok_pieces += cs->p[i].ok;
	/* Interior edges the pillow left outside 3..5 (at concave or convex corners of R). */
	{
		struct hexi_kmap seen = {0};
		if (ivec_push(&cs->badoff, 0)) {
			hexi_kmap_free(&seen);
			goto oom;
		}
		for (size_t i = 0; i < np; i++) {
			const int32_t *hn = m->hex + 8 * (size_t)st->ph.v[i];
			for (int e = 0; e < 12; e++) {
				int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
				if (!kput(&seen, ekey(u, v), 0, &added)) {
					hexi_kmap_free(&seen);
					goto oom;
				}
				if (!added)
					continue;
				int bnd, f = hex_edge_valence(&st->a, u, v, NULL, &bnd);
				if (bnd || (f >= 3 && f <= 5))
					continue;
				int32_t hs[64];
				int k = hex_adj_edge_hexes(&st->a, u, v, hs, 64);
				if (ivec_push(&cs->bad, u) || ivec_push(&cs->bad, v)) {
					hexi_kmap_free(&seen);
					goto oom;
				}
				for (int j = 0; j < k && j < 64; j++)
					if (ivec_push(&cs->badhex, hs[j])) {
						hexi_kmap_free(&seen);
						goto oom;
					}
				if (ivec_push(&cs->badoff, (int32_t)cs->badhex.n)) {
					hexi_kmap_free(&seen);
					goto oom;
				}
			}
		}
		hexi_kmap_free(&seen);
		if (!(cs->gone = calloc(cs->bad.n / 2 + 1, 1)))
			goto oom;
	}
	/* Components of P with nothing selected. */
	for (size_t i = 0; i < np; i++)
		cs->lab[i] = -1;
	for (size_t i0 = 0; i0 < np; i0++) {
		if (cs->lab[i0] >= 0)
			continue;
		cs->queue.n = 0;
		cs->lab[i0] = (int32_t)cs->ncomp0;
		if (ivec_push(&cs->queue, (int32_t)i0))
			goto oom;
		for (size_t qi = 0; qi < cs->queue.n; qi++)
			for (int f = 0; f < 4; f++) {
				int32_t y = cs->plat[4 * (size_t)cs->queue.v[qi] + f];
				if (y >= 0 && cs->lab[y] < 0) {
					cs->lab[y] = (int32_t)cs->ncomp0;
					if (ivec_push(&cs->queue, y))
						goto oom;
				}
			}
		cs->ncomp0++;
	}
	goto out;
oom:
	rc = nomem(st);
out:
	free(pair_of);
	free(eq.v);
	hexi_kmap_free(&eseen);
	hexi_kmap_free(&hseen);
	return rc;
}

/* A chord candidate: the selected pieces and the colouring polarity. */
struct ccand {
	struct ivec pieces;
	int polarity;
};

/* Structural check and layout of a selection of pieces with a polarity (0: the lowest
 * region of each tree is a sink).  Fills the layout and the counts; returns 1 valid, 0 not
 * (why set), -1 out of memory. */
static int chords_eval(struct state *st, struct chordset *cs, const int32_t *pieces, size_t npieces, int polarity,
                       struct hex_layout *l, size_t *region_removed, size_t *mesh_removed, const char **why)
{
	size_t np = st->ph.n;
	int ok = 1;
	*why = NULL;
	*region_removed = *mesh_removed = 0;
	memset(l, 0, sizeof *l);
	size_t nsel = 0;
	for (size_t i = 0; i < npieces; i++)
		nsel += cs->p[pieces[i]].chords.n;
	for (size_t i = 0; i < np; i++)
		cs->lab[i] = -1;
	for (size_t i = 0; i < npieces; i++) {
		const struct piece *P = &cs->p[pieces[i]];
		if (!P->ok)
			return *why = P->why, 0;
		for (size_t j = 0; j < P->chords.n; j++) {
			const struct chord *C = &cs->c[P->chords.v[j]];
			for (size_t k = 0; k < C->n; k++) {
				if (cs->lab[cs->chx.v[C->off + k]] == -2)
					return *why = "two selected chords cross", 0;
				cs->lab[cs->chx.v[C->off + k]] = -2;
			}
		}
	}
	/* Regions of Q cut by the selected chords. */
	cs->rsize.n = 0;
	for (size_t i0 = 0; i0 < np; i0++) {
		if (cs->lab[i0] != -1)
			continue;
		int32_t id = (int32_t)cs->rsize.n;
		if (ivec_push(&cs->rsize, 0))
			return -1;
		cs->queue.n = 0;
		cs->lab[i0] = id;
		if (ivec_push(&cs->queue, (int32_t)i0))
			return -1;
		for (size_t qi = 0; qi < cs->queue.n; qi++) {
			cs->rsize.v[id]++;
			for (int f = 0; f < 4; f++) {
				int32_t y = cs->plat[4 * (size_t)cs->queue.v[qi] + f];
				if (y >= 0 && cs->lab[y] == -1) {
					cs->lab[y] = id;
					if (ivec_push(&cs->queue, y))
						return -1;
				}
			}
		}
	}
	size_t nreg = cs->rsize.n;
	/* Each chord: one region on each side, different, and the region graph two-colourable
	 * (a forest on a sphere; cycles where Q has several rims, as around a hole). */
	int32_t *side = malloc((2 * nsel + 1) * sizeof *side); /* A, B region per selected chord */
	int32_t *cid = malloc((nsel + 1) * sizeof *cid);
	cs->uf.n = cs->col.n = 0;
	if (!side || !cid) {
		free(side), free(cid);
		return -1;
	}
	for (size_t r = 0; r < nreg; r++)
		if (ivec_push(&cs->uf, (int32_t)r) || ivec_push(&cs->col, -1)) {
			free(side), free(cid);
			return -1;
		}
	size_t k = 0;
	for (size_t i = 0; i < npieces && ok; i++) {
		const struct piece *P = &cs->p[pieces[i]];
		for (size_t j = 0; j < P->chords.n && ok; j++) {
			int32_t c = P->chords.v[j];
			const struct chord *C = &cs->c[c];
			int32_t A = -1, B = -1;
			for (size_t t = 0; t < C->n && ok; t++)
				for (int s = 0; s < 2 && ok; s++) {
					int32_t y = (s ? cs->sb : cs->sa).v[C->off + t];
					if (y < 0)
						continue;
					int32_t *X = s ? &B : &A;
					if (cs->lab[y] == -2)
						ok = 0, *why = "two selected chords with no band between";
					else if (*X >= 0 && *X != cs->lab[y])
						ok = 0, *why = "a chord side is split";
					else
						*X = cs->lab[y];
				}
			if (DBG("LAYDBG2")) fprintf(stderr, "  chord c%d n %zu ring %d: A %d B %d nreg %zu\n", c+1, C->n, C->ring, A, B, nreg);
			if (ok && (A < 0 || B < 0 || A == B))
				ok = 0, *why = "a chord that does not separate the pillow";
			if (!ok)
				break;
			side[2 * k] = A, side[2 * k + 1] = B, cid[k] = c, k++;
		}
	}
	if (ok) {
		/* Two-colour each component: BFS from its lowest region over the chords. */
		for (size_t r0 = 0; r0 < nreg; r0++) {
			if (cs->col.v[r0] >= 0)
				continue;
			cs->col.v[r0] = polarity ? 1 : 0; /* 0 sink, 1 source */
			cs->queue.n = 0;
			if (ivec_push(&cs->queue, (int32_t)r0))
				goto oom;
			for (size_t qi = 0; qi < cs->queue.n; qi++) {
				int32_t r = cs->queue.v[qi];
				for (size_t t = 0; t < k; t++) {
					int32_t o = side[2 * t] == r ? side[2 * t + 1] : side[2 * t + 1] == r ? side[2 * t] : -1;
					if (o >= 0 && cs->col.v[o] < 0) {
						cs->col.v[o] = 1 - cs->col.v[r];
						if (ivec_push(&cs->queue, o))
							goto oom;
					} else if (o >= 0 && cs->col.v[o] == cs->col.v[r]) {
						ok = 0, *why = "the chords cut the pillow into an odd cycle of regions";
					}
				}
			}
		}
		if (!ok) {
			free(side), free(cid);
			return 0;
		}
		/* A region no chord bounds stays (a source); one bounded is a sink or a source. */
		for (size_t r = 0; r < nreg; r++) {
			int bounded = 0;
			for (size_t t = 0; t < k; t++)
				bounded |= side[2 * t] == (int32_t)r || side[2 * t + 1] == (int32_t)r;
			if (!bounded)
				cs->col.v[r] = 1;
		}
		/* E components: union-find over pieces (0..npieces-1) and regions (npieces + r). */
		size_t nu = npieces + nreg;
		int32_t *eu = malloc((nu + 1) * sizeof *eu);
		l->collapse = malloc((4 * k + 1) * sizeof *l->collapse);
		l->extract = malloc((2 * npieces + 1) * sizeof *l->extract);
		if (!eu || !l->collapse || !l->extract) {
			free(eu);
			goto oom;
		}
		for (size_t i = 0; i < nu; i++)
			eu[i] = (int32_t)i;
		size_t t = 0;
		for (size_t i = 0; i < npieces && ok; i++) {
			const struct piece *P = &cs->p[pieces[i]];
			for (size_t j = 0; j < P->chords.n; j++, t++) {
				const struct chord *C = &cs->c[cid[t]];
				int sinkA = cs->col.v[side[2 * t]] == 0;
				if (C->convex[!sinkA] || C->concave[sinkA]) {
					ok = 0, *why = C->convex[!sinkA] ? "a chord collapsing over a convex edge of the region"
					                                 : "a chord collapsing away from a concave edge of the region";
					break;
				}
				int32_t sink = side[2 * t + !sinkA];
				int32_t a = uf_find(eu, (int32_t)i), b = uf_find(eu, (int32_t)(npieces + (size_t)sink));
				eu[a] = b;
				/* labels a = inner away, b = inner toward, c = outer toward, d = outer away */
				int32_t *o = l->collapse + 4 * l->ncollapse++;
				if (sinkA)
					o[0] = C->q[0], o[1] = C->q[1], o[2] = C->q[2], o[3] = C->q[3];
				else
					o[0] = C->q[1], o[1] = C->q[0], o[2] = C->q[3], o[3] = C->q[2];
				*mesh_removed += C->n;
			}
		}
		for (size_t r = 0; r < nreg; r++)
			if (cs->col.v[r] == 0)
				*mesh_removed += (size_t)cs->rsize.v[r];
		/* Pieces of one E component must not cross (the sheet would cross itself); one seed
		 * per component; the region hexes removed are the union of the pieces. */
		cs->rmark_list.n = 0;
		for (size_t i = 0; i < npieces && ok; i++) {
			const struct piece *P = &cs->p[pieces[i]];
			int32_t e = uf_find(eu, (int32_t)i);
			int first = 1;
			for (size_t j = 0; j < i; j++)
				first &= uf_find(eu, (int32_t)j) != e;
			if (first) {
				l->extract[2 * l->nextract] = P->seed[0];
				l->extract[2 * l->nextract + 1] = P->seed[1];
				l->nextract++;
			}
			for (size_t j = 0; j < P->hexes.n; j++) {
				int32_t ri = kfind(&st->rindex, P->hexes.v[j]);
				if (cs->rmark[ri] == e + 1) {
					ok = 0, *why = "pieces of one extraction sheet cross";
					break;
				}
				if (!cs->rmark[ri]) {
					(*region_removed)++;
					if (ivec_push(&cs->rmark_list, ri)) {
						free(eu);
						goto oom;
					}
				}
				cs->rmark[ri] = e + 1;
			}
		}
		for (size_t i = 0; i < cs->rmark_list.n; i++)
			cs->rmark[cs->rmark_list.v[i]] = 0;
		*mesh_removed += *region_removed;
		free(eu);
	}
	free(side), free(cid);
	if (!ok)
		hex_layout_free(l);
	return ok;
oom:
	free(side), free(cid);
	hex_layout_free(l);
	return -1;
}

/* Pieces whose chords run beside one of c's at two or three strips (on either side): the
 * partners that, added together, leave one thin source band between (the pair rule of the
 * families, found without them).  Walks from every chord hex across its sides. */
static int chords_partners(struct state *st, struct chordset *cs)
{
	for (size_t ci = 0; ci < cs->n; ci++) {
		const struct chord *C = &cs->c[ci];
		if (!C->ok || C->piece < 0)
			continue;
		struct piece *P = &cs->p[C->piece];
		for (size_t k = 0; k < C->n; k++)
			for (int sd = 0; sd < 2; sd++) {
				int32_t prev = cs->chx.v[C->off + k], x = (sd ? cs->sb : cs->sa).v[C->off + k];
				for (int d = 1; d <= 3 && x >= 0; d++) {
					int t = -1;
					for (int j = 0; j < 4; j++)
						if (cs->plat[4 * (size_t)x + j] == prev)
							t = j;
					if (t < 0)
						break;
					if (d >= 2) {
						int32_t pc = cs->pch[2 * (size_t)x + 1 - (t >> 1)];
						int32_t pp = pc >= 0 && cs->c[pc].ok ? cs->c[pc].piece : -1;
						int dup = pp < 0 || pp == C->piece;
						for (size_t j = 0; j < P->partners.n && !dup; j++)
							dup = P->partners.v[j] == pp;
						if (!dup && cs->p[pp].ok && ivec_push(&P->partners, pp))
							return nomem(st);
					}
					prev = x, x = cs->plat[4 * (size_t)x + (t ^ 1)];
				}
			}
	}
	return HEX_OK;
}

/* The search over piece selections: single pieces and partner pairs (both colourings) as
 * seeds, then greedy growth of the accepted ones by a piece or a partner pair at a time,
 * each step predicting the few structurally best extensions until one is accepted.  Every
 * candidate predicted joins cl. */
struct cscore {
	int32_t add[2]; /* the pieces added (add[1] = -1: one) */
	int pol;
	int good;       /* net > 0 */
	long dist;      /* points from the target */
	double net, rc;
	size_t rrem, mrem;
};

static int cscore_cmp(const void *x, const void *y)
{
	const struct cscore *a = x, *b = y;
	if (a->good != b->good)
		return a->good ? -1 : 1;
	if (a->dist != b->dist)
		return a->dist < b->dist ? -1 : 1;
	if (fabs(a->net - b->net) > 1e-12)
		return a->net > b->net ? -1 : 1;
	for (int i = 0; i < 2; i++)
		if (a->add[i] != b->add[i])
			return a->add[i] < b->add[i] ? -1 : 1;
	return a->pol - b->pol;
}

static int add_chord_cand(struct candlist *cl, const int32_t *pieces, size_t n, int pol, const struct hex_layout *lay,
                          size_t rrem, size_t mrem, const struct hex_layout_report *r, const struct hex_layout_prediction *pred)
{
	if (cl->n == cl->cap) {
		size_t cap = cl->cap ? 2 * cl->cap : 64;
		struct cand *p = realloc(cl->c, cap * sizeof *p);
		if (!p)
			return -1;
		cl->c = p, cl->cap = cap;
	}
	struct cand *c = &cl->c[cl->n];
	memset(c, 0, sizeof *c);
	c->family = -1, c->valid = 1, c->q = 2.0;
	c->g = malloc((n + 1) * sizeof *c->g); /* the pieces, one group each (lo = piece id) */
	c->lay.collapse = malloc((4 * lay->ncollapse + 1) * sizeof(int32_t));
	c->lay.extract = malloc((2 * lay->nextract + 1) * sizeof(int32_t));
	if (!c->g || !c->lay.collapse || !c->lay.extract) {
		free(c->g), free(c->lay.collapse), free(c->lay.extract);
		return -1;
	}
	for (size_t i = 0; i < n; i++)
		c->g[i] = (struct group){pol, pieces[i], pieces[i]};
	c->ngroups = (int)n;
	memcpy(c->lay.collapse, lay->collapse, 4 * lay->ncollapse * sizeof(int32_t));
	memcpy(c->lay.extract, lay->extract, 2 * lay->nextract * sizeof(int32_t));
	c->lay.ncollapse = lay->ncollapse, c->lay.nextract = lay->nextract;
	c->region_removed = rrem, c->mesh_removed = mrem;
	double r0 = (double)r->region_before;
	c->rc = 1.0 - ((double)r->region_now - (double)rrem) / r0;
	c->net = ((double)r->mesh_before - ((double)r->mesh_now - (double)mrem)) / r0;
	c->predicted = 1, c->pred = *pred;
	cl->n++;
	return 0;
}

struct csearch {
	struct state *st;
	struct chordset *cs;
	const struct local *loc;
	const struct hex_predict_opts *po;
	double ratio;
	struct hex_layout_report *r;
	struct candlist *cl;
	int32_t *sel; /* the selection being tried */
	struct cscore *sc;
	size_t nsc, capsc;
};

/* Structural score of cur[0..n) + the additions with polarity pol; 1 valid, 0 not, -1 oom. */
static int cs_score(struct csearch *S, size_t n, const int32_t add[2], int pol, struct cscore *out)
{
	size_t k = n;
	for (int i = 0; i < 2; i++)
		if (add[i] >= 0)
			S->sel[k++] = add[i];
	struct hex_layout l;
	size_t rrem, mrem;
	const char *why;
	int v = chords_eval(S->st, S->cs, S->sel, k, pol, &l, &rrem, &mrem, &why);
	if (v <= 0)
		return v;
	hex_layout_free(&l);
	double r0 = (double)S->r->region_before;
	double rcv = 1.0 - ((double)S->r->region_now - (double)rrem) / r0;
	double net = ((double)S->r->mesh_before - ((double)S->r->mesh_now - (double)mrem)) / r0;
	*out = (struct cscore){{add[0], add[1]}, pol, net > 0, lround(100.0 * fabs(rcv - S->ratio)), net, rcv, rrem, mrem};
	return 1;
}

static void mark_gone(const struct state *st, struct chordset *cs, const int32_t *sel, size_t k);
#ifdef LAYOUT_DEBUG
static void dbg_failing(struct csearch *S, size_t k, int pol);
#endif

/* Predict cur[0..n) + x's additions; *accepted; the candidate joins cl.  0 ok, -1 oom,
 * else a hex status. */
static int cs_predict(struct csearch *S, size_t n, const struct cscore *x, int *accepted)
{
	size_t k = n;
	for (int i = 0; i < 2; i++)
		if (x->add[i] >= 0)
			S->sel[k++] = x->add[i];
	struct hex_layout l;
	size_t rrem, mrem;
	const char *why;
	struct hex_layout_prediction pr;
	if (chords_eval(S->st, S->cs, S->sel, k, x->pol, &l, &rrem, &mrem, &why) != 1)
		return -1;
	/* which of the pillow's bad edges the layout touches; the predictor judges those (under
	 * their new names when merges rename them), the others stay as they are */
	struct chordset *cs = S->cs;
	mark_gone(S->st, cs, S->sel, k);
	int rc = local_predict_must(S->loc, &l, S->po, &pr, cs->bad.v, cs->bad.n / 2, cs->gone, S->st->err);
	if (!rc) {
		S->r->npredicted++, S->r->ncandidates++;
		if (add_chord_cand(S->cl, S->sel, k, x->pol, &l, rrem, mrem, S->r, &pr))
			rc = -1;
		if (DBG("LAYDBG"))
			fprintf(stderr, "predict n %zu +p%d+p%d pol %d: rrem %zu mrem %zu net %.3f acc %d rej %zu prob %zu\n", n,
			        x->add[0] + 1, x->add[1] + 1, x->pol, rrem, mrem, x->net, pr.accepted, pr.rejected_edges,
			        pr.problems);
	}
	hex_layout_free(&l);
#ifdef LAYOUT_DEBUG
	if (!rc && !pr.accepted && DBG("LAYDBG3"))
		dbg_failing(S, k, x->pol);
#endif
	*accepted = !rc && pr.accepted;
	return rc;
}

static int cs_push(struct csearch *S, const struct cscore *x)
{
	if (S->nsc == S->capsc) {
		size_t cap = S->capsc ? 2 * S->capsc : 256;
		struct cscore *p = realloc(S->sc, cap * sizeof *p);
		if (!p)
			return -1;
		S->sc = p, S->capsc = cap;
	}
	S->sc[S->nsc++] = *x;
	return 0;
}

/* Score every extension of cur[0..n) (a piece, or a piece and one of its partners) not in
 * it, both colourings, keeping those better than *best (all when best is NULL). */
static int cs_extensions(struct csearch *S, const int32_t *U, size_t nu, size_t n, const struct cscore *best)
{
	S->nsc = 0;
	for (size_t i = 0; i < nu; i++) {
		int in = 0;
		for (size_t j = 0; j < n; j++)
			in |= S->sel[j] == U[i];
		if (in)
			continue;
		const struct piece *P = &S->cs->p[U[i]];
		for (size_t q = 0; q <= P->partners.n; q++) {
			int32_t add[2] = {U[i], q ? P->partners.v[q - 1] : -1};
			if (add[1] >= 0 && add[1] < add[0]) {
				/* each pair once, from its lower piece, unless the lower one is not a
				 * partner's partner (the walk is not symmetric near singular points) */
				const struct piece *Q = &S->cs->p[add[1]];
				int back = 0;
				for (size_t j = 0; j < Q->partners.n; j++)
					back |= Q->partners.v[j] == add[0];
				if (back)
					continue;
			}
			for (size_t j = 0; j < n && add[1] >= 0; j++)
				if (S->sel[j] == add[1])
					add[1] = -2;
			if (add[1] == -2)
				continue;
			for (int pol = 0; pol < 2; pol++) {
				struct cscore x;
				int v = cs_score(S, n, add, pol, &x);
				if (v < 0)
					return -1;
				if (v && (!best || cscore_cmp(&x, best) < 0) && cs_push(S, &x))
					return -1;
			}
		}
	}
	if (S->nsc > 1)
		qsort(S->sc, S->nsc, sizeof *S->sc, cscore_cmp);
	return 0;
}

static int chord_search(struct state *st, struct chordset *cs, const struct local *loc, const struct hex_predict_opts *po,
                        double ratio, struct hex_layout_report *r, struct candlist *cl)
{
	struct csearch S = {st, cs, loc, po, ratio, r, cl, NULL, NULL, 0, 0};
	size_t nu = 0;
	int32_t *U = malloc((cs->np + 1) * sizeof *U);
	S.sel = malloc((cs->np + 3) * sizeof *S.sel);
	int rc = 0;
	enum { NSEED_PREDICT = 16, NSEEDS = 4, NSTEP_PREDICT = 6, MAX_STEPS = 64 };
	struct cscore seeds[NSEEDS];
	int nseed = 0;
	if (!U || !S.sel)
		goto oom;
	if (chords_partners(st, cs))
		goto oom;
	for (size_t i = 0; i < cs->np; i++)
		if (cs->p[i].ok)
			U[nu++] = (int32_t)i;
	/* seeds: the best single pieces and partner pairs that the prediction accepts */
	if (cs_extensions(&S, U, nu, 0, NULL))
		goto oom;
#ifdef LAYOUT_DEBUG
	if (DBG("LAYDBG4"))
		for (size_t i = 0; i < S.nsc; i++) {
			int acc;
			struct cscore x = S.sc[i];
			if ((rc = cs_predict(&S, 0, &x, &acc)))
				goto out;
			fprintf(stderr, "ALL p%d+p%d pol %d net %.3f rc %.3f acc %d\n", x.add[0] + 1, x.add[1] + 1, x.pol, x.net, x.rc, acc);
		}
#endif
	for (size_t i = 0; i < S.nsc && i < NSEED_PREDICT && nseed < NSEEDS; i++) {
		int acc;
		struct cscore x = S.sc[i];
		if ((rc = cs_predict(&S, 0, &x, &acc)))
			goto out;
		if (acc)
			seeds[nseed++] = x;
	}
	for (int s = 0; s < nseed; s++) {
		size_t n = 0;
		for (int i = 0; i < 2; i++)
			if (seeds[s].add[i] >= 0)
				S.sel[n++] = seeds[s].add[i];
		struct cscore best = seeds[s];
		for (int step = 0; step < MAX_STEPS && best.dist > 0; step++) {
			if (cs_extensions(&S, U, nu, n, &best))
				goto oom;
			int taken = 0;
			/* First a batch: the best extension, then each next one that still improves the
			 * selection, until the target; predicted at once, so a large region takes a few
			 * steps rather than one per piece. */
			if (S.nsc > 1) {
				size_t nb = n, nadd = 0;
				struct cscore bb = best;
				int polb = best.pol;
				for (size_t i = 0; i < S.nsc && bb.dist > 0; i++) {
					struct cscore x;
					int dup = 0;
					for (int j = 0; j < 2; j++)
						for (size_t q = n; q < nb && S.sc[i].add[j] >= 0; q++)
							dup |= S.sel[q] == S.sc[i].add[j];
					if (dup)
						continue;
					int v = 0;
					for (int pol = 0; pol < 2 && v <= 0; pol++) {
						int pp = pol ? !polb : polb;
						v = cs_score(&S, nb, S.sc[i].add, pp, &x);
						if (v < 0)
							goto oom;
						if (v && cscore_cmp(&x, &bb) >= 0)
							v = 0;
					}
					if (!v)
						continue;
					for (int j = 0; j < 2; j++)
						if (S.sc[i].add[j] >= 0)
							S.sel[nb++] = S.sc[i].add[j];
					bb = x, polb = x.pol, nadd++;
				}
				if (nadd > 1) {
					int acc;
					struct cscore x = bb;
					x.add[0] = x.add[1] = -1;
					if ((rc = cs_predict(&S, nb, &x, &acc)))
						goto out;
					if (acc) {
						n = nb, best = bb, taken = 1;
						continue;
					}
				}
			}
			for (size_t i = 0; i < S.nsc && i < NSTEP_PREDICT && !taken; i++) {
				int acc;
				struct cscore x = S.sc[i];
				if ((rc = cs_predict(&S, n, &x, &acc)))
					goto out;
				if (acc) {
					for (int j = 0; j < 2; j++)
						if (x.add[j] >= 0)
							S.sel[n++] = x.add[j];
					best = x, taken = 1;
				}
			}
			if (!taken)
				break;
		}
	}
	goto out;
oom:
	rc = -1;
out:
	free(U), free(S.sel), free(S.sc);
	return rc;
}

/* ---------------------------------------------------------------- beam search over pieces
 *
 * The greedy growth above needs every step accepted by the prediction, so it stops where the
 * target needs a selection whose smaller subsets are rejected (the pillow's bad edges are
 * touched only once enough sinks are chosen, the net coarsening turns positive only with
 * several pieces).  This search grows selections by their structure alone (chords_eval:
 * valid, which of the pillow's bad edges stay untouched, net and region coarsening), keeps
 * the best few per size, and lets the prediction judge only those that could be chosen:
 * every bad edge touched and a positive net.  Bounded: at most BEAM_EVALS structural checks
 * (fewer on a large pillow: each costs the pillow) and BEAM_PREDICT predictions. */

struct bcand {
	int32_t parent;  /* index into the previous beam, -1: the empty selection */
	int32_t add[2];  /* pieces added (add[1] = -1: one) */
	int pol;
	size_t left;     /* bad edges of the pillow the layout leaves untouched */
	int good;        /* net > 0 */
	long dist;       /* whole points from the target */
	double net, rc;
};

/* Tie-breaks shared by both orders: positive net, more net, then the selection's ids. */
static int bcand_rest(const struct bcand *a, const struct bcand *b)
{
	if (a->good != b->good)
		return a->good ? -1 : 1;
	if (fabs(a->net - b->net) > 1e-12)
		return a->net > b->net ? -1 : 1;
	if (a->parent != b->parent)
		return a->parent < b->parent ? -1 : 1;
	for (int i = 0; i < 2; i++)
		if (a->add[i] != b->add[i])
			return a->add[i] < b->add[i] ? -1 : 1;
	return a->pol - b->pol;
}

/* Half the beam: fewest bad edges left, then nearest the target (a selection that can be
 * accepted); the other half: nearest the target, then fewest left (one that can grow there
 * and pick up the bad edges on the way). */
static int bcand_cmp_left(const void *x, const void *y)
{
	const struct bcand *a = x, *b = y;
	if (a->left != b->left)
		return a->left < b->left ? -1 : 1;
	if (a->dist != b->dist)
		return a->dist < b->dist ? -1 : 1;
	return bcand_rest(a, b);
}

static int bcand_cmp_dist(const void *x, const void *y)
{
	const struct bcand *a = x, *b = y;
	if (a->dist != b->dist)
		return a->dist < b->dist ? -1 : 1;
	if (a->left != b->left)
		return a->left < b->left ? -1 : 1;
	return bcand_rest(a, b);
}

/* After a valid chords_eval of sel[0..k): the pillow's bad edges none of whose hexes the
 * layout removes (a selected chord hex, a sink hex, or a hex of a selected piece), the rule
 * of cs_predict.  inpiece: per region hex index scratch, zero on entry and on return. */
static size_t bad_left(const struct state *st, const struct chordset *cs, const int32_t *sel, size_t k,
                       uint8_t *inpiece)
{
	for (size_t q = 0; q < k; q++)
		for (size_t t = 0; t < cs->p[sel[q]].hexes.n; t++)
			inpiece[kfind(&st->rindex, cs->p[sel[q]].hexes.v[t])] = 1;
	size_t left = 0;
	for (size_t i = 0; i + 1 < cs->badoff.n; i++) {
		int any = 0;
		for (int32_t j = cs->badoff.v[i]; j < cs->badoff.v[i + 1] && !any; j++) {
			int32_t h = cs->badhex.v[j];
			if (st->pmask[h]) {
				int32_t lb = cs->lab[kfind(&st->pindex, h)];
				any = lb == -2 || (lb >= 0 && cs->col.v[lb] == 0);
			} else if (st->rmask[h]) {
				any = inpiece[kfind(&st->rindex, h)];
			}
		}
		left += !any;
	}
	for (size_t q = 0; q < k; q++)
		for (size_t t = 0; t < cs->p[sel[q]].hexes.n; t++)
			inpiece[kfind(&st->rindex, cs->p[sel[q]].hexes.v[t])] = 0;
	return left;
}

static int cmp_i32(const void *x, const void *y)
{
	int32_t a = *(const int32_t *)x, b = *(const int32_t *)y;
	return (a > b) - (a < b);
}

static int chord_beam(struct state *st, struct chordset *cs, const struct local *loc, const struct hex_predict_opts *po,
                      double ratio, struct hex_layout_report *r, struct candlist *cl)
{
	enum { BEAM_WIDTH = 6, BEAM_PREDICT = 48, BEAM_PREDICT_STEP = 3, BEAM_EVALS = 20000 };
	/* structural checks cost the pillow and the chords each: at most 4e7 of that work in all,
	 * so a large region's search stays within seconds (fewer checks, the same rules) */
	size_t max_evals = (size_t)4e7 / (st->ph.n + cs->chx.n + 1);
	if (max_evals > BEAM_EVALS)
		max_evals = BEAM_EVALS;
	if (max_evals < 64)
		max_evals = 64;
	struct csearch S = {st, cs, loc, po, ratio, r, cl, NULL, NULL, 0, 0};
	size_t nu = 0, W = BEAM_WIDTH, stride = cs->np + 3;
	int32_t *U = malloc((cs->np + 1) * sizeof *U);
	int32_t *beam = malloc(W * stride * sizeof *beam), *next = malloc(W * stride * sizeof *next);
	size_t bn[BEAM_WIDTH], nn[BEAM_WIDTH];
	int npol[BEAM_WIDTH];
	uint8_t *inpiece = calloc(st->rh.n + 1, 1);
	struct bcand *bc = NULL;
	size_t nbc = 0, capbc = 0, nbeam = 1, evals = 0, npred = 0;
	/* the selections predicted, to predict none twice: sorted pieces, then pol, -1 ends */
	struct ivec done = {0};
	int rc = 0;
	S.sel = malloc((cs->np + 3) * sizeof *S.sel);
	if (!U || !beam || !next || !inpiece || !S.sel)
		goto oom;
	if (chords_partners(st, cs))
		goto oom;
	for (size_t i = 0; i < cs->np; i++)
		if (cs->p[i].ok)
			U[nu++] = (int32_t)i;
	bn[0] = 0;
	for (size_t step = 0; step < nu && nbeam && evals < max_evals && npred < BEAM_PREDICT; step++) {
		nbc = 0;
		for (size_t b = 0; b < nbeam && evals < max_evals; b++) {
			const int32_t *cur = beam + b * stride;
			size_t n = bn[b];
			for (size_t i = 0; i < nu && evals < max_evals; i++) {
				int in = 0;
				for (size_t j = 0; j < n && !in; j++)
					in = cur[j] == U[i];
				if (in)
					continue;
				const struct piece *P = &cs->p[U[i]];
				for (size_t q = 0; q <= P->partners.n; q++) {
					int32_t add[2] = {U[i], q ? P->partners.v[q - 1] : -1};
					if (add[1] >= 0) {
						int dup = add[1] < add[0];
						for (size_t j = 0; j < n && !dup; j++)
							dup = cur[j] == add[1];
						if (dup)
							continue;
					}
					for (int pol = 0; pol < 2; pol++) {
						memcpy(S.sel, cur, n * sizeof *cur);
						size_t k = n;
						S.sel[k++] = add[0];
						if (add[1] >= 0)
							S.sel[k++] = add[1];
						struct hex_layout l;
						size_t rrem, mrem;
						const char *why;
						evals++;
						int v = chords_eval(st, cs, S.sel, k, pol, &l, &rrem, &mrem, &why);
						if (v < 0)
							goto oom;
						if (!v && DBG("LAYDBG4")) {
							fprintf(stderr, "  beam %zu:", step);
							for (size_t j = 0; j < k; j++) fprintf(stderr, " p%d", S.sel[j] + 1);
							fprintf(stderr, " pol %d: %s\n", pol, why);
						}
						if (!v)
							continue;
						hex_layout_free(&l);
						double r0 = (double)r->region_before;
						double rcv = 1.0 - ((double)r->region_now - (double)rrem) / r0;
						double net = ((double)r->mesh_before - ((double)r->mesh_now - (double)mrem)) / r0;
						if (DBG("LAYDBG5")) {
							fprintf(stderr, "  valid %zu:", step);
							for (size_t j = 0; j < k; j++) fprintf(stderr, " p%d", S.sel[j] + 1);
							fprintf(stderr, " pol %d: rrem %zu mrem %zu net %.3f\n", pol, rrem, mrem, net);
						}
						if (rcv > ratio + 0.25)
							continue; /* far past the target: no use growing it */
						if (nbc == capbc) {
							size_t cap = capbc ? 2 * capbc : 256;
							struct bcand *p = realloc(bc, cap * sizeof *p);
							if (!p)
								goto oom;
							bc = p, capbc = cap;
						}
						bc[nbc++] = (struct bcand){(int32_t)b, {add[0], add[1]}, pol,
						                           bad_left(st, cs, S.sel, k, inpiece), net > 0,
						                           lround(100.0 * fabs(rcv - ratio)), net, rcv};
					}
				}
			}
		}
		if (!nbc)
			break;
		qsort(bc, nbc, sizeof *bc, bcand_cmp_left);
		if (DBG("LAYDBG"))
			fprintf(stderr, "beam step %zu: %zu cands, best left %zu good %d dist %ld net %.3f rc %.3f (bad %zu)\n", step, nbc,
			        bc[0].left, bc[0].good, bc[0].dist, bc[0].net, bc[0].rc, cs->bad.n / 2);
		/* the next beam: the best distinct selections */
		size_t nnext = 0, npstep = 0;
		for (int half = 0; half < 2; half++) {
			if (half)
				qsort(bc, nbc, sizeof *bc, bcand_cmp_dist);
			for (size_t i = 0; i < nbc && nnext < (half ? W : W / 2); i++) {
				const struct bcand *x = &bc[i];
				int32_t *sel = next + nnext * stride;
				size_t n = bn[x->parent];
				memcpy(sel, beam + (size_t)x->parent * stride, n * sizeof *sel);
				sel[n++] = x->add[0];
				if (x->add[1] >= 0)
					sel[n++] = x->add[1];
				qsort(sel, n, sizeof *sel, cmp_i32);
				int dup = 0;
				for (size_t j = 0; j < nnext && !dup; j++)
					dup = nn[j] == n && npol[j] == x->pol && !memcmp(next + j * stride, sel, n * sizeof *sel);
				if (dup)
					continue;
				nn[nnext] = n, npol[nnext] = x->pol, nnext++;
				if (x->left || !x->good || npstep >= BEAM_PREDICT_STEP || npred >= BEAM_PREDICT)
					continue;
				/* predicted before (by this search)? */
				int seen = 0;
				for (size_t j = 0; j < done.n && !seen;) {
					size_t e = j;
					while (done.v[e] != -1)
						e++;
					seen = e - j == n + 1 && done.v[e - 1] == x->pol && !memcmp(done.v + j, sel, n * sizeof *sel);
					j = e + 1;
				}
				if (seen)
					continue;
				for (size_t j = 0; j < n; j++)
					if (ivec_push(&done, sel[j]))
						goto oom;
				if (ivec_push(&done, x->pol) || ivec_push(&done, -1))
					goto oom;
				memcpy(S.sel, sel, n * sizeof *sel);
				struct cscore cx = {{-1, -1}, x->pol, x->good, x->dist, x->net, x->rc, 0, 0};
				int acc;
				if ((rc = cs_predict(&S, n, &cx, &acc)))
					goto out;
				npred++, npstep++;
			}
		}
		int32_t *t = beam;
		beam = next, next = t;
		memcpy(bn, nn, sizeof bn);
		nbeam = nnext;
	}
	goto out;
oom:
	rc = -1;
out:
	free(U), free(beam), free(next), free(inpiece), free(bc), free(done.v), free(S.sel), free(S.sc);
	return rc;
}

/* ---------------------------------------------------------------- failing edges and repair
 *
 * A candidate the prediction rejects fails at a few edges.  Predicted again, they name what
 * blocks it (the refusal) and which of its pieces make them: a piece with a hex on a failing
 * edge's node (a region hex of the piece, or a hex of its chords).  The repair drops such a
 * piece or swaps it for one of its partners, in both colourings, and predicts the result;
 * bounded by REPAIR_PREDICT predictions. */

enum { FAIL_MAX = 8 };
struct failing {
	size_t n, total;            /* listed (at most FAIL_MAX), failing in all */
	int32_t node[2 * FAIL_MAX]; /* global ids */
	int faces[FAIL_MAX], hexes[FAIL_MAX], merged[FAIL_MAX], boundary[FAIL_MAX];
	int before[FAIL_MAX];       /* faces before (interior), hexes before (boundary); -1 new */
	double angle[FAIL_MAX];     /* boundary: the material dihedral angle (degrees) */
	size_t untouched;           /* edges the pillow left outside 3..5 that the layout keeps */
	int32_t keep[2];            /* the first of them, -1 none */
};

/* Which of the pillow's bad edges the selection sel[0..k) touches (cs->gone), after a valid
 * chords_eval of it (its labels and colours): a hex of the edge is removed (a selected chord
 * hex, a sink hex, or a hex of a selected piece).  The predictor judges those. */
static void mark_gone(const struct state *st, struct chordset *cs, const int32_t *sel, size_t k)
{
	for (size_t i = 0; i + 1 < cs->badoff.n; i++) {
		int any = 0;
		for (int32_t j = cs->badoff.v[i]; j < cs->badoff.v[i + 1] && !any; j++) {
			int32_t h = cs->badhex.v[j];
			if (st->pmask[h]) {
				int32_t lb = cs->lab[kfind(&st->pindex, h)];
				any = lb == -2 || (lb >= 0 && cs->col.v[lb] == 0);
			} else if (st->rmask[h]) {
				for (size_t q = 0; q < k && !any; q++)
					for (size_t t = 0; t < cs->p[sel[q]].hexes.n && !any; t++)
						any = cs->p[sel[q]].hexes.v[t] == h;
			}
		}
		cs->gone[i] = (uint8_t)any;
	}
}

static int layout_failing(struct state *st, const struct chordset *cs, const struct local *L,
                          const struct hex_predict_opts *po, const struct hex_layout *gl, struct failing *f);

/* The failing edges of chord selection sel[0..k) with polarity pol: *found = 1 and f filled,
 * 0 when the selection is not valid.  Returns 0, -1 out of memory, else a hex status (err). */
static int chord_failing(struct state *st, struct chordset *cs, const struct local *L, const struct hex_predict_opts *po,
                         const int32_t *sel, size_t k, int pol, struct failing *f, int *found)
{
	struct hex_layout gl;
	size_t rrem, mrem;
	const char *why;
	memset(f, 0, sizeof *f);
	f->keep[0] = f->keep[1] = -1;
	*found = 0;
	int v = chords_eval(st, cs, sel, k, pol, &gl, &rrem, &mrem, &why);
	if (v <= 0)
		return v;
	mark_gone(st, cs, sel, k);
	int rc = layout_failing(st, cs, L, po, &gl, f);
	hex_layout_free(&gl);
	*found = !rc;
	return rc;
}

/* The failing edges of layout gl (global ids); with cs, also the pillow's bad edges it keeps
 * (cs->gone set for it).  0, -1 out of memory, else a hex status. */
static int layout_failing(struct state *st, const struct chordset *cs, const struct local *L,
                          const struct hex_predict_opts *po, const struct hex_layout *gl, struct failing *f)
{
	memset(f, 0, sizeof *f);
	f->keep[0] = f->keep[1] = -1;
	struct hex_layout l = *gl;
	int32_t *c = malloc((4 * l.ncollapse + 1) * sizeof *c), *e = malloc((2 * l.nextract + 1) * sizeof *e);
	int32_t *back = malloc((L->m->nnodes + 1) * sizeof *back); /* local node -> global */
	struct hex_prediction p;
	memset(&p, 0, sizeof p);
	int rc = -1;
	if (!c || !e || !back)
		goto out;
	for (size_t i = 0; i < L->node.cap; i++)
		if (L->node.key[i] != UINT64_MAX)
			back[L->node.val[i]] = (int32_t)L->node.key[i];
	for (size_t i = 0; i < 4 * l.ncollapse; i++)
		c[i] = kfind(&L->node, gl->collapse[i]);
	for (size_t i = 0; i < 2 * l.nextract; i++)
		e[i] = kfind(&L->node, gl->extract[i]);
	l.collapse = c, l.extract = e;
	if ((rc = local_prediction(L, &l, po, &p, st->err)))
		goto out;
	for (size_t i = 0; i < p.nedges; i++) {
		const struct hex_pred_edge *x = &p.edges[i];
		if (!x->bad)
			continue;
		if (f->n < FAIL_MAX) {
			f->node[2 * f->n] = back[x->a], f->node[2 * f->n + 1] = back[x->b];
			f->faces[f->n] = x->faces, f->before[f->n] = x->boundary ? x->before_hexes : x->before_faces;
			f->merged[f->n] = x->merged, f->boundary[f->n] = x->boundary;
			f->hexes[f->n] = x->hexes, f->angle[f->n] = x->angle;
			f->n++;
		}
		f->total++;
	}
	/* an edge the pillow left outside 3..5 stays unless touched or changed (local_predict_must) */
	for (size_t i = 0; cs && i < cs->bad.n / 2; i++) {
		if (cs->gone[i])
			continue;
		int32_t a = kfind(&L->node, cs->bad.v[2 * i]), b = kfind(&L->node, cs->bad.v[2 * i + 1]);
		int listed = 0;
		for (size_t j = 0; j < p.nedges && !listed; j++)
			listed = (p.edges[j].a == a && p.edges[j].b == b) || (p.edges[j].a == b && p.edges[j].b == a);
		if (listed)
			continue;
		if (!f->untouched++)
			f->keep[0] = cs->bad.v[2 * i], f->keep[1] = cs->bad.v[2 * i + 1];
		f->total++;
	}
	rc = 0;
out:
	hex_prediction_free(&p);
	free(c), free(e), free(back);
	return rc;
}

/* One line naming the failing edges (at most 3), the valence predicted and what they were:
 * on a singular curve (valence 3 or 5 before), a regular edge, or edges merged into one. */
static void describe_failing(const struct state *st, const struct failing *f, char *buf, size_t len)
{
	size_t k = 0;
	buf[0] = 0;
	for (size_t i = 0; i < f->n && i < 3 && k + 1 < len; i++) {
		char was[96];
		if (f->merged[i])
			snprintf(was, sizeof was, "edges merged into one");
		else if (f->before[i] >= 0 && !f->boundary[i] && f->before[i] != 4)
			snprintf(was, sizeof was, "on a singular curve of valence %d", f->before[i]);
		else if (f->before[i] >= 0)
			snprintf(was, sizeof was, "%d %s before", f->before[i], f->boundary[i] ? "hexes" : "faces");
		else
			snprintf(was, sizeof was, "a new edge");
		int w;
		if (f->boundary[i]) /* judged by the angle per hex, not by a valence */
			w = snprintf(buf + k, len - k, "%sboundary edge %ld-%ld: %d hexes over %.0f degrees (%s)", i ? ", " : "",
			             (long)f->node[2 * i] + 1, (long)f->node[2 * i + 1] + 1, f->hexes[i], f->angle[i], was);
		else
			w = snprintf(buf + k, len - k, "%sinterior edge %ld-%ld: valence %d (%s)", i ? ", " : "",
			             (long)f->node[2 * i] + 1, (long)f->node[2 * i + 1] + 1, f->faces[i], was);
		if (w < 0)
			return;
		k += (size_t)w < len - k ? (size_t)w : len - k - 1;
	}
	if (f->untouched && k + 1 < len) {
		int bnd, v = hex_edge_valence(&st->a, f->keep[0], f->keep[1], NULL, &bnd);
		int w = snprintf(buf + k, len - k, "%s%zu edge%s the pillow left outside 3..5 and the layout keeps (nodes %ld-%ld, valence %d)",
		                 k ? "; " : "", f->untouched, f->untouched == 1 ? "" : "s", (long)f->keep[0] + 1,
		                 (long)f->keep[1] + 1, v);
		if (w > 0)
			k += (size_t)w < len - k ? (size_t)w : len - k - 1;
	}
	if (f->total > 3 + (f->untouched ? f->untouched : 0) && k + 1 < len && f->n > 3)
		snprintf(buf + k, len - k, " and %zu more", f->total - 3 - f->untouched);
}

#ifdef LAYOUT_DEBUG
static void dbg_failing(struct csearch *S, size_t k, int pol)
{
	struct failing f;
	int found;
	int32_t *sel = malloc((k + 1) * sizeof *sel);
	memcpy(sel, S->sel, k * sizeof *sel);
	if (!chord_failing(S->st, S->cs, S->loc, S->po, sel, k, pol, &f, &found) && found) {
		char d[448];
		describe_failing(S->st, &f, d, sizeof d);
		fprintf(stderr, "   fail:");
		for (size_t i = 0; i < k; i++)
			fprintf(stderr, " p%d", sel[i] + 1);
		fprintf(stderr, " pol %d: %s\n", pol, d);
	}
	free(sel);
}
#endif

/* Whether hex h has a node of a failing edge. */
static int hex_on_failing(const struct state *st, int32_t h, const struct failing *f)
{
	for (int v = 0; v < 8; v++)
		for (size_t i = 0; i < 2 * f->n; i++)
			if (st->m->hex[8 * (size_t)h + v] == f->node[i])
				return 1;
	return 0;
}

/* Whether piece P is beside a failing edge: a node of one on a region hex of P, on a hex of
 * its chords or on their side neighbours (where a merge renames a node, its image is the node
 * of the collapse quad on the side it collapses to). */
static int piece_on_failing(const struct state *st, const struct chordset *cs, const struct piece *P,
                            const struct failing *f)
{
	for (size_t t = 0; t < P->hexes.n; t++)
		if (hex_on_failing(st, P->hexes.v[t], f))
			return 1;
	for (size_t j = 0; j < P->chords.n; j++) {
		const struct chord *C = &cs->c[P->chords.v[j]];
		for (size_t t = 0; t < C->n; t++) {
			int32_t x[3] = {cs->chx.v[C->off + t], cs->sa.v[C->off + t], cs->sb.v[C->off + t]};
			for (int i = 0; i < 3; i++)
				if (x[i] >= 0 && hex_on_failing(st, st->ph.v[x[i]], f))
					return 1;
		}
	}
	return 0;
}

/* The pieces of sel[0..k) beside a failing edge: resp[] (at most k). */
static size_t blamed_pieces(const struct state *st, const struct chordset *cs, const int32_t *sel, size_t k,
                            const struct failing *f, int32_t *resp)
{
	size_t nr = 0;
	for (size_t q = 0; q < k; q++)
		if (piece_on_failing(st, cs, &cs->p[sel[q]], f))
			resp[nr++] = sel[q];
	return nr;
}

/* Whether selection sel[0..k) + add with polarity pol was tried (done: sorted selections, then
 * the polarity and -1); records it when not.  -1 out of memory. */
static int repair_seen(struct ivec *done, const int32_t *sel, size_t k, int32_t add, int pol, int32_t *tmp)
{
	size_t n = 0;
	for (size_t i = 0; i < k; i++)
		tmp[n++] = sel[i];
	if (add >= 0)
		tmp[n++] = add;
	qsort(tmp, n, sizeof *tmp, cmp_i32);
	for (size_t j = 0; j < done->n;) {
		size_t e = j;
		while (done->v[e] != -1)
			e++;
		if (e - j == n + 1 && done->v[e - 1] == pol && !memcmp(done->v + j, tmp, n * sizeof *tmp))
			return 1;
		j = e + 1;
	}
	for (size_t i = 0; i < n; i++)
		if (ivec_push(done, tmp[i]))
			return -1;
	return ivec_push(done, pol) || ivec_push(done, -1) ? -1 : 0;
}

static int chord_repair(struct state *st, struct chordset *cs, const struct local *loc, const struct hex_predict_opts *po,
                        double ratio, struct hex_layout_report *r, struct candlist *cl)
{
	enum { REPAIR_SEEDS = 4, REPAIR_PREDICT = 32, REPAIR_ROUNDS = 3 };
	struct csearch S = {st, cs, loc, po, ratio, r, cl, NULL, NULL, 0, 0};
	int32_t *sel = malloc((cs->np + 3) * sizeof *sel), *resp = malloc((cs->np + 3) * sizeof *resp);
	int32_t *tmp = malloc((cs->np + 3) * sizeof *tmp);
	struct ivec done = {0};
	S.sel = malloc((cs->np + 3) * sizeof *S.sel);
	size_t npred = 0, tried_from = 0;
	int rc = 0;
	if (!sel || !resp || !tmp || !S.sel)
		goto oom;
	for (int round = 0; round < REPAIR_ROUNDS && npred < REPAIR_PREDICT; round++) {
		/* the seeds: the rejected net-positive chord candidates made since the last round,
		 * fewest failing edges first (the earlier one at a tie) */
		size_t seeds[REPAIR_SEEDS], ns = 0, n0 = cl->n;
		for (size_t i = tried_from; i < n0; i++) {
			const struct cand *c = &cl->c[i];
			if (c->family >= 0 || !c->predicted || c->pred.accepted || !(c->net > 0))
				continue;
			size_t at = ns;
			while (at > 0 && cl->c[seeds[at - 1]].pred.rejected_edges > c->pred.rejected_edges)
				at--;
			if (at >= REPAIR_SEEDS)
				continue;
			if (ns < REPAIR_SEEDS)
				ns++;
			for (size_t j = ns - 1; j > at; j--)
				seeds[j] = seeds[j - 1];
			seeds[at] = i;
		}
		tried_from = n0;
		if (!ns)
			break;
		for (size_t s = 0; s < ns && npred < REPAIR_PREDICT; s++) {
			const struct cand *c = &cl->c[seeds[s]];
			size_t k = (size_t)c->ngroups;
			int pol = c->ngroups ? c->g[0].type : 0;
			for (size_t i = 0; i < k; i++)
				sel[i] = c->g[i].lo;
			struct failing f;
			int found;
			if ((rc = chord_failing(st, cs, loc, po, sel, k, pol, &f, &found)))
				goto out;
			if (!found)
				continue;
			size_t nr = blamed_pieces(st, cs, sel, k, &f, resp);
			if (DBG("LAYDBG"))
				fprintf(stderr, "repair: cand %zu (%zu pieces, %zu fail): %zu blamed\n", seeds[s], k, f.total, nr);
			for (size_t b = 0; b < nr && npred < REPAIR_PREDICT; b++) {
				/* drop it, or swap it for a partner not selected yet */
				const struct piece *P = &cs->p[resp[b]];
				for (size_t q = 0; q <= P->partners.n && npred < REPAIR_PREDICT; q++) {
					int32_t with = q ? P->partners.v[q - 1] : -1;
					size_t n = 0;
					int dup = 0;
					for (size_t i = 0; i < k; i++) {
						dup |= sel[i] == with;
						if (sel[i] != resp[b])
							S.sel[n++] = sel[i];
					}
					if (dup || (!n && with < 0))
						continue;
					const int32_t add[2] = {with, -1};
					for (int pp = 0; pp < 2 && npred < REPAIR_PREDICT; pp++) {
						struct cscore x;
						int sv = cs_score(&S, n, add, pp, &x);
						if (sv < 0)
							goto oom;
						if (!sv || !x.good)
							continue;
						int seen = repair_seen(&done, S.sel, n, with, pp, tmp);
						if (seen < 0)
							goto oom;
						if (seen)
							continue;
						int acc;
						if ((rc = cs_predict(&S, n, &x, &acc)))
							goto out;
						npred++;
					}
				}
			}
			/* or add an unselected piece beside a failing edge (its collapse may be what the
			 * edge needs: a sink or a piece taking the edge's hexes away) */
			for (size_t u = 0; u < cs->np && npred < REPAIR_PREDICT; u++) {
				int in = !cs->p[u].ok;
				for (size_t i = 0; i < k && !in; i++)
					in = sel[i] == (int32_t)u;
				if (in || !piece_on_failing(st, cs, &cs->p[u], &f))
					continue;
				memcpy(S.sel, sel, k * sizeof *sel);
				const int32_t add[2] = {(int32_t)u, -1};
				for (int pp = 0; pp < 2 && npred < REPAIR_PREDICT; pp++) {
					struct cscore x;
					int sv = cs_score(&S, k, add, pp, &x);
					if (sv < 0)
						goto oom;
					if (!sv || !x.good)
						continue;
					int seen = repair_seen(&done, S.sel, k, (int32_t)u, pp, tmp);
					if (seen < 0)
						goto oom;
					if (seen)
						continue;
					int acc;
					if ((rc = cs_predict(&S, k, &x, &acc)))
						goto out;
					npred++;
				}
			}
		}
	}
	goto out;
oom:
	rc = -1;
out:
	free(sel), free(resp), free(tmp), free(done.v), free(S.sel), free(S.sc);
	return rc;
}

/* ---------------------------------------------------------------- components left whole
 *
 * Where singular curves inside the region split it into base-complex components, say which
 * one the layout leaves whole and why.  The components are the region's own: separatrices are
 * traced (through regular edges, to the opposite face, as hex_singularity does) only from the
 * singular edges inside R (all their hexes region hexes), so the staircase of R's boundary
 * and the singular edges the pillow makes there do not shatter it; cost: the region.  The
 * note names the largest component left whole (at least 4 hexes and a twentieth of R), a
 * singular edge along it, and what the chord search found there: no usable sheet piece (the
 * first one's reason, by hex), or usable pieces that do not fit the chosen layout
 * (chords_eval's reason) or that no accepted layout holds. */

/* The two local faces of hex hn holding nodes u and v (an edge). */
static void edge_faces(const int32_t *hn, int32_t u, int32_t v, int f[2])
{
	int k = 0;
	f[0] = f[1] = -1;
	for (int g = 0; g < 6 && k < 2; g++) {
		int in = 0;
		for (int j = 0; j < 4; j++)
			in += hn[hex_face_nodes[g][j]] == u || hn[hex_face_nodes[g][j]] == v;
		if (in == 2)
			f[k++] = g;
	}
}

/* An edge inside R: every hex around it a region hex, none on the boundary.  Its valence. */
static int inner_valence(const struct state *st, int32_t u, int32_t v)
{
	int32_t hs[64];
	int bnd, k = hex_adj_edge_hexes(&st->a, u, v, hs, 64);
	int faces = hex_edge_valence(&st->a, u, v, NULL, &bnd);
	if (bnd || k > 64 || faces != k)
		return -1;
	for (int i = 0; i < k; i++)
		if (!st->rmask[hs[i]])
			return -1;
	return k;
}

/* Trace the separatrix from face f of region hex x (index xi) away from its edge (u, v). */
static void trace_separatrix(const struct state *st, int32_t x, int f, int32_t u, int32_t v, uint8_t *blocked)
{
	const struct hex_mesh *m = st->m;
	for (size_t step = 0; step <= 6 * st->rh.n; step++) {
		const int32_t *hn = m->hex + 8 * (size_t)x;
		int32_t xi = kfind(&st->rindex, x);
		if (blocked[6 * (size_t)xi + f])
			return;
		blocked[6 * (size_t)xi + f] = 1;
		int32_t y = hex_adj_neighbor(&st->a, x, f);
		int32_t q[4];
		for (int j = 0; j < 4; j++)
			q[j] = hn[hex_face_nodes[f][j]];
		if (y < 0 || !st->rmask[y])
			return;
		int fy = hex_local_face(m->hex + 8 * (size_t)y, q);
		blocked[6 * (size_t)kfind(&st->rindex, y) + fy] = 1;
		/* the opposite edge of the quad */
		int iu = -1;
		for (int j = 0; j < 4; j++)
			if (q[j] == u && (q[(j + 1) % 4] == v || q[(j + 3) % 4] == v))
				iu = j;
		if (iu < 0)
			return;
		int iv = q[(iu + 1) % 4] == v ? (iu + 1) % 4 : (iu + 3) % 4;
		/* iu, iv adjacent: across the quad from them are r (from u) and p (from v) */
		int32_t p = q[(iv + 2) % 4], r = q[(iu + 2) % 4];
		if (inner_valence(st, p, r) != 4)
			return; /* a singular edge or R's boundary: the separatrix ends */
		/* around (p, r): x | y is one face; the face sharing no hex with it is the next */
		int fx[2];
		edge_faces(hn, p, r, fx);
		int gx = fx[0] == f ? fx[1] : fx[0];
		int32_t d = hex_adj_neighbor(&st->a, x, gx); /* the hex beyond x around the edge */
		if (d < 0 || !st->rmask[d])
			return;
		const int32_t *dn = m->hex + 8 * (size_t)d;
		int32_t qx[4];
		for (int j = 0; j < 4; j++)
			qx[j] = hn[hex_face_nodes[gx][j]];
		int fd[2], gd = hex_local_face(dn, qx);
		edge_faces(dn, p, r, fd);
		int next = fd[0] == gd ? fd[1] : fd[0];
		x = d, f = next, u = p, v = r;
	}
}

static int component_note(struct state *st, struct chordset *cs, const struct cand *c, struct hex_layout_report *r)
{
	const struct hex_mesh *m = st->m;
	size_t nr = st->rh.n;
	int rc = -1, added;
	struct hexi_kmap seen = {0};
	r->note[0] = 0, r->ncomponents = r->ncomponents_left = 0;
	uint8_t *blocked = calloc(6 * nr + 1, 1), *gone = calloc(nr + 1, 1);
	int32_t *ci = malloc((nr + 1) * sizeof *ci), *queue = malloc((nr + 1) * sizeof *queue);
	size_t *cnt = calloc(nr + 1, sizeof *cnt), *rem = calloc(nr + 1, sizeof *rem);
	int32_t *sing = malloc((3 * nr + 3) * sizeof *sing); /* per component: a singular edge and its valence */
	if (!blocked || !gone || !ci || !queue || !cnt || !rem || !sing)
		goto out;
	size_t nsing = 0;
	for (size_t i = 0; i < nr; i++) {
		const int32_t *hn = m->hex + 8 * (size_t)st->rh.v[i];
		for (int e = 0; e < 12; e++) {
			int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
			if (!kput(&seen, ekey(u, v), 0, &added))
				goto out;
			if (!added)
				continue;
			int val = inner_valence(st, u, v);
			if (val < 0 || val == 4)
				continue;
			nsing++;
			int32_t hs[64];
			int k = hex_adj_edge_hexes(&st->a, u, v, hs, 64);
			for (int j = 0; j < k && j < 64; j++) {
				int fs[2];
				edge_faces(m->hex + 8 * (size_t)hs[j], u, v, fs);
				for (int t = 0; t < 2; t++)
					if (fs[t] >= 0)
						trace_separatrix(st, hs[j], fs[t], u, v, blocked);
			}
		}
	}
	/* components: region hexes joined across faces off the separatrices */
	size_t nc = 0;
	for (size_t i = 0; i < nr; i++)
		ci[i] = -1;
	for (size_t i0 = 0; i0 < nr; i0++) {
		if (ci[i0] >= 0)
			continue;
		size_t qn = 0;
		ci[i0] = (int32_t)nc, queue[qn++] = (int32_t)i0;
		for (size_t qi = 0; qi < qn; qi++) {
			int32_t xi = queue[qi], x = st->rh.v[xi];
			cnt[nc]++;
			for (int f = 0; f < 6; f++) {
				int32_t y = hex_adj_neighbor(&st->a, x, f);
				if (blocked[6 * (size_t)xi + f] || y < 0 || !st->rmask[y])
					continue;
				int32_t yi = kfind(&st->rindex, y);
				if (ci[yi] < 0)
					ci[yi] = (int32_t)nc, queue[qn++] = yi;
			}
		}
		nc++;
	}
	r->ncomponents = nc;
	if (nc < 2 || !nsing) {
		rc = 0;
		goto out;
	}
	/* the region hexes the chosen layout removes */
	for (int g = 0; c && g < c->ngroups; g++) {
		if (c->family < 0) {
			const struct piece *P = &cs->p[c->g[g].lo];
			for (size_t t = 0; t < P->hexes.n; t++)
				gone[kfind(&st->rindex, P->hexes.v[t])] = 1;
			continue;
		}
		const struct lfamily *F = &st->fam[c->family];
		for (int k = 0; k < (c->g[g].type == G_PAIR ? 2 : 1); k++) {
			const struct lsheet *L = &st->sh[F->sheet.v[k ? c->g[g].hi : c->g[g].lo]];
			for (size_t t = 0; t < L->local.n; t++)
				if (st->rmask[L->local.v[t]])
					gone[kfind(&st->rindex, L->local.v[t])] = 1;
		}
	}
	for (size_t i = 0; i < nr; i++)
		rem[ci[i]] += gone[i];
	size_t floor = nr / 20 > 4 ? nr / 20 : 4;
	int32_t worst = -1;
	for (size_t k = 0; k < nc; k++)
		if (!rem[k] && cnt[k] >= floor) {
			r->ncomponents_left++;
			if (worst < 0 || cnt[k] > cnt[(size_t)worst])
				worst = (int32_t)k;
		}
	if (worst < 0) {
		rc = 0;
		goto out;
	}
	/* a singular edge inside R on one of its hexes, and its first hex */
	int32_t eu = -1, ev = -1, eval = 0, firsthex = -1;
	for (size_t i = 0; i < nr; i++) {
		if (ci[i] != worst)
			continue;
		if (firsthex < 0)
			firsthex = st->rh.v[i];
		const int32_t *hn = m->hex + 8 * (size_t)st->rh.v[i];
		for (int e = 0; e < 12 && eu < 0; e++) {
			int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
			int val = inner_valence(st, u, v);
			if (val >= 0 && val != 4)
				eu = u < v ? u : v, ev = u < v ? v : u, eval = val;
		}
	}
	char where[120] = "";
	if (eu >= 0)
		snprintf(where, sizeof where, ", beside the valence-%d singular edge %ld-%ld", (int)eval, (long)eu + 1,
		         (long)ev + 1);
	/* what the chord search found there */
	char why[240] = "";
	size_t nthrough = 0, nusable = 0;
	const struct piece *bad = NULL, *usable = NULL;
	for (size_t p = 0; cs && p < cs->np; p++) {
		const struct piece *P = &cs->p[p];
		int in = 0;
		for (size_t t = 0; t < P->hexes.n && !in; t++)
			in = ci[kfind(&st->rindex, P->hexes.v[t])] == worst;
		if (!in)
			continue;
		nthrough++;
		if (P->ok) {
			nusable++;
			if (!usable)
				usable = P;
		} else if (!bad) {
			bad = P;
		}
	}
	if (cs && cs->np && !nthrough) {
		snprintf(why, sizeof why, "no sheet piece bounded by the pillow's chords reaches it");
	} else if (nthrough && !nusable) {
		snprintf(why, sizeof why, "none of its %zu sheet pieces is usable (the piece through hex %ld %s)", nthrough,
		         (long)bad->hexes.v[0] + 1, bad->why);
	} else if (nusable && c && c->family < 0) {
		/* does one of its usable pieces (the first 64) fit the chosen layout, in either
		 * colouring?  Else the first one's reason, by a hex of it in the component. */
		int32_t *sel = malloc(((size_t)c->ngroups + 2) * sizeof *sel);
		if (!sel)
			goto out;
		for (int g = 0; g < c->ngroups; g++)
			sel[g] = c->g[g].lo;
		const char *w0 = NULL;
		int fits = 0;
		size_t tried = 0;
		for (size_t p = 0; p < cs->np && !fits && tried < 64; p++) {
			const struct piece *P = &cs->p[p];
			int in = 0, chosen = 0;
			for (size_t t = 0; t < P->hexes.n && !in; t++)
				in = ci[kfind(&st->rindex, P->hexes.v[t])] == worst;
			for (int g = 0; g < c->ngroups; g++)
				chosen |= c->g[g].lo == (int32_t)p;
			if (!in || !P->ok || chosen)
				continue;
			tried++;
			sel[c->ngroups] = (int32_t)p;
			for (int pol = 0; pol < 2 && !fits; pol++) {
				struct hex_layout l;
				size_t rr, mr;
				const char *w = NULL;
				int v = chords_eval(st, cs, sel, (size_t)c->ngroups + 1, pol, &l, &rr, &mr, &w);
				if (v < 0) {
					free(sel);
					goto out;
				}
				if (v == 1)
					hex_layout_free(&l), fits = 1;
				else if (!w0)
					w0 = w, usable = P;
			}
		}
		free(sel);
		int32_t hx = -1;
		for (size_t t = 0; t < usable->hexes.n && hx < 0; t++)
			if (ci[kfind(&st->rindex, usable->hexes.v[t])] == worst)
				hx = usable->hexes.v[t];
		if (!fits)
			snprintf(why, sizeof why, "%zu of its %zu sheet pieces are usable, but with the chosen layout %s (the piece through hex %ld)",
			         nusable, nthrough, w0 ? w0 : "the layout is not valid", (long)hx + 1);
		else
			snprintf(why, sizeof why, "%zu of its %zu sheet pieces are usable and one fits the chosen layout, which is nearer the target without it",
			         nusable, nthrough);
	} else if (nusable) {
		snprintf(why, sizeof why, "%zu of its %zu sheet pieces are usable, but no layout holding one is accepted",
		         nusable, nthrough);
	} else if (c && c->family >= 0) {
		snprintf(why, sizeof why, "no selected sheet of the chosen family crosses it");
	}
	snprintf(r->note, sizeof r->note, "%zu of the region's %zu base-complex components %s whole; the largest, %zu hexes from hex %ld%s: %s",
	         r->ncomponents_left, nc, r->ncomponents_left > 1 ? "are left" : "is left", cnt[worst], (long)firsthex + 1,
	         where, why[0] ? why : "no layout reaches it");
	rc = 0;
out:
	hexi_kmap_free(&seen);
	free(blocked), free(gone), free(ci), free(queue), free(cnt), free(rem), free(sing);
	return rc;
}

/* ---------------------------------------------------------------- look-ahead pruning */

/* Whether carrying out and smoothing candidate pick (the look-ahead's next) can change what
 * hex_layout_find returns: the chosen layout and its report, or the refusal.  The look-ahead
 * only ranks candidates that tie on every criterion above it (cand_cmp), so a candidate the
 * prediction and the counts have already ranked out is not smoothed:
 *  - in Woodbury mode the greedy layout is carried out unless an accepted net-positive chord
 *    layout exists (then the mode becomes --all's);
 *  - when an accepted net-positive candidate exists, one that is not net-positive cannot be
 *    chosen, and without a quality floor neither can one further from the target or of the
 *    other kind (family, chord) than the best of them;
 *  - when none exists the search refuses ("region too small"): nothing is carried out, and
 *    the refusal names the best candidate by the criteria above the look-ahead. */
static int lookahead_matters(const struct candlist *cl, const struct cand *pick, const struct hex_layout_opts *o,
                             int woodbury_mode)
{
	const struct cand *top = NULL; /* the best accepted net-positive one, ignoring the look-ahead */
	for (size_t i = 0; i < cl->n; i++) {
		const struct cand *c = &cl->c[i];
		if (!c->valid || !c->predicted || !c->pred.accepted || !(c->net > 0) || (woodbury_mode && c->family >= 0))
			continue;
		if (!top || lround(100.0 * fabs(c->rc - o->ratio)) < lround(100.0 * fabs(top->rc - o->ratio)) ||
		    (lround(100.0 * fabs(c->rc - o->ratio)) == lround(100.0 * fabs(top->rc - o->ratio)) &&
		     top->family < 0 && c->family >= 0))
			top = c;
	}
	if (woodbury_mode && !top)
		return 0;
	if (top) {
		if (!(pick->net > 0))
			return 0;
		if (o->min_quality > 0)
			return 1;
		return lround(100.0 * fabs(pick->rc - o->ratio)) == lround(100.0 * fabs(top->rc - o->ratio)) &&
		       (pick->family < 0) == (top->family < 0);
	}
	/* None: the search refuses ("region too small") and carries nothing out; the refusal
	 * names the best candidate ranked without the look-ahead. */
	return 0;
}

/* ---------------------------------------------------------------- entry point */


void hex_layout_defaults(struct hex_layout_opts *o)
{
	memset(o, 0, sizeof *o);
	o->region_name = "region";
	o->pillow_name = "pillow";
	o->ratio = 0.5;
	o->mode = HEX_LAYOUT_ALL;
	o->family = -1;
	o->predict = 1;
	o->lookahead = 2;
	o->smooth_layers = 1;
}

struct fctx {
	const struct hex_mesh *m;
	const int32_t *hexes;
	double *f;
};

static void fshape_chunk(void *ctx, size_t b, size_t e, size_t chunk)
{
	(void)chunk;
	struct fctx *x = ctx;
	for (size_t i = b; i < e; i++) {
		double p[24];
		struct hex_metrics mt;
		hex_corners(x->m, x->hexes[i], p);
		hex_metrics_compute(p, 0, &mt);
		x->f[i] = mt.knupp_shape;
	}
}

static void state_free(struct state *st)
{
	hex_adj_free(&st->a);
	free(st->rmask);
	free(st->pmask);
	free(st->nr);
	free(st->np);
	free(st->mark);
	free(st->rh.v);
	hexi_kmap_free(&st->rindex);
	hexi_kmap_free(&st->colpos);
	hexi_kmap_free(&st->pindex);
	free(st->pnb);
	free(st->pcol);
	free(st->ph.v);
	free(st->rsheet);
	for (size_t i = 0; i < st->nsheets; i++) {
		free(st->sh[i].local.v);
		free(st->sh[i].cols.v);
		free(st->sh[i].toward[0].v);
		free(st->sh[i].toward[1].v);
	}
	free(st->sh);
	for (size_t i = 0; i < st->nfam; i++)
		free(st->fam[i].sheet.v);
	free(st->fam);
}

int hex_layout_find(const struct hex_mesh *m, const struct hex_layout_opts *o, struct hex_layout *l,
                    struct hex_layout_report *r, struct hex_err *err)
{
	memset(l, 0, sizeof *l);
	memset(r, 0, sizeof *r);
	r->family = -1;
	r->target = o->ratio;
	r->simulated_min_sj = -2;
	if (!(o->ratio > 0 && o->ratio < 1))
		return hex_err_set(err, HEX_EARG, "ratio %g: want 0 < ratio < 1", o->ratio);
	init_face_perp();
	struct state st;
	memset(&st, 0, sizeof st);
	st.m = m, st.err = err;
	struct candlist cl = {0};
	struct local loc = {0};
	struct comps cc = {0};
	struct chordset chs = {0};
	double *fsh = NULL;
	int rc = HEX_OK;
	const struct hex_section *cs = hex_mesh_find(m, HEX_SEC_COARSENING, NULL);
	if (!cs || cs->type != HEX_I32 || cs->ncomp != 2 || cs->count < 1)
		return hex_err_hint(err, HEX_EDATA, HEX_HINT_PILLOW_FIRST, "no coarsening section (i32x2): the region is not pillowed");
	if (cs->i32[0] <= 0 || cs->i32[1] <= 0)
		return hex_err_set(err, HEX_EDATA, "coarsening section: counts %ld,%ld must be positive",
		                   (long)cs->i32[0], (long)cs->i32[1]);
	r->region_before = (size_t)cs->i32[0], r->mesh_before = (size_t)cs->i32[1];
	if (!(st.rmask = hex_mesh_set_mask(m, o->region_name, err)) ||
	    !(st.pmask = hex_mesh_set_mask(m, o->pillow_name, err))) {
		rc = err->status;
		goto out;
	}
	if ((rc = hex_adj_build(&st.a, m, err)))
		goto out;
	st.nr = calloc(m->nnodes + 1, 1);
	st.np = calloc(m->nnodes + 1, 1);
	st.mark = calloc(m->nnodes + 1, 1);
	if (!st.nr || !st.np || !st.mark)
		goto oom;
	for (size_t h = 0; h < m->nhexes; h++) {
		if (st.rmask[h] && st.pmask[h]) {
			rc = hex_err_set(err, HEX_EDATA, "hex %zu is in both sets %s and %s", h + 1, o->region_name,
			                 o->pillow_name);
			goto out;
		}
		if (st.rmask[h]) {
			int added;
			if (!kput(&st.rindex, (int64_t)h, (int32_t)st.rh.n, &added) || ivec_push(&st.rh, (int32_t)h))
				goto oom;
			for (int k = 0; k < 8; k++)
				st.nr[m->hex[8 * h + k]] = 1;
		}
		if (st.pmask[h]) {
			int added;
			if (!kput(&st.pindex, (int64_t)h, (int32_t)st.ph.n, &added) || ivec_push(&st.ph, (int32_t)h))
				goto oom;
			r->pillow_now++;
			for (int k = 0; k < 8; k++)
				st.np[m->hex[8 * h + k]] = 1;
		}
	}
	r->region_now = st.rh.n, r->mesh_now = m->nhexes;
	if (!st.rh.n) {
		rc = hex_err_set(err, HEX_EDATA, "set %s is empty", o->region_name);
		goto out;
	}
	if (!r->pillow_now) {
		rc = hex_err_hint(err, HEX_EDATA, HEX_HINT_PILLOW_FIRST, "set %s is empty: the region is not pillowed", o->pillow_name);
		goto out;
	}
	/* Initial valences of the region: outside 3..5 means the predictor does not apply. */
	{ /* region-local: each edge of a region hex once */
		struct hexi_kmap seen = {0};
		for (size_t i = 0; i < st.rh.n; i++) {
			const int32_t *hn = m->hex + 8 * (size_t)st.rh.v[i];
			for (int e = 0; e < 12; e++) {
				int32_t u = hn[hex_edge_nodes[e][0]], w = hn[hex_edge_nodes[e][1]];
				int added;
				if (!kput(&seen, ekey(u, w), 0, &added)) {
					hexi_kmap_free(&seen);
					goto oom;
				}
				if (!added)
					continue;
				int bnd, faces = hex_edge_valence(&st.a, u, w, NULL, &bnd);
				r->initial_bad += !bnd && (faces < 3 || faces > 5);
			}
		}
		hexi_kmap_free(&seen);
	}
	r->mode = o->mode;
	if (o->mode == HEX_LAYOUT_ALL && r->initial_bad)
		r->mode = HEX_LAYOUT_WOODBURY, r->fallback = 1;

	st.rsheet = malloc((3 * st.rh.n + 1) * sizeof *st.rsheet);
	fsh = malloc((st.rh.n + 1) * sizeof *fsh);
	if (!st.rsheet || !fsh)
		goto oom;
	for (size_t i = 0; i < 3 * st.rh.n; i++)
		st.rsheet[i] = -1;
	if ((rc = find_sheets(&st)) || (rc = build_families(&st)))
		goto out;
	struct fctx fc = {m, st.rh.v, fsh};
	if (hexi_parallel_for(st.rh.n, fshape_chunk, &fc))
		goto oom;
	for (size_t ri = 0; ri < st.rh.n; ri++)
		for (int c = 0; c < 3; c++)
			if (st.rsheet[3 * ri + c] >= 0)
				st.sh[st.rsheet[3 * ri + c]].fmin = fmin(st.sh[st.rsheet[3 * ri + c]].fmin, fsh[ri]);
	for (size_t s = 0; s < st.nsheets; s++) {
		const struct lsheet *L = &st.sh[s];
		for (size_t i = 0; i < L->local.n; i++) {
			int added;
			if (L->family >= 0 && st.pmask[L->local.v[i]] &&
			    !kput(&st.colpos, colkey(&st, L->local.v[i], L->family), (int32_t)s, &added))
				goto oom;
		}
	}
	if (prepare_sheets(&st))
		goto oom;
	/* Face neighbours and column sheets of the pillow hexes, once: the candidate checks
	 * (label_components, side_labels) walk the pillow for every candidate. */
	st.pnb = malloc((6 * st.ph.n + 1) * sizeof *st.pnb);
	st.pcol = malloc((st.nfam * st.ph.n + 1) * sizeof *st.pcol);
	if (!st.pnb || !st.pcol)
		goto oom;
	for (size_t i = 0; i < st.ph.n; i++) {
		for (int f = 0; f < 6; f++) {
			int32_t y = hex_adj_neighbor(&st.a, st.ph.v[i], f);
			st.pnb[6 * i + f] = y >= 0 && st.pmask[y] ? kfind(&st.pindex, y) : -1;
		}
		for (size_t f = 0; f < st.nfam; f++)
			st.pcol[i * st.nfam + f] = kfind(&st.colpos, colkey(&st, st.ph.v[i], (int)f));
	}
	r->nsheets = st.nsheets;
	for (size_t s = 0; s < st.nsheets; s++)
		r->nusable += st.sh[s].usable && st.sh[s].family >= 0 && st.fam[st.sh[s].family].usable;
	r->nfamilies = st.nfam;
	{
		size_t k = 0;
		for (size_t f = 0; f < st.nfam && k + 24 < sizeof r->families; f++) {
			size_t nu = 0;
			for (size_t i = 0; i < st.fam[f].sheet.n; i++)
				nu += st.sh[st.fam[f].sheet.v[i]].usable;
			int w = snprintf(r->families + k, sizeof r->families - k, "%s%zu/%zu%s", f ? " " : "",
			                 st.fam[f].sheet.n, nu, st.fam[f].chain ? "~" : "");
			if (w < 0)
				break;
			k += (size_t)w;
		}
	}
	if (o->family >= 0 && (size_t)o->family >= st.nfam) {
		rc = hex_err_set(err, HEX_EARG, "family %d: the region has %zu", o->family + 1, st.nfam);
		goto out;
	}

	double budget = o->ratio * (double)r->region_before - ((double)r->region_before - (double)r->region_now);
	if (budget <= 0)
		goto out; /* the target is reached already: an empty layout */
	if (!o->chords_only && woodbury(&st, budget, o->family, &cl))
		goto oom;
	if (!o->chords_only && r->mode == HEX_LAYOUT_ALL && enumerate(&st, budget, o->family, &cl))
		goto oom;
	r->ncandidates = cl.n;
	int use_pred = r->mode == HEX_LAYOUT_ALL && o->predict;
	if (DBG("LAYDBG")) fprintf(stderr, "mode %d initial_bad %zu\n", r->mode, r->initial_bad);
	struct hex_predict_opts pdef;
	hex_predict_defaults(&pdef);
	/* The chord search predicts even where the region starts with edges outside the band
	 * (the pillow makes one at a crease of R): an edge it touches must end inside it. */
	int chord_pred = o->mode == HEX_LAYOUT_ALL && o->predict && o->family < 0;
	/* the family candidates are predicted on the same local copy (--family K too) */
	if ((chord_pred || use_pred) && local_build(&st, &loc, o->smooth_layers))
		goto oom;
	cc.label = malloc((st.ph.n + 1) * sizeof *cc.label);
	if (!cc.label)
		goto oom;
	for (size_t i = 0; i < cl.n; i++)
		if (eval_cand(&st, &cl.c[i], r, &cc) == -2)
			goto oom;
	/* Predict bucket by bucket, best bucket first (net coarsening positive, then whole points
	 * from the target: the criteria that rank above prediction-derived ones once a candidate
	 * is accepted), and stop after the first bucket holding an accepted candidate: the choice
	 * is the same as with every candidate predicted, at a fraction of the cost.  When none is
	 * accepted, a second round adds the shorter runs of groups (enumerate_runs) and predicts
	 * those. */
	for (int round = 0; round < 2; round++) {
	int found = 0;
	if (round == 1) {
		size_t n0 = cl.n;
		if (!o->chords_only && enumerate_runs(&st, o->family, &cl, n0 + 4096))
			goto oom;
		r->ncandidates = cl.n;
		for (size_t i = n0; i < cl.n; i++)
			if (eval_cand(&st, &cl.c[i], r, &cc) == -2)
				goto oom;
	}
	for (long bucket = 0; use_pred && bucket <= 201; bucket++) {
		int any = 0;
		size_t nb = 0, *bidx = malloc((cl.n + 1) * sizeof *bidx);
		if (!bidx)
			goto oom;
		for (size_t i = 0; i < cl.n; i++) {
			struct cand *c = &cl.c[i];
			if (!c->valid || c->predicted)
				continue;
			long key = (c->net > 0 ? 0 : 101) + lround(100.0 * fabs(c->rc - o->ratio));
			if (key == bucket)
				bidx[nb++] = i;
		}
		if (nb && (rc = predict_bucket(&st, &loc, &cl, bidx, nb, o->popts ? o->popts : &pdef, err))) {
			free(bidx);
			if (rc < 0)
				goto oom;
			goto out;
		}
		for (size_t b = 0; b < nb; b++) {
			struct cand *c = &cl.c[bidx[b]];
			c->predicted = 1;
			r->npredicted++;
			any |= c->pred.accepted;
		}
		free(bidx);
		if (any) {
			found = 1;
			/* With a quality floor, gather up to `lookahead` accepted candidates over the
			 * next buckets too: the look-ahead may find the floor only further from the
			 * target. */
			size_t nacc = 0;
			for (size_t i = 0; i < cl.n; i++)
				nacc += cl.c[i].valid && cl.c[i].predicted && cl.c[i].pred.accepted;
			if (!(o->min_quality > 0) || nacc >= (size_t)o->lookahead)
				break;
		}
	}
	if (found || !use_pred)
		break; /* round 1 runs only with the predictor, after a round without acceptance */
	}
	/* The chord search (any region, structured or not): its candidates are predicted where
	 * they are made and ranked with the family ones. */
	/* The chord search runs where the families give no accepted net-positive layout (the
	 * unstructured case): on structured regions the choice stays the families' (make study
	 * and its quality floors were tuned on them). */
	int family_exact = 0;
	for (size_t i = 0; i < cl.n && use_pred; i++)
		family_exact |= cl.c[i].family >= 0 && cl.c[i].valid && cl.c[i].predicted && cl.c[i].pred.accepted &&
		                cl.c[i].net > 0;
	if (chord_pred && !family_exact) {
		if ((rc = chords_build(&st, &chs)))
			goto out;
		r->nchords = chs.n, r->nchords_ok = chs.nok_chords;
		for (size_t i = 0; i < chs.n; i++)
			r->nrings += chs.c[i].ring, r->chord_hexes += chs.c[i].n;
		r->npieces = chs.np, r->npieces_ok = chs.nok_pieces;
		if (DBG("LAYDBG")) { fprintf(stderr, "chords %zu ok %zu pieces %zu ok %zu ncomp0 %zu\n", chs.n, chs.nok_chords, chs.np, chs.nok_pieces, chs.ncomp0);
		for (size_t i = 0; i < chs.n; i++) fprintf(stderr, " c%zu n %zu ring %d ok %d piece %d cvx %d%d ccv %d%d %s\n", i+1, chs.c[i].n, chs.c[i].ring, chs.c[i].ok, chs.c[i].piece+1, chs.c[i].convex[0], chs.c[i].convex[1], chs.c[i].concave[0], chs.c[i].concave[1], chs.c[i].why ? chs.c[i].why : "");
		for (size_t i = 0; i < chs.np; i++) fprintf(stderr, " p%zu hexes %zu chords %zu ok %d %s\n", i+1, chs.p[i].hexes.n, chs.p[i].chords.n, chs.p[i].ok, chs.p[i].why ? chs.p[i].why : ""); }
		int crc = chord_search(&st, &chs, &loc, o->popts ? o->popts : &pdef, o->ratio, r, &cl);
		if (!crc)
			crc = chord_beam(&st, &chs, &loc, o->popts ? o->popts : &pdef, o->ratio, r, &cl);
		/* no accepted net-positive layout: repair the best rejected ones */
		int good = 0;
		for (size_t i = 0; i < cl.n && !crc; i++)
			good |= cl.c[i].valid && cl.c[i].predicted && cl.c[i].pred.accepted && cl.c[i].net > 0;
		if (!crc && !good)
			crc = chord_repair(&st, &chs, &loc, o->popts ? o->popts : &pdef, o->ratio, r, &cl);
		if (crc < 0)
			goto oom;
		if (crc) {
			rc = crc;
			goto out;
		}
	}
	/* Smoothing look-ahead: the best few accepted candidates (by the criteria above) are
	 * carried out on the local copy and smoothed; the minimum scaled Jacobian reached ranks
	 * them next, after the distance to the target. */
	size_t naccepted = 0;
	for (size_t i = 0; i < cl.n; i++)
		naccepted += cl.c[i].valid && cl.c[i].predicted && cl.c[i].pred.accepted;
	/* The picks do not depend on the smoothings' results (the candidates not yet smoothed
	 * rank among themselves by the criteria above the look-ahead), and neither does the stop
	 * unless a quality floor asks whether one smoothed so far meets it: so up to
	 * hexi_threads() picks are planned, then smoothed at once (simulate_jobs), and a plan is
	 * carried out early only where the stop needs its results.  The same candidates are
	 * smoothed, in the same order, as one at a time. */
	int nplan = 0, maxplan = hexi_threads();
	size_t plan[64];
	struct sim_job jobs[64];
	maxplan = maxplan > 64 ? 64 : maxplan < 1 ? 1 : maxplan;
	for (int k = 0, stop = 0; !stop || nplan; ) {
		int flush = nplan == maxplan;
		int pick = -1;
		if (!flush && !stop) {
			if (!((use_pred || chord_pred) && (naccepted > 1 || o->min_quality > 0) && k < o->lookahead))
				stop = 1;
			for (size_t i = 0; i < cl.n && !stop; i++) {
				const struct cand *c = &cl.c[i];
				int planned = 0;
				for (int j = 0; j < nplan; j++)
					planned |= plan[j] == i;
				if (!c->valid || !c->predicted || !c->pred.accepted || c->simulated || planned)
					continue;
				if (pick < 0 || cand_cmp(c, &cl.c[pick], o->ratio, use_pred, 0) < 0)
					pick = (int)i;
			}
			if (!stop && pick < 0)
				stop = 1;
		}
		if (pick >= 0) {
			struct cand *c = &cl.c[pick];
			/* only within the best bucket of accepted candidates, unless a quality floor is
			 * set and not met yet */
			long key = lround(100.0 * fabs(c->rc - o->ratio));
			int worse = 0, met = 0;
			for (size_t i = 0; i < cl.n; i++)
				if (cl.c[i].simulated) {
					worse |= lround(100.0 * fabs(cl.c[i].rc - o->ratio)) < key;
					met |= cl.c[i].sim_min >= o->min_quality;
				}
			int worse_planned = 0;
			for (int j = 0; j < nplan; j++)
				worse_planned |= lround(100.0 * fabs(cl.c[plan[j]].rc - o->ratio)) < key;
			if (!met && o->min_quality > 0 && (worse || worse_planned) && nplan)
				flush = 1, pick = -1; /* the stop needs the planned results: smooth them first */
			else if ((worse || worse_planned) && (!(o->min_quality > 0) || met))
				stop = 1, pick = -1;
			else if (!lookahead_matters(&cl, c, o, r->mode == HEX_LAYOUT_WOODBURY))
				stop = 1, pick = -1;
		}
		if (pick >= 0) {
			struct sim_job *j = &jobs[nplan];
			memset(j, 0, sizeof *j);
			j->L = &loc;
			if (to_layout(&st, &cl.c[pick], &j->l)) {
				for (int i = 0; i < nplan; i++)
					hex_layout_free(&jobs[i].l);
				goto oom;
			}
			plan[nplan++] = (size_t)pick;
			k++;
			continue;
		}
		if (!nplan)
			continue;
		simulate_jobs(jobs, nplan);
		rc = HEX_OK;
		for (int i = 0; i < nplan; i++) {
			hex_layout_free(&jobs[i].l);
			if (!rc && jobs[i].rc) {
				rc = jobs[i].rc;
				*err = jobs[i].err;
			}
			if (!rc) {
				cl.c[plan[i]].sim_min = jobs[i].minsj;
				cl.c[plan[i]].simulated = 1;
				r->nsimulated++;
			}
		}
		nplan = 0;
		if (rc)
			goto out;
	}
	/* Woodbury mode: the greedy layout (candidate 0) as it is; ALL: the best valid one.  After
	 * the fallback, an accepted net-positive chord layout still wins over the unpredicted
	 * greedy one. */
	int best = -1, chord_best = -1;
	for (size_t i = 0; i < cl.n && r->mode == HEX_LAYOUT_WOODBURY && chord_pred; i++) {
		const struct cand *c = &cl.c[i];
		if (c->family < 0 && c->pred.accepted && c->net > 0 &&
		    (chord_best < 0 || cand_cmp(c, &cl.c[chord_best], o->ratio, 1, o->min_quality) < 0))
			chord_best = (int)i;
	}
	if (chord_best >= 0)
		r->mode = HEX_LAYOUT_ALL, use_pred = 1;
	for (size_t i = 0; i < cl.n; i++) {
		const struct cand *c = &cl.c[i];
		if (!c->valid)
			continue;
		if (r->mode == HEX_LAYOUT_WOODBURY) {
			if (c->family < 0)
				continue;
			best = (int)i;
			break;
		}
		if (best < 0 || cand_cmp(c, &cl.c[best], o->ratio, use_pred, o->min_quality) < 0)
			best = (int)i;
	}
	/* What the chord search found, for a refusal: the pieces that cannot be used say why,
	 * naming one hex of the first (the part of the region that blocks). */
	char cnote[768] = "";
	/* Where a usable chord runs beside a step of the region's staircase boundary (a convex or
	 * concave edge of R), its collapse has one direction only, or none when steps lie on both
	 * of its sides: then at most one chord can be selected on each side of a family and the
	 * layout removes little more than the pillow added. */
	char steps[160] = "";
	{
		size_t one = 0, none = 0, ok = 0;
		for (size_t i = 0; i < chs.n; i++) {
			const struct chord *C = &chs.c[i];
			if (!C->ok || C->piece < 0 || !chs.p[C->piece].ok)
				continue;
			int toA = !C->convex[1] && !C->concave[0], toB = !C->convex[0] && !C->concave[1];
			ok++, one += toA != toB, none += !toA && !toB;
		}
		if (none + one)
			snprintf(steps, sizeof steps,
			         "; of the pillow's %zu usable chords, %zu run beside steps of the region's boundary on "
			         "both sides (no collapse direction), %zu on one side (one direction)",
			         ok, none, one);
	}
	if (chs.np) {
		const struct piece *bad = NULL;
		for (size_t i = 0; i < chs.np && !bad; i++)
			if (!chs.p[i].ok && chs.p[i].hexes.n)
				bad = &chs.p[i];
		if (bad)
			snprintf(cnote, sizeof cnote, "; chord search: %zu sheet pieces, %zu usable (the piece through hex %ld %s)",
			         chs.np, chs.nok_pieces, (long)bad->hexes.v[0] + 1, bad->why);
		else
			snprintf(cnote, sizeof cnote, "; chord search: %zu sheet pieces, all usable", chs.np);
	}
	/* Which base-complex component the layout leaves whole (a refusal: the largest), and why. */
	if (component_note(&st, &chs, best >= 0 ? &cl.c[best] : NULL, r))
		goto oom;
	if (r->note[0] && (best < 0 || (use_pred && !cl.c[best].pred.accepted) || !(cl.c[best].net > 0))) {
		size_t k = strlen(cnote);
		snprintf(cnote + k, sizeof cnote - k, "; %s", r->note);
	}
	if (best < 0) {
		rc = hex_err_set(err, HEX_EREFUSED,
		                 "no coarsening layout: %zu sheets cross the region, %zu usable in %zu families; "
		                 "none can be paired with a band between (enlarge the region or lower the ratio)%s",
		                 r->nsheets, r->nusable, r->nfamilies, cnote);
		goto out;
	}
	const struct cand *c = &cl.c[best];
	if (use_pred && !c->pred.accepted) {
		/* what blocks: the best candidate's failing edges, predicted again */
		char fnote[512] = "";
		struct failing f;
		int found = 0;
		if (loc.m && c->family < 0) {
			int32_t *sel = malloc(((size_t)c->ngroups + 1) * sizeof *sel);
			if (!sel)
				goto oom;
			for (int i = 0; i < c->ngroups; i++)
				sel[i] = c->g[i].lo;
			rc = chord_failing(&st, &chs, &loc, o->popts ? o->popts : &pdef, sel, (size_t)c->ngroups,
			                   c->ngroups ? c->g[0].type : 0, &f, &found);
			free(sel);
		} else if (loc.m) {
			struct hex_layout fl;
			if (to_layout(&st, c, &fl))
				goto oom;
			rc = layout_failing(&st, NULL, &loc, o->popts ? o->popts : &pdef, &fl, &f);
			found = !rc;
			hex_layout_free(&fl);
		}
		if (rc < 0)
			goto oom;
		if (rc)
			goto out;
		if (found) {
			char d[448];
			describe_failing(&st, &f, d, sizeof d);
			if (d[0])
				snprintf(fnote, sizeof fnote, ": %s", d);
		}
		rc = hex_err_set(err, HEX_EREFUSED,
		                 "every one of %zu candidate layouts is rejected by the valence prediction (best: %zu edges fail%s)%s",
		                 r->npredicted, c->pred.rejected_edges, fnote, cnote);
		goto out;
	}
	if (!(c->net > 0)) {
		/* what blocks: the pillow costs more than any layout the prediction accepts removes */
		const struct cand *most = c;
		for (size_t i = 0; i < cl.n; i++)
			if (cl.c[i].valid && (!use_pred || cl.c[i].pred.accepted) && cl.c[i].mesh_removed > most->mesh_removed)
				most = &cl.c[i];
		if (most != c)
			rc = hex_err_set(err, HEX_EREFUSED,
			                 "region too small: the pillow added %zu hexes and no layout removes more (the best "
			                 "removes %zu, net coarsening %.3f; the most any %s layout removes is %zu, region "
			                 "coarsening %.3f); enlarge the region%s%s",
			                 r->pillow_now, c->mesh_removed, c->net, use_pred ? "accepted" : "valid",
			                 most->mesh_removed, most->rc, steps, cnote);
		else
			rc = hex_err_set(err, HEX_EREFUSED,
			                 "region too small: the best layout removes %zu hexes but the pillow added %zu "
			                 "(net coarsening %.3f); enlarge the region%s%s",
			                 c->mesh_removed, r->pillow_now, c->net, steps, cnote);
		goto out;
	}
	if (to_layout(&st, c, l))
		goto oom;
	r->family = c->family;
	r->chord_layout = c->family < 0;
	if (c->family >= 0) {
		r->family_size = st.fam[c->family].sheet.n;
		for (int i = 0; i < c->ngroups; i++)
			r->npairs += c->g[i].type == G_PAIR, r->ncaps += c->g[i].type != G_PAIR;
	} else {
		r->npieces_chosen = (size_t)c->ngroups;
	}
	r->region_removed = c->region_removed, r->mesh_removed = c->mesh_removed;
	r->region_coarsening = c->rc, r->net_coarsening = c->net, r->woodbury_q = c->q;
	r->predicted = c->predicted, r->prediction = c->pred;
	r->simulated_min_sj = c->simulated ? c->sim_min : -2;
	describe(c, r->groups, sizeof r->groups);
	goto out;
oom:
	rc = nomem(&st);
out:
	if (r->family < 0 && !r->chord_layout) {
		r->region_coarsening = 1.0 - (double)r->region_now / (double)(r->region_before ? r->region_before : 1);
		r->net_coarsening = ((double)r->mesh_before - (double)r->mesh_now) / (double)(r->region_before ? r->region_before : 1);
	}
	for (size_t i = 0; i < cl.n; i++) {
		free(cl.c[i].g);
		hex_layout_free(&cl.c[i].lay);
	}
	free(cl.c);
	chordset_free(&chs);
	free(fsh);
	free(cc.label);
	free(cc.size.v);
	free(cc.lo.v);
	free(cc.hi.v);
	free(cc.queue.v);
	local_free(&loc);
	state_free(&st);
	return rc;
}
