/* Hex quality metrics: Verdict's scaled Jacobian, Jacobian, shape, condition and volume, and
 * Knupp's f_shape (thesis eq. 2-2).
 *
 * Two semantics share one evaluation:
 *  - HEX_QUALITY_VERDICT reproduces VTK 9.1's bundled Verdict 1.1.2 bit for bit: the same
 *    operation order, glibc pow, its absolute 1e-30 thresholds and 1e30 sentinels.
 *  - the default gives the same numbers on every well-shaped hex (the determinants and
 *    lengths are computed in Verdict's order) but replaces the absolute thresholds by a
 *    scale-invariant degeneracy test: a degenerate hex scores 0, an inverted one has shape 0
 *    and infinite condition, and a perfect cube of any size scores 1.
 * The Makefile compiles with -ffp-contract=off: FMA contraction would change the last bits. */
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"

const char *const hex_metric_names[HEX_NMETRICS] = {"scaled_jacobian", "jacobian", "shape",
                                                   "condition", "volume", "knupp_shape"};

/* Verdict 1.1.2's VERDICT_DBL_MIN and VERDICT_DBL_MAX. */
#define V_MIN 1.0e-30
#define V_MAX 1.0e30

/* A vector shorter than this fraction of the longest edge counts as vanished.  Verdict 1.4.5
 * uses 2.2e-15 on squared lengths normalised by the bounding-box diagonal (about 4.7e-8 in
 * length); 1e-8 of the longest edge is the same order and independent of the hex's size. */
#define DEGENERATE_RATIO 1e-8

/* fmin/fmax are library calls without -ffast-math; the values here are never NaN. */
static inline double min2(double a, double b) { return b < a ? b : a; }
static inline double max2(double a, double b) { return b > a ? b : a; }

/* Corner k's frame: edge vectors to these corners, right-handed (Verdict's order):
 * {1,3,4} {2,0,5} {3,1,6} {0,2,7} {7,5,0} {4,6,1} {5,7,2} {6,4,3} (frames_compute). */

/* Operations written as Verdict's VerdictVector does them, so results agree to the bit. */
static double dot(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

static void cross(const double a[3], const double b[3], double r[3])
{
	r[0] = a[1] * b[2] - a[2] * b[1];
	r[1] = a[2] * b[0] - a[0] * b[2];
	r[2] = a[0] * b[1] - a[1] * b[0];
}

/* Verdict's calc_hex_efg(1..3): the principal axes, summed in its order (written out: the
 * loops over tables cost more than the sums at -O2). */
static inline double axis_sum(const double *p, int c, int a0, int a1, int a2, int a3, int m0, int m1, int m2, int m3)
{
	return p[3 * a0 + c] + p[3 * a1 + c] + p[3 * a2 + c] + p[3 * a3 + c] - p[3 * m0 + c] - p[3 * m1 + c] -
	       p[3 * m2 + c] - p[3 * m3 + c];
}

static void principal_axes(const double *p, double ax[3][3])
{
	for (int c = 0; c < 3; c++) {
		ax[0][c] = axis_sum(p, c, 1, 2, 5, 6, 0, 3, 4, 7);
		ax[1][c] = axis_sum(p, c, 2, 3, 6, 7, 0, 1, 4, 5);
		ax[2][c] = axis_sum(p, c, 4, 5, 6, 7, 0, 1, 2, 3);
	}
}

/* Everything the metrics need: 9 frames (0..7 corners, 8 the centre), their determinants
 * and squared column lengths. */
struct frames {
	double v[9][3][3];
	double c12[9][3]; /* v1 x v2, shared by the determinant and the condition number */
	double det[9];
	double len2[9][3];
};

/* Frame k: edge vectors from corner k to corners a, b, c, its cross product, determinant and
 * squared lengths (one corner's work, inlined with constant corners). */
static inline void frame_at(const double *p, struct frames *f, int k, int a, int b, int c)
{
	double(*v)[3] = f->v[k];
	for (int x = 0; x < 3; x++) {
		v[0][x] = p[3 * a + x] - p[3 * k + x];
		v[1][x] = p[3 * b + x] - p[3 * k + x];
		v[2][x] = p[3 * c + x] - p[3 * k + x];
	}
}

static inline void frame_products(struct frames *f, int k)
{
	double(*v)[3] = f->v[k];
	cross(v[1], v[2], f->c12[k]);
	f->det[k] = dot(v[0], f->c12[k]);
	f->len2[k][0] = dot(v[0], v[0]);
	f->len2[k][1] = dot(v[1], v[1]);
	f->len2[k][2] = dot(v[2], v[2]);
}

static void frames_compute(const double *p, struct frames *f)
{
	frame_at(p, f, 0, 1, 3, 4), frame_at(p, f, 1, 2, 0, 5), frame_at(p, f, 2, 3, 1, 6), frame_at(p, f, 3, 0, 2, 7);
	frame_at(p, f, 4, 7, 5, 0), frame_at(p, f, 5, 4, 6, 1), frame_at(p, f, 6, 5, 7, 2), frame_at(p, f, 7, 6, 4, 3);
	principal_axes(p, f->v[8]);
	for (int k = 0; k < 9; k++)
		frame_products(f, k);
}

/* Scale-invariant degeneracy: an edge or a principal axis (a sum of 4 edges, hence / 4)
 * vanishes relative to the longest edge. */
static int frames_degenerate(const struct frames *f)
{
	double lo = f->len2[0][0], hi = lo;
	for (int k = 0; k < 8; k++)
		for (int j = 0; j < 3; j++) {
			lo = min2(lo, f->len2[k][j]);
			hi = max2(hi, f->len2[k][j]);
		}
	for (int j = 0; j < 3; j++)
		lo = min2(lo, f->len2[8][j] / 16);
	return !(hi > 0) || lo <= DEGENERATE_RATIO * DEGENERATE_RATIO * hi;
}

/* Longest edge, squared. */
static double max_edge2(const struct frames *f)
{
	double hi = 0;
	for (int k = 0; k < 8; k++)
		for (int j = 0; j < 3; j++)
			hi = max2(hi, f->len2[k][j]);
	return hi;
}

/* r[k] = det[k]^(-1/3) for 8 positive determinants, without a division: a bit-level first
 * guess (3.4% off), then four Newton steps r <- r (4 - x r^3) / 3 (errors 2e-3, 1e-5, 2e-10,
 * then a few ulp).  The corners are independent, so the steps pipeline across them. */
static void inv_cbrt8(const double *det, double r[8])
{
	int normal = 1;
	for (int k = 0; k < 8; k++)
		normal &= det[k] > 1e-290 && det[k] < 1e290;
	if (!normal) {
		for (int k = 0; k < 8; k++)
			r[k] = 1 / cbrt(det[k]);
		return;
	}
	for (int k = 0; k < 8; k++) {
		uint64_t i;
		memcpy(&i, &det[k], sizeof i);
		i = UINT64_C(0x553EF10000000000) - i / 3;
		memcpy(&r[k], &i, sizeof i);
	}
	for (int it = 0; it < 4; it++)
		for (int k = 0; k < 8; k++)
			r[k] = r[k] * (4 - det[k] * (r[k] * r[k] * r[k])) * (1.0 / 3);
}

/* Per-corner condition term |A||adj A| / det, as Verdict's v_condition_comp without its
 * threshold. */
static double condition_comp(const struct frames *f, int k)
{
	const double(*v)[3] = f->v[k];
	double c01[3], c20[3];
	cross(v[0], v[1], c01);
	cross(v[2], v[0], c20);
	double term1 = f->len2[k][0] + f->len2[k][1] + f->len2[k][2];
	double term2 = dot(c01, c01) + dot(f->c12[k], f->c12[k]) + dot(c20, c20);
	return sqrt(term1 * term2) / f->det[k];
}

static double clamp_v(double x) { return x > 0 ? fmin(x, V_MAX) : fmax(x, -V_MAX); }

/* VTK 9.1 / Verdict 1.1.2, statement for statement. */
static void verdict_metrics(const struct frames *f, struct hex_metrics *o)
{
	/* v_hex_jacobian: centre / 64 first, then the corners. */
	double jac = V_MAX;
	if (f->det[8] / 64.0 < jac)
		jac = f->det[8] / 64.0;
	for (int k = 0; k < 8; k++)
		if (f->det[k] < jac)
			jac = f->det[k];
	o->jacobian = clamp_v(jac);

	/* v_hex_scaled_jacobian: centre, then corners; any short vector returns the sentinel. */
	double sj = V_MAX;
	int short_vector = 0;
	for (int i = 0; i < 9 && !short_vector; i++) {
		int k = i == 0 ? 8 : i - 1;
		const double *l = f->len2[k];
		if (l[0] <= V_MIN || l[1] <= V_MIN || l[2] <= V_MIN) {
			short_vector = 1;
			break;
		}
		double t = f->det[k] / sqrt(l[0] * l[1] * l[2]);
		if (t < sj)
			sj = t;
	}
	o->scaled_jacobian = short_vector ? V_MAX : clamp_v(sj);

	/* v_hex_shape */
	static const double two_thirds = 2.0 / 3.0;
	double shape = 1.0;
	for (int k = 0; k < 8; k++) {
		if (!(f->det[k] > V_MIN)) {
			shape = 0;
			break;
		}
		double s = 3 * pow(f->det[k], two_thirds) / (f->len2[k][0] + f->len2[k][1] + f->len2[k][2]);
		if (s < shape)
			shape = s;
	}
	if (shape <= V_MIN)
		shape = 0;
	o->shape = clamp_v(shape);

	/* v_hex_max_aspect_frobenius = v_hex_condition */
	double cond = 0;
	for (int k = 0; k < 8; k++) {
		double c = f->det[k] <= V_MIN ? V_MAX : condition_comp(f, k);
		if (k == 0 || c > cond)
			cond = c;
	}
	cond /= 3.;
	o->condition = clamp_v(cond);

	/* v_hex_volume: the one-point centre estimate. */
	o->volume = clamp_v(f->det[8] / 64.0);
}

static unsigned honest_metrics(const struct frames *f, struct hex_metrics *o)
{
	unsigned st = 0;
	double jac = f->det[8] / 64.0, mindet = f->det[8];
	for (int k = 0; k < 8; k++) {
		jac = min2(jac, f->det[k]);
		mindet = min2(mindet, f->det[k]);
	}
	o->jacobian = jac;
	o->volume = f->det[8] / 64.0;
	if (frames_degenerate(f)) {
		o->scaled_jacobian = o->shape = o->knupp_shape = 0;
		o->condition = INFINITY;
		return HEX_DEGENERATE;
	}
	/* Same order as Verdict: equal to the bit on every non-degenerate hex. */
	double sj = INFINITY;
	for (int i = 0; i < 9; i++) {
		int k = i == 0 ? 8 : i - 1;
		const double *l = f->len2[k];
		double t = f->det[k] / sqrt(l[0] * l[1] * l[2]);
		if (t < sj)
			sj = t;
	}
	o->scaled_jacobian = sj;
	if (!(mindet > 0))
		st |= HEX_INVERTED;
	int corners_positive = 1;
	for (int k = 0; k < 8; k++)
		corners_positive &= f->det[k] > 0;
	if (!corners_positive) {
		o->shape = o->knupp_shape = 0;
		o->condition = INFINITY;
		return st | HEX_INVERTED;
	}
	/* t_k = tr(A_k^T A_k) / det_k^(2/3): Verdict's shape is min_k 3 / t_k, Knupp's f_shape
	 * (thesis eq. 2-2) their harmonic mean 24 / sum_k t_k. */
	double r[8], c[8];
	inv_cbrt8(f->det, r);
	for (int k = 0; k < 8; k++)
		c[k] = condition_comp(f, k);
	double tmax = 0, tsum = 0, cond = c[0];
	for (int k = 0; k < 8; k++) {
		double t = (f->len2[k][0] + f->len2[k][1] + f->len2[k][2]) * (r[k] * r[k]);
		tmax = max2(tmax, t);
		tsum += t;
		cond = max2(cond, c[k]);
	}
	o->shape = min2(1.0, 3 / tmax);
	o->condition = cond / 3.;
	o->knupp_shape = 24 / tsum;
	return st;
}

unsigned hex_metrics_eval(const double p[24], unsigned flags, struct hex_metrics *out)
{
	struct frames f;
	if (flags & HEX_QUALITY_VERDICT) {
		frames_compute(p, &f);
		verdict_metrics(&f, out);
		/* Counts and Knupp's f_shape do not depend on the mode. */
		struct hex_metrics h;
		unsigned st = honest_metrics(&f, &h);
		out->knupp_shape = h.knupp_shape;
		return st;
	}
	frames_compute(p, &f);
	/* Rescale by a power of two (exact) only when products of lengths could under- or
	 * overflow (L^6 must stay within the double range): the common case costs one test. */
	double hi = max_edge2(&f);
	if (!(hi >= 1e-80 && hi <= 1e80)) {
		double ext = 0;
		for (int k = 1; k < 8; k++)
			for (int c = 0; c < 3; c++)
				ext = max2(ext, fabs(p[3 * k + c] - p[c]));
		if (ext > 0 && isfinite(ext)) {
			double q[24], s = ldexp(1.0, -ilogb(ext));
			for (int i = 0; i < 24; i++)
				q[i] = p[i] * s;
			frames_compute(q, &f);
			unsigned st = honest_metrics(&f, out);
			/* Size metrics go back to the caller's units. */
			double s3 = 1 / (s * s * s);
			out->jacobian *= s3;
			out->volume *= s3;
			return st;
		}
	}
	return honest_metrics(&f, out);
}

void hex_metrics_compute(const double p[24], unsigned flags, struct hex_metrics *out)
{
	hex_metrics_eval(p, flags, out);
}

int hex_is_degenerate(const double p[24])
{
	struct hex_metrics m;
	return (hex_metrics_eval(p, 0, &m) & HEX_DEGENERATE) != 0;
}

/* ---------------------------------------------------------------- blocks of hexes */

/* The default metrics of LANES hexes at once, as structure of arrays (lane s of every array
 * belongs to hex s), so that the compiler vectorises each step across the hexes.  Every
 * lane's operations are those of frames_compute and honest_metrics in the same order, so
 * each hex gets the same bits as hex_metrics_eval; a hex needing the rescaled path is handed
 * to hex_metrics_eval itself. */
#define LANES 8
#define EACH(s) for (int s = 0; s < LANES; s++)
typedef double lanes[LANES];

/* On x86-64 the block runs with AVX2 where the processor has it (4 lanes per instruction
 * instead of SSE2's 2; HEXI_AVX2_CLONES, core_impl.h); its steps are inlined into it so that
 * they are compiled for it too. */
#define BLOCK_TARGETS HEXI_AVX2_CLONES
#if HEXI_HAVE_CLONES
#define BLOCK_STEP static inline __attribute__((always_inline))
#else
#define BLOCK_STEP static inline
#endif

struct block {
	lanes p[24];
	lanes v[9][3][3];
	lanes c12[9][3], det[9], len2[9][3];
	lanes cond[8], r[8];
};

BLOCK_STEP void block_frame(struct block *b, int k, int c0, int c1, int c2)
{
	for (int x = 0; x < 3; x++)
		EACH(s)
		{
			b->v[k][0][x][s] = b->p[3 * c0 + x][s] - b->p[3 * k + x][s];
			b->v[k][1][x][s] = b->p[3 * c1 + x][s] - b->p[3 * k + x][s];
			b->v[k][2][x][s] = b->p[3 * c2 + x][s] - b->p[3 * k + x][s];
		}
}

BLOCK_STEP void block_axis(struct block *b, int ax, int c, int a0, int a1, int a2, int a3, int m0, int m1,
                              int m2, int m3)
{
	EACH(s)
	b->v[8][ax][c][s] = b->p[3 * a0 + c][s] + b->p[3 * a1 + c][s] + b->p[3 * a2 + c][s] + b->p[3 * a3 + c][s] -
	                    b->p[3 * m0 + c][s] - b->p[3 * m1 + c][s] - b->p[3 * m2 + c][s] - b->p[3 * m3 + c][s];
}

BLOCK_STEP void block_cross(const lanes a[3], const lanes c[3], lanes r[3])
{
	EACH(s)
	{
		r[0][s] = a[1][s] * c[2][s] - a[2][s] * c[1][s];
		r[1][s] = a[2][s] * c[0][s] - a[0][s] * c[2][s];
		r[2][s] = a[0][s] * c[1][s] - a[1][s] * c[0][s];
	}
}

BLOCK_STEP void block_dot(const lanes a[3], const lanes c[3], lanes r)
{
	EACH(s) r[s] = a[0][s] * c[0][s] + a[1][s] * c[1][s] + a[2][s] * c[2][s];
}

BLOCK_STEP void block_frames(struct block *b)
{
	block_frame(b, 0, 1, 3, 4), block_frame(b, 1, 2, 0, 5), block_frame(b, 2, 3, 1, 6), block_frame(b, 3, 0, 2, 7);
	block_frame(b, 4, 7, 5, 0), block_frame(b, 5, 4, 6, 1), block_frame(b, 6, 5, 7, 2), block_frame(b, 7, 6, 4, 3);
	for (int c = 0; c < 3; c++) {
		block_axis(b, 0, c, 1, 2, 5, 6, 0, 3, 4, 7);
		block_axis(b, 1, c, 2, 3, 6, 7, 0, 1, 4, 5);
		block_axis(b, 2, c, 4, 5, 6, 7, 0, 1, 2, 3);
	}
	for (int k = 0; k < 9; k++) {
		block_cross((const lanes *)b->v[k][1], (const lanes *)b->v[k][2], b->c12[k]);
		block_dot((const lanes *)b->v[k][0], (const lanes *)b->c12[k], b->det[k]);
		for (int j = 0; j < 3; j++)
			block_dot((const lanes *)b->v[k][j], (const lanes *)b->v[k][j], b->len2[k][j]);
	}
}

/* condition_comp and inv_cbrt8 of every corner of every lane (meaningful only where the
 * corners' determinants are positive; elsewhere the values are not used). */
BLOCK_STEP void block_corner_terms(struct block *b)
{
	for (int k = 0; k < 8; k++) {
		lanes c01[3], c20[3], d01, d12, d20;
		block_cross((const lanes *)b->v[k][0], (const lanes *)b->v[k][1], c01);
		block_cross((const lanes *)b->v[k][2], (const lanes *)b->v[k][0], c20);
		block_dot((const lanes *)c01, (const lanes *)c01, d01);
		block_dot((const lanes *)b->c12[k], (const lanes *)b->c12[k], d12);
		block_dot((const lanes *)c20, (const lanes *)c20, d20);
		EACH(s)
		{
			double term1 = b->len2[k][0][s] + b->len2[k][1][s] + b->len2[k][2][s];
			double term2 = d01[s] + d12[s] + d20[s];
			b->cond[k][s] = sqrt(term1 * term2) / b->det[k][s];
		}
	}
	/* inv_cbrt8 lane by lane: the bit-level guess, four Newton steps, and 1 / cbrt where a
	 * determinant is outside the normal range. */
	for (int k = 0; k < 8; k++)
		EACH(s)
		{
			uint64_t i;
			memcpy(&i, &b->det[k][s], sizeof i);
			i = UINT64_C(0x553EF10000000000) - i / 3;
			memcpy(&b->r[k][s], &i, sizeof i);
		}
	for (int it = 0; it < 4; it++)
		for (int k = 0; k < 8; k++)
			EACH(s)
	b->r[k][s] = b->r[k][s] * (4 - b->det[k][s] * (b->r[k][s] * b->r[k][s] * b->r[k][s])) * (1.0 / 3);
	EACH(s)
	{
		int normal = 1;
		for (int k = 0; k < 8; k++)
			normal &= b->det[k][s] > 1e-290 && b->det[k][s] < 1e290;
		if (!normal)
			for (int k = 0; k < 8; k++)
				b->r[k][s] = 1 / cbrt(b->det[k][s]);
	}
}

/* honest_metrics of lane s from the block's values. */
BLOCK_STEP unsigned block_finish(const struct block *b, int s, lanes sj, struct hex_metrics *o)
{
	unsigned st = 0;
	double jac = b->det[8][s] / 64.0, mindet = b->det[8][s];
	for (int k = 0; k < 8; k++) {
		jac = min2(jac, b->det[k][s]);
		mindet = min2(mindet, b->det[k][s]);
	}
	o->jacobian = jac;
	o->volume = b->det[8][s] / 64.0;
	double lo = b->len2[0][0][s], hi = lo;
	for (int k = 0; k < 8; k++)
		for (int j = 0; j < 3; j++) {
			lo = min2(lo, b->len2[k][j][s]);
			hi = max2(hi, b->len2[k][j][s]);
		}
	for (int j = 0; j < 3; j++)
		lo = min2(lo, b->len2[8][j][s] / 16);
	if (!(hi > 0) || lo <= DEGENERATE_RATIO * DEGENERATE_RATIO * hi) {
		o->scaled_jacobian = o->shape = o->knupp_shape = 0;
		o->condition = INFINITY;
		return HEX_DEGENERATE;
	}
	o->scaled_jacobian = sj[s];
	if (!(mindet > 0))
		st |= HEX_INVERTED;
	int corners_positive = 1;
	for (int k = 0; k < 8; k++)
		corners_positive &= b->det[k][s] > 0;
	if (!corners_positive) {
		o->shape = o->knupp_shape = 0;
		o->condition = INFINITY;
		return st | HEX_INVERTED;
	}
	double tmax = 0, tsum = 0, cond = b->cond[0][s];
	for (int k = 0; k < 8; k++) {
		double t = (b->len2[k][0][s] + b->len2[k][1][s] + b->len2[k][2][s]) * (b->r[k][s] * b->r[k][s]);
		tmax = max2(tmax, t);
		tsum += t;
		cond = max2(cond, b->cond[k][s]);
	}
	o->shape = min2(1.0, 3 / tmax);
	o->condition = cond / 3.;
	o->knupp_shape = 24 / tsum;
	return st;
}

/* The corners of hexes hs[0..n) into the lanes (the last hex repeated in the lanes past n). */
BLOCK_STEP void block_load(struct block *b, const struct hex_mesh *m, const int32_t *hs, int n)
{
	EACH(s)
	{
		const int32_t *hn = m->hex + 8 * (size_t)hs[s < n ? s : n - 1];
		for (int k = 0; k < 8; k++)
			for (int c = 0; c < 3; c++)
				b->p[3 * k + c][s] = m->xyz[3 * (size_t)hn[k] + c];
	}
}

/* The default metrics (flags 0) of the n <= LANES hexes hs[], as hex_metrics_eval gives them.
 * Named as an internal symbol though static: clang exports the clones' resolver under the
 * function's name (tests/api.bats). */
BLOCK_TARGETS static void hexi_block_eval(const struct hex_mesh *m, const int32_t *hs, int n, struct hex_metrics *out, unsigned *st)
{
	struct block b;
	block_load(&b, m, hs, n);
	block_frames(&b);
	block_corner_terms(&b);
	lanes sj, hi;
	EACH(s) sj[s] = INFINITY, hi[s] = 0;
	for (int i = 0; i < 9; i++) {
		int k = i == 0 ? 8 : i - 1;
		EACH(s)
		{
			double t = b.det[k][s] / sqrt(b.len2[k][0][s] * b.len2[k][1][s] * b.len2[k][2][s]);
			sj[s] = t < sj[s] ? t : sj[s];
		}
	}
	for (int k = 0; k < 8; k++)
		for (int j = 0; j < 3; j++)
			EACH(s) hi[s] = max2(hi[s], b.len2[k][j][s]);
	for (int s = 0; s < n; s++) {
		if (!(hi[s] >= 1e-80 && hi[s] <= 1e80)) {
			double p[24];
			for (int i = 0; i < 24; i++)
				p[i] = b.p[i][s];
			st[s] = hex_metrics_eval(p, 0, &out[s]);
		} else
			st[s] = block_finish(&b, s, sj, &out[s]);
	}
}

void hexi_metrics_block(const struct hex_mesh *m, const int32_t *hs, int n, struct hex_metrics *out,
                        unsigned *st)
{
	hexi_block_eval(m, hs, n, out, st);
}

/* Only the status bits of the block (HEX_DEGENERATE, HEX_INVERTED), as block_finish returns
 * them: they depend on the frames' determinants and edge lengths alone, so the corner terms
 * (condition numbers, cube roots) and the scaled Jacobian's square roots are not computed.
 * The same lanes take hex_metrics_eval's rescaled path as in hexi_block_eval. */
BLOCK_TARGETS static void hexi_block_status(const struct hex_mesh *m, const int32_t *hs, int n, unsigned *st)
{
	struct block b;
	block_load(&b, m, hs, n);
	block_frames(&b);
	lanes hi, lo, mindet, pos;
	EACH(s) hi[s] = 0, lo[s] = b.len2[0][0][s], mindet[s] = b.det[8][s], pos[s] = 1;
	for (int k = 0; k < 8; k++)
		for (int j = 0; j < 3; j++)
			EACH(s) hi[s] = max2(hi[s], b.len2[k][j][s]), lo[s] = min2(lo[s], b.len2[k][j][s]);
	for (int j = 0; j < 3; j++)
		EACH(s) lo[s] = min2(lo[s], b.len2[8][j][s] / 16);
	for (int k = 0; k < 8; k++)
		EACH(s) mindet[s] = min2(mindet[s], b.det[k][s]), pos[s] = b.det[k][s] > 0 ? pos[s] : 0;
	for (int s = 0; s < n; s++) {
		if (!(hi[s] >= 1e-80 && hi[s] <= 1e80)) {
			double p[24];
			struct hex_metrics x;
			for (int i = 0; i < 24; i++)
				p[i] = b.p[i][s];
			st[s] = hex_metrics_eval(p, 0, &x);
		} else if (!(hi[s] > 0) || lo[s] <= DEGENERATE_RATIO * DEGENERATE_RATIO * hi[s])
			st[s] = HEX_DEGENERATE;
		else
			st[s] = mindet[s] > 0 && pos[s] > 0 ? 0 : HEX_INVERTED;
	}
}

void hexi_metrics_status(const struct hex_mesh *m, const int32_t *hs, int n, unsigned *st)
{
	hexi_block_status(m, hs, n, st);
}

/* ---------------------------------------------------------------- whole mesh */

struct all_ctx {
	const struct hex_mesh *m;
	unsigned flags;
	struct hex_metrics *out;
};

static void all_range(void *vc, size_t b, size_t e, size_t chunk)
{
	(void)chunk;
	struct all_ctx *c = vc;
	double p[24];
	if (c->flags)
		for (size_t h = b; h < e; h++) {
			hex_corners(c->m, (int32_t)h, p);
			hex_metrics_eval(p, c->flags, &c->out[h]);
		}
	else
		for (size_t h = b; h < e; h += LANES) {
			int32_t hs[LANES];
			unsigned st[LANES];
			int n = e - h < LANES ? (int)(e - h) : LANES;
			for (int i = 0; i < n; i++)
				hs[i] = (int32_t)(h + (size_t)i);
			hexi_block_eval(c->m, hs, n, &c->out[h], st);
		}
}

int hex_quality_all(const struct hex_mesh *m, unsigned flags, struct hex_metrics *out,
                    struct hex_err *err)
{
	for (size_t h = 0; h < 8 * m->nhexes; h++)
		if (m->hex[h] < 0 || (size_t)m->hex[h] >= m->nnodes)
			return hex_err_set(err, HEX_EDATA, "hex %zu: node id %ld out of range 1..%zu", h / 8 + 1,
			                   (long)m->hex[h] + 1, m->nnodes);
	struct all_ctx c = {m, flags, out};
	return hexi_parallel_for(m->nhexes, all_range, &c);
}

/* Compensated (Neumaier) summation: the mean is then close to exactly rounded, and the
 * chunk-order reduction keeps it independent of the thread count. */
static void sum_add(double *s, double *comp, double x)
{
	double t = *s + x;
	if (fabs(*s) >= fabs(x))
		*comp += (*s - t) + x;
	else
		*comp += (x - t) + *s;
	*s = t;
}

struct part {
	struct hex_quality_report r;
	double sum[HEX_NMETRICS], comp[HEX_NMETRICS];
};

struct summary_ctx {
	const struct hex_mesh *m;
	unsigned flags;
	const uint8_t *mask;
	struct part *part;
};

static double metric_at(const struct hex_metrics *x, int i)
{
	switch (i) {
	case HEX_M_SCALED_JACOBIAN: return x->scaled_jacobian;
	case HEX_M_JACOBIAN: return x->jacobian;
	case HEX_M_SHAPE: return x->shape;
	case HEX_M_CONDITION: return x->condition;
	case HEX_M_VOLUME: return x->volume;
	default: return x->knupp_shape;
	}
}

double hex_metric_value(const struct hex_metrics *x, int i) { return metric_at(x, i); }

static void stat_init(struct hex_quality_report *r)
{
	memset(r, 0, sizeof *r);
	for (int i = 0; i < HEX_NMETRICS; i++) {
		r->stat[i].min = INFINITY;
		r->stat[i].max = -INFINITY;
	}
}

/* One hex into a chunk's statistics. */
static void summary_add(struct part *pt, const struct hex_metrics *x, unsigned st)
{
	struct hex_quality_report *r = &pt->r;
	r->hexes++;
	r->degenerate += (st & HEX_DEGENERATE) != 0;
	r->inverted += st == HEX_INVERTED;
	for (int i = 0; i < HEX_NMETRICS; i++) {
		double v = metric_at(x, i);
		if (!isfinite(v))
			continue;
		struct hex_quality_stat *s = &r->stat[i];
		s->count++;
		s->min = min2(s->min, v);
		s->max = max2(s->max, v);
		sum_add(&pt->sum[i], &pt->comp[i], v);
	}
	/* The histogram leaves degenerate hexes and sentinels out: they are counted apart. */
	double sj = x->scaled_jacobian;
	if (st & HEX_DEGENERATE)
		return;
	if (sj >= -1 && sj <= 1) {
		int bin = (int)floor((sj + 1) * (HEX_SJ_BINS / 2));
		r->sj_hist[bin < HEX_SJ_BINS ? bin : HEX_SJ_BINS - 1]++;
	} else
		r->sj_outside++;
}

static void summary_range(void *vc, size_t b, size_t e, size_t chunk)
{
	struct summary_ctx *c = vc;
	struct part *pt = &c->part[chunk];
	stat_init(&pt->r);
	if (c->flags) {
		double p[24];
		for (size_t h = b; h < e; h++) {
			if (c->mask && !c->mask[h])
				continue;
			hex_corners(c->m, (int32_t)h, p);
			struct hex_metrics x;
			unsigned st = hex_metrics_eval(p, c->flags, &x);
			summary_add(pt, &x, st);
		}
		return;
	}
	/* The default metrics LANES hexes at a time, added in hex order as above. */
	int32_t hs[LANES];
	struct hex_metrics x[LANES];
	unsigned st[LANES];
	int n = 0;
	for (size_t h = b; h < e; h++) {
		if (c->mask && !c->mask[h])
			continue;
		hs[n++] = (int32_t)h;
		if (n < LANES && h + 1 < e)
			continue;
		hexi_block_eval(c->m, hs, n, x, st);
		for (int i = 0; i < n; i++)
			summary_add(pt, &x[i], st[i]);
		n = 0;
	}
	if (n) {
		hexi_block_eval(c->m, hs, n, x, st);
		for (int i = 0; i < n; i++)
			summary_add(pt, &x[i], st[i]);
	}
}

int hex_quality_summary(const struct hex_mesh *m, unsigned flags, const uint8_t *mask,
                        struct hex_quality_report *r, struct hex_err *err)
{
	stat_init(r);
	for (size_t h = 0; h < 8 * m->nhexes; h++)
		if (m->hex[h] < 0 || (size_t)m->hex[h] >= m->nnodes)
			return hex_err_set(err, HEX_EDATA, "hex %zu: node id %ld out of range 1..%zu", h / 8 + 1,
			                   (long)m->hex[h] + 1, m->nnodes);
	size_t nch = hexi_nchunks(m->nhexes);
	struct part *pt = calloc(nch + 1, sizeof *pt);
	if (!pt)
		return hex_err_set(err, HEX_ENOMEM, "out of memory summarising quality");
	struct summary_ctx c = {m, flags, mask, pt};
	hexi_parallel_for(m->nhexes, summary_range, &c);
	double sum[HEX_NMETRICS] = {0}, comp[HEX_NMETRICS] = {0};
	for (size_t k = 0; k < nch; k++) {
		const struct hex_quality_report *q = &pt[k].r;
		r->hexes += q->hexes;
		r->inverted += q->inverted;
		r->degenerate += q->degenerate;
		r->sj_outside += q->sj_outside;
		for (int b = 0; b < HEX_SJ_BINS; b++)
			r->sj_hist[b] += q->sj_hist[b];
		for (int i = 0; i < HEX_NMETRICS; i++) {
			struct hex_quality_stat *s = &r->stat[i];
			s->count += q->stat[i].count;
			s->min = fmin(s->min, q->stat[i].min);
			s->max = fmax(s->max, q->stat[i].max);
			sum_add(&sum[i], &comp[i], pt[k].sum[i]);
			sum_add(&sum[i], &comp[i], pt[k].comp[i]);
		}
	}
	for (int i = 0; i < HEX_NMETRICS; i++) {
		struct hex_quality_stat *s = &r->stat[i];
		if (s->count) {
			s->mean = (sum[i] + comp[i]) / (double)s->count;
		} else
			s->min = s->max = s->mean = 0;
	}
	free(pt);
	return HEX_OK;
}

/* The summary and the valence count are independent whole-mesh passes of about the same cost:
 * with two or more threads the count runs on a thread of its own while the summary's chunks
 * run here (each pass keeps its own fixed chunks, so the results are those of the two calls
 * one after the other, for any thread count).  Both passes are threaded whole (the count's
 * corner lists too, in windows of nodes: topo.c's count_windows), so the two sets of threads
 * share the cores and neither pass is a serial floor under the other. */
struct valence_job {
	const struct hex_mesh *m;
	const struct hex_adj *a;
	const uint8_t *mask;
	struct hex_valence *v;
	struct hex_err err;
	int rc;
};

static void *valence_job_run(void *p)
{
	struct valence_job *j = p;
	j->rc = hex_valence_count(j->m, j->a, j->mask, j->v, &j->err);
	return NULL;
}

int hex_quality_and_valences(const struct hex_mesh *m, unsigned flags, const uint8_t *mask, const struct hex_adj *a,
                             struct hex_quality_report *r, struct hex_valence *v, struct hex_err *err)
{
	struct valence_job j = {m, a, mask, v, {0}, 0};
	pthread_t tid;
	if (hexi_threads() < 2 || pthread_create(&tid, NULL, valence_job_run, &j) != 0) {
		int rc = hex_quality_summary(m, flags, mask, r, err);
		return rc ? rc : hex_valence_count(m, a, mask, v, err);
	}
	int rc = hex_quality_summary(m, flags, mask, r, err);
	pthread_join(tid, NULL);
	if (rc)
		return rc;
	if (j.rc)
		*err = j.err;
	return j.rc;
}
