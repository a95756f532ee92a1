/* Unstructured sample families with a singularity structure known from their construction:
 * a 7-block cube-sphere, a cylinder whose O-grid also wraps its ends, a padded polycube L
 * junction and a box with a pillowed, smoothed inner region.
 *
 * The block families are assembled from structured blocks, each a map of the unit cube,
 * glued by merging coincident nodes; hexes are made right-handed, then the dihedral
 * classifier finds the designed features (its threshold lies halfway between the
 * construction's right angles and the turn of its smooth surfaces) and hex_smooth with its
 * defaults improves the hexes the blends leave poor where blocks meet.  Jitter moves interior
 * nodes only (boundary nodes stay where the construction put them), by a fraction of their
 * shortest edge; a jitter that would invert a hex is refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"

typedef void (*block_map)(const void *ctx, double u, double v, double w, double xyz[3]);

/* Append a structured nu x nv x nw block (its nodes unmerged); tag[h] = tag for its hexes. */
static int add_block(struct hex_mesh *m, int nu, int nv, int nw, block_map map, const void *ctx, int32_t **tag,
                     size_t *tagcap, int32_t tagval)
{
	size_t base = m->nnodes, nh = (size_t)nu * nv * nw;
	if (hex_mesh_reserve(m, m->nnodes + (size_t)(nu + 1) * (nv + 1) * (nw + 1), m->nhexes + nh))
		return HEX_ENOMEM;
	if (m->nhexes + nh > *tagcap) {
		size_t c = 2 * (m->nhexes + nh) + 16;
		int32_t *p = realloc(*tag, c * sizeof *p);
		if (!p)
			return HEX_ENOMEM;
		*tag = p, *tagcap = c;
	}
	for (int k = 0; k <= nw; k++)
		for (int j = 0; j <= nv; j++)
			for (int i = 0; i <= nu; i++) {
				double p[3];
				map(ctx, (double)i / nu, (double)j / nv, (double)k / nw, p);
				hex_mesh_add_node(m, p[0], p[1], p[2]);
			}
	int32_t sx = 1, sy = nu + 1, sz = (nu + 1) * (nv + 1);
	for (int k = 0; k < nw; k++)
		for (int j = 0; j < nv; j++)
			for (int i = 0; i < nu; i++) {
				int32_t b = (int32_t)(base + (size_t)k * sz + (size_t)j * sy + i);
				int32_t v[8] = {b, b + sx, b + sx + sy, b + sy, b + sz, b + sx + sz, b + sx + sy + sz, b + sy + sz};
				(*tag)[m->nhexes] = tagval;
				hex_mesh_add_hex(m, v);
			}
	return HEX_OK;
}

/* Merge the blocks, make every hex right-handed (or refuse), classify with threshold thr. */
static int finish_blocks(struct hex_mesh *m, double tol, double thr, struct hex_err *err)
{
	size_t merged;
	int rc = hex_mesh_merge_nodes(m, tol, &merged, err);
	if (rc)
		return rc;
	hex_mesh_fix_orientation(m);
	for (size_t h = 0; h < m->nhexes; h++)
		if (hex_orientation(m, (int32_t)h) != 1)
			return hex_err_set(err, HEX_EARG, "these parameters give a hex %zu that is not right-handed", h + 1);
	return hex_classify_features(m, thr, err);
}

/* Smooth the whole mesh (hex_smooth defaults: boundary nodes stay on their entities): the
 * blends of the block maps leave poor hexes where three blocks meet a feature. */
static int smooth_all(struct hex_mesh *m, struct hex_err *err)
{
	struct hex_smooth_opts so;
	struct hex_smooth_stats st;
	hex_smooth_defaults(&so);
	return hex_smooth(m, NULL, &so, &st, err);
}

/* Move interior nodes (dimension 3) by jitter times their shortest edge, uniformly in each
 * axis; refuse a result with a hex that is not right-handed. */
static int jitter_interior(struct hex_mesh *m, double jitter, uint64_t seed, struct hex_err *err)
{
	if (!(jitter > 0))
		return HEX_OK;
	double *len = malloc((m->nnodes + 1) * sizeof *len);
	if (!len)
		return hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	for (size_t n = 0; n < m->nnodes; n++)
		len[n] = INFINITY;
	for (size_t h = 0; h < m->nhexes; h++)
		for (int e = 0; e < 12; e++) {
			int32_t a = m->hex[8 * h + hex_edge_nodes[e][0]], b = m->hex[8 * h + hex_edge_nodes[e][1]];
			double d = 0;
			for (int c = 0; c < 3; c++)
				d += (m->xyz[3 * (size_t)a + c] - m->xyz[3 * (size_t)b + c]) * (m->xyz[3 * (size_t)a + c] - m->xyz[3 * (size_t)b + c]);
			d = sqrt(d);
			len[a] = fmin(len[a], d), len[b] = fmin(len[b], d);
		}
	uint64_t st = seed;
	for (size_t n = 0; n < m->nnodes; n++) {
		double r[3];
		for (int c = 0; c < 3; c++) /* always draw: the pattern does not depend on who moves */
			r[c] = hexi_random_unit(&st) - 0.5;
		if (hex_mesh_node_dim(m, (int32_t)n, NULL) == 3)
			for (int c = 0; c < 3; c++)
				m->xyz[3 * n + c] += jitter * r[c] * len[n];
	}
	free(len);
	for (size_t h = 0; h < m->nhexes; h++)
		if (hex_orientation(m, (int32_t)h) != 1)
			return hex_err_set(err, HEX_EARG, "jitter %g would invert hex %zu (use a smaller jitter)", jitter, h + 1);
	return HEX_OK;
}

static int check_args(double jitter, double hexes, struct hex_err *err)
{
	if (!(jitter >= 0 && jitter < 0.5))
		return hex_err_set(err, HEX_EARG, "jitter %g out of range [0, 0.5)", jitter);
	if (hexes > 2e8)
		return hex_err_set(err, HEX_EARG, "mesh too large (%.0f hexes; at most 2e8)", hexes);
	return HEX_OK;
}

/* Region from a per-hex tag predicate, then the mesh or NULL. */
static struct hex_mesh *finish(struct hex_mesh *m, int rc, uint8_t *mask, struct hex_err *err)
{
	if (!rc && mask && hex_mesh_set_from_mask(m, "region", mask))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	if (rc == HEX_ENOMEM && err && err->status != HEX_ENOMEM)
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	if (rc) {
		hex_mesh_free(m);
		return NULL;
	}
	return m;
}

/* ---------------------------------------------------------------- 7-block families */

/* An inner box [-c0, c0] x [-c1, c1] x [-c2, c2] and six blocks from its faces to an outer
 * surface (sphere or cylinder), w radial. */
struct seven {
	double c[3];
	int shape;     /* 0 sphere of radius r, 1 cylinder of radius r and half-height hz along z */
	double r, hz;
	int face;      /* block: -1 the inner box, else 2*axis + (side > 0) */
};

static void inner_point(const struct seven *s, double u, double v, double w, double q[3])
{
	q[0] = s->c[0] * (2 * u - 1), q[1] = s->c[1] * (2 * v - 1), q[2] = s->c[2] * (2 * w - 1);
}

static void outer_point(const struct seven *s, const double q[3], double p[3])
{
	if (s->shape == 0) {
		double l = sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
		for (int c = 0; c < 3; c++)
			p[c] = s->r * q[c] / l;
		return;
	}
	double l = sqrt(q[0] * q[0] + q[1] * q[1]);
	if (s->face == 4 || s->face == 5) { /* an end: the square onto the disc, ring by ring */
		double mx = fmax(fabs(q[0]), fabs(q[1]));
		double f = l > 0 ? s->r / s->c[0] * mx / l : 0;
		p[0] = q[0] * f, p[1] = q[1] * f, p[2] = q[2] > 0 ? s->hz : -s->hz;
	} else {
		p[0] = s->r * q[0] / l, p[1] = s->r * q[1] / l, p[2] = q[2] * s->hz / s->c[2];
	}
}

static void seven_map(const void *vc, double u, double v, double w, double xyz[3])
{
	const struct seven *s = vc;
	if (s->face < 0) {
		inner_point(s, u, v, w, xyz);
		return;
	}
	/* (u, v) on the face, w from the face (0) to the outer surface (1). */
	int axis = s->face / 2, side = s->face % 2;
	double uvw[3];
	uvw[axis] = side ? 1.0 : 0.0;
	uvw[(axis + 1) % 3] = u, uvw[(axis + 2) % 3] = v;
	double q[3], p[3];
	inner_point(s, uvw[0], uvw[1], uvw[2], q);
	outer_point(s, q, p);
	for (int c = 0; c < 3; c++)
		xyz[c] = (1 - w) * q[c] + w * p[c];
}

/* n[axis] cells along each axis of the inner box, nr radial. Region: the inner box and the
 * inner half of the radial layers. */
static struct hex_mesh *seven_blocks(struct seven *s, const int n[3], int nr, double jitter, uint64_t seed,
                                     struct hex_err *err)
{
	struct hex_mesh *m = hex_mesh_new();
	int32_t *tag = NULL;
	size_t cap = 0;
	uint8_t *mask = NULL;
	int rc = m ? HEX_OK : HEX_ENOMEM;
	s->face = -1;
	if (!rc)
		rc = add_block(m, n[0], n[1], n[2], seven_map, s, &tag, &cap, 0);
	for (int f = 0; f < 6 && !rc; f++) {
		s->face = f;
		int a = f / 2;
		/* Tag: radial layer + 1 (the inner box is 0): row k of the block is layer k. */
		size_t first = m->nhexes;
		rc = add_block(m, n[(a + 1) % 3], n[(a + 2) % 3], nr, seven_map, s, &tag, &cap, 0);
		for (size_t h = first; !rc && h < m->nhexes; h++)
			tag[h] = 1 + (int32_t)((h - first) / ((size_t)n[(a + 1) % 3] * n[(a + 2) % 3]));
	}
	if (!m) {
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		return NULL;
	}
	if (rc == HEX_ENOMEM)
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	int nmin = n[0] < n[1] ? n[0] : n[1];
	nmin = nmin < n[2] ? nmin : n[2];
	if (!rc)
		rc = finish_blocks(m, 1e-9 * s->r, 0.5 * (90.0 + 90.0 / nmin), err);
	if (!rc)
		rc = smooth_all(m, err);
	if (!rc)
		rc = jitter_interior(m, jitter, seed, err);
	if (!rc && !(mask = malloc(m->nhexes + 1)))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	if (!rc)
		for (size_t h = 0; h < m->nhexes; h++)
			mask[h] = tag[h] <= nr / 2;
	m = finish(m, rc, mask, err);
	free(tag), free(mask);
	return m;
}

#define SPHERE_CORE 0.4 /* half-size of the inner cube / radius */

struct hex_mesh *hex_gen_cubesphere(double radius, int n, int nr, double jitter, uint64_t seed, struct hex_err *err)
{
	if (!(radius > 0 && isfinite(radius))) {
		hex_err_set(err, HEX_EARG, "cube-sphere radius %g must be positive", radius);
		return NULL;
	}
	if (n < 1 || nr < 1 || n > 100000 || nr > 100000) {
		hex_err_set(err, HEX_EARG, "cube-sphere resolution %d,%d out of range (cells >= 1, radial >= 1)", n, nr);
		return NULL;
	}
	if (check_args(jitter, (double)n * n * n + 6.0 * n * n * nr, err))
		return NULL;
	struct seven s = {{SPHERE_CORE * radius, SPHERE_CORE * radius, SPHERE_CORE * radius}, 0, radius, 0, -1};
	int cells[3] = {n, n, n};
	return seven_blocks(&s, cells, nr, jitter, seed, err);
}

#define BUTTERFLY_CORE 0.45 /* at least this fraction of the radius and half-height is inner box */

struct hex_mesh *hex_gen_butterfly(double radius, double height, int n, int nz, int nr, double jitter,
                                   uint64_t seed, struct hex_err *err)
{
	if (!(radius > 0 && height > 0 && isfinite(radius) && isfinite(height))) {
		hex_err_set(err, HEX_EARG, "butterfly radius %g and height %g must be positive", radius, height);
		return NULL;
	}
	if (n < 1 || nz < 1 || nr < 1 || n > 100000 || nz > 100000 || nr > 100000) {
		hex_err_set(err, HEX_EARG, "butterfly resolution %d,%d,%d out of range (cells, axial, radial >= 1)", n, nz, nr);
		return NULL;
	}
	if (check_args(jitter, (double)n * n * nz + 4.0 * n * nz * nr + 2.0 * n * n * nr, err))
		return NULL;
	/* The box leaves the same gap to the wall and to the ends, so that the face between a wall
	 * block and an end block meets the rim at 45 degrees to both. */
	double gap = (1 - BUTTERFLY_CORE) * fmin(radius, 0.5 * height);
	struct seven s = {{radius - gap, radius - gap, 0.5 * height - gap}, 1, radius, 0.5 * height, -1};
	int cells[3] = {n, n, nz};
	struct hex_mesh *m = seven_blocks(&s, cells, nr, jitter, seed, err);
	if (m) /* the construction is centred; hexgen's cylinder stands on z = 0 */
		for (size_t i = 0; i < m->nnodes; i++)
			m->xyz[3 * i + 2] += 0.5 * height;
	return m;
}

/* ---------------------------------------------------------------- padded L junction */

struct rect3 {
	double o[3], d[3];
};

static void rect3_map(const void *vc, double u, double v, double w, double xyz[3])
{
	const struct rect3 *r = vc;
	xyz[0] = r->o[0] + r->d[0] * u, xyz[1] = r->o[1] + r->d[1] * v, xyz[2] = r->o[2] + r->d[2] * w;
}

/* One layer of hexes on the whole boundary: every boundary node gets a twin moved by
 * `depth` of the way to the mean centre of its hexes, the old hexes take the twins, and each
 * boundary quad becomes a hex between its twins and itself.  The old boundary nodes stay on
 * the boundary, so every former feature edge ends up inside the mesh. */
static int pad_boundary(struct hex_mesh *m, double depth, struct hex_err *err)
{
	struct hex_adj a;
	struct hex_topo t;
	int rc = hex_adj_build(&a, m, err);
	if (rc)
		return rc;
	rc = hex_topo_build(&t, m, &a, err);
	if (rc) {
		hex_adj_free(&a);
		return rc;
	}
	size_t nn = m->nnodes, nb = 0, nq = 0;
	int32_t *twin = malloc((nn + 1) * sizeof *twin);
	if (!twin) {
		rc = HEX_ENOMEM;
		goto out;
	}
	for (size_t f = 0; f < t.nfaces; f++)
		nq += t.face_nhex[f] == 1;
	for (size_t n = 0; n < nn; n++)
		nb += (t.node_flag[n] & HEX_BOUNDARY) != 0;
	if (hex_mesh_reserve(m, nn + nb, m->nhexes + nq)) {
		rc = HEX_ENOMEM;
		goto out;
	}
	for (size_t n = 0; n < nn; n++) {
		twin[n] = (int32_t)n;
		if (!(t.node_flag[n] & HEX_BOUNDARY))
			continue;
		double c[3] = {0, 0, 0};
		int k = a.off[n + 1] - a.off[n];
		for (int32_t i = a.off[n]; i < a.off[n + 1]; i++)
			for (int j = 0; j < 8; j++)
				for (int x = 0; x < 3; x++)
					c[x] += m->xyz[3 * (size_t)m->hex[8 * (size_t)a.list[i] + j] + x] / (8.0 * k);
		const double *p = m->xyz + 3 * n;
		twin[n] = hex_mesh_add_node(m, p[0] + depth * (c[0] - p[0]), p[1] + depth * (c[1] - p[1]),
		                            p[2] + depth * (c[2] - p[2]));
	}
	size_t old = m->nhexes;
	for (size_t f = 0; f < t.nfaces; f++)
		if (t.face_nhex[f] == 1) {
			const int32_t *q = t.face + 4 * f; /* outward normal, as in its hex */
			int32_t h[8] = {twin[q[0]], twin[q[1]], twin[q[2]], twin[q[3]], q[0], q[1], q[2], q[3]};
			hex_mesh_add_hex(m, h);
		}
	for (size_t i = 0; i < 8 * old; i++)
		m->hex[i] = twin[m->hex[i]];
	rc = HEX_OK;
out:
	free(twin);
	hex_topo_free(&t);
	hex_adj_free(&a);
	if (rc == HEX_ENOMEM)
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	return rc;
}

#define PAD_DEPTH 0.5 /* twins move half way to the centre of their hexes */

struct hex_mesh *hex_gen_ljunction(int n, double unit, double jitter, uint64_t seed, struct hex_err *err)
{
	if (!(unit > 0 && isfinite(unit))) {
		hex_err_set(err, HEX_EARG, "L junction unit %g must be positive", unit);
		return NULL;
	}
	if (n < 1 || n > 100000) {
		hex_err_set(err, HEX_EARG, "L junction cells %d out of range (1..100000)", n);
		return NULL;
	}
	if (check_args(jitter, 3.0 * n * n * n + 14.0 * n * n, err))
		return NULL;
	/* Three unit cubes: the corner (0,0), the arms (1,0) and (0,1). */
	struct hex_mesh *m = hex_mesh_new();
	int32_t *tag = NULL;
	size_t cap = 0;
	uint8_t *mask = NULL;
	int rc = m ? HEX_OK : HEX_ENOMEM;
	static const int cell[3][2] = {{0, 0}, {1, 0}, {0, 1}};
	for (int b = 0; b < 3 && !rc; b++) {
		struct rect3 r = {{cell[b][0] * unit, cell[b][1] * unit, 0}, {unit, unit, unit}};
		rc = add_block(m, n, n, n, rect3_map, &r, &tag, &cap, b);
	}
	if (!m) {
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		return NULL;
	}
	if (rc == HEX_ENOMEM)
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	size_t merged;
	if (!rc)
		rc = hex_mesh_merge_nodes(m, 1e-9 * unit, &merged, err);
	if (!rc)
		rc = pad_boundary(m, PAD_DEPTH, err);
	/* The padding hexes were appended: they belong to the block of the hex they pad, but a
	 * region by position is simpler: hexes whose centre lies within 1.5 units of the corner. */
	if (!rc)
		rc = finish_blocks(m, 0, 45.0, err);
	if (!rc)
		rc = smooth_all(m, err);
	if (!rc)
		rc = jitter_interior(m, jitter, seed, err);
	if (!rc && !(mask = malloc(m->nhexes + 1)))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	if (!rc)
		for (size_t h = 0; h < m->nhexes; h++) {
			double c[3] = {0, 0, 0};
			for (int k = 0; k < 8; k++)
				for (int x = 0; x < 2; x++)
					c[x] += m->xyz[3 * (size_t)m->hex[8 * h + k] + x] / 8;
			mask[h] = c[0] < 1.5 * unit && c[1] < 1.5 * unit;
		}
	m = finish(m, rc, mask, err);
	free(tag), free(mask);
	return m;
}

/* ---------------------------------------------------------------- pillowed box */

struct hex_mesh *hex_gen_pillowbox(int n, int k, double jitter, uint64_t seed, struct hex_err *err)
{
	if (n < 3 || n > 100000 || k < 1 || k > n - 2 || (n - k) % 2) {
		hex_err_set(err, HEX_EARG,
		            "pillowed box %d cells with an inner region of %d out of range (1 <= region <= cells - 2, "
		            "cells - region even)",
		            n, k);
		return NULL;
	}
	if (check_args(jitter, (double)n * n * n + 6.0 * k * k, err))
		return NULL;
	double size[3] = {n, n, n};
	struct hex_mesh *m = hex_gen_box(n, n, n, size, jitter, seed, err);
	if (!m)
		return NULL;
	uint8_t *mask = malloc(m->nhexes + 1);
	int rc = mask ? HEX_OK : hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	int lo = (n - k) / 2, hi = lo + k;
	/* hex_gen_box numbers hexes x fastest. */
	for (size_t h = 0; !rc && h < m->nhexes; h++) {
		int i = (int)(h % (size_t)n), j = (int)(h / (size_t)n % (size_t)n), l = (int)(h / ((size_t)n * n));
		mask[h] = i >= lo && i < hi && j >= lo && j < hi && l >= lo && l < hi;
	}
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	if (!rc)
		rc = hex_pillow(m, mask, &po, err);
	/* The region for coarsening studies: the pillowed region and its pillow; the pillowing's
	 * own bookkeeping (the pillow set, the pre-pillow counts) would mislead a later pass. */
	uint8_t *pil = NULL;
	if (!rc && (free(mask), mask = hex_mesh_set_mask(m, po.region_name, err)) &&
	    (pil = hex_mesh_set_mask(m, po.pillow_name, err))) {
		for (size_t h = 0; h < m->nhexes; h++)
			mask[h] = mask[h] || pil[h];
		struct hex_section *s;
		while ((s = hex_mesh_find(m, HEX_SEC_SET, po.pillow_name)))
			hex_mesh_remove_section(m, s);
		while ((s = hex_mesh_find(m, HEX_SEC_COARSENING, NULL)))
			hex_mesh_remove_section(m, s);
		struct hex_smooth_opts so;
		struct hex_smooth_stats st;
		hex_smooth_defaults(&so);
		rc = hex_smooth(m, mask, &so, &st, err);
	} else if (!rc)
		rc = err->status ? err->status : HEX_ENOMEM;
	free(pil);
	for (size_t h = 0; !rc && h < m->nhexes; h++)
		if (hex_orientation(m, (int32_t)h) != 1)
			rc = hex_err_set(err, HEX_EARG, "these parameters give a hex %zu that is not right-handed", h + 1);
	m = finish(m, rc, mask, err);
	free(mask);
	return m;
}
