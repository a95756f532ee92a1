/* Smoothing: never lowers the minimum scaled Jacobian, keeps boundary nodes on their
 * surface and curve, leaves everything outside the set and its rings untouched, untangles. */
#include <stdlib.h>

#include "hex.h"
#include "smooth_impl.h"
#include "surface_impl.h"
#include "unit.h"

static struct hex_mesh *box(int n, double jitter, uint64_t seed)
{
	double size[3] = {n, n, n};
	struct hex_err err;
	return hex_gen_box(n, n, n, size, jitter, seed, &err);
}

static uint8_t *block(int n, int i0, int i1, int j0, int j1, int k0, int k1)
{
	uint8_t *m = calloc((size_t)n * n * n, 1);
	for (int k = k0; k < k1; k++)
		for (int j = j0; j < j1; j++)
			for (int i = i0; i < i1; i++)
				m[((size_t)k * n + j) * n + i] = 1;
	return m;
}

/* Minimum over hexes in mask of the minimum corner Jacobian ratio det/(|u||v||w|): an
 * independent lower-level check (the smoother also looks at the centre). */
static double min_corner_sj(const struct hex_mesh *m, const uint8_t *mask)
{
	static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
	                             {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
	double mn = 2;
	for (size_t h = 0; h < m->nhexes; h++) {
		if (mask && !mask[h])
			continue;
		double p[24];
		hex_corners(m, (int32_t)h, p);
		for (int k = 0; k < 8; k++) {
			double u[3], v[3], w[3];
			for (int c = 0; c < 3; c++) {
				u[c] = p[3 * nb[k][0] + c] - p[3 * k + c];
				v[c] = p[3 * nb[k][1] + c] - p[3 * k + c];
				w[c] = p[3 * nb[k][2] + c] - p[3 * k + c];
			}
			double d = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
			           u[2] * (v[0] * w[1] - v[1] * w[0]);
			double l = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]) * sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) *
			           sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
			if (d / l < mn)
				mn = d / l;
		}
	}
	return mn;
}

/* The set plus one ring of hexes sharing a node. */
static uint8_t *grow(const struct hex_mesh *m, const uint8_t *set)
{
	struct hex_adj a;
	struct hex_err err;
	hex_adj_build(&a, m, &err);
	uint8_t *g = calloc(m->nhexes, 1);
	for (size_t h = 0; h < m->nhexes; h++)
		if (set[h])
			for (int c = 0; c < 8; c++) {
				int32_t n = m->hex[8 * h + c];
				for (int32_t j = a.off[n]; j < a.off[n + 1]; j++)
					g[a.list[j]] = 1;
			}
	hex_adj_free(&a);
	return g;
}

TEST(smoothing_a_pillowed_region_keeps_quality_boundary_and_outside)
{
	int n = 7;
	struct hex_mesh *m = box(n, 0.3, 5);
	uint8_t *mask = block(n, 1, 4, 2, 5, 4, 7); /* touches the top surface */
	struct hex_err err;
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	po.offset = 0.1;
	CHECK_EQ(hex_pillow(m, mask, &po, &err), HEX_OK);
	uint8_t *set = hex_mesh_set_mask(m, "region", &err), *pil = hex_mesh_set_mask(m, "pillow", &err);
	for (size_t h = 0; h < m->nhexes; h++)
		set[h] |= pil[h];
	uint8_t *ring = grow(m, set);
	struct hex_mesh *before = hex_mesh_clone(m);
	double q0 = min_corner_sj(m, ring);
	struct hex_smooth_stats st;
	CHECK_EQ(hex_smooth(m, set, NULL, &st, &err), HEX_OK);
	double q1 = min_corner_sj(m, ring);
	CHECK(st.min_after >= st.min_before);
	CHECK(q1 >= q0);
	printf("# corner min %g -> %g, smoother %g -> %g\n", q0, q1, st.min_before, st.min_after);
	CHECK(st.moved > 0);
	CHECK(st.min_after > st.min_before); /* the thin pillow (offset 0.1) gets thicker */
	/* Hexes outside set + ring keep every corner bit for bit; so do nodes of such hexes. */
	size_t changed = 0, top = 0, off_top = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (!ring[h])
			for (int c = 0; c < 8; c++) {
				int32_t v = m->hex[8 * h + c];
				changed += memcmp(m->xyz + 3 * (size_t)v, before->xyz + 3 * (size_t)v, 3 * sizeof(double)) != 0;
			}
	CHECK_EQ(changed, 0);
	/* Top-surface nodes stay exactly on z = n; curve nodes keep their two fixed coordinates. */
	for (size_t v = 0; v < m->nnodes; v++) {
		int32_t e, d = hex_mesh_node_dim(m, (int32_t)v, &e);
		const double *p = m->xyz + 3 * v;
		if (d == 2 && e == 6) {
			top += memcmp(p, before->xyz + 3 * v, 3 * sizeof(double)) != 0;
			off_top += p[2] != n;
		}
		if (d == 1) {
			int fixed = (p[0] == 0 || p[0] == n) + (p[1] == 0 || p[1] == n) + (p[2] == 0 || p[2] == n);
			CHECK(fixed >= 2);
		}
		if (d == 0)
			CHECK(memcmp(p, before->xyz + 3 * v, 3 * sizeof(double)) == 0);
	}
	CHECK(top > 0); /* some surface nodes did move, within the surface */
	CHECK_EQ(off_top, 0);
	struct hex_validity val;
	CHECK(hex_mesh_validate(m, &val, &err) == HEX_OK);
	CHECK_EQ(val.inverted, 0);
	/* Deterministic: the same input smooths to the same bits. */
	struct hex_mesh *again = hex_mesh_clone(before);
	CHECK_EQ(hex_smooth(again, set, NULL, NULL, &err), HEX_OK);
	CHECK(memcmp(again->xyz, m->xyz, 3 * m->nnodes * sizeof(double)) == 0);
	free(mask), free(set), free(pil), free(ring);
	hex_mesh_free(m), hex_mesh_free(before), hex_mesh_free(again);
}

TEST(smoothing_untangles_an_inverted_interior_node)
{
	int n = 4;
	struct hex_mesh *m = box(n, 0.0, 1);
	/* Push lattice node (2,2,2) past its neighbour (3,2,2): its hexes invert. */
	size_t v = (size_t)((2 * (n + 1) + 2) * (n + 1) + 2);
	m->xyz[3 * v] = 3.4;
	struct hex_validity val;
	struct hex_err err;
	hex_mesh_validate(m, &val, &err);
	CHECK(val.inverted > 0);
	struct hex_smooth_stats st;
	CHECK_EQ(hex_smooth(m, NULL, NULL, &st, &err), HEX_OK);
	CHECK(st.inverted_before > 0);
	CHECK_EQ(st.inverted_after, 0);
	hex_mesh_validate(m, &val, &err);
	CHECK_EQ(val.inverted, 0);
	CHECK(min_corner_sj(m, NULL) > 0.5);
	hex_mesh_free(m);
}

TEST(zero_iterations_change_nothing)
{
	struct hex_mesh *m = box(4, 0.3, 9), *c = hex_mesh_clone(m);
	struct hex_smooth_opts o;
	hex_smooth_defaults(&o);
	o.iterations = 0;
	struct hex_err err;
	CHECK_EQ(hex_smooth(m, NULL, &o, NULL, &err), HEX_OK);
	CHECK(memcmp(m->xyz, c->xyz, 3 * m->nnodes * sizeof(double)) == 0);
	hex_mesh_free(m), hex_mesh_free(c);
}

/* The boundary reconstruction the smoother and the merged-node placement project onto: on a
 * swept cylinder (16 facets around) the midpoint of a lateral quad's diagonal, which cuts
 * the chord (up to 1 - cos(pi/16) ~ 0.019 inside), projects back onto the radius-1 cylinder
 * within 5e-4 (an O(h^3) reconstruction: 100 times closer), and a plane (the top) is
 * reproduced exactly. */
TEST(reconstruction_puts_chord_midpoints_back_on_the_cylinder)
{
	struct hex_err err;
	struct hex_mesh *m = hex_gen_cylinder(1.0, 4.0, 4, 3, 8, 0.0, 1, &err);
	CHECK(m != NULL);
	struct hex_adj a;
	CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
	size_t lateral = 0, top = 0;
	double worst_chord = 0, worst = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		for (int f = 0; f < 6; f++) {
			if (hex_adj_neighbor(&a, (int32_t)h, f) != -1)
				continue;
			int32_t q[4], e0, e2;
			for (int c = 0; c < 4; c++)
				q[c] = m->hex[8 * h + hex_face_nodes[f][c]];
			if (hex_mesh_node_dim(m, q[0], &e0) != 2 || hex_mesh_node_dim(m, q[2], &e2) != 2 || e0 != e2)
				continue;
			const double *x = m->xyz + 3 * (size_t)q[0], *y = m->xyz + 3 * (size_t)q[2];
			double p[3] = {0.5 * (x[0] + y[0]), 0.5 * (x[1] + y[1]), 0.5 * (x[2] + y[2])};
			int32_t ids[2] = {q[0], q[2]};
			if (x[2] == 4.0 && y[2] == 4.0) { /* the top plane */
				CHECK_EQ(hexi_bnd_project_near(m, &a, 2, e0, ids, 2, p), 0);
				top += p[2] == 4.0;
				continue;
			}
			if (x[2] == y[2])
				continue; /* a bottom quad */
			double r0 = sqrt(p[0] * p[0] + p[1] * p[1]);
			CHECK_EQ(hexi_bnd_project_near(m, &a, 2, e0, ids, 2, p), 0);
			double r = sqrt(p[0] * p[0] + p[1] * p[1]);
			worst_chord = fabs(r0 - 1) > worst_chord ? fabs(r0 - 1) : worst_chord;
			worst = fabs(r - 1) > worst ? fabs(r - 1) : worst;
			lateral++;
		}
	printf("# %zu lateral midpoints: chord off the cylinder by %g, projected by %g; %zu top exact\n", lateral,
	       worst_chord, worst, top);
	CHECK(lateral > 0);
	CHECK(worst_chord > 1e-2);
	CHECK(worst < 5e-4);
	CHECK(top > 0);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

/* The optimisation objective at a corner, computed independently: kappa^2 of J = [u v w] is
 * |J|_F^2 |J^-1|_F^2 / 9 (|adj J| = det |J^-1|), with J^-1 from the explicit inverse. */
static double kappa2(const double p[24], int k)
{
	static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
	                             {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
	double J[3][3]; /* J[r][c]: row r (coordinate), column c (edge) */
	for (int c = 0; c < 3; c++)
		for (int r = 0; r < 3; r++)
			J[r][c] = p[3 * nb[k][c] + r] - p[3 * k + r];
	double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
	             J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
	if (!(det > 0))
		return HUGE_VAL;
	double n = 0, ni = 0;
	for (int r = 0; r < 3; r++)
		for (int c = 0; c < 3; c++) {
			/* (J^-1)[c][r] = cofactor(r, c) / det */
			int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
			double cof = J[r1][c1] * J[r2][c2] - J[r1][c2] * J[r2][c1];
			n += J[r][c] * J[r][c], ni += (cof / det) * (cof / det);
		}
	return n * ni / 9;
}

/* hexi_corner_cost_derivs against central differences of the independent kappa2: gradient
 * (step 1e-6 of the hex size) and Hessian (second differences, step 3e-5) of every corner
 * whose value the node's position changes, on random hexes at three scales; barrier. */
TEST(analytic_derivatives_match_finite_differences)
{
	static const int nb[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
	                             {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
	static const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
	uint64_t r = 12345;
	double worst_v = 0, worst_g = 0, worst_h = 0;
	int cases = 0;
	for (int t = 0; t < 300; t++) {
		double scale = t % 3 == 0 ? 1e-3 : t % 3 == 1 ? 1 : 1e3, p[24];
		for (int i = 0; i < 24; i++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			p[i] = scale * (cube[i] + 0.5 * ((double)(r >> 11) / 9007199254740992.0 - 0.5));
		}
		for (int k = 0; k < 8; k++)
			for (int j = 0; j < 4; j++) {
				int q = j ? nb[k][j - 1] : k;
				double g[3] = {0, 0, 0}, H[3][3] = {{0}};
				double c = hexi_corner_cost_derivs(p, q, k, g, H), c0 = kappa2(p, q);
				if (!isfinite(c0)) {
					CHECK(!isfinite(c));
					CHECK(g[0] == 0 && g[1] == 0 && g[2] == 0 && H[0][0] == 0 && H[1][2] == 0);
					continue;
				}
				/* only well-shaped corners: near the barrier the differences are not accurate */
				if (c0 > 30)
					continue;
				cases++;
				worst_v = fmax(worst_v, fabs(c - c0) / c0);
				worst_v = fmax(worst_v, fabs(hexi_corner_cost(p, q) - c0) / c0);
				double gs = 0, hs = 0;
				for (int a = 0; a < 3; a++) {
					gs = fmax(gs, fabs(g[a]));
					for (int b = 0; b < 3; b++)
						hs = fmax(hs, fabs(H[a][b]));
				}
				for (int a = 0; a < 3; a++) {
					double e = 1e-6 * scale, pp[24], pm[24];
					memcpy(pp, p, sizeof pp), memcpy(pm, p, sizeof pm);
					pp[3 * k + a] += e, pm[3 * k + a] -= e;
					double fd = (kappa2(pp, q) - kappa2(pm, q)) / (2 * e);
					worst_g = fmax(worst_g, fabs(fd - g[a]) / fmax(gs, c0 / scale));
					for (int b = 0; b < 3; b++) {
						double h = 3e-5 * scale, v[4];
						for (int s = 0; s < 4; s++) {
							double x[24];
							memcpy(x, p, sizeof x);
							x[3 * k + a] += s & 1 ? -h : h;
							x[3 * k + b] += s & 2 ? -h : h;
							v[s] = kappa2(x, q);
						}
						double fh = (v[0] - v[1] - v[2] + v[3]) / (4 * h * h);
						worst_h = fmax(worst_h, fabs(fh - H[a][b]) / fmax(hs, c0 / (scale * scale)));
					}
				}
			}
	}
	printf("# %d corners: value %.2g, gradient %.2g, Hessian %.2g (largest relative differences)\n", cases,
	       worst_v, worst_g, worst_h);
	CHECK(cases > 1000);
	CHECK(worst_v < 1e-12);
	CHECK(worst_g < 1e-7);
	CHECK(worst_h < 1e-5);
	/* an inverted corner: the barrier, nothing added */
	double p[24], g[3] = {0, 0, 0}, H[3][3] = {{0}};
	memcpy(p, cube, sizeof p);
	p[2] = 1.5; /* node 0 above the top */
	CHECK(!isfinite(hexi_corner_cost_derivs(p, 0, 0, g, H)));
	CHECK(g[0] == 0 && g[1] == 0 && g[2] == 0);
}

/* hexi_node_cost_derivs's and hexi_node_cost's lanes against their scalar sums, bit for bit: random hexes around a
 * random node (1..64 of them, so full and partial blocks of 8), each with the node at a
 * random corner, at three scales, mostly valid, some with an inverted corner (both 0). */
TEST(derivative_lanes_equal_the_scalar_sum_bit_for_bit)
{
	static const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
	static double p[64][24];
	int local[64];
	uint64_t r = 987654321;
	int same = 0, valid = 0, cases = 400, costs_same = 0;
	for (int t = 0; t < cases; t++) {
		double scale = t % 3 == 0 ? 1e-3 : t % 3 == 1 ? 1 : 1e3, x[3];
		r = r * 6364136223846793005ULL + 1442695040888963407ULL;
		int nh = 1 + (int)(r >> 33) % 64;
		double jit = t % 4 == 3 ? 1.2 : 0.5; /* larger: inverted corners */
		for (int c = 0; c < 3; c++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			x[c] = scale * ((double)(r >> 11) / 9007199254740992.0 - 0.5);
		}
		for (int i = 0; i < nh; i++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			local[i] = (int)(r >> 40) % 8;
			for (int j = 0; j < 24; j++) {
				r = r * 6364136223846793005ULL + 1442695040888963407ULL;
				p[i][j] = scale * (cube[j] - cube[j % 3 + 3 * local[i]] +
				                   jit * ((double)(r >> 11) / 9007199254740992.0 - 0.5)) + x[j % 3];
			}
			memcpy(p[i] + 3 * local[i], x, sizeof x);
		}
		double f[2], g[2][3], H[2][3][3], c[2];
		static double det[2][64][4], len2[2][64][4];
		for (int l = 0; l < 2; l++)
			c[l] = hexi_node_cost(nh, (const double(*)[24])p, local, l, det[l], len2[l]);
		costs_same += memcmp(&c[0], &c[1], sizeof c[0]) == 0 && memcmp(det[0], det[1], (size_t)nh * sizeof det[0][0]) == 0 &&
		              memcmp(len2[0], len2[1], (size_t)nh * sizeof len2[0][0]) == 0;
		int ok[2];
		for (int l = 0; l < 2; l++)
			ok[l] = hexi_node_cost_derivs(nh, (const double(*)[24])p, local, l, &f[l], g[l], H[l]);
		/* the derivatives' value is the objective's, bit for bit */
		costs_same -= ok[0] && memcmp(&f[0], &c[0], sizeof f[0]) != 0;
		if (ok[0] != ok[1])
			continue;
		valid += ok[0];
		if (!ok[0]) {
			same++;
			continue;
		}
		same += memcmp(&f[0], &f[1], sizeof f[0]) == 0 && memcmp(g[0], g[1], sizeof g[0]) == 0 &&
		        memcmp(H[0], H[1], sizeof H[0]) == 0;
	}
	printf("# %d nodes, %d with every corner positive: derivatives %d, objective %d the same bits\n", cases, valid,
	       same, costs_same);
	CHECK(same == cases);
	CHECK(costs_same == cases);
	CHECK(valid > cases / 4 && valid < cases);
}

/* hexi_pattern_trials's lanes against the scalar loop they replaced, bit for bit: random
 * nodes (1..64 hexes, the node at a random corner, three scales, some hexes inverted, the
 * fixed corners' minimum random and sometimes at or below the trials' values), 6 trials
 * around the node, and the node's minimum cur at, just above and just below the trials' own
 * minima (each found by the scalar loop alone) and in between: the trial taken and the best
 * value the same.  And hexi_min_below's lanes at each trial position, stopped at those
 * values: below at the same hex, or the same value. */
TEST(pattern_trial_lanes_equal_the_scalar_loop_bit_for_bit)
{
	static const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
	static const double dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
	static double p[64][24];
	int local[64];
	double fixed[64];
	uint64_t r = 123456789;
	int cases = 0, same = 0, taken = 0, none = 0, nodes = 300, mcases = 0, msame = 0, mbelow = 0;
	for (int t = 0; t < nodes; t++) {
		double scale = t % 3 == 0 ? 1e-3 : t % 3 == 1 ? 1 : 1e3, x[3], X[6][3];
		r = r * 6364136223846793005ULL + 1442695040888963407ULL;
		int nh = 1 + (int)(r >> 33) % 64;
		double jit = t % 4 == 3 ? 1.2 : 0.5;
		for (int c = 0; c < 3; c++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			x[c] = scale * ((double)(r >> 11) / 9007199254740992.0 - 0.5);
		}
		for (int i = 0; i < nh; i++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			local[i] = (int)(r >> 40) % 8;
			fixed[i] = (r >> 20) % 5 == 0 ? HUGE_VAL : (double)(r >> 24 & 0xffff) / 65536.0 * 1.2 - 0.1;
			for (int j = 0; j < 24; j++) {
				r = r * 6364136223846793005ULL + 1442695040888963407ULL;
				p[i][j] = scale * (cube[j] - cube[j % 3 + 3 * local[i]] +
				                   jit * ((double)(r >> 11) / 9007199254740992.0 - 0.5)) + x[j % 3];
			}
			memcpy(p[i] + 3 * local[i], x, sizeof x); /* the node: no reader uses it */
		}
		r = r * 6364136223846793005ULL + 1442695040888963407ULL;
		double step = scale * (0.02 + 0.3 * (double)(r >> 11) / 9007199254740992.0);
		for (int d = 0; d < 6; d++)
			for (int c = 0; c < 3; c++)
				X[d][c] = x[c] + step * dirs[d][c];
		/* each trial's minimum: the trial alone (all six the same) from far below */
		double m[6], curs[20];
		int nc = 0;
		for (int d = 0; d < 6; d++) {
			double Y[6][3];
			for (int e = 0; e < 6; e++)
				memcpy(Y[e], X[d], sizeof Y[e]);
			CHECK(hexi_pattern_trials(nh, (const double(*)[24])p, local, fixed, (const double(*)[3])Y, -2, 0, &m[d]) == 0);
			curs[nc++] = m[d], curs[nc++] = nextafter(m[d], -HUGE_VAL);
			if (d % 2)
				curs[nc++] = nextafter(m[d], HUGE_VAL);
		}
		curs[nc++] = -2, curs[nc++] = 0.5 * (m[0] + m[3]);
		/* hexi_min_below at each trial position, stopped at the same values */
		for (int d = 0; d < 6; d++)
			for (int k = 0; k < nc; k += 3) {
				int first[2];
				double v[2];
				for (int l = 0; l < 2; l++)
					v[l] = hexi_min_below(nh, (const double(*)[24])p, local, fixed, X[d], curs[k], l, &first[l]);
				int below = v[0] < curs[k];
				mcases++, mbelow += below;
				msame += below == (v[1] < curs[k]) && first[0] == first[1] &&
				         (below || memcmp(&v[0], &v[1], sizeof v[0]) == 0);
			}
		for (int k = 0; k < nc; k++) {
			double best[2];
			int bd[2];
			for (int l = 0; l < 2; l++)
				bd[l] = hexi_pattern_trials(nh, (const double(*)[24])p, local, fixed, (const double(*)[3])X, curs[k], l,
				                            &best[l]);
			cases++;
			same += bd[0] == bd[1] && memcmp(&best[0], &best[1], sizeof best[0]) == 0;
			taken += bd[0] >= 0, none += bd[0] == -1;
		}
	}
	printf("# %d rounds: %d the same, %d with a trial taken, %d with none\n", cases, same, taken, none);
	CHECK(same == cases);
	CHECK(taken > cases / 4 && none > cases / 4);
	printf("# %d minima: %d the same, %d stopped below\n", mcases, msame, mbelow);
	CHECK(msame == mcases);
	CHECK(mbelow > mcases / 8 && mbelow < 7 * mcases / 8);
}

/* hexi_moved_below's lanes against the scalar loop they replaced, bit for bit: random nodes
 * as above, the moved corners' determinants and length products from hexi_node_cost, and
 * stop at, just above and just below the values themselves (all of them found by the scalar
 * loop with no stop) and far on either side: the same first hex below, or none and the same
 * values. */
TEST(moved_below_lanes_equal_the_scalar_loop_bit_for_bit)
{
	static const double cube[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
	static double p[64][24], det[64][4], len2[64][4], mv[2][64][5];
	int local[64];
	uint64_t r = 55555;
	int cases = 0, same = 0, below = 0, none = 0, nodes = 300;
	for (int t = 0; t < nodes; t++) {
		double scale = t % 3 == 0 ? 1e-3 : t % 3 == 1 ? 1 : 1e3, x[3];
		r = r * 6364136223846793005ULL + 1442695040888963407ULL;
		int nh = 1 + (int)(r >> 33) % 64;
		double jit = t % 4 == 3 ? 1.2 : 0.5;
		for (int c = 0; c < 3; c++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			x[c] = scale * ((double)(r >> 11) / 9007199254740992.0 - 0.5);
		}
		for (int i = 0; i < nh; i++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			local[i] = (int)(r >> 40) % 8;
			for (int j = 0; j < 24; j++) {
				r = r * 6364136223846793005ULL + 1442695040888963407ULL;
				p[i][j] = scale * (cube[j] - cube[j % 3 + 3 * local[i]] +
				                   jit * ((double)(r >> 11) / 9007199254740992.0 - 0.5)) + x[j % 3];
			}
			if (t % 5 == 4)
				memset(p[i] + 3 * (local[i] ^ 1), 0, 3 * sizeof p[i][0]); /* far corners: some flat */
			memcpy(p[i] + 3 * local[i], x, sizeof x);
		}
		hexi_node_cost(nh, (const double(*)[24])p, local, 1, det, len2);
		CHECK(hexi_moved_below(nh, (const double(*)[24])p, local, x, (const double(*)[4])det,
		                       (const double(*)[4])len2, -HUGE_VAL, 0, mv[0]) == -1);
		double stops[8];
		int ns = 0;
		for (int k = 0; k < 2; k++) {
			r = r * 6364136223846793005ULL + 1442695040888963407ULL;
			double v = mv[0][(r >> 33) % (uint64_t)nh][(r >> 20) % 5];
			stops[ns++] = v, stops[ns++] = nextafter(v, HUGE_VAL), stops[ns++] = nextafter(v, -HUGE_VAL);
		}
		stops[ns++] = -2, stops[ns++] = 2;
		for (int k = 0; k < ns; k++) {
			int first[2];
			for (int l = 0; l < 2; l++)
				first[l] = hexi_moved_below(nh, (const double(*)[24])p, local, x, (const double(*)[4])det,
				                            (const double(*)[4])len2, stops[k], l, mv[l]);
			cases++;
			same += first[0] == first[1] && (first[0] >= 0 || memcmp(mv[0], mv[1], (size_t)nh * sizeof mv[0][0]) == 0);
			below += first[0] >= 0, none += first[0] == -1;
		}
	}
	printf("# %d line-search tests: %d the same, %d with a value below, %d with none\n", cases, same, below, none);
	CHECK(same == cases);
	CHECK(below > cases / 4 && none > cases / 8);
}

int main(void)
{
	RUN(smoothing_a_pillowed_region_keeps_quality_boundary_and_outside);
	RUN(smoothing_untangles_an_inverted_interior_node);
	RUN(zero_iterations_change_nothing);
	RUN(reconstruction_puts_chord_midpoints_back_on_the_cylinder);
	RUN(analytic_derivatives_match_finite_differences);
	RUN(derivative_lanes_equal_the_scalar_sum_bit_for_bit);
	RUN(pattern_trial_lanes_equal_the_scalar_loop_bit_for_bit);
	RUN(moved_below_lanes_equal_the_scalar_loop_bit_for_bit);
	return DONE();
}
