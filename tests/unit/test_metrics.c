/* Quality metrics: Verdict reference values, both semantics, degenerate cases, scale
 * invariance, whole-mesh summaries and their determinism. */
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

/* Verbatim copy of ../shared/reference/verdict-reference.tsv: 12 hexes in VTK order and what
 * VTK 9.1 (python3-vtk9, bundled Verdict 1.1.2) computes for them, all %.17g. */
static const char reference_tsv[] =
	"name\tx0\ty0\tz0\tx1\ty1\tz1\tx2\ty2\tz2\tx3\ty3\tz3\tx4\ty4\tz4\tx5\ty5\tz5\tx6\ty6\tz6\tx7\ty7\tz7\tscaled_jacobian\tshape\tcondition\tjacobian\tvolume\n"
	"unit_cube\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0\t0\t1\t1\t0\t1\t1\t1\t1\t0\t1\t1\t1\t1\t1\t1\t1\n"
	"box_2x1x0.5\t0\t0\t0\t2\t0\t0\t2\t1\t0\t0\t1\t0\t0\t0\t0.5\t2\t0\t0.5\t2\t1\t0.5\t0\t1\t0.5\t1\t0.5714285714285714\t1.75\t1\t1\n"
	"cube_rotated_translated\t9.6532751560666945\t-3.6553774325305586\t6.5524932363314745\t10.434914329973719\t-3.1052602018262001\t6.2585353578928942\t9.9519850457595069\t-2.2732300680515656\t6.5314916967812078\t9.1703458718524811\t-2.8233472987559241\t6.825449575219789\t10.048014954240493\t-3.7267699319484344\t7.4685083032187922\t10.829654128147519\t-3.1766527012440759\t7.174550424780211\t10.346724843933305\t-2.3446225674694414\t7.4475067636685255\t9.5650856700262814\t-2.8947397981737999\t7.7414646421071058\t0.99999999999999989\t0.99999999999999989\t1.0000000000000002\t0.99999999999999856\t1.0000000000000002\n"
	"shear_top_x_0.5\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0.5\t0\t1\t1.5\t0\t1\t1.5\t1\t1\t0.5\t1\t1\t0.89442719099991586\t0.92307692307692313\t1.0833333333333333\t1\t1\n"
	"shear_top_xy_1.0\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t1\t1\t1\t2\t1\t1\t2\t2\t1\t1\t2\t1\t0.57735026918962584\t0.59999999999999998\t1.6666666666666667\t1\t1\n"
	"taper_top_half\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0.25\t0.25\t1\t0.75\t0.25\t1\t0.75\t0.75\t1\t0.25\t0.75\t1\t0.94280904158206347\t0.73264663936993835\t1.3096861371251427\t0.25\t0.5625\n"
	"taper_top_0.1_pyramidlike\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0.45000000000000001\t0.45000000000000001\t1\t0.55000000000000004\t0.45000000000000001\t1\t0.55000000000000004\t0.55000000000000004\t1\t0.45000000000000001\t0.55000000000000004\t1\t0.84364908121919557\t0.097717659655005951\t6.1836477907461678\t0.010000000000000007\t0.30249999999999982\n"
	"taper_one_side_wedgeish\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0\t0\t1\t1\t0\t3\t1\t1\t3\t0\t1\t1\t0.44721359549995793\t0.41601676461038084\t2.3333333333333335\t1\t2\n"
	"twist_top_30deg\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0.31698729810778059\t-0.1830127018922193\t1\t1.1830127018922192\t0.31698729810778059\t1\t0.68301270189221941\t1.1830127018922192\t1\t-0.1830127018922193\t0.68301270189221941\t1\t0.93907080158804423\t0.9572508991051355\t1.0446581987385206\t0.93301270189221941\t0.93301270189221941\n"
	"twist_top_90deg\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t1\t0\t1\t1\t1\t1\t5.5511151231257827e-17\t1\t1\t0\t5.5511151231257827e-17\t1\t0.70710678118654746\t0.75\t1.3333333333333333\t0.5\t0.5\n"
	"warped_top_node6_z1.5\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0\t0\t1\t1\t0\t1\t1\t1\t1.5\t0\t1\t1\t0.80000000000000004\t0.82760254553965151\t1.1863420280034791\t1\t1.125\n"
	"concave_node6_pushed_in\t0\t0\t0\t1\t0\t0\t1\t1\t0\t0\t1\t0\t0\t0\t1\t1\t0\t1\t0.40000000000000002\t0.40000000000000002\t0.40000000000000002\t0\t1\t1\t-0.96909416525277459\t0\t3.3333333333333332e+29\t-0.79999999999999993\t0.55000000000000004\n"
;

struct ref {
	char name[64];
	double p[24];
	double sj, shape, cond, jac, vol;
};

/* Parses reference_tsv (header line first); returns the number of rows. */
static int load_reference(struct ref *r, int max)
{
	const char *s = strchr(reference_tsv, '\n') + 1;
	int n = 0;
	while (*s && n < max) {
		char *end;
		const char *tab = strchr(s, '\t');
		size_t len = (size_t)(tab - s);
		memcpy(r[n].name, s, len);
		r[n].name[len] = 0;
		s = tab;
		double v[29];
		for (int i = 0; i < 29; i++) {
			v[i] = strtod(s, &end);
			s = end;
		}
		memcpy(r[n].p, v, sizeof r[n].p);
		r[n].sj = v[24], r[n].shape = v[25], r[n].cond = v[26], r[n].jac = v[27], r[n].vol = v[28];
		s = strchr(s, '\n') + 1;
		n++;
	}
	return n;
}

TEST(verdict_mode_reproduces_vtk_bit_for_bit)
{
	struct ref r[16];
	int n = load_reference(r, 16);
	CHECK_EQ(n, 12);
	for (int i = 0; i < n; i++) {
		struct hex_metrics m;
		hex_metrics_compute(r[i].p, HEX_QUALITY_VERDICT, &m);
		if (m.scaled_jacobian != r[i].sj || m.shape != r[i].shape || m.condition != r[i].cond ||
		    m.jacobian != r[i].jac || m.volume != r[i].vol)
			printf("#   %s: %.17g %.17g %.17g %.17g %.17g\n", r[i].name, m.scaled_jacobian, m.shape,
			       m.condition, m.jacobian, m.volume);
		CHECK(m.scaled_jacobian == r[i].sj);
		CHECK(m.shape == r[i].shape);
		CHECK(m.condition == r[i].cond);
		CHECK(m.jacobian == r[i].jac);
		CHECK(m.volume == r[i].vol);
	}
}

TEST(default_mode_equals_verdict_on_well_shaped_hexes)
{
	struct ref r[16];
	int n = load_reference(r, 16);
	for (int i = 0; i < n; i++) {
		struct hex_metrics m;
		unsigned st = hex_metrics_eval(r[i].p, 0, &m);
		CHECK_NEAR(m.scaled_jacobian, r[i].sj, 1e-12);
		CHECK_NEAR(m.jacobian, r[i].jac, 1e-12);
		CHECK_NEAR(m.volume, r[i].vol, 1e-12);
		if (r[i].sj > 0) {
			CHECK_EQ(st, 0);
			CHECK_NEAR(m.shape, r[i].shape, 1e-12);
			CHECK_NEAR(m.condition, r[i].cond, 1e-12);
			CHECK(m.knupp_shape >= m.shape - 1e-15); /* a harmonic mean >= the minimum */
		} else {
			/* the concave hex: inverted, honest answers instead of Verdict's sentinels */
			CHECK_EQ(st, HEX_INVERTED);
			CHECK(m.shape == 0 && m.knupp_shape == 0);
			CHECK(isinf(m.condition) && m.condition > 0);
		}
	}
}

static void unit_cube(double p[24])
{
	static const double c[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 1, 1, 1, 1, 0, 1, 1};
	memcpy(p, c, sizeof c);
}

/* ALGORITHMS.md section 4 table (Verdict 1.4.5, 8 digits; Knupp f_shape from eq. 2-2). */
TEST(algorithms_table)
{
	double p[24];
	struct hex_metrics m;
	unit_cube(p);
	hex_metrics_compute(p, 0, &m);
	CHECK(m.scaled_jacobian == 1 && m.jacobian == 1 && m.shape == 1 && m.condition == 1 && m.knupp_shape == 1);
	/* box 2 x 1 x 0.5 */
	unit_cube(p);
	for (int k = 0; k < 8; k++)
		p[3 * k] *= 2, p[3 * k + 2] *= 0.5;
	hex_metrics_compute(p, 0, &m);
	CHECK_NEAR(m.scaled_jacobian, 1, 1e-15);
	CHECK_NEAR(m.shape, 0.57142857, 1e-8);
	CHECK_NEAR(m.condition, 1.75, 1e-12);
	CHECK_NEAR(m.knupp_shape, 0.57142857, 1e-8);
	/* shear: top shifted +0.5 in x */
	unit_cube(p);
	for (int k = 4; k < 8; k++)
		p[3 * k] += 0.5;
	hex_metrics_compute(p, 0, &m);
	CHECK_NEAR(m.scaled_jacobian, 0.89442719, 1e-8);
	CHECK_NEAR(m.jacobian, 1, 1e-12);
	CHECK_NEAR(m.shape, 0.92307692, 1e-8);
	CHECK_NEAR(m.condition, 1.0833333, 1e-7);
	CHECK_NEAR(m.knupp_shape, 0.92307692, 1e-8);
	/* node 6 at (1,1,2) */
	unit_cube(p);
	p[20] = 2;
	hex_metrics_compute(p, 0, &m);
	CHECK_NEAR(m.scaled_jacobian, 0.5, 1e-12);
	CHECK_NEAR(m.jacobian, 1, 1e-12);
	CHECK_NEAR(m.shape, 0.59527539, 1e-8);
	CHECK_NEAR(m.condition, 1.5634719, 1e-7);
	CHECK_NEAR(m.knupp_shape, 0.832771, 1e-6);
	/* node 6 pushed in to (.3,.3,.3): inverted */
	unit_cube(p);
	p[18] = p[19] = p[20] = 0.3;
	CHECK_EQ(hex_metrics_eval(p, 0, &m), HEX_INVERTED);
	CHECK_NEAR(m.scaled_jacobian, -0.99384125, 1e-8);
	CHECK_NEAR(m.jacobian, -1.1, 1e-12);
	CHECK(m.shape == 0 && m.knupp_shape == 0 && isinf(m.condition));
	hex_metrics_compute(p, HEX_QUALITY_VERDICT, &m);
	CHECK(m.shape == 0 && m.condition == 1e30 / 3);
	/* verdict hex_test1 */
	static const double t1[24] = {-.2, -.7, -.3, -.7, .4, -.6, -.5, .5, .3, -.3, -.5, .5,
	                              .5, -.8, -.2, .4, .4, -.6, .2, .5, .2, .5, -.3, .8};
	hex_metrics_compute(t1, 0, &m);
	CHECK_NEAR(m.scaled_jacobian, 0.77784951, 1e-8);
	CHECK_NEAR(m.jacobian, 0.477, 1e-12);
	CHECK_NEAR(m.shape, 0.78978528, 1e-8);
	CHECK_NEAR(m.condition, 1.2730598, 1e-7);
	CHECK_NEAR(m.knupp_shape, 0.8783715, 1e-7);
	/* top face shrunk to [.25,.75]^2 */
	unit_cube(p);
	for (int k = 4; k < 8; k++)
		for (int c = 0; c < 2; c++)
			p[3 * k + c] = 0.25 + 0.5 * p[3 * k + c];
	hex_metrics_compute(p, 0, &m);
	CHECK_NEAR(m.scaled_jacobian, 0.94280904, 1e-8);
	CHECK_NEAR(m.jacobian, 0.25, 1e-12);
	CHECK_NEAR(m.shape, 0.73264664, 1e-8);
	CHECK_NEAR(m.condition, 1.3096861, 1e-7);
	CHECK_NEAR(m.knupp_shape, 0.83105447, 1e-8);
	/* inside-out cube: Jacobian -1, scaled Jacobian -1 */
	unit_cube(p);
	double t[12];
	memcpy(t, p, sizeof t);
	memcpy(p, p + 12, sizeof t);
	memcpy(p + 12, t, sizeof t);
	CHECK_EQ(hex_metrics_eval(p, 0, &m), HEX_INVERTED);
	CHECK(m.scaled_jacobian == -1 && m.jacobian == -1 && m.shape == 0 && m.knupp_shape == 0);
}

TEST(collapsed_and_flat_hexes_are_degenerate)
{
	double p[24];
	struct hex_metrics m;
	/* collapsed: P4 = P5 = (0,0,1), P6 = P7 = (0,1,1) */
	unit_cube(p);
	p[15] = 0, p[18] = 0;
	CHECK(hex_is_degenerate(p));
	CHECK_EQ(hex_metrics_eval(p, 0, &m), HEX_DEGENERATE);
	CHECK(m.scaled_jacobian == 0 && m.shape == 0 && m.knupp_shape == 0 && isinf(m.condition));
	CHECK(m.jacobian == 0);
	hex_metrics_compute(p, HEX_QUALITY_VERDICT, &m);
	CHECK(m.scaled_jacobian == 1e30); /* Verdict's sentinel, kept in --verdict */
	CHECK(m.shape == 0);
	/* flat: verdict hex_test3 */
	static const double flat[24] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0,
	                                0.1, 0.1, 0, 0.9, 0.1, 0, 0.9, 0.9, 0, 0.1, 0.9, 0};
	CHECK(hex_is_degenerate(flat));
	hex_metrics_compute(flat, 0, &m);
	CHECK(m.scaled_jacobian == 0 && m.volume == 0 && m.jacobian == 0);
	hex_metrics_compute(flat, HEX_QUALITY_VERDICT, &m);
	CHECK(m.scaled_jacobian == 1e30);
	/* all eight corners at one point */
	double pt[24];
	for (int i = 0; i < 24; i++)
		pt[i] = 3.0;
	CHECK(hex_is_degenerate(pt));
	/* an edge shrunk to 1e-9 of the others is degenerate, to 1e-6 is not */
	unit_cube(p);
	p[3] = 1e-9;
	p[15] = 1e-9;
	CHECK(hex_is_degenerate(p));
	unit_cube(p);
	p[3] = 1e-6;
	p[15] = 1e-6;
	CHECK(!hex_is_degenerate(p));
}

TEST(metrics_are_scale_invariant)
{
	double p[24], q[24];
	static const double t1[24] = {-.2, -.7, -.3, -.7, .4, -.6, -.5, .5, .3, -.3, -.5, .5,
	                              .5, -.8, -.2, .4, .4, -.6, .2, .5, .2, .5, -.3, .8};
	struct hex_metrics a, b;
	hex_metrics_compute(t1, 0, &a);
	static const double scales[] = {1e-11, 1e-100, 1e-150, 1e100, 3.7e150, 0.001};
	for (size_t s = 0; s < sizeof scales / sizeof *scales; s++) {
		for (int i = 0; i < 24; i++)
			q[i] = t1[i] * scales[s];
		hex_metrics_compute(q, 0, &b);
		CHECK_NEAR(b.scaled_jacobian, a.scaled_jacobian, 1e-13);
		CHECK_NEAR(b.shape, a.shape, 1e-13);
		CHECK_NEAR(b.condition, a.condition, 1e-13);
		CHECK_NEAR(b.knupp_shape, a.knupp_shape, 1e-13);
		double s3 = scales[s] * scales[s] * scales[s];
		if (isfinite(s3) && s3 > 1e-300)
			CHECK(fabs(b.jacobian / s3 - a.jacobian) <= 1e-12 * fabs(a.jacobian));
		CHECK(!hex_is_degenerate(q));
	}
	/* A perfect 1e-11 cube scores 1; Verdict's absolute thresholds give shape 0. */
	unit_cube(p);
	for (int i = 0; i < 24; i++)
		p[i] *= 1e-11;
	hex_metrics_compute(p, 0, &a);
	CHECK(a.scaled_jacobian == 1 && a.knupp_shape == 1 && a.condition == 1);
	CHECK_NEAR(a.shape, 1, 1e-15);
	hex_metrics_compute(p, HEX_QUALITY_VERDICT, &b);
	CHECK(b.shape == 0);
	CHECK(b.condition == 1e30 / 3);
}

static int summaries_equal(const struct hex_quality_report *a, const struct hex_quality_report *b)
{
	return memcmp(a, b, sizeof *a) == 0;
}

TEST(summary_is_deterministic_and_matches_per_hex_values)
{
	double size[3] = {60, 50, 45};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(60, 50, 45, size, 0.35, 11, &err); /* 135000 hexes: 3 chunks */
	CHECK(m != NULL);
	if (!m)
		return;
	struct hex_quality_report r1, r2;
	setenv("HEXKIT_THREADS", "1", 1);
	CHECK(hex_quality_summary(m, 0, NULL, &r1, &err) == HEX_OK);
	setenv("HEXKIT_THREADS", "2", 1);
	CHECK(hex_quality_summary(m, 0, NULL, &r2, &err) == HEX_OK);
	CHECK(summaries_equal(&r1, &r2));
	setenv("HEXKIT_THREADS", "3", 1);
	CHECK(hex_quality_summary(m, 0, NULL, &r2, &err) == HEX_OK);
	CHECK(summaries_equal(&r1, &r2));
	unsetenv("HEXKIT_THREADS");
	/* Against the per-hex values with a long-double sum. */
	struct hex_metrics *all = malloc(m->nhexes * sizeof *all);
	CHECK(hex_quality_all(m, 0, all, &err) == HEX_OK);
	long double sum = 0;
	double lo = INFINITY;
	size_t hist = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		sum += all[h].scaled_jacobian;
		lo = fmin(lo, all[h].scaled_jacobian);
	}
	for (int b = 0; b < HEX_SJ_BINS; b++)
		hist += r1.sj_hist[b];
	CHECK_EQ(r1.hexes, m->nhexes);
	CHECK_EQ(hist + r1.sj_outside + r1.degenerate, m->nhexes);
	CHECK(r1.stat[HEX_M_SCALED_JACOBIAN].min == lo);
	CHECK_NEAR(r1.stat[HEX_M_SCALED_JACOBIAN].mean, (double)(sum / (long double)m->nhexes), 1e-15);
	/* A mask: every other hex. */
	uint8_t *mask = calloc(m->nhexes, 1);
	size_t nm = 0;
	for (size_t h = 0; h < m->nhexes; h += 2)
		mask[h] = 1, nm++;
	CHECK(hex_quality_summary(m, 0, mask, &r2, &err) == HEX_OK);
	CHECK_EQ(r2.hexes, nm);
	free(mask);
	free(all);
	hex_mesh_free(m);
}

/* hex_quality_and_valences runs the summary and the valence count at once: the results must be
 * those of the two calls one after the other, for 1, 2 and 3 threads, with and without a mask
 * and a given adjacency; an id out of range gives the summary's error. */
TEST(summary_and_valences_at_once_equal_the_two_calls)
{
	double size[3] = {50, 40, 40};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(50, 40, 40, size, 0.3, 5, &err); /* 80000 hexes, 2 chunks */
	CHECK(m != NULL);
	if (!m)
		return;
	uint8_t *region = calloc(m->nhexes, 1);
	for (size_t h = 20000; h < 30000; h++)
		region[h] = 1;
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	CHECK(hex_pillow(m, region, &po, &err) == HEX_OK); /* valences other than 4 */
	free(region);
	uint8_t *mask = calloc(m->nhexes, 1);
	for (size_t h = 0; h < m->nhexes; h += 3)
		mask[h] = 1;
	struct hex_adj a;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	const char *threads[] = {"1", "2", "3"};
	for (int with = 0; with < 4; with++) {
		const uint8_t *mk = with & 1 ? mask : NULL;
		const struct hex_adj *ap = with & 2 ? &a : NULL;
		struct hex_quality_report want, got;
		struct hex_valence wv, gv;
		setenv("HEXKIT_THREADS", "1", 1);
		CHECK(hex_quality_summary(m, 0, mk, &want, &err) == HEX_OK);
		CHECK(hex_valence_count(m, ap, mk, &wv, &err) == HEX_OK);
		CHECK(wv.interior_edges > 0);
		for (int t = 0; t < 3; t++) {
			setenv("HEXKIT_THREADS", threads[t], 1);
			memset(&got, 0xa5, sizeof got);
			memset(&gv, 0xa5, sizeof gv);
			CHECK(hex_quality_and_valences(m, 0, mk, ap, &got, &gv, &err) == HEX_OK);
			CHECK(summaries_equal(&want, &got));
			CHECK(memcmp(&wv, &gv, sizeof wv) == 0);
		}
	}
	unsetenv("HEXKIT_THREADS");
	hex_adj_free(&a);
	/* A bad id: both passes refuse it; the summary's message is the one given. */
	struct hex_quality_report r;
	struct hex_valence v;
	struct hex_err e1 = {0}, e2 = {0};
	m->hex[8 * 7 + 3] = (int32_t)m->nnodes;
	CHECK(hex_quality_summary(m, 0, NULL, &r, &e1) == HEX_EDATA);
	CHECK(hex_quality_and_valences(m, 0, NULL, NULL, &r, &v, &e2) == HEX_EDATA);
	CHECK(strcmp(e1.msg, e2.msg) == 0);
	CHECK(strstr(e2.msg, "hex 8:") != NULL);
	free(mask);
	hex_mesh_free(m);
}

/* hex_quality_summary evaluates the default metrics 8 hexes at a time (structure of arrays);
 * each hex must get hex_metrics_eval's bits whatever lane it sits in.  Meshes of 1 to 19
 * disjoint random hexes of every kind (jittered, sheared, inverted, collapsed, tiny and huge
 * scales): the summary's minima, maxima, counts and histogram against hex_metrics_eval's
 * values of each hex. */
TEST(summary_blocks_equal_per_hex_metrics)
{
	srand(17);
	struct hex_err err;
	for (int trial = 0; trial < 300; trial++) {
		struct hex_mesh *m = hex_mesh_new();
		int n = 1 + trial % 19;
		struct hex_metrics x[19];
		unsigned st[19];
		for (int h = 0; h < n; h++) {
			double p[24];
			unit_cube(p);
			int kind = rand() % 6;
			double scale = kind == 4 ? 1e-60 : kind == 5 ? 1e60 : 1 + rand() % 5;
			for (int i = 0; i < 24; i++)
				p[i] = (p[i] + 0.3 * ((double)rand() / RAND_MAX - 0.5)) * scale + 10 * h * scale;
			if (kind == 1) /* corner 6 pushed through the hex: inverted */
				for (int c = 0; c < 3; c++)
					p[18 + c] = p[c] + 0.2 * (p[18 + c] - p[c]) - 0.1 * scale;
			if (kind == 2) /* corner 5 onto corner 4: degenerate */
				memcpy(p + 15, p + 12, 3 * sizeof *p);
			if (kind == 3) /* a strong shear of the top */
				for (int k = 4; k < 8; k++)
					p[3 * k] += 2 * scale;
			int32_t ids[8];
			for (int k = 0; k < 8; k++)
				ids[k] = hex_mesh_add_node(m, p[3 * k], p[3 * k + 1], p[3 * k + 2]);
			hex_mesh_add_hex(m, ids);
			st[h] = hex_metrics_eval(p, 0, &x[h]);
		}
		struct hex_quality_report r;
		CHECK(hex_quality_summary(m, 0, NULL, &r, &err) == HEX_OK);
		size_t inv = 0, deg = 0, hist[HEX_SJ_BINS] = {0};
		for (int h = 0; h < n; h++) {
			inv += st[h] == HEX_INVERTED;
			deg += (st[h] & HEX_DEGENERATE) != 0;
			double sj = x[h].scaled_jacobian;
			if (!(st[h] & HEX_DEGENERATE) && sj >= -1 && sj <= 1) {
				int bin = (int)floor((sj + 1) * (HEX_SJ_BINS / 2));
				hist[bin < HEX_SJ_BINS ? bin : HEX_SJ_BINS - 1]++;
			}
		}
		CHECK_EQ(r.hexes, n);
		CHECK_EQ(r.inverted, inv);
		CHECK_EQ(r.degenerate, deg);
		CHECK(memcmp(r.sj_hist, hist, sizeof hist) == 0);
		for (int i = 0; i < HEX_NMETRICS; i++) {
			double lo = INFINITY, hi = -INFINITY;
			size_t count = 0;
			for (int h = 0; h < n; h++) {
				double v = hex_metric_value(&x[h], i);
				if (isfinite(v))
					lo = fmin(lo, v), hi = fmax(hi, v), count++;
			}
			CHECK_EQ(r.stat[i].count, count);
			if (count)
				CHECK(r.stat[i].min == lo && r.stat[i].max == hi);
		}
		hex_mesh_free(m);
		if (unit_case_failed)
			break;
	}
}

TEST(summary_counts_inverted_and_degenerate)
{
	struct hex_mesh *m = hex_mesh_new();
	double p[24];
	unit_cube(p);
	for (int k = 0; k < 8; k++)
		hex_mesh_add_node(m, p[3 * k], p[3 * k + 1], p[3 * k + 2]);
	hex_mesh_add_node(m, 0.3, 0.3, 0.3);                 /* node 8: pushes corner 6 in */
	hex_mesh_add_node(m, 0, 0, 1), hex_mesh_add_node(m, 0, 1, 1); /* 9, 10 collapse the top */
	int32_t good[8] = {0, 1, 2, 3, 4, 5, 6, 7}, bad[8] = {0, 1, 2, 3, 4, 5, 8, 7};
	int32_t flat[8] = {0, 1, 2, 3, 4, 9, 10, 7};
	hex_mesh_add_hex(m, good), hex_mesh_add_hex(m, bad), hex_mesh_add_hex(m, flat);
	struct hex_quality_report r;
	struct hex_err err;
	CHECK(hex_quality_summary(m, 0, NULL, &r, &err) == HEX_OK);
	CHECK_EQ(r.hexes, 3);
	CHECK_EQ(r.inverted, 1);
	CHECK_EQ(r.degenerate, 1);
	CHECK_EQ(r.stat[HEX_M_CONDITION].count, 1); /* +inf left out */
	CHECK(r.stat[HEX_M_CONDITION].max == 1);
	CHECK_NEAR(r.stat[HEX_M_SCALED_JACOBIAN].min, -0.99384125, 1e-8);
	CHECK(r.stat[HEX_M_SHAPE].min == 0);
	CHECK(hex_quality_summary(m, HEX_QUALITY_VERDICT, NULL, &r, &err) == HEX_OK);
	CHECK(r.stat[HEX_M_SCALED_JACOBIAN].max == 1e30);
	CHECK_EQ(r.sj_outside, 0); /* the sentinel hex is degenerate: counted apart */
	hex_mesh_free(m);
}

TEST(offenders_are_named_by_hex)
{
	double size[3] = {3, 3, 3};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(3, 3, 3, size, 0.2, 4, &err);
	struct hex_adj a;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	uint8_t flags[64];
	CHECK(hex_mesh_offenders(m, &a, flags, &err) == HEX_OK);
	int any = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		any |= flags[h];
	CHECK_EQ(any, 0);
	hex_adj_free(&a);
	/* hex 27 duplicates hex 13; hex 28 shares the bottom and front faces of hex 0 */
	int32_t dup[8], dbl[8];
	memcpy(dup, m->hex + 8 * 13, sizeof dup);
	memcpy(dbl, m->hex, sizeof dbl);
	dbl[6] = hex_mesh_add_node(m, 1, 1, 1.5);
	dbl[7] = hex_mesh_add_node(m, 0, 1, 1.5);
	hex_mesh_add_hex(m, dup);
	hex_mesh_add_hex(m, dbl);
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_mesh_offenders(m, &a, flags, &err) == HEX_OK);
	CHECK(flags[13] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[27] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[0] & HEX_OFFENCE_FACE_DOUBLET);
	CHECK(flags[28] & HEX_OFFENCE_FACE_DOUBLET);
	CHECK(!(flags[5] & (HEX_OFFENCE_DUPLICATE | HEX_OFFENCE_FACE_DOUBLET)));
	/* the duplicate makes the faces of hex 13 non-manifold (3 hexes on an interior face) */
	CHECK(flags[13] & HEX_OFFENCE_NONMANIFOLD);
	struct hex_validity v;
	CHECK(hex_mesh_validate(m, &v, &err) == HEX_OK);
	CHECK_EQ(v.duplicates, 1);
	CHECK(v.face_doublets >= 1);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(verdict_mode_reproduces_vtk_bit_for_bit);
	RUN(default_mode_equals_verdict_on_well_shaped_hexes);
	RUN(algorithms_table);
	RUN(collapsed_and_flat_hexes_are_degenerate);
	RUN(metrics_are_scale_invariant);
	RUN(summary_is_deterministic_and_matches_per_hex_values);
	RUN(summary_and_valences_at_once_equal_the_two_calls);
	RUN(summary_blocks_equal_per_hex_metrics);
	RUN(summary_counts_inverted_and_degenerate);
	RUN(offenders_are_named_by_hex);
	return DONE();
}
