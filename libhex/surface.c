/* A smooth reconstruction of the classified boundary for smoothing and merged-node placement:
 * curved quad patches from node normals, Hermite curve segments from node tangents (see
 * surface_impl.h).  Everything is local: a piece looks at its nodes' hexes only. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "surface_impl.h"

static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static double norm(const double a[3]) { return sqrt(dot(a, a)); }

static void cross(const double a[3], const double b[3], double out[3])
{
	out[0] = a[1] * b[2] - a[2] * b[1];
	out[1] = a[2] * b[0] - a[0] * b[2];
	out[2] = a[0] * b[1] - a[1] * b[0];
}

static const double *X(const struct hex_mesh *m, int32_t n) { return m->xyz + 3 * (size_t)n; }

int32_t hexi_bnd_face_entity(const struct hex_mesh *m, const int32_t q[4])
{
	for (int c = 0; c < 4; c++) {
		int32_t e;
		if (hex_mesh_node_dim(m, q[c], &e) == 2)
			return e;
	}
	return 0;
}

int hexi_bnd_curve_nbrs(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t c, int32_t out[8])
{
	int k = 0;
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		const int32_t *hn = m->hex + 8 * (size_t)a->list[j];
		for (int e = 0; e < 12; e++) {
			int32_t u = hn[hex_edge_nodes[e][0]], v = hn[hex_edge_nodes[e][1]];
			if (u != n && v != n)
				continue;
			int32_t x = u == n ? v : u, xe, xd = hex_mesh_node_dim(m, x, &xe);
			if (!((xd == 1 && xe == c) || xd == 0))
				continue;
			int dup = 0;
			for (int i = 0; i < k; i++)
				dup |= out[i] == x;
			int bnd = 0;
			if (dup || k == 8)
				continue;
			hex_edge_valence(a, n, x, NULL, &bnd);
			if (bnd)
				out[k++] = x;
		}
	}
	return k;
}

/* Area-weighted normal at node n of the boundary quads on surface ent (quads without a
 * surface node count for every surface); 0 when there is none. */
int hexi_bnd_node_normal(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t ent, double out[3])
{
	out[0] = out[1] = out[2] = 0;
	for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
		int32_t h = a->list[j];
		const int32_t *hn = m->hex + 8 * (size_t)h;
		for (int f = 0; f < 6; f++) {
			int32_t q[4];
			int has = 0;
			for (int c = 0; c < 4; c++)
				q[c] = hn[hex_face_nodes[f][c]], has |= q[c] == n;
			if (!has || hex_adj_neighbor(a, h, f) != -1)
				continue;
			int32_t fe = hexi_bnd_face_entity(m, q);
			if (fe != ent && fe != 0)
				continue;
			double d0[3], d1[3], c[3];
			for (int i = 0; i < 3; i++)
				d0[i] = X(m, q[2])[i] - X(m, q[0])[i], d1[i] = X(m, q[3])[i] - X(m, q[1])[i];
			cross(d0, d1, c);
			for (int i = 0; i < 3; i++)
				out[i] += c[i];
		}
	}
	double l = norm(out);
	if (!(l > 0))
		return 0;
	for (int i = 0; i < 3; i++)
		out[i] /= l;
	return 1;
}

/* Unit tangent at curve node n of curve ent: that of the circle through n and its two curve
 * neighbours (exact for any spacing); 0 at a curve end or a vertex. */
int hexi_bnd_node_tangent(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t ent, double out[3])
{
	int32_t e, nb[8];
	if (hex_mesh_node_dim(m, n, &e) != 1 || e != ent || hexi_bnd_curve_nbrs(m, a, n, ent, nb) != 2)
		return 0;
	double e0[3], e1[3];
	for (int i = 0; i < 3; i++)
		e0[i] = X(m, n)[i] - X(m, nb[0])[i], e1[i] = X(m, nb[1])[i] - X(m, n)[i];
	double l0 = norm(e0), l1 = norm(e1);
	if (!(l0 > 0) || !(l1 > 0))
		return 0;
	for (int i = 0; i < 3; i++)
		out[i] = e0[i] * (l1 / l0) + e1[i] * (l0 / l1);
	double l = norm(out);
	if (!(l > 0))
		return 0;
	for (int i = 0; i < 3; i++)
		out[i] /= l;
	return 1;
}

/* Deviation c of the quadratic edge x(t) = x0 + d t + c t(1-t) whose tangents at both ends
 * are perpendicular to the end normals (Nagata 2005): c = alpha n0 + beta n1 solving
 * n0.(d + c) = 0, n1.(d - c) = 0.  Straight where the normals are (nearly) parallel; at
 * most the edge's length, so a bad normal cannot throw the patch away. */
static void edge_deviation(const double x0[3], const double n0[3], const double x1[3], const double n1[3],
                           double c[3])
{
	double d[3] = {x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]};
	double cs = dot(n0, n1), det = 1 - cs * cs;
	c[0] = c[1] = c[2] = 0;
	if (det < 1e-10)
		return;
	double r0 = -dot(n0, d), r1 = dot(n1, d);
	double al = (r0 - cs * r1) / det, be = (r1 - cs * r0) / det;
	for (int i = 0; i < 3; i++)
		c[i] = al * n0[i] + be * n1[i];
	double lc = norm(c), ld = norm(d);
	if (lc > ld)
		for (int i = 0; i < 3; i++)
			c[i] *= ld / lc;
}

void hexi_bnd_quad_piece(const struct hex_mesh *m, const struct hex_adj *a, const int32_t q[4], int32_t ent,
                        double out[HEXI_PIECE])
{
	double nrm[4][3], fn[3], d0[3], d1[3];
	for (int c = 0; c < 4; c++)
		memcpy(out + 3 * c, X(m, q[c]), 3 * sizeof *out);
	for (int i = 0; i < 3; i++)
		d0[i] = out[6 + i] - out[i], d1[i] = out[9 + i] - out[3 + i];
	cross(d0, d1, fn);
	double l = norm(fn);
	for (int i = 0; i < 3; i++)
		fn[i] = l > 0 ? fn[i] / l : 0;
	for (int c = 0; c < 4; c++)
		if (!hexi_bnd_node_normal(m, a, q[c], ent, nrm[c]))
			memcpy(nrm[c], fn, sizeof fn);
	/* edges 0-1, 1-2, 3-2, 0-3: the bottom, right, top and left of the (u, v) square */
	static const int ends[4][2] = {{0, 1}, {1, 2}, {3, 2}, {0, 3}};
	for (int k = 0; k < 4; k++)
		edge_deviation(out + 3 * ends[k][0], nrm[ends[k][0]], out + 3 * ends[k][1], nrm[ends[k][1]],
		               out + 12 + 3 * k);
}

void hexi_bnd_seg_piece(const struct hex_mesh *m, const struct hex_adj *a, int32_t n0, int32_t n1, int32_t ent,
                       double out[HEXI_PIECE])
{
	memset(out, 0, HEXI_PIECE * sizeof *out);
	memcpy(out, X(m, n0), 3 * sizeof *out);
	memcpy(out + 3, X(m, n1), 3 * sizeof *out);
	double d[3] = {out[3] - out[0], out[4] - out[1], out[5] - out[2]}, L = norm(d), t0[3], t1[3];
	if (!(L > 0))
		return;
	for (int i = 0; i < 3; i++)
		d[i] /= L;
	int h0 = hexi_bnd_node_tangent(m, a, n0, ent, t0), h1 = hexi_bnd_node_tangent(m, a, n1, ent, t1);
	if (h0 && dot(t0, d) < 0)
		for (int i = 0; i < 3; i++)
			t0[i] = -t0[i];
	if (h1 && dot(t1, d) < 0)
		for (int i = 0; i < 3; i++)
			t1[i] = -t1[i];
	/* a curve end: the mirror image of the other tangent in the chord (exact on a circle) */
	if (!h0 && h1)
		for (int i = 0; i < 3; i++)
			t0[i] = 2 * dot(d, t1) * d[i] - t1[i];
	if (!h1 && h0)
		for (int i = 0; i < 3; i++)
			t1[i] = 2 * dot(d, t0) * d[i] - t0[i];
	if (!h0 && !h1)
		memcpy(t0, d, sizeof d), memcpy(t1, d, sizeof d);
	for (int i = 0; i < 3; i++)
		out[6 + i] = L * t0[i], out[9 + i] = L * t1[i];
}

/* ---------------------------------------------------------------- evaluation */

/* Coons patch of the 4 quadratic edges and its partial derivatives.  Written from corner 0
 * by differences, so a coordinate the 4 corners share (a plane) is reproduced exactly. */
static void patch_eval(const double *x, double u, double v, double p[3], double pu[3], double pv[3])
{
	const double *c = x + 12;
	for (int i = 0; i < 3; i++) {
		double x0 = x[i], a1 = x[3 + i] - x0, a3 = x[9 + i] - x0, a2 = x0 - x[3 + i] + x[6 + i] - x[9 + i];
		double c0 = c[i], c1 = c[3 + i], c2 = c[6 + i], c3 = c[9 + i];
		p[i] = x0 + u * a1 + v * a3 + u * v * a2 + u * (1 - u) * ((1 - v) * c0 + v * c2) +
		       v * (1 - v) * ((1 - u) * c3 + u * c1);
		pu[i] = a1 + v * a2 + (1 - 2 * u) * ((1 - v) * c0 + v * c2) + v * (1 - v) * (c1 - c3);
		pv[i] = a3 + u * a2 + (1 - 2 * v) * ((1 - u) * c3 + u * c1) + u * (1 - u) * (c2 - c0);
	}
}

/* Cubic Hermite segment and its derivative, from end 0 by differences (a straight curve's
 * constant coordinates stay exact). */
static void seg_eval(const double *x, double s, double p[3], double ps[3])
{
	double s2 = s * s, s3 = s2 * s;
	double h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
	double d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s, d11 = 3 * s2 - 2 * s;
	for (int i = 0; i < 3; i++) {
		double dx = x[3 + i] - x[i];
		p[i] = x[i] + h01 * dx + h10 * x[6 + i] + h11 * x[9 + i];
		ps[i] = d01 * dx + d10 * x[6 + i] + d11 * x[9 + i];
	}
}

static double clamp01(double t) { return t < 0 ? 0 : t > 1 ? 1 : t; }

static double dist2(const double a[3], const double b[3])
{
	double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
	return dot(d, d);
}

/* Closest point of a quad patch to p by projected Gauss-Newton from the centre. */
static double patch_closest(const double *x, const double p[3], double out[3])
{
	double u = 0.5, v = 0.5, q[3], qu[3], qv[3];
	for (int it = 0; it < 12; it++) {
		patch_eval(x, u, v, q, qu, qv);
		double r[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
		double a11 = dot(qu, qu), a12 = dot(qu, qv), a22 = dot(qv, qv), b1 = -dot(qu, r), b2 = -dot(qv, r);
		double det = a11 * a22 - a12 * a12;
		if (!(det > 0))
			break;
		double du = (a22 * b1 - a12 * b2) / det, dv = (a11 * b2 - a12 * b1) / det;
		double nu = clamp01(u + du), nv = clamp01(v + dv);
		if (fabs(nu - u) < 1e-13 && fabs(nv - v) < 1e-13)
			break;
		u = nu, v = nv;
	}
	patch_eval(x, u, v, out, qu, qv);
	return dist2(out, p);
}

static double seg_closest(const double *x, const double p[3], double out[3])
{
	double ab[3] = {x[3] - x[0], x[4] - x[1], x[5] - x[2]}, ap[3] = {p[0] - x[0], p[1] - x[1], p[2] - x[2]};
	double l = dot(ab, ab), s = clamp01(l > 0 ? dot(ap, ab) / l : 0), q[3], qs[3];
	for (int it = 0; it < 12; it++) {
		seg_eval(x, s, q, qs);
		double r[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]}, a = dot(qs, qs);
		if (!(a > 0))
			break;
		double ns = clamp01(s - dot(qs, r) / a);
		if (fabs(ns - s) < 1e-13)
			break;
		s = ns;
	}
	seg_eval(x, s, out, qs);
	return dist2(out, p);
}

/* A lower bound of the squared distance from p to a patch: to its bounding sphere (corners
 * plus the largest edge bulge), so far patches skip the Newton solve. */
static double flat_rank(const double *x, const double p[3])
{
	double c[3] = {0, 0, 0}, r2 = 0, bulge = 0;
	for (int k = 0; k < 4; k++)
		for (int i = 0; i < 3; i++)
			c[i] += 0.25 * x[3 * k + i];
	for (int k = 0; k < 4; k++) {
		double d = dist2(c, x + 3 * k), b = norm(x + 12 + 3 * k);
		r2 = d > r2 ? d : r2;
		bulge = b > bulge ? b : bulge;
	}
	double d = sqrt(dist2(c, p)) - sqrt(r2) - bulge;
	return d > 0 ? d * d : 0;
}

void hexi_bnd_project(const double *pieces, size_t n, int dim, double p[3])
{
	if (!n)
		return;
	double best[3] = {p[0], p[1], p[2]}, bd = HUGE_VAL, q[3];
	for (size_t i = 0; i < n; i++) {
		const double *x = pieces + HEXI_PIECE * i;
		if (dim == 2 && flat_rank(x, p) >= bd)
			continue; /* the patch cannot be nearer than the best (bounding sphere, slack below) */
		double d = dim == 2 ? patch_closest(x, p, q) : seg_closest(x, p, q);
		if (d < bd)
			bd = d, memcpy(best, q, sizeof best);
	}
	memcpy(p, best, sizeof best);
}

int hexi_bnd_project_near(const struct hex_mesh *m, const struct hex_adj *a, int dim, int32_t ent,
                         const int32_t *nodes, int nn, double p[3])
{
	if (dim != 1 && dim != 2)
		return 0;
	size_t np = 0, cap = 16;
	double *pc = malloc(cap * HEXI_PIECE * sizeof *pc);
	int32_t (*seen)[4] = malloc(cap * sizeof *seen);
	if (!pc || !seen) {
		free(pc), free(seen);
		return -1;
	}
	for (int t = 0; t < nn; t++) {
		int32_t n = nodes[t];
		for (int32_t j = a->off[n]; j < a->off[n + 1]; j++) {
			int32_t h = a->list[j];
			const int32_t *hn = m->hex + 8 * (size_t)h;
			for (int f = 0; f < 6; f++) {
				int32_t q[4];
				int has = 0;
				for (int c = 0; c < 4; c++)
					q[c] = hn[hex_face_nodes[f][c]], has |= q[c] == n;
				if (!has || hex_adj_neighbor(a, h, f) != -1)
					continue;
				if (dim == 2) {
					int32_t fe = hexi_bnd_face_entity(m, q);
					if (fe != ent && fe != 0)
						continue;
				}
				for (int e = 0; e < (dim == 2 ? 1 : 4); e++) {
					int32_t key[4] = {q[0], q[1], q[2], q[3]};
					if (dim == 1) {
						int32_t u = q[e], v = q[(e + 1) % 4], ue, ve;
						if (u != n && v != n)
							continue;
						int ud = hex_mesh_node_dim(m, u, &ue), vd = hex_mesh_node_dim(m, v, &ve);
						if (!((ud == 1 && ue == ent) || ud == 0) || !((vd == 1 && ve == ent) || vd == 0) ||
						    (ud == 0 && vd == 0))
							continue;
						key[0] = u < v ? u : v, key[1] = u < v ? v : u, key[2] = key[3] = -1;
					}
					int dup = 0;
					for (size_t i = 0; i < np && !dup; i++)
						dup = dim == 2 ? hex_same_quad(seen[i], key) : seen[i][0] == key[0] && seen[i][1] == key[1];
					if (dup)
						continue;
					if (np == cap) {
						cap *= 2;
						double *npc = realloc(pc, cap * HEXI_PIECE * sizeof *pc);
						if (npc)
							pc = npc;
						int32_t(*ns)[4] = realloc(seen, cap * sizeof *seen);
						if (ns)
							seen = ns;
						if (!npc || !ns) {
							free(pc), free(seen);
							return -1;
						}
					}
					memcpy(seen[np], key, sizeof key);
					if (dim == 2)
						hexi_bnd_quad_piece(m, a, q, ent, pc + HEXI_PIECE * np);
					else
						hexi_bnd_seg_piece(m, a, key[0], key[1], ent, pc + HEXI_PIECE * np);
					np++;
				}
			}
		}
	}
	hexi_bnd_project(pc, np, dim, p);
	free(pc), free(seen);
	return 0;
}
