/* Pillowing a shrink set (ALGORITHMS.md 2.1; Mitchell & Tautges 1995; Cubit "pillow").
 *
 * K is the shrink set, Q the interface quads: faces of K shared with a hex outside K, plus
 * the faces of K on the mesh boundary when the pillow runs along the boundary.  Every node
 * of Q gets a twin that replaces it in the hexes of K; one new hex per quad joins the twins
 * (bottom) to the originals (top).  Originals keep their ids and coordinates, so the mesh
 * outside K is unchanged bit for bit; twins and new hexes are appended.
 *
 * Every step works on K, Q and the hexes around Q nodes through a node-to-hex adjacency of
 * the hexes near K (local_adj) and small hash tables: beyond one streaming pass over the
 * mask and the connectivity, nothing is proportional to the mesh (appending to node- and
 * hex-attached sections may reallocate them). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>

#include "hex.h"
#include "alloc_impl.h"
#include "kmap_impl.h"

static uint64_t edge_key(int32_t a, int32_t b)
{
	if (a > b) {
		int32_t t = a;
		a = b, b = t;
	}
	return (uint64_t)(uint32_t)a << 32 | (uint32_t)b;
}

/* Growable int32 array. */
struct ivec {
	int32_t *v;
	size_t n, cap;
};

static int ivec_push(struct ivec *a, int32_t x)
{
	if (a->n == a->cap) {
		size_t cap = a->cap ? 2 * a->cap : 64;
		int32_t *p = realloc(a->v, cap * sizeof *p);
		if (!p)
			return -1;
		a->v = p, a->cap = cap;
	}
	a->v[a->n++] = x;
	return 0;
}

/* ---------------------------------------------------------------- the interface */

/* The interface of a shrink set: quads, edges with their quad counts, nodes with their quads. */
struct iface {
	struct ivec quad;  /* 4 per quad: nodes in the K hex's outward order */
	struct ivec qhex;  /* the K hex of each quad */
	struct hexi_kmap edges; /* edge key -> index into ecount */
	struct ivec ecount;
	struct ivec equad;  /* first quad of each edge (for messages) */
	struct ivec enodes; /* 2 per edge */
	struct hexi_kmap nodes;  /* node -> index into qnode */
	struct ivec qnode;  /* interface nodes in discovery order */
	int32_t *noff, *nlist; /* CSR: quads of each interface node */
};

static void iface_free(struct iface *f)
{
	free(f->quad.v), free(f->qhex.v), free(f->ecount.v), free(f->equad.v), free(f->enodes.v);
	free(f->qnode.v), free(f->noff), free(f->nlist);
	hexi_kmap_free(&f->edges), hexi_kmap_free(&f->nodes);
	memset(f, 0, sizeof *f);
}

static int nomem(struct hex_err *err) { return hex_err_set(err, HEX_ENOMEM, "pillow: out of memory"); }

/* Build Q from the K list.  Returns HEX_EREFUSED on a non-manifold face. */
static int iface_build(const struct hex_adj *a, const uint8_t *in, const struct ivec *K, int along,
                       struct iface *f, struct hex_err *err)
{
	memset(f, 0, sizeof *f);
	int added;
	for (size_t i = 0; i < K->n; i++) {
		int32_t h = K->v[i];
		const int32_t *hn = a->hex + 8 * (size_t)h;
		for (int fc = 0; fc < 6; fc++) {
			int32_t nb = hex_adj_neighbor(a, h, fc);
			if (nb == -2)
				return hex_err_set(err, HEX_EREFUSED,
				                   "pillow: face %ld,%ld,%ld,%ld of hex %ld is shared by more than two hexes",
				                   (long)hn[hex_face_nodes[fc][0]] + 1, (long)hn[hex_face_nodes[fc][1]] + 1,
				                   (long)hn[hex_face_nodes[fc][2]] + 1, (long)hn[hex_face_nodes[fc][3]] + 1,
				                   (long)h + 1);
			if (nb >= 0 ? in[nb] : !along)
				continue;
			int32_t qi = (int32_t)f->qhex.n;
			if (ivec_push(&f->qhex, h))
				return nomem(err);
			for (int c = 0; c < 4; c++) {
				int32_t n = hn[hex_face_nodes[fc][c]], m = hn[hex_face_nodes[fc][(c + 1) % 4]];
				if (ivec_push(&f->quad, n))
					return nomem(err);
				int32_t *slot = hexi_kmap_put(&f->nodes, (uint64_t)(uint32_t)n, (int32_t)f->qnode.n, &added);
				if (!slot || (added && ivec_push(&f->qnode, n)))
					return nomem(err);
				int32_t *e = hexi_kmap_put(&f->edges, edge_key(n, m), (int32_t)f->ecount.n, &added);
				if (!e)
					return nomem(err);
				if (added) {
					if (ivec_push(&f->ecount, 0) || ivec_push(&f->equad, qi) ||
					    ivec_push(&f->enodes, n < m ? n : m) || ivec_push(&f->enodes, n < m ? m : n))
						return nomem(err);
				}
				f->ecount.v[*e]++;
			}
		}
	}
	size_t nn = f->qnode.n, nq = f->qhex.n;
	f->noff = calloc(nn + 1, sizeof *f->noff);
	f->nlist = malloc((4 * nq + 1) * sizeof *f->nlist);
	if (!f->noff || !f->nlist)
		return nomem(err);
	for (size_t i = 0; i < 4 * nq; i++)
		f->noff[hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)f->quad.v[i]) + 1]++;
	for (size_t i = 0; i < nn; i++)
		f->noff[i + 1] += f->noff[i];
	int32_t *pos = malloc((nn + 1) * sizeof *pos);
	if (!pos)
		return nomem(err);
	memcpy(pos, f->noff, (nn + 1) * sizeof *pos);
	for (size_t i = 0; i < 4 * nq; i++)
		f->nlist[pos[hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)f->quad.v[i])]++] = (int32_t)(i / 4);
	free(pos);
	return HEX_OK;
}

static int quad_has(const int32_t *q, int32_t n)
{
	return q[0] == n || q[1] == n || q[2] == n || q[3] == n;
}

static int find_root(int *p, int i)
{
	while (p[i] != i)
		i = p[i] = p[p[i]];
	return i;
}

/* Number of connected pieces of the interface quads around node index ni, linked through
 * interface edges at the node.  Quads around one node are few (bounded by the node's hexes). */
static int node_pieces(const struct iface *f, int32_t ni)
{
	int32_t n = f->qnode.v[ni];
	int k = f->noff[ni + 1] - f->noff[ni];
	const int32_t *ql = f->nlist + f->noff[ni];
	int par[256];
	if (k > 256)
		return 2; /* a node in more than 256 interface quads is not a disc of a hex mesh */
	for (int i = 0; i < k; i++)
		par[i] = i;
	for (int i = 0; i < k; i++) {
		const int32_t *qi = f->quad.v + 4 * (size_t)ql[i];
		int c = 0;
		while (qi[c] != n)
			c++;
		int32_t nbr[2] = {qi[(c + 1) % 4], qi[(c + 3) % 4]};
		for (int j = i + 1; j < k; j++) {
			const int32_t *qj = f->quad.v + 4 * (size_t)ql[j];
			for (int s = 0; s < 2; s++) {
				if (!quad_has(qj, nbr[s]))
					continue;
				int d = 0;
				while (qj[d] != n)
					d++;
				if (qj[(d + 1) % 4] == nbr[s] || qj[(d + 3) % 4] == nbr[s]) {
					int x = find_root(par, i), y = find_root(par, j);
					par[x] = y;
				}
			}
		}
	}
	int pieces = 0;
	for (int i = 0; i < k; i++)
		pieces += find_root(par, i) == i;
	return pieces;
}

/* Problems of an interface: edges in more than 2 quads (or 1 quad along the boundary) and
 * nodes whose quads form more than one piece.  Lists them (edges as indices, nodes as ids). */
static int iface_problems(const struct iface *f, int along, struct ivec *bad_edges, struct ivec *bad_nodes)
{
	for (size_t e = 0; e < f->ecount.n; e++) {
		int c = f->ecount.v[e];
		if (c > 2 || (c == 1 && along))
			if (ivec_push(bad_edges, (int32_t)e))
				return -1;
	}
	for (size_t i = 0; i < f->qnode.n; i++)
		if (node_pieces(f, (int32_t)i) > 1)
			if (ivec_push(bad_nodes, f->qnode.v[i]))
				return -1;
	return 0;
}

static int cone_direction(const struct hex_mesh *m, const struct iface *f, int32_t ni, const double *tangent_n,
                          double d[3]);

static int k_from_mask(const struct hex_mesh *m, const uint8_t *in, struct ivec *K, struct hex_err *err)
{
	for (size_t h = 0; h < m->nhexes; h++)
		if (in[h] && ivec_push(K, (int32_t)h))
			return nomem(err);
	return HEX_OK;
}

/* Node-to-hex adjacency restricted to the hexes that share a node with K.  Every query the
 * pillow makes concerns a node of K, or an edge or face with a node of K, and all hexes on
 * those are listed, so the answers equal the whole-mesh adjacency's.  One streaming pass over
 * the connectivity instead of the full counting sort (lists stay ascending). */
static int local_adj(const struct hex_mesh *m, const struct ivec *K, struct hex_adj *a, struct hex_err *err)
{
	memset(a, 0, sizeof *a);
	a->nnodes = m->nnodes, a->nhexes = m->nhexes, a->hex = m->hex;
	uint8_t *mark = hexi_big_calloc_whole(m->nnodes + 1, 1); /* read whole by the pass */
	struct ivec near = {0};
	a->off = hexi_big_calloc_whole(m->nnodes + 2, sizeof *a->off); /* hex_adj_free frees it */
	if (!mark || !a->off)
		goto oom;
	for (size_t i = 0; i < K->n; i++)
		for (int c = 0; c < 8; c++)
			mark[m->hex[8 * (size_t)K->v[i] + c]] = 1;
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *hn = m->hex + 8 * h;
		if (!(mark[hn[0]] | mark[hn[1]] | mark[hn[2]] | mark[hn[3]] | mark[hn[4]] | mark[hn[5]] |
		      mark[hn[6]] | mark[hn[7]]))
			continue;
		if (ivec_push(&near, (int32_t)h))
			goto oom;
		for (int k = 0; k < 8; k++) {
			int dup = 0;
			for (int j = 0; j < k; j++)
				dup |= hn[j] == hn[k];
			if (!dup)
				a->off[hn[k] + 1]++;
		}
	}
	for (size_t n = 0; n < m->nnodes; n++)
		a->off[n + 1] += a->off[n];
	a->list = hexi_big_alloc(((size_t)a->off[m->nnodes] + 1) * sizeof *a->list);
	if (!a->list)
		goto oom;
	/* Fill using off[n+1] as a moving cursor, then shift back. */
	for (size_t i = 0; i < near.n; i++) {
		const int32_t *hn = m->hex + 8 * (size_t)near.v[i];
		for (int k = 0; k < 8; k++) {
			int dup = 0;
			for (int j = 0; j < k; j++)
				dup |= hn[j] == hn[k];
			if (!dup)
				a->list[a->off[hn[k]]++] = near.v[i];
		}
	}
	for (size_t n = m->nnodes; n > 0; n--)
		a->off[n] = a->off[n - 1];
	a->off[0] = 0;
	hexi_big_free(mark);
	free(near.v);
	return HEX_OK;
oom:
	hexi_big_free(mark);
	free(near.v);
	hex_adj_free(a);
	return nomem(err);
}

static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

int hex_pillow_repair(const struct hex_mesh *m, uint8_t *shrink, int along_boundary, int max_rounds,
                      size_t *added, struct hex_err *err)
{
	struct hex_adj a;
	struct ivec K = {0}, be = {0}, bn = {0}, nbr = {0};
	struct iface f;
	memset(&f, 0, sizeof f);
	size_t total = 0;
	if (added)
		*added = 0;
	memset(&a, 0, sizeof a);
	int rc = k_from_mask(m, shrink, &K, err);
	if (rc)
		goto out;
	for (int round = 0;; round++) {
		iface_free(&f);
		hex_adj_free(&a);
		be.n = bn.n = 0;
		if ((rc = local_adj(m, &K, &a, err)))
			goto out;
		if ((rc = iface_build(&a, shrink, &K, along_boundary, &f, err)))
			goto out;
		if (iface_problems(&f, along_boundary, &be, &bn)) {
			rc = nomem(err);
			goto out;
		}
		if (!be.n && !bn.n) {
			/* Manifold: now the folds, nodes where no direction enters K on the positive
			 * side of every interface quad at the node, so no twin placement can keep the
			 * new hexes positive. */
			for (size_t i = 0; i < f.qnode.n; i++) {
				double d[3];
				if (!cone_direction(m, &f, (int32_t)i, NULL, d) && ivec_push(&bn, f.qnode.v[i]))
					goto oom;
			}
		}
		if (!be.n && !bn.n)
			break;
		if (round >= max_rounds) {
			rc = hex_err_set(err, HEX_EREFUSED,
			                 "pillow: the interface is still not a manifold surface after %d filling rounds "
			                 "(%zu edges, %zu nodes remain)", max_rounds, be.n, bn.n);
			goto out;
		}
		/* Fill: every hex around a bad edge or a bad node joins the set. */
		nbr.n = 0;
		for (size_t i = 0; i < be.n; i++) {
			int32_t n0 = f.enodes.v[2 * (size_t)be.v[i]], n1 = f.enodes.v[2 * (size_t)be.v[i] + 1];
			for (int32_t j = a.off[n0]; j < a.off[n0 + 1]; j++)
				if (hex_local_node(m->hex + 8 * (size_t)a.list[j], n1) >= 0 && ivec_push(&nbr, a.list[j]))
					goto oom;
		}
		for (size_t i = 0; i < bn.n; i++)
			for (int32_t j = a.off[bn.v[i]]; j < a.off[bn.v[i] + 1]; j++)
				if (ivec_push(&nbr, a.list[j]))
					goto oom;
		for (size_t i = 0; i < nbr.n; i++)
			if (!shrink[nbr.v[i]]) {
				shrink[nbr.v[i]] = 1;
				total++;
				if (ivec_push(&K, nbr.v[i]))
					goto oom;
			}
		qsort(K.v, K.n, sizeof *K.v, cmp_i32);
	}
	if (added)
		*added = total;
	rc = HEX_OK;
	goto out;
oom:
	rc = nomem(err);
out:
	iface_free(&f);
	free(K.v), free(be.v), free(bn.v), free(nbr.v);
	hex_adj_free(&a);
	return rc;
}

/* ---------------------------------------------------------------- pillowing */

void hex_pillow_defaults(struct hex_pillow_opts *o)
{
	o->along_boundary = 0;
	o->offset = HEX_PILLOW_OFFSET_DEFAULT;
	o->region_name = "region";
	o->pillow_name = "pillow";
}

/* Where a twin goes: a direction target and its new classification. */
struct twin {
	double target[3];
	int32_t dim, entity;
	int same; /* the twin stays on its original's entity (interior, surface, curve): it then
	             joins the original's node sets */
	int move;      /* how the optimisation may move it: 3 freely, 2 within the boundary faces
	                  of K at the original, 1 along the curve edge to `along` */
	int32_t along; /* move 1: the other end of the curve edge */
	double normal[3]; /* move 2: mean normal of those faces */
};

static int node_on_boundary(const struct hex_adj *a, int32_t n)
{
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		const int32_t *hn = a->hex + 8 * (size_t)a->list[j];
		for (int f = 0; f < 6; f++) {
			int32_t q[4];
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[f][c]];
			if (quad_has(q, n) && hex_adj_neighbor(a, a->list[j], f) == -1)
				return 1;
		}
	}
	return 0;
}

/* Surface entity of a boundary face: the entity of a dimension-2 node on it, 0 if none. */
static int32_t face_surface(const struct hex_mesh *m, const int32_t q[4])
{
	for (int c = 0; c < 4; c++) {
		int32_t e, d = hex_mesh_node_dim(m, q[c], &e);
		if (d == 2)
			return e;
	}
	return 0;
}

static void face_normal(const struct hex_mesh *m, const int32_t q[4], double nrm[3])
{
	const double *p0 = m->xyz + 3 * (size_t)q[0], *p1 = m->xyz + 3 * (size_t)q[1];
	const double *p2 = m->xyz + 3 * (size_t)q[2], *p3 = m->xyz + 3 * (size_t)q[3];
	double u[3], v[3];
	for (int c = 0; c < 3; c++)
		u[c] = p2[c] - p0[c], v[c] = p3[c] - p1[c];
	nrm[0] = u[1] * v[2] - u[2] * v[1];
	nrm[1] = u[2] * v[0] - u[0] * v[2];
	nrm[2] = u[0] * v[1] - u[1] * v[0];
	double l = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
	for (int c = 0; c < 3; c++)
		nrm[c] = l > 0 ? nrm[c] / l : 0;
}

/* Decide where the twin of node n moves (the Cubit rule, ALGORITHMS.md 2.1 step 2):
 *  - n on no boundary face of K (or the pillow runs along the boundary): the twin is an
 *    interior node, moving toward the mean centroid of the K hexes at n;
 *  - n on a surface: the twin stays on that surface, moving toward the mean centre of the K
 *    boundary faces at n;
 *  - n on a curve or a vertex: if exactly one boundary edge (n,x) of K lies on a curve and
 *    has only K hexes around it, the twin moves along it (classified on that curve); if none,
 *    and the K boundary faces at n lie on one surface, the twin moves within that surface;
 *    otherwise ownership is ambiguous and the pillow is refused.
 * Without a geometry section a boundary twin may only move within a patch that is flat to
 * the default feature angle (the normals of its K boundary faces within 30 degrees of each
 * other); elsewhere it refuses. */
/* Direction for an interior twin: minus the mean unit corner normal of the interface quads
 * at the node (quads are oriented out of K), so the twin enters K on the positive side of
 * every quad at its corner, which is what keeps the new hexes positive on warped quads.
 * Returns 0 when that direction is not strictly inside every corner normal's half space. */
static int cone_direction(const struct hex_mesh *m, const struct iface *f, int32_t ni, const double *tangent_n,
                          double d[3])
{
	int32_t n = f->qnode.v[ni];
	const double *p = m->xyz + 3 * (size_t)n;
	double nr[256][3];
	int k = 0;
	d[0] = d[1] = d[2] = 0;
	for (int32_t j = f->noff[ni]; j < f->noff[ni + 1] && k < 256; j++, k++) {
		const int32_t *q = f->quad.v + 4 * (size_t)f->nlist[j];
		int c = 0;
		while (q[c] != n)
			c++;
		const double *a = m->xyz + 3 * (size_t)q[(c + 1) % 4], *b = m->xyz + 3 * (size_t)q[(c + 3) % 4];
		double u[3] = {a[0] - p[0], a[1] - p[1], a[2] - p[2]}, v[3] = {b[0] - p[0], b[1] - p[1], b[2] - p[2]};
		double w[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
		if (tangent_n) { /* a surface twin moves in the tangent plane */
			double t = w[0] * tangent_n[0] + w[1] * tangent_n[1] + w[2] * tangent_n[2];
			for (int x = 0; x < 3; x++)
				w[x] -= t * tangent_n[x];
		}
		double l = sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
		if (!(l > 0))
			return 0;
		for (int x = 0; x < 3; x++)
			nr[k][x] = -w[x] / l, d[x] += nr[k][x];
	}
	/* Raise the worst dot product: step toward the worst normal (a subgradient ascent of the
	 * minimum over the normals), a fixed number of times. */
	for (int it = 0; it < 32; it++) {
		double l = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
		if (!(l > 0))
			return 0;
		for (int x = 0; x < 3; x++)
			d[x] /= l;
		int worst = 0;
		double wd = HUGE_VAL;
		for (int i = 0; i < k; i++) {
			double t = nr[i][0] * d[0] + nr[i][1] * d[1] + nr[i][2] * d[2];
			if (t < wd)
				wd = t, worst = i;
		}
		if (wd > 0.2 || k == 0)
			return k > 0;
		for (int x = 0; x < 3; x++)
			d[x] += 0.5 * nr[worst][x];
	}
	double wd = HUGE_VAL;
	for (int i = 0; i < k; i++) {
		double t = nr[i][0] * d[0] + nr[i][1] * d[1] + nr[i][2] * d[2];
		wd = t < wd ? t : wd;
	}
	return wd > 1e-3;
}

/* Closest point to p on the quads (split into triangles 012, 023) listed flat in qs. */
static void project_quads(const double *qs, int nqs, double p[3])
{
	double best[3] = {p[0], p[1], p[2]}, bd = HUGE_VAL;
	for (int i = 0; i < nqs; i++)
		for (int t = 0; t < 2; t++) {
			const double *a = qs + 12 * i, *b = qs + 12 * i + 3 * (t + 1), *c = qs + 12 * i + 3 * (t + 2);
			/* Ericson 5.1.5 */
			double ab[3], ac[3], ap[3], q[3];
			for (int x = 0; x < 3; x++)
				ab[x] = b[x] - a[x], ac[x] = c[x] - a[x], ap[x] = p[x] - a[x];
			double d1 = ab[0] * ap[0] + ab[1] * ap[1] + ab[2] * ap[2], d2 = ac[0] * ap[0] + ac[1] * ap[1] + ac[2] * ap[2];
			double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]}, cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
			double d3 = ab[0] * bp[0] + ab[1] * bp[1] + ab[2] * bp[2], d4 = ac[0] * bp[0] + ac[1] * bp[1] + ac[2] * bp[2];
			double d5 = ab[0] * cp[0] + ab[1] * cp[1] + ab[2] * cp[2], d6 = ac[0] * cp[0] + ac[1] * cp[1] + ac[2] * cp[2];
			double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
			if (d1 <= 0 && d2 <= 0)
				memcpy(q, a, sizeof q);
			else if (d3 >= 0 && d4 <= d3)
				memcpy(q, b, sizeof q);
			else if (vc <= 0 && d1 >= 0 && d3 <= 0)
				for (int x = 0; x < 3; x++)
					q[x] = a[x] + d1 / (d1 - d3) * ab[x];
			else if (d6 >= 0 && d5 <= d6)
				memcpy(q, c, sizeof q);
			else if (vb <= 0 && d2 >= 0 && d6 <= 0)
				for (int x = 0; x < 3; x++)
					q[x] = a[x] + d2 / (d2 - d6) * ac[x];
			else if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
				for (int x = 0; x < 3; x++)
					q[x] = b[x] + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c[x] - b[x]);
			else {
				double den = 1 / (va + vb + vc);
				for (int x = 0; x < 3; x++)
					q[x] = a[x] + ab[x] * vb * den + ac[x] * vc * den;
			}
			double dd = (q[0] - p[0]) * (q[0] - p[0]) + (q[1] - p[1]) * (q[1] - p[1]) + (q[2] - p[2]) * (q[2] - p[2]);
			if (dd < bd)
				bd = dd, memcpy(best, q, sizeof best);
		}
	memcpy(p, best, sizeof best);
}

static int twin_place(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *in, int along,
                      const struct iface *fc_, int32_t ni, int has_geom, struct twin *t, struct hex_err *err)
{
	int32_t n = fc_->qnode.v[ni];
	int32_t ent, dim = hex_mesh_node_dim(m, n, &ent);
	double hc[3] = {0, 0, 0}, fcen[3] = {0, 0, 0};
	int nk = 0, nf = 0;
	int32_t surf = -1, vol = 1;
	int mixed = 0, curved = 0;
	double n0[3] = {0, 0, 0}, nsum[3] = {0, 0, 0}, qs[12 * 32];
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		int32_t h = a->list[j];
		if (!in[h])
			continue;
		const int32_t *hn = m->hex + 8 * (size_t)h;
		for (int c = 0; c < 8; c++)
			for (int x = 0; x < 3; x++)
				hc[x] += m->xyz[3 * (size_t)hn[c] + x] / 8;
		nk++;
		for (int c = 0; c < 8; c++) {
			int32_t e2;
			if (hex_mesh_node_dim(m, hn[c], &e2) == 3 && has_geom)
				vol = e2;
		}
		if (along)
			continue;
		for (int fc = 0; fc < 6; fc++) {
			int32_t q[4];
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[fc][c]];
			if (!quad_has(q, n) || hex_adj_neighbor(a, h, fc) != -1)
				continue;
			for (int c = 0; c < 4; c++)
				for (int x = 0; x < 3; x++)
					fcen[x] += m->xyz[3 * (size_t)q[c] + x] / 4;
			int32_t s = face_surface(m, q);
			if (surf < 0)
				surf = s;
			else if (s != surf)
				mixed = 1;
			double nr[3];
			face_normal(m, q, nr);
			for (int x = 0; x < 3; x++)
				nsum[x] += nr[x];
			if (nf < 32)
				for (int c = 0; c < 4; c++)
					memcpy(qs + 12 * nf + 3 * c, m->xyz + 3 * (size_t)q[c], 3 * sizeof *qs);
			if (nf == 0)
				memcpy(n0, nr, sizeof n0);
			else if (n0[0] * nr[0] + n0[1] * nr[1] + n0[2] * nr[2] < cos(HEX_FEATURE_ANGLE_DEFAULT * 3.14159265358979323846 / 180))
				curved = 1;
			nf++;
		}
	}
	for (int x = 0; x < 3; x++)
		hc[x] /= nk ? nk : 1;
	if (nf == 0) { /* interior twin */
		double d[3];
		const double *p = m->xyz + 3 * (size_t)n;
		double h = sqrt((hc[0] - p[0]) * (hc[0] - p[0]) + (hc[1] - p[1]) * (hc[1] - p[1]) +
		                (hc[2] - p[2]) * (hc[2] - p[2]));
		if (cone_direction(m, fc_, ni, NULL, d))
			for (int x = 0; x < 3; x++)
				hc[x] = p[x] + h * d[x];
		memcpy(t->target, hc, sizeof hc);
		t->dim = 3, t->entity = dim == 3 ? ent : vol;
		t->same = !node_on_boundary(a, n);
		t->move = 3;
		return HEX_OK;
	}
	for (int x = 0; x < 3; x++)
		fcen[x] /= nf;
	/* Surface move: along the interface cone direction in the tangent plane when there is one
	 * (else toward the face centres), then back onto the boundary faces of K at the node, which
	 * keeps a planar surface exact. */
	double ftarget[3];
	memcpy(ftarget, fcen, sizeof ftarget);
	{
		double l = sqrt(nsum[0] * nsum[0] + nsum[1] * nsum[1] + nsum[2] * nsum[2]), d[3];
		const double *p = m->xyz + 3 * (size_t)n;
		double h = sqrt((fcen[0] - p[0]) * (fcen[0] - p[0]) + (fcen[1] - p[1]) * (fcen[1] - p[1]) +
		                (fcen[2] - p[2]) * (fcen[2] - p[2]));
		t->move = 2;
		memcpy(t->normal, nsum, sizeof nsum);
		if (l > 0) {
			for (int x = 0; x < 3; x++)
				nsum[x] /= l, t->normal[x] = nsum[x];
			if (cone_direction(m, fc_, ni, nsum, d))
				for (int x = 0; x < 3; x++)
					ftarget[x] = p[x] + h * d[x];
		}
		project_quads(qs, nf < 32 ? nf : 32, ftarget);
	}
	if (!has_geom) {
		if (curved)
			return hex_err_set(err, HEX_EREFUSED,
			                   "pillow: node %ld: the boundary bends here and the stream has no geometry "
			                   "section to say which curve or surface the new node may move along "
			                   "(classify it first: hexclassify)",
			                   (long)n + 1);
		memcpy(t->target, ftarget, sizeof ftarget);
		t->dim = 3, t->entity = 0;
		t->same = 1;
		return HEX_OK;
	}
	if (dim == 2) {
		memcpy(t->target, ftarget, sizeof ftarget);
		t->dim = 2, t->entity = ent;
		t->same = 1;
		return HEX_OK;
	}
	/* Curve or vertex: look for boundary edges of K along a curve with only K hexes. */
	int ncand = 0;
	int32_t cx = -1, ccurve = 0, seen[64];
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		int32_t h = a->list[j];
		if (!in[h])
			continue;
		const int32_t *hn = m->hex + 8 * (size_t)h;
		for (int e = 0; e < 12; e++) {
			int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
			if (u != n && v != n)
				continue;
			int32_t x = u == n ? v : u, xe, xd = hex_mesh_node_dim(m, x, &xe);
			int32_t curve = 0;
			if (dim == 1 && ((xd == 1 && xe == ent) || xd == 0))
				curve = ent;
			else if (dim == 0 && xd == 1)
				curve = xe;
			int dup = 0;
			for (int i = 0; i < ncand && i < 64; i++)
				dup |= seen[i] == x;
			if (!curve || dup)
				continue;
			int32_t hs[64];
			int k = hex_adj_edge_hexes(a, n, x, hs, 64), allk = k <= 64;
			for (int i = 0; i < k && i < 64; i++)
				allk &= in[hs[i]] != 0;
			int bnd = 0;
			hex_edge_valence(a, n, x, NULL, &bnd);
			if (!allk || !bnd)
				continue;
			if (ncand < 64)
				seen[ncand] = x;
			ncand++;
			cx = x, ccurve = curve;
		}
	}
	if (ncand == 1) {
		for (int c = 0; c < 3; c++)
			t->target[c] = 0.5 * (m->xyz[3 * (size_t)n + c] + m->xyz[3 * (size_t)cx + c]);
		t->move = 1, t->along = cx;
		t->dim = 1, t->entity = ccurve;
		t->same = dim == 1 && ccurve == ent;
		return HEX_OK;
	}
	if (ncand == 0 && !mixed && surf <= 0 && !curved) {
		/* The boundary faces of K at the node have no surface node (a thin feature: all
		 * their nodes lie on curves) but are flat: the surface is the one the other
		 * boundary faces at the node name, when they name exactly one. */
		for (int32_t j = a->off[n]; j < a->off[n + 1] && surf != -2; j++) {
			const int32_t *hn = m->hex + 8 * (size_t)a->list[j];
			for (int fc = 0; fc < 6; fc++) {
				int32_t q[4];
				for (int c = 0; c < 4; c++)
					q[c] = hn[hex_face_nodes[fc][c]];
				if (!quad_has(q, n) || hex_adj_neighbor(a, a->list[j], fc) != -1)
					continue;
				int32_t sf = face_surface(m, q);
				if (sf > 0 && surf > 0 && sf != surf)
					surf = -2;
				else if (sf > 0 && surf != -2)
					surf = sf;
			}
		}
	}
	if (ncand == 0 && !mixed && surf > 0) {
		memcpy(t->target, ftarget, sizeof ftarget);
		t->dim = 2, t->entity = surf;
		t->same = 0;
		return HEX_OK;
	}
	return hex_err_set(err, HEX_EREFUSED,
	                   "pillow: node %ld on a %s: ambiguous ownership (%d curves of the set meet it, "
	                   "its boundary faces lie on %s) so the new node has no single curve or surface to move along",
	                   (long)n + 1, dim == 0 ? "vertex" : "curve", ncand, mixed ? "several surfaces" : "no surface");
}

/* Append records to a node- or hex-attached section: new record i copies old record src[i]. */
static int extend_section(struct hex_section *s, size_t oldn, const int32_t *src, size_t nnew)
{
	if (s->count != oldn)
		return HEX_OK; /* malformed: leave it (the writer will complain) */
	if (hex_section_resize(s, oldn + nnew))
		return HEX_ENOMEM;
	size_t per = (size_t)s->ncomp;
	for (size_t i = 0; i < nnew; i++) {
		size_t d = oldn + i, o = (size_t)src[i];
		if (s->type == HEX_F64)
			memcpy(s->f64 + d * per, s->f64 + o * per, per * sizeof *s->f64);
		else if (s->type == HEX_I32)
			memcpy(s->i32 + d * per, s->i32 + o * per, per * sizeof *s->i32);
		else {
			const char *t = s->text[o] ? s->text[o] : "";
			size_t l = strlen(t) + 1;
			if (!(s->text[d] = malloc(l)))
				return HEX_ENOMEM;
			memcpy(s->text[d], t, l);
		}
	}
	return HEX_OK;
}

static struct hex_section *find_hexset(struct hex_mesh *m, const char *name)
{
	for (size_t i = 0; i < m->nsections; i++)
		if (strcmp(m->sections[i].keyword, HEX_SEC_SET) == 0 && m->sections[i].attach == HEX_ATTACH_HEXID &&
		    strcmp(m->sections[i].name, name) == 0)
			return &m->sections[i];
	return NULL;
}

static int write_hexset(struct hex_mesh *m, const char *name, const int32_t *ids, size_t n, int32_t first)
{
	struct hex_section *s = find_hexset(m, name);
	if (s) {
		if (s->type != HEX_I32 || s->ncomp != 1)
			return HEX_EDATA;
		if (hex_section_resize(s, n))
			return HEX_ENOMEM;
	} else if (!(s = hex_mesh_add_section(m, HEX_SEC_SET, name, HEX_ATTACH_HEXID, HEX_I32, 1, n)))
		return HEX_ENOMEM;
	for (size_t i = 0; i < n; i++)
		s->i32[i] = ids ? ids[i] : first + (int32_t)i;
	return HEX_OK;
}

/* ---------------------------------------------------------------- twin placement */

/* Scaled Jacobian as Verdict defines it for a hex: the minimum over the 8 corners and the
 * centre of the normalised determinant of the three edge (or principal axis) vectors;
 * -1 when one of them vanishes.  The objective of the twin optimisation. */
static double sj9(const double p[24])
{
	static const int cn[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
	                             {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
	double best = HUGE_VAL;
	for (int k = 0; k < 9; k++) {
		double v[3][3];
		if (k < 8)
			for (int j = 0; j < 3; j++)
				for (int x = 0; x < 3; x++)
					v[j][x] = p[3 * cn[k][j] + x] - p[3 * k + x];
		else
			for (int x = 0; x < 3; x++) {
				const double *q = p + x;
				v[0][x] = (q[3] + q[6] + q[15] + q[18]) - (q[0] + q[9] + q[12] + q[21]);
				v[1][x] = (q[6] + q[9] + q[18] + q[21]) - (q[0] + q[3] + q[12] + q[15]);
				v[2][x] = (q[12] + q[15] + q[18] + q[21]) - (q[0] + q[3] + q[6] + q[9]);
			}
		double l0 = sqrt(v[0][0] * v[0][0] + v[0][1] * v[0][1] + v[0][2] * v[0][2]);
		double l1 = sqrt(v[1][0] * v[1][0] + v[1][1] * v[1][1] + v[1][2] * v[1][2]);
		double l2 = sqrt(v[2][0] * v[2][0] + v[2][1] * v[2][1] + v[2][2] * v[2][2]);
		if (!(l0 > 0 && l1 > 0 && l2 > 0))
			return -1;
		double d = v[0][0] * (v[1][1] * v[2][2] - v[1][2] * v[2][1]) - v[0][1] * (v[1][0] * v[2][2] - v[1][2] * v[2][0]) +
		           v[0][2] * (v[1][0] * v[2][1] - v[1][1] * v[2][0]);
		d /= l0 * l1 * l2;
		best = d < best ? d : best;
	}
	return best;
}

/* A hex is acceptable when hexquality would count it neither inverted nor degenerate and its
 * scaled Jacobian is clearly positive: a corner flat up to rounding (a twin moved along a
 * curve that an interface quad continues) passes the sign tests by luck. */
#define HEX_PILLOW_SJ_MIN 1e-6
static int valid_hex(const double p[24])
{
	struct hex_metrics x;
	return hex_metrics_eval(p, 0, &x) == 0 && sj9(p) > HEX_PILLOW_SJ_MIN;
}

/* Everything the pillow of one shrink set needs, computed before the mesh changes. */
struct plan {
	struct hex_adj a;
	struct ivec K;
	struct iface f;
	struct twin *tw;
	double *pos;     /* twin coordinates */
	int32_t *newhex; /* 8 per quad: twins as nn0 + twin index, then the originals */
	int has_geom;
	/* hexes around each twin (CSR): ref >= 0 a hex of K, ref < 0 new hex -(ref + 1) */
	int32_t *toff, *tref;
	/* why it was refused: blocker kinds (enum hex_pillow_reason) and elements (n1 = -1: node) */
	struct ivec bkind, bn0, bn1;
};

static void plan_free(struct plan *p)
{
	iface_free(&p->f);
	hex_adj_free(&p->a);
	free(p->K.v), free(p->tw), free(p->pos), free(p->newhex), free(p->toff), free(p->tref);
	free(p->bkind.v), free(p->bn0.v), free(p->bn1.v);
	memset(p, 0, sizeof *p);
}

static int blocker(struct plan *p, int kind, int32_t n0, int32_t n1)
{
	return ivec_push(&p->bkind, kind) || ivec_push(&p->bn0, n0) || ivec_push(&p->bn1, n1);
}

/* Corner coordinates of a hex around a twin with the twins at their planned positions. */
static void plan_corners(const struct hex_mesh *m, const struct plan *p, int32_t ref, double out[24])
{
	size_t nn0 = m->nnodes;
	for (int c = 0; c < 8; c++) {
		const double *x;
		if (ref < 0) {
			int32_t n = p->newhex[8 * (size_t)(-(ref + 1)) + c];
			x = (size_t)n >= nn0 ? p->pos + 3 * ((size_t)n - nn0) : m->xyz + 3 * (size_t)n;
		} else {
			int32_t n = m->hex[8 * (size_t)ref + c], ti = hexi_kmap_find(&p->f.nodes, (uint64_t)(uint32_t)n);
			x = ti >= 0 ? p->pos + 3 * (size_t)ti : m->xyz + 3 * (size_t)n;
		}
		memcpy(out + 3 * c, x, 3 * sizeof *out);
	}
}

/* The worst scaled Jacobian of the hexes around twin ti. */
static double twin_objective(const struct hex_mesh *m, const struct plan *p, int32_t ti)
{
	double worst = HUGE_VAL, c[24];
	for (int32_t j = p->toff[ti]; j < p->toff[ti + 1]; j++) {
		plan_corners(m, p, p->tref[j], c);
		double s = sj9(c);
		worst = s < worst ? s : worst;
	}
	return worst;
}

/* Boundary faces of K at node n (flat, 12 doubles each), at most max. */
static int k_faces_at(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *in, int32_t n,
                      double *qs, int max)
{
	int nf = 0;
	for (int32_t j = a->off[n]; j < a->off[n + 1] && nf < max; j++) {
		int32_t h = a->list[j];
		if (!in[h])
			continue;
		const int32_t *hn = m->hex + 8 * (size_t)h;
		for (int fc = 0; fc < 6 && nf < max; fc++) {
			int32_t q[4];
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[fc][c]];
			if (!quad_has(q, n) || hex_adj_neighbor(a, h, fc) != -1)
				continue;
			for (int c = 0; c < 4; c++)
				memcpy(qs + 12 * nf + 3 * c, m->xyz + 3 * (size_t)q[c], 3 * sizeof *qs);
			nf++;
		}
	}
	return nf;
}

/* Pattern search for one twin: raise the worst scaled Jacobian of its hexes by moving it
 * within its entity (freely inside, within the boundary faces of K on a surface, along the
 * curve edge on a curve).  Steps along fixed directions, halved when none improves;
 * deterministic. */
static void twin_optimise(const struct hex_mesh *m, struct plan *p, const uint8_t *in, int32_t ti, double step)
{
	struct twin *t = &p->tw[ti];
	int32_t n = p->f.qnode.v[ti];
	const double *o = m->xyz + 3 * (size_t)n;
	double *x = p->pos + 3 * (size_t)ti;
	double dir[6][3], qs[12 * 32];
	int nd = 0, nf = 0;
	if (t->move == 1) {
		const double *b = m->xyz + 3 * (size_t)t->along;
		double l = sqrt((b[0] - o[0]) * (b[0] - o[0]) + (b[1] - o[1]) * (b[1] - o[1]) + (b[2] - o[2]) * (b[2] - o[2]));
		if (!(l > 0))
			return;
		for (int c = 0; c < 3; c++)
			dir[0][c] = (b[c] - o[c]) / l, dir[1][c] = -dir[0][c];
		nd = 2;
	} else if (t->move == 2) {
		const double *nr = t->normal;
		double u[3] = {1, 0, 0};
		if (fabs(nr[0]) > 0.6)
			u[0] = 0, u[1] = 1;
		double d = u[0] * nr[0] + u[1] * nr[1] + u[2] * nr[2];
		for (int c = 0; c < 3; c++)
			u[c] -= d * nr[c];
		double l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
		if (!(l > 0))
			return;
		double v[3] = {nr[1] * u[2] - nr[2] * u[1], nr[2] * u[0] - nr[0] * u[2], nr[0] * u[1] - nr[1] * u[0]};
		double lv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
		for (int c = 0; c < 3; c++) {
			dir[0][c] = u[c] / l, dir[1][c] = -u[c] / l;
			dir[2][c] = v[c] / lv, dir[3][c] = -v[c] / lv;
		}
		nd = 4;
		nf = k_faces_at(m, &p->a, in, n, qs, 32);
	} else {
		memset(dir, 0, sizeof dir);
		for (int c = 0; c < 3; c++)
			dir[2 * c][c] = 1, dir[2 * c + 1][c] = -1;
		nd = 6;
	}
	double best = twin_objective(m, p, ti), cur[3], h = step;
	memcpy(cur, x, sizeof cur);
	for (int it = 0; it < 40 && h > 1e-3 * step; it++) {
		int bd = -1;
		double bx[3], bv = best;
		for (int d = 0; d < nd; d++) {
			double y[3];
			for (int c = 0; c < 3; c++)
				y[c] = cur[c] + h * dir[d][c];
			if (t->move == 1) { /* stay strictly inside the edge */
				const double *b = m->xyz + 3 * (size_t)t->along;
				double l2 = 0, s = 0;
				for (int c = 0; c < 3; c++)
					l2 += (b[c] - o[c]) * (b[c] - o[c]), s += (y[c] - o[c]) * (b[c] - o[c]);
				if (!(s > 0.02 * l2 && s < 0.98 * l2))
					continue;
			} else if (t->move == 2 && nf) {
				project_quads(qs, nf, y);
			}
			memcpy(x, y, sizeof y);
			double v = twin_objective(m, p, ti);
			if (v > bv + 1e-12)
				bv = v, bd = d, memcpy(bx, y, sizeof bx);
		}
		if (bd >= 0)
			best = bv, memcpy(cur, bx, sizeof cur);
		else
			h *= 0.5;
	}
	memcpy(x, cur, sizeof cur);
}

/* The hexes a placement must keep valid that it does not: new hexes, and hexes of K touching a
 * twin that were valid before.  Lists them as refs; returns the count. */
static int plan_bad_hexes(const struct hex_mesh *m, struct plan *p, struct ivec *bad)
{
	bad->n = 0;
	for (size_t i = 0; i < p->f.qhex.n; i++) {
		double c[24];
		plan_corners(m, p, -(int32_t)i - 1, c);
		if (!valid_hex(c) && ivec_push(bad, -(int32_t)i - 1))
			return -1;
	}
	for (size_t i = 0; i < p->K.n; i++) {
		int32_t h = p->K.v[i];
		const int32_t *hn = m->hex + 8 * (size_t)h;
		int touched = 0;
		for (int c = 0; c < 8; c++)
			touched |= hexi_kmap_find(&p->f.nodes, (uint64_t)(uint32_t)hn[c]) >= 0;
		if (!touched)
			continue;
		double c[24], c0[24];
		plan_corners(m, p, h, c);
		hex_corners(m, h, c0);
		if (!valid_hex(c) && valid_hex(c0) && ivec_push(bad, h))
			return -1;
	}
	return 0;
}

/* Place the twins: the offset rule, halving the moves of the twins of a hex that would not be
 * valid (16 rounds); where that is not enough, the pattern search on the twins of the hexes
 * still invalid and, round by round, of the hexes that become invalid.  On failure lists
 * fold blockers: for each invalid hex, its twin with the worst hexes. */
static int plan_place(const struct hex_mesh *m, struct plan *p, const uint8_t *in, double offset,
                      struct hex_err *err)
{
	size_t nt = p->f.qnode.n, nn0 = m->nnodes, nh0 = m->nhexes;
	double *scale = malloc((nt + 1) * sizeof *scale);
	uint8_t *halve = calloc(nt + 1, 1), *active = calloc(nt + 1, 1);
	struct ivec bad = {0};
	int rc = HEX_OK;
	if (!scale || !halve || !active)
		goto oom;
	for (size_t i = 0; i < nt; i++)
		scale[i] = offset;
	for (int attempt = 0; attempt < 16; attempt++) {
		for (size_t i = 0; i < nt; i++) {
			const double *o = m->xyz + 3 * (size_t)p->f.qnode.v[i];
			if (halve[i])
				scale[i] *= 0.5, halve[i] = 0;
			for (int c = 0; c < 3; c++)
				p->pos[3 * i + c] = o[c] + scale[i] * (p->tw[i].target[c] - o[c]);
		}
		if (plan_bad_hexes(m, p, &bad))
			goto oom;
		if (!bad.n)
			break;
		for (size_t b = 0; b < bad.n; b++) {
			int32_t ref = bad.v[b];
			for (int c = 0; c < 8; c++) {
				int32_t n = ref < 0 ? p->newhex[8 * (size_t)(-(ref + 1)) + c] : m->hex[8 * (size_t)ref + c];
				int32_t ti = ref < 0 ? ((size_t)n >= nn0 ? (int32_t)((size_t)n - nn0) : -1)
				                     : hexi_kmap_find(&p->f.nodes, (uint64_t)(uint32_t)n);
				if (ti >= 0)
					halve[ti] = 1;
			}
		}
	}
	/* The optimisation, from where the halving left the twins, when the offset rule could not
	 * keep every hex valid: the twins of the hexes still invalid and, sweep by sweep, of the
	 * hexes that become so.  (Where the rule works its placement stands: the downstream
	 * smoothing evens the layer out.) */
	for (int sweep = 0; sweep < 12 && bad.n; sweep++) {
		for (size_t b = 0; b < bad.n; b++) {
			int32_t ref = bad.v[b];
			for (int c = 0; c < 8; c++) {
				int32_t n = ref < 0 ? p->newhex[8 * (size_t)(-(ref + 1)) + c] : m->hex[8 * (size_t)ref + c];
				int32_t ti = ref < 0 ? ((size_t)n >= nn0 ? (int32_t)((size_t)n - nn0) : -1)
				                     : hexi_kmap_find(&p->f.nodes, (uint64_t)(uint32_t)n);
				if (ti >= 0)
					active[ti] = 1;
			}
		}
		for (size_t i = 0; i < nt; i++) {
			if (!active[i])
				continue;
			const double *o = m->xyz + 3 * (size_t)p->f.qnode.v[i];
			double d = 0;
			for (int c = 0; c < 3; c++)
				d += (p->tw[i].target[c] - o[c]) * (p->tw[i].target[c] - o[c]);
			twin_optimise(m, p, in, (int32_t)i, 0.5 * offset * sqrt(d));
		}
		if (plan_bad_hexes(m, p, &bad))
			goto oom;
	}
	if (!bad.n)
		goto done;
	for (size_t b = 0; b < bad.n; b++) {
		int32_t ref = bad.v[b], worst = -1;
		double wv = HUGE_VAL;
		for (int c = 0; c < 8; c++) {
			int32_t n = ref < 0 ? p->newhex[8 * (size_t)(-(ref + 1)) + c] : m->hex[8 * (size_t)ref + c];
			int32_t ti = ref < 0 ? ((size_t)n >= nn0 ? (int32_t)((size_t)n - nn0) : -1)
			                     : hexi_kmap_find(&p->f.nodes, (uint64_t)(uint32_t)n);
			if (ti < 0)
				continue;
			/* a node where no direction enters K on the positive side of every interface
			 * quad (a fold of the interface itself) goes first, then the worst hexes */
			double d[3], v = twin_objective(m, p, ti) + (cone_direction(m, &p->f, ti, NULL, d) ? 4 : 0);
			if (v < wv)
				wv = v, worst = ti;
		}
		if (worst >= 0 && blocker(p, HEX_PILLOW_FOLD, p->f.qnode.v[worst], -1))
			goto oom;
	}
	{
		int32_t ref = bad.v[0];
		long hid = ref < 0 ? (long)(nh0 + (size_t)(-(ref + 1))) + 1 : (long)ref + 1;
		rc = hex_err_set(err, HEX_EREFUSED,
		                 "pillow: no placement of the new nodes keeps %s hex %ld valid: the interface "
		                 "folds at node %ld (%zu such hexes)",
		                 ref < 0 ? "new" : "region", hid, p->bn0.n ? (long)p->bn0.v[0] + 1 : 0L, bad.n);
	}
	goto out;
oom:
	rc = nomem(err);
	goto out;
done:
	rc = HEX_OK;
out:
	free(scale), free(halve), free(active), free(bad.v);
	return rc;
}

/* The interior edges a pillow of a manifold interface would make outside valence 3..5,
 * counted before it runs (ALGORITHMS.md 2.1).  An interface edge with k_in hexes of K and
 * k_out outside it, in c interface quads, becomes two edges: the original, around which the
 * outside hexes and one new hex per quad lie (k_out + c), and its twin, around which the K
 * hexes and the same new hexes lie (k_in + c).  Each interface node n gets the edge n-twin,
 * around which lie the new hexes of the interface quads at n (as many as those quads).  No
 * other edge changes its hexes.  The original stays interior iff it was; the twin too, or
 * always along the boundary (the K faces on the boundary get covered); the edge n-twin iff
 * every interface edge at n has two quads (the new hexes close up around it).
 * Lists each offending element once: an interface edge whose two edges hold more such
 * valences than the edge held before (n0 < n1), or a node (n1 = -1), with the valence;
 * *net: the change in the number of interior edges outside 3..5 over the whole mesh. */
static int valence_bad(int v) { return v < 3 || v > 5; }

static int valence_problems(const struct plan *p, const uint8_t *in, int along, struct ivec *n0s,
                            struct ivec *n1s, struct ivec *vals, long *net)
{
	long change = 0;
	const struct iface *f = &p->f;
	uint8_t *rim = calloc(f->qnode.n + 1, 1);
	if (!rim)
		return -1;
	for (size_t e = 0; e < f->ecount.n; e++) {
		int32_t a = f->enodes.v[2 * e], b = f->enodes.v[2 * e + 1], c = f->ecount.v[e];
		if (c == 1) {
			rim[hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)a)] = 1;
			rim[hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)b)] = 1;
		}
		int32_t hs[256];
		int k = hex_adj_edge_hexes(&p->a, a, b, hs, 256), kin = 0, bnd = 0;
		for (int i = 0; i < k && i < 256; i++)
			kin += in[hs[i]] != 0;
		hex_edge_valence(&p->a, a, b, NULL, &bnd);
		int outer = k - kin + c, inner = kin + c;
		int before = !bnd && valence_bad(k);
		int after = (!bnd && valence_bad(outer)) + ((!bnd || along) && valence_bad(inner));
		change += after - before;
		if (after > before)
			if (ivec_push(n0s, a) || ivec_push(n1s, b) ||
			    ivec_push(vals, !bnd && valence_bad(outer) ? outer : inner))
				goto oom;
	}
	for (size_t i = 0; i < f->qnode.n; i++) {
		int deg = f->noff[i + 1] - f->noff[i];
		if (!rim[i] && valence_bad(deg)) {
			change++;
			if (ivec_push(n0s, f->qnode.v[i]) || ivec_push(n1s, -1) || ivec_push(vals, deg))
				goto oom;
		}
	}
	if (net)
		*net = change;
	free(rim);
	return 0;
oom:
	free(rim);
	return -1;
}

/* Plan the pillow of the shrink set: the interface, its validity, the twins and their
 * positions.  HEX_EREFUSED with blockers listed when an adjustment of the set could help. */
static int plan_build(const struct hex_mesh *m, const uint8_t *shrink, int along, double offset, int check_valence,
                      struct plan *p, struct hex_err *err)
{
	struct ivec be = {0}, bn = {0}, vn0 = {0}, vn1 = {0}, vv = {0};
	memset(p, 0, sizeof *p);
	int rc = k_from_mask(m, shrink, &p->K, err);
	if (rc)
		return rc;
	if (p->K.n == 0)
		return hex_err_set(err, HEX_EARG, "pillow: the shrink set is empty");
	if ((rc = local_adj(m, &p->K, &p->a, err)))
		return rc;
	if ((rc = iface_build(&p->a, shrink, &p->K, along, &p->f, err)))
		return rc;
	struct iface *f = &p->f;
	size_t nq = f->qhex.n, nt = f->qnode.n;
	if (nq == 0)
		return hex_err_hint(err, HEX_EREFUSED, HEX_HINT_ALONG_BOUNDARY,
		                    "pillow: the set has no interface (it is the whole mesh)");
	if (iface_problems(f, along, &be, &bn))
		goto oom;
	if (be.n || bn.n) {
		for (size_t i = 0; i < be.n; i++)
			if (blocker(p, HEX_PILLOW_NONMANIFOLD, f->enodes.v[2 * (size_t)be.v[i]],
			            f->enodes.v[2 * (size_t)be.v[i] + 1]))
				goto oom;
		for (size_t i = 0; i < bn.n; i++)
			if (blocker(p, HEX_PILLOW_PINCHED, bn.v[i], -1))
				goto oom;
		if (be.n) {
			int32_t e = be.v[0];
			const int32_t *q = f->quad.v + 4 * (size_t)f->equad.v[e];
			rc = hex_err_set(err, HEX_EREFUSED,
			                 "pillow: the interface is not a manifold surface: edge %ld,%ld lies in %d "
			                 "interface faces (one is %ld,%ld,%ld,%ld); %zu such edges, %zu pinched nodes",
			                 (long)f->enodes.v[2 * (size_t)e] + 1, (long)f->enodes.v[2 * (size_t)e + 1] + 1,
			                 f->ecount.v[e], (long)q[0] + 1, (long)q[1] + 1, (long)q[2] + 1, (long)q[3] + 1,
			                 be.n, bn.n);
		} else {
			int32_t n = bn.v[0], ni = hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)n);
			const int32_t *q = f->quad.v + 4 * (size_t)f->nlist[f->noff[ni]];
			rc = hex_err_set(err, HEX_EREFUSED,
			                 "pillow: the interface is not a manifold surface: it is pinched at node %ld "
			                 "(its interface faces, e.g. %ld,%ld,%ld,%ld, form %d separate pieces); %zu such nodes",
			                 (long)n + 1, (long)q[0] + 1, (long)q[1] + 1, (long)q[2] + 1, (long)q[3] + 1,
			                 node_pieces(f, ni), bn.n);
		}
		goto out;
	}
	/* Edge valences before geometry: an adjustment for them changes the set anyway. */
	if (check_valence) {
		if (valence_problems(p, shrink, along, &vn0, &vn1, &vv, NULL))
			goto oom;
		for (size_t i = 0; i < vn0.n; i++)
			if (blocker(p, HEX_PILLOW_VALENCE, vn0.v[i], vn1.v[i]))
				goto oom;
		if (vn0.n) {
			if (vn1.v[0] >= 0)
				rc = hex_err_set(err, HEX_EREFUSED,
				                 "pillow: the pillow would make interior edges of valence outside 3..5: "
				                 "edge %ld,%ld would become one of valence %d; %zu such places",
				                 (long)vn0.v[0] + 1, (long)vn1.v[0] + 1, vv.v[0], vn0.n);
			else
				rc = hex_err_set(err, HEX_EREFUSED,
				                 "pillow: the pillow would make interior edges of valence outside 3..5: "
				                 "node %ld and its twin would join an edge of valence %d; %zu such places",
				                 (long)vn0.v[0] + 1, vv.v[0], vn0.n);
			goto out;
		}
	}
	const struct hex_section *geom = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	p->has_geom = geom && geom->attach == HEX_ATTACH_NODE && geom->type == HEX_I32 && geom->ncomp >= 2 &&
	              geom->count == m->nnodes;
	p->tw = calloc(nt + 1, sizeof *p->tw);
	p->pos = malloc((3 * nt + 1) * sizeof *p->pos);
	p->newhex = malloc((8 * nq + 1) * sizeof *p->newhex);
	p->toff = calloc(nt + 2, sizeof *p->toff);
	if (!p->tw || !p->pos || !p->newhex || !p->toff)
		goto oom;
	struct hex_err first = {0};
	for (size_t i = 0; i < nt; i++) {
		struct hex_err e1 = {0};
		if (twin_place(m, &p->a, shrink, along, f, (int32_t)i, p->has_geom, &p->tw[i], &e1) == HEX_OK)
			continue;
		if (!p->bkind.n)
			first = e1;
		if (blocker(p, HEX_PILLOW_BOUNDARY, f->qnode.v[i], -1))
			goto oom;
	}
	if (p->bkind.n) {
		*err = first;
		rc = HEX_EREFUSED;
		goto out;
	}
	size_t nn0 = m->nnodes;
	for (size_t i = 0; i < nq; i++) {
		const int32_t *q = f->quad.v + 4 * i;
		for (int c = 0; c < 4; c++) {
			p->newhex[8 * i + c] = (int32_t)(nn0 + (size_t)hexi_kmap_find(&f->nodes, (uint64_t)(uint32_t)q[c]));
			p->newhex[8 * i + 4 + c] = q[c];
		}
	}
	/* Hexes around each twin: its new hexes (one per interface quad at the node) and the
	 * hexes of K at the node. */
	for (size_t i = 0; i < nt; i++) {
		int32_t n = f->qnode.v[i], k = f->noff[i + 1] - f->noff[i];
		for (int32_t j = p->a.off[n]; j < p->a.off[n + 1]; j++)
			k += shrink[p->a.list[j]] != 0;
		p->toff[i + 1] = p->toff[i] + k;
	}
	if (!(p->tref = malloc(((size_t)p->toff[nt] + 1) * sizeof *p->tref)))
		goto oom;
	for (size_t i = 0; i < nt; i++) {
		int32_t n = f->qnode.v[i], k = p->toff[i];
		for (int32_t j = f->noff[i]; j < f->noff[i + 1]; j++)
			p->tref[k++] = -f->nlist[j] - 1;
		for (int32_t j = p->a.off[n]; j < p->a.off[n + 1]; j++)
			if (shrink[p->a.list[j]])
				p->tref[k++] = p->a.list[j];
	}
	rc = plan_place(m, p, shrink, offset, err);
	goto out;
oom:
	rc = nomem(err);
out:
	free(be.v), free(bn.v), free(vn0.v), free(vn1.v), free(vv.v);
	return rc;
}

const char *const hex_pillow_reason_names[HEX_PILLOW_NREASONS] = {"non-manifold edges", "pinched nodes",
                                                                   "boundary feature", "fold",
                                                                   "edge valence"};

int hex_pillow(struct hex_mesh *m, const uint8_t *shrink, const struct hex_pillow_opts *o,
               struct hex_err *err)
{
	struct hex_pillow_opts def;
	if (!o) {
		hex_pillow_defaults(&def);
		o = &def;
	}
	if (!(o->offset > 0 && o->offset < 1))
		return hex_err_set(err, HEX_EARG, "pillow: offset %g out of range (want 0 < F < 1)", o->offset);
	const char *rname = o->region_name && *o->region_name ? o->region_name : "region";
	const char *pname = o->pillow_name && *o->pillow_name ? o->pillow_name : "pillow";
	if (strcmp(rname, pname) == 0)
		return hex_err_set(err, HEX_EARG, "pillow: the region and pillow sets need different names");
	for (int w = 0; w < 2; w++) {
		struct hex_section *s = find_hexset(m, w ? pname : rname);
		if (s && (s->type != HEX_I32 || s->ncomp != 1))
			return hex_err_set(err, HEX_EDATA, "pillow: hex set '%s' is not i32x1", s->name);
	}
	struct plan p;
	int32_t *kmap = NULL;
	int rc = plan_build(m, shrink, o->along_boundary != 0, o->offset, 0, &p, err);
	if (rc)
		goto out;
	struct iface *fp = &p.f;
	struct twin *tw = p.tw;
	size_t nq = fp->qhex.n, nt = fp->qnode.n, nn0 = m->nnodes, nh0 = m->nhexes;
	/* Everything is decided: change the mesh. */
	if (hex_mesh_reserve(m, nn0 + nt, nh0 + nq)) {
		rc = nomem(err);
		goto out;
	}
	kmap = malloc((nt > nq ? nt : nq) * sizeof *kmap + 1);
	if (!kmap) {
		rc = nomem(err);
		goto out;
	}
	for (size_t i = 0; i < nt; i++)
		kmap[i] = fp->qnode.v[i];
	for (size_t s = 0; s < m->nsections; s++) {
		struct hex_section *sec = &m->sections[s];
		if (sec->attach == HEX_ATTACH_NODE && extend_section(sec, nn0, kmap, nt)) {
			rc = nomem(err);
			goto out;
		}
	}
	for (size_t s = 0; s < m->nsections; s++) {
		struct hex_section *sec = &m->sections[s];
		if (sec->attach == HEX_ATTACH_HEX && extend_section(sec, nh0, fp->qhex.v, nq)) {
			rc = nomem(err);
			goto out;
		}
	}
	/* Node sets: a twin joins the node sets of its original when it stays on the same entity
	 * (an interior twin of an interior node, a surface twin on the same surface, a curve twin
	 * on the same curve); a twin that leaves the boundary, a curve or a vertex does not. */
	for (size_t s = 0; s < m->nsections; s++) {
		struct hex_section *sec = &m->sections[s];
		if (strcmp(sec->keyword, HEX_SEC_SET) || sec->attach != HEX_ATTACH_NODEID || sec->type != HEX_I32 ||
		    sec->ncomp != 1)
			continue;
		size_t n0 = sec->count, extra = 0;
		for (size_t i = 0; i < n0; i++) {
			int32_t ti = hexi_kmap_find(&fp->nodes, (uint64_t)(uint32_t)sec->i32[i]);
			extra += ti >= 0 && tw[ti].same;
		}
		if (!extra)
			continue;
		if (hex_section_resize(sec, n0 + extra)) {
			rc = nomem(err);
			goto out;
		}
		size_t k = n0;
		for (size_t i = 0; i < n0; i++) {
			int32_t ti = hexi_kmap_find(&fp->nodes, (uint64_t)(uint32_t)sec->i32[i]);
			if (ti >= 0 && tw[ti].same)
				sec->i32[k++] = (int32_t)(nn0 + (size_t)ti);
		}
	}
	if (p.has_geom) {
		struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
		for (size_t i = 0; i < nt; i++) {
			g->i32[(size_t)g->ncomp * (nn0 + i)] = tw[i].dim;
			g->i32[(size_t)g->ncomp * (nn0 + i) + 1] = tw[i].entity;
		}
	}
	for (size_t i = 0; i < nt; i++)
		hex_mesh_add_node(m, p.pos[3 * i], p.pos[3 * i + 1], p.pos[3 * i + 2]);
	for (size_t i = 0; i < p.K.n; i++) {
		int32_t *hn = m->hex + 8 * (size_t)p.K.v[i];
		for (int c = 0; c < 8; c++) {
			int32_t ti = hexi_kmap_find(&fp->nodes, (uint64_t)(uint32_t)hn[c]);
			if (ti >= 0)
				hn[c] = (int32_t)(nn0 + (size_t)ti);
		}
	}
	for (size_t i = 0; i < nq; i++)
		hex_mesh_add_hex(m, p.newhex + 8 * i);
	if (write_hexset(m, rname, p.K.v, p.K.n, 0) || write_hexset(m, pname, NULL, nq, (int32_t)nh0)) {
		rc = hex_err_set(err, HEX_EDATA, "pillow: cannot write the hex sets '%s' and '%s'", rname, pname);
		goto out;
	}
	if (!hex_mesh_find(m, HEX_SEC_COARSENING, NULL)) {
		struct hex_section *c =
			hex_mesh_add_section(m, HEX_SEC_COARSENING, "-", HEX_ATTACH_GLOBAL, HEX_I32, 2, 1);
		if (!c) {
			rc = nomem(err);
			goto out;
		}
		c->i32[0] = (int32_t)p.K.n, c->i32[1] = (int32_t)nh0;
	}
	rc = HEX_OK;
out:
	plan_free(&p);
	free(kmap);
	return rc;
}

/* ---------------------------------------------------------------- adjusting the set */

/* Hexes around a blocker: around edge n0,n1 when n1 >= 0, else around node n0. */
static int blocker_hexes(const struct plan *p, int32_t n0, int32_t n1, struct ivec *out)
{
	out->n = 0;
	if (n1 >= 0) {
		int32_t hs[256];
		int k = hex_adj_edge_hexes(&p->a, n0, n1, hs, 256);
		for (int i = 0; i < k && i < 256; i++)
			if (ivec_push(out, hs[i]))
				return -1;
		return 0;
	}
	for (int32_t j = p->a.off[n0]; j < p->a.off[n0 + 1]; j++)
		if (ivec_push(out, p->a.list[j]))
			return -1;
	return 0;
}

/* What the one-ring rule allows a hex (hex_pillow_adjust): joining if it shares a node with
 * the given set (or was in it), leaving if it shares a node with a hex outside it (or was
 * not in it), at most twice in all. */
struct ring {
	const uint8_t *nk0, *nout0, *k0, *changes;
	int fill_only;
};

static int ring_may_change(const struct hex_mesh *m, const struct ring *r, const uint8_t *in, int32_t h)
{
	const int32_t *hn = m->hex + 8 * (size_t)h;
	int near = 0, rim = 0;
	for (int c = 0; c < 8; c++)
		near |= r->nk0[hn[c]], rim |= r->nout0[hn[c]];
	if (r->changes[h] >= 2)
		return 0;
	return in[h] ? !r->fill_only && (rim || !r->k0[h]) : near || r->k0[h];
}

/* An ear of the interface at node n: a hex at n two of whose three faces at n are interface
 * quads.  Changing its side takes the edge those two faces share off the interface and
 * shortens the ring of interface quads around n by one (a node in more than five of them
 * would be joined to its twin by an edge of valence 6 or more); at its other two edges at n
 * one more hex lies on its new side.  The ear the ring rule allows whose change keeps those
 * two edges' pillow valences in 3..5, else any allowed ear; joins first, then lower ids;
 * -1 if there is none. */
static int32_t node_ear(const struct hex_mesh *m, const struct plan *p, const uint8_t *in, int along, int32_t n,
                        const struct ring *r)
{
	int32_t best = -1;
	int best_score = 1 << 30;
	for (int32_t j = p->a.off[n]; j < p->a.off[n + 1]; j++) {
		int32_t h = p->a.list[j];
		const int32_t *hn = m->hex + 8 * (size_t)h;
		int nif = 0;
		int32_t far[2] = {-1, -1}, shared = -1;
		for (int fc = 0; fc < 6; fc++) {
			int32_t q[4];
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[fc][c]];
			if (!quad_has(q, n))
				continue;
			int32_t nb = hex_adj_neighbor(&p->a, h, fc);
			if (!(nb >= 0 ? (in[nb] != 0) != (in[h] != 0) : along && in[h]))
				continue;
			int c = 0;
			while (q[c] != n)
				c++;
			int32_t x = q[(c + 1) % 4], y = q[(c + 3) % 4];
			if (nif == 0)
				far[0] = x, far[1] = y;
			else if (nif == 1) /* the edge both faces hold is shared; the others stay */
				shared = x == far[0] || x == far[1] ? x : y, far[far[0] == shared ? 0 : 1] = x == shared ? y : x;
			nif++;
		}
		if (nif != 2 || shared < 0 || !ring_may_change(m, r, in, h))
			continue;
		int score = 0;
		for (int e = 0; e < 2; e++) {
			int32_t hs[256];
			int k = hex_adj_edge_hexes(&p->a, n, far[e], hs, 256), kin = 0, bnd = 0;
			for (int i = 0; i < k && i < 256; i++)
				kin += in[hs[i]] != 0;
			kin += in[h] ? -1 : 1;
			hex_edge_valence(&p->a, n, far[e], NULL, &bnd);
			score += (!bnd && kin > 0 && kin < k && valence_bad(k - kin + 2)) +
			         ((!bnd || along) && kin > 0 && kin < k && valence_bad(kin + 2));
		}
		score = 2 * score + (in[h] != 0);
		if (score < best_score)
			best_score = score, best = h;
	}
	return best;
}

static int adjust_run(const struct hex_mesh *m, uint8_t *shrink, const struct hex_pillow_opts *o, int fill_only,
                      int valences, int ears, struct hex_pillow_adjustment *adj, struct hex_err *err)
{
	memset(adj, 0, sizeof *adj);
	/* One ring: a hex may join only if it shares a node with the given set K0, leave only if
	 * it shares a node with a hex outside K0; either way it may go back to its given state,
	 * and it changes at most twice, so the rounds cannot cycle for long. */
	uint8_t *nk0 = calloc(m->nnodes + 1, 1), *nout0 = calloc(m->nnodes + 1, 1);
	uint8_t *k0 = malloc(m->nhexes + 1), *changes = calloc(m->nhexes + 1, 1), *why = calloc(m->nhexes + 1, 1);
	struct ivec around = {0};
	struct plan p;
	memset(&p, 0, sizeof p);
	int rc;
	if (!nk0 || !nout0 || !k0 || !changes || !why) {
		rc = nomem(err);
		goto out;
	}
	size_t nk = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		uint8_t *mk = shrink[h] ? nk0 : nout0;
		k0[h] = shrink[h] != 0;
		nk += k0[h];
		for (int c = 0; c < 8; c++)
			mk[m->hex[8 * h + c]] = 1;
	}
	struct ring ring = {nk0, nout0, k0, changes, fill_only};
	int check_valence = valences;
	for (int round = 0;; round++) {
		plan_free(&p);
		rc = plan_build(m, shrink, o->along_boundary != 0, o->offset, check_valence, &p, err);
		if (rc != HEX_EREFUSED || !p.bkind.n)
			break;
		if (round == 64) {
			char msg[sizeof err->msg];
			snprintf(msg, sizeof msg, "%s", err->msg);
			rc = hex_err_set(err, HEX_EREFUSED, "%s; still so after 64 rounds of adjusting the region", msg);
			break;
		}
		adj->rounds = round + 1;
		size_t changed = 0;
		int32_t stuck = -1;
		for (size_t b = 0; b < p.bkind.n; b++) {
			int kind = p.bkind.v[b];
			if (blocker_hexes(&p, p.bn0.v[b], p.bn1.v[b], &around)) {
				rc = nomem(err);
				goto out;
			}
			size_t nin = 0, nout = 0;
			/* first choice: hexes not changed yet, within the ring; else a hex may also go
			 * back to its given state, once */
			int can_add = 1, can_drop = !fill_only, back_add = 1, back_drop = !fill_only;
			for (size_t i = 0; i < around.n; i++) {
				int32_t h = around.v[i];
				const int32_t *hn = m->hex + 8 * (size_t)h;
				int near = 0, rim = 0;
				for (int c = 0; c < 8; c++)
					near |= nk0[hn[c]], rim |= nout0[hn[c]];
				if (shrink[h]) {
					nin++;
					can_drop &= !changes[h] && rim;
					back_drop &= changes[h] < 2 && (!k0[h] || rim);
				} else {
					nout++;
					can_add &= !changes[h] && near;
					back_add &= changes[h] < 2 && (k0[h] || near);
				}
			}
			if (!nin || !nout)
				continue; /* an earlier change this round took it off the interface */
			if (nin >= nk)
				can_drop = back_drop = 0;
			if (!can_add && !can_drop)
				can_add = back_add, can_drop = back_drop;
			int add = can_add && (!can_drop || nout <= nin);
			if (ears && kind == HEX_PILLOW_VALENCE && p.bn1.v[b] < 0 && (add ? nout : can_drop ? nin : 9) > 4) {
				/* A node in too many interface quads, where taking all its hexes to one
				 * side would change more than a 2x2x2 corner: one ear a round instead. */
				int32_t ni = hexi_kmap_find(&p.f.nodes, (uint64_t)(uint32_t)p.bn0.v[b]);
				int32_t h = ni >= 0 && p.f.noff[ni + 1] - p.f.noff[ni] > 5
				                    ? node_ear(m, &p, shrink, o->along_boundary != 0, p.bn0.v[b], &ring)
				                    : -1;
				if (h >= 0 && (!shrink[h] || nk > 1)) {
					shrink[h] = !shrink[h], changes[h]++, why[h] = (uint8_t)kind, changed++;
					nk += shrink[h] ? 1 : (size_t)-1;
					continue;
				}
			}
			if (!add && !can_drop) {
				if (stuck < 0)
					stuck = (int32_t)b;
				continue;
			}
			for (size_t i = 0; i < around.n; i++) {
				int32_t h = around.v[i];
				if (!shrink[h] == !add)
					continue;
				shrink[h] = (uint8_t)add, changes[h]++, why[h] = (uint8_t)kind, changed++;
				nk += add ? 1 : (size_t)-1;
			}
		}
		if (!changed && p.bkind.v[0] == HEX_PILLOW_VALENCE) {
			/* Valences no change within the ring removes: pillow with them, and say so. */
			check_valence = 0;
			continue;
		}
		if (!changed) {
			int32_t b = stuck >= 0 ? stuck : 0;
			char msg[sizeof err->msg];
			snprintf(msg, sizeof msg, "%s", err->msg);
			if (p.bn1.v[b] >= 0)
				rc = hex_err_set(err, HEX_EREFUSED, "%s; the region cannot be adjusted at edge %ld,%ld within one ring of it",
				                 msg, (long)p.bn0.v[b] + 1, (long)p.bn1.v[b] + 1);
			else
				rc = hex_err_set(err, HEX_EREFUSED, "%s; the region cannot be adjusted at node %ld within one ring of it",
				                 msg, (long)p.bn0.v[b] + 1);
			break;
		}
	}
	if (rc == HEX_OK) {
		/* What the pillow of the adjusted set still makes outside valence 3..5. */
		struct ivec v0 = {0}, v1 = {0}, vv = {0};
		long net = 0;
		if (valence_problems(&p, shrink, o->along_boundary != 0, &v0, &v1, &vv, &net))
			rc = nomem(err);
		adj->valence_left = v0.n, adj->valence_net = net;
		int len = 0;
		for (size_t i = 0; i < v0.n && len < (int)sizeof adj->valence_msg - 40; i++) {
			if (i == 6) {
				len += snprintf(adj->valence_msg + len, sizeof adj->valence_msg - (size_t)len, ", ...");
				break;
			}
			if (v1.v[i] >= 0)
				len += snprintf(adj->valence_msg + len, sizeof adj->valence_msg - (size_t)len,
				                "%sedge %ld,%ld (%d)", i ? ", " : "", (long)v0.v[i] + 1, (long)v1.v[i] + 1,
				                vv.v[i]);
			else
				len += snprintf(adj->valence_msg + len, sizeof adj->valence_msg - (size_t)len,
				                "%snode %ld (%d)", i ? ", " : "", (long)v0.v[i] + 1, vv.v[i]);
		}
		free(v0.v), free(v1.v), free(vv.v);
	}
	/* What changed, net, by the reason of each hex's last change. */
	for (size_t h = 0; h < m->nhexes; h++)
		if (!shrink[h] != !k0[h]) {
			if (shrink[h])
				adj->added[why[h]]++;
			else
				adj->dropped[why[h]]++;
		}
out:
	plan_free(&p);
	free(nk0), free(nout0), free(k0), free(changes), free(why), free(around.v);
	return rc;
}

int hex_pillow_adjust(const struct hex_mesh *m, uint8_t *shrink, const struct hex_pillow_opts *o, int fill_only,
                      struct hex_pillow_adjustment *adj, struct hex_err *err)
{
	struct hex_pillow_opts def;
	if (!o) {
		hex_pillow_defaults(&def);
		o = &def;
	}
	if (!(o->offset > 0 && o->offset < 1))
		return hex_err_set(err, HEX_EARG, "pillow: offset %g out of range (want 0 < F < 1)", o->offset);
	struct hex_pillow_adjustment local;
	if (!adj)
		adj = &local;
	/* Valences with ears first; when the set cannot then be adjusted (an ear can pinch the
	 * interface at another of its nodes, and every change uses up changes the ring allows),
	 * again from the given set without ears, then without valences (which are then
	 * reported).  The first refusal is the one returned. */
	uint8_t *given = malloc(m->nhexes + 1);
	if (!given)
		return nomem(err);
	memcpy(given, shrink, m->nhexes);
	struct hex_err first;
	int rc = adjust_run(m, shrink, o, fill_only, 1, 1, adj, err);
	for (int attempt = 1; rc == HEX_EREFUSED && attempt < 3; attempt++) {
		if (attempt == 1)
			first = *err;
		memcpy(shrink, given, m->nhexes);
		rc = adjust_run(m, shrink, o, fill_only, attempt == 1, 0, adj, err);
		if (rc == HEX_EREFUSED && attempt == 2) {
			memcpy(shrink, given, m->nhexes);
			*err = first;
		}
	}
	free(given);
	return rc;
}
