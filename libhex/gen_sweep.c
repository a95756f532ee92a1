/* Swept sample families like the thesis's examples: an O-grid cylinder, a plate with holes
 * and a boss, stacked blocks.
 *
 * Each family is a 2D quad section made of structured patches (glued where their sides
 * coincide), swept along z through a list of levels; every section quad carries its own
 * number of layers, so a boss or a stacked block is a set of quads that rise higher ("2.5D"
 * sweep).  Hexes are right-handed by construction (counter-clockwise quads swept upward).
 *
 * Classification: every sharp edge of these constructions is a right angle and every curved
 * boundary is a regular polygon turning by 90/NA degrees per segment, so the dihedral
 * classifier with a threshold halfway between the two recovers exactly the designed vertices,
 * curves and surfaces; it runs on the exact positions, before any jitter.
 *
 * Jitter moves a node only in the directions along which its neighbourhood is symmetric: in
 * the plane when the node is not on a vertical wall, along z when no horizontal face touches
 * it.  So surface nodes stay on their planes and walls, curve nodes on their curves, and
 * vertices do not move.  A jitter that would invert a hex is refused. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"

/* ---------------------------------------------------------------- the 2D section */

struct section {
	size_t nv, nq, capv, capq;
	double *xy;   /* 2*nv */
	int32_t *q;   /* 4*nq, counter-clockwise */
	int32_t *tag; /* per quad, chosen by the family */
};

static int sec_grow(struct section *s, size_t addv, size_t addq)
{
	if (s->nv + addv > s->capv) {
		size_t c = 2 * (s->nv + addv) + 16;
		double *p = realloc(s->xy, 2 * c * sizeof *p);
		if (!p)
			return HEX_ENOMEM;
		s->xy = p, s->capv = c;
	}
	if (s->nq + addq > s->capq) {
		size_t c = 2 * (s->nq + addq) + 16;
		int32_t *p = realloc(s->q, 4 * c * sizeof *p), *t;
		if (!p)
			return HEX_ENOMEM;
		s->q = p;
		if (!(t = realloc(s->tag, c * sizeof *t)))
			return HEX_ENOMEM;
		s->tag = t, s->capq = c;
	}
	return HEX_OK;
}

static void sec_free(struct section *s)
{
	free(s->xy), free(s->q), free(s->tag);
	memset(s, 0, sizeof *s);
}

/* A structured patch of nu x nv cells: map(ctx, u, v, xy) for u, v in [0, 1].  Its points
 * are added unmerged; sec_merge glues coincident points afterwards. */
typedef void (*patch_map)(const void *ctx, double u, double v, double xy[2]);

static int sec_patch(struct section *s, int nu, int nv, patch_map map, const void *ctx, int32_t tag)
{
	if (sec_grow(s, (size_t)(nu + 1) * (nv + 1), (size_t)nu * nv))
		return HEX_ENOMEM;
	size_t base = s->nv;
	for (int j = 0; j <= nv; j++)
		for (int i = 0; i <= nu; i++) {
			map(ctx, (double)i / nu, (double)j / nv, s->xy + 2 * s->nv);
			s->nv++;
		}
	for (int j = 0; j < nv; j++)
		for (int i = 0; i < nu; i++) {
			int32_t b = (int32_t)(base + (size_t)j * (nu + 1) + i), *q = s->q + 4 * s->nq;
			q[0] = b, q[1] = b + 1, q[2] = b + 1 + nu + 1, q[3] = b + nu + 1;
			s->tag[s->nq++] = tag;
		}
	return HEX_OK;
}

/* Points are bucketed in square cells of side 2 tol: two points closer than tol are in the
 * same or in neighbouring cells.  Sorted by (cell x, cell y), each point is compared only
 * with the points of its own and the next column's three nearby cells: n log n overall. */
struct bucket {
	int64_t cx, cy;
	int32_t i;
};

static int cmp_bucket(const void *a, const void *b)
{
	const struct bucket *p = a, *q = b;
	if (p->cx != q->cx)
		return p->cx < q->cx ? -1 : 1;
	if (p->cy != q->cy)
		return p->cy < q->cy ? -1 : 1;
	return (p->i > q->i) - (p->i < q->i);
}

static int32_t root(int32_t *rep, int32_t i)
{
	while (rep[i] != i)
		i = rep[i] = rep[rep[i]];
	return i;
}

/* Glue points closer than tol (the earliest point wins), renumber in order of first
 * appearance and make every quad counter-clockwise. */
static int sec_merge(struct section *s, double tol)
{
	size_t n = s->nv;
	int32_t *ord = malloc((n + 1) * sizeof *ord), *rep = malloc((n + 1) * sizeof *rep);
	struct bucket *b = malloc((n + 1) * sizeof *b);
	if (!ord || !rep || !b) {
		free(ord), free(rep), free(b);
		return HEX_ENOMEM;
	}
	double h = 2 * tol;
	for (size_t i = 0; i < n; i++) {
		rep[i] = (int32_t)i;
		b[i].cx = (int64_t)floor(s->xy[2 * i] / h), b[i].cy = (int64_t)floor(s->xy[2 * i + 1] / h);
		b[i].i = (int32_t)i;
	}
	qsort(b, n, sizeof *b, cmp_bucket);
	for (size_t a = 0; a < n; a++) {
		const double *p = s->xy + 2 * (size_t)b[a].i;
		/* Own column, from a on, up to cy+1; then the next column from cy-1 to cy+1. */
		for (int col = 0; col < 2; col++) {
			size_t lo = a + 1;
			if (col == 1) { /* binary search for (cx+1, cy-1) */
				struct bucket key = {b[a].cx + 1, b[a].cy - 1, INT32_MIN};
				size_t l = a + 1, r = n;
				while (l < r) {
					size_t mid = l + (r - l) / 2;
					if (cmp_bucket(&b[mid], &key) < 0)
						l = mid + 1;
					else
						r = mid;
				}
				lo = l;
			}
			for (size_t c = lo; c < n && b[c].cx == b[a].cx + col && b[c].cy <= b[a].cy + 1; c++) {
				const double *q = s->xy + 2 * (size_t)b[c].i;
				if (fabs(p[0] - q[0]) > tol || fabs(p[1] - q[1]) > tol)
					continue;
				int32_t i = root(rep, b[a].i), j = root(rep, b[c].i);
				if (i < j)
					rep[j] = i;
				else if (j < i)
					rep[i] = j;
			}
		}
	}
	free(b);
	size_t nv = 0;
	for (size_t i = 0; i < n; i++) {
		int32_t r = root(rep, (int32_t)i);
		if (r == (int32_t)i) {
			s->xy[2 * nv] = s->xy[2 * i], s->xy[2 * nv + 1] = s->xy[2 * i + 1];
			ord[i] = (int32_t)nv++;
		} else
			ord[i] = ord[r]; /* r < i: already numbered */
	}
	s->nv = nv;
	for (size_t k = 0; k < 4 * s->nq; k++)
		s->q[k] = ord[s->q[k]];
	for (size_t k = 0; k < s->nq; k++) {
		int32_t *q = s->q + 4 * k;
		const double *p0 = s->xy + 2 * q[0], *p1 = s->xy + 2 * q[1], *p2 = s->xy + 2 * q[2], *p3 = s->xy + 2 * q[3];
		double area = (p2[0] - p0[0]) * (p3[1] - p1[1]) - (p2[1] - p0[1]) * (p3[0] - p1[0]);
		if (area < 0) {
			int32_t t = q[1];
			q[1] = q[3], q[3] = t;
		}
	}
	free(ord), free(rep);
	return HEX_OK;
}

/* ---------------------------------------------------------------- the 2.5D sweep */

struct sweep {
	const struct section *s;
	int nlev;        /* layers; levels 0..nlev */
	const double *z; /* nlev+1 increasing heights */
	const int *top;  /* per quad: layers 0..top-1 are present */
};

static int cmp_i64(const void *a, const void *b)
{
	int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
	return (x > y) - (x < y);
}

/* Build the mesh, classify it with the dihedral threshold thr, then jitter.  id_out, when
 * not NULL, receives the node id of (level k, section node v) at id_out[k*nv + v] (-1 when
 * absent) and hex_quad / hex_layer the section quad and layer of every hex. */
static struct hex_mesh *sweep_build(const struct sweep *w, double thr, double jitter, uint64_t seed,
                                    int32_t **hex_quad, int32_t **hex_layer, struct hex_err *err)
{
	const struct section *s = w->s;
	size_t nv = s->nv, nq = s->nq, L = (size_t)w->nlev;
	struct hex_mesh *m = hex_mesh_new();
	int32_t *id = malloc(((L + 1) * nv + 1) * sizeof *id);
	int *mintop = malloc((nv + 1) * sizeof *mintop), *maxtop = malloc((nv + 1) * sizeof *maxtop);
	double *hmin = malloc((nv + 1) * sizeof *hmin);
	uint8_t *onbnd = calloc(nv + 1, 1);
	int64_t *edges = malloc((4 * nq + 1) * sizeof *edges);
	int32_t *qoff = calloc(nv + 2, sizeof *qoff), *qlist = malloc((4 * nq + 1) * sizeof *qlist);
	int32_t *hq = NULL, *hl = NULL;
	if (!m || !id || !mintop || !maxtop || !hmin || !onbnd || !edges || !qoff || !qlist)
		goto nomem;
	/* Section node data: quads around each node (CSR), lowest and highest column, boundary
	 * nodes (on an edge of one quad) and the shortest edge. */
	for (size_t v = 0; v < nv; v++)
		mintop[v] = w->nlev + 1, maxtop[v] = 0, hmin[v] = INFINITY;
	for (size_t q = 0; q < nq; q++)
		for (int c = 0; c < 4; c++)
			qoff[s->q[4 * q + c] + 1]++;
	for (size_t v = 0; v < nv; v++)
		qoff[v + 1] += qoff[v];
	{
		int32_t *pos = malloc((nv + 1) * sizeof *pos);
		if (!pos)
			goto nomem;
		memcpy(pos, qoff, (nv + 1) * sizeof *pos);
		for (size_t q = 0; q < nq; q++)
			for (int c = 0; c < 4; c++) {
				int32_t v = s->q[4 * q + c];
				qlist[pos[v]++] = (int32_t)q;
				if (w->top[q] < mintop[v])
					mintop[v] = w->top[q];
				if (w->top[q] > maxtop[v])
					maxtop[v] = w->top[q];
			}
		free(pos);
	}
	for (size_t q = 0; q < nq; q++)
		for (int c = 0; c < 4; c++) {
			int64_t a = s->q[4 * q + c], b = s->q[4 * q + (c + 1) % 4];
			double dx = s->xy[2 * a] - s->xy[2 * b], dy = s->xy[2 * a + 1] - s->xy[2 * b + 1];
			double len = sqrt(dx * dx + dy * dy);
			if (len < hmin[a])
				hmin[a] = len;
			if (len < hmin[b])
				hmin[b] = len;
			edges[4 * q + c] = a < b ? a * (int64_t)nv + b : b * (int64_t)nv + a;
		}
	qsort(edges, 4 * nq, sizeof *edges, cmp_i64);
	for (size_t i = 0; i < 4 * nq;) {
		size_t j = i;
		while (j < 4 * nq && edges[j] == edges[i])
			j++;
		if (j - i == 1)
			onbnd[edges[i] / (int64_t)nv] = onbnd[edges[i] % (int64_t)nv] = 1;
		i = j;
	}
	/* Nodes level by level: (k, v) exists when some quad around v reaches level k. */
	size_t nn = 0, nh = 0;
	for (size_t k = 0; k <= L; k++)
		for (size_t v = 0; v < nv; v++)
			id[k * nv + v] = maxtop[v] >= (int)k ? (int32_t)nn++ : -1;
	for (size_t q = 0; q < nq; q++)
		nh += (size_t)w->top[q];
	if (nn > (size_t)INT32_MAX || nh > (size_t)INT32_MAX / 8) {
		hex_err_set(err, HEX_EARG, "mesh too large (%zu nodes, %zu hexes)", nn, nh);
		goto fail;
	}
	if (hex_mesh_reserve(m, nn, nh))
		goto nomem;
	for (size_t k = 0; k <= L; k++)
		for (size_t v = 0; v < nv; v++)
			if (id[k * nv + v] >= 0)
				hex_mesh_add_node(m, s->xy[2 * v], s->xy[2 * v + 1], w->z[k]);
	hq = malloc((nh + 1) * sizeof *hq), hl = malloc((nh + 1) * sizeof *hl);
	if (!hq || !hl)
		goto nomem;
	for (size_t k = 0; k < L; k++)
		for (size_t q = 0; q < nq; q++)
			if ((int)k < w->top[q]) {
				const int32_t *c = s->q + 4 * q;
				int32_t h[8];
				for (int i = 0; i < 4; i++)
					h[i] = id[k * nv + c[i]], h[i + 4] = id[(k + 1) * nv + c[i]];
				hq[m->nhexes] = (int32_t)q, hl[m->nhexes] = (int32_t)k;
				hex_mesh_add_hex(m, h);
			}
	int rc = hex_classify_features(m, thr, err);
	if (rc) {
		if (rc == HEX_ENOMEM)
			goto nomem;
		goto fail;
	}
	if (jitter > 0) {
		uint64_t st = seed;
		for (size_t k = 0; k <= L; k++)
			for (size_t v = 0; v < nv; v++) {
				int32_t n = id[k * nv + v];
				if (n < 0)
					continue;
				double r[3];
				for (int c = 0; c < 3; c++) /* always draw: the pattern does not depend on who moves */
					r[c] = hexi_random_unit(&st) - 0.5;
				/* In the plane: not on the section boundary, and in the layers below and above
				 * the quads around v are all present or all absent (no vertical wall). */
				int xyfree = !onbnd[v];
				for (int l = (int)k - 1; l <= (int)k && xyfree; l++)
					if (l >= 0 && l < w->nlev && !(l < mintop[v] || l >= maxtop[v]))
						xyfree = 0;
				/* Along z: strictly between levels where a horizontal face touches v. */
				int zfree = k > 0 && k < L;
				for (int32_t i = qoff[v]; i < qoff[v + 1] && zfree; i++)
					if (w->top[qlist[i]] == (int)k)
						zfree = 0;
				double *p = m->xyz + 3 * (size_t)n;
				if (xyfree)
					p[0] += jitter * r[0] * hmin[v], p[1] += jitter * r[1] * hmin[v];
				if (zfree) {
					double dz = fmin(w->z[k] - w->z[k - 1], w->z[k + 1] - w->z[k]);
					p[2] += jitter * r[2] * dz;
				}
			}
	}
	/* Every corner Jacobian positive, or no mesh at all. */
	for (size_t h = 0; h < m->nhexes; h++)
		if (hex_orientation(m, (int32_t)h) != 1) {
			if (jitter > 0)
				hex_err_set(err, HEX_EARG, "jitter %g would invert hex %zu (use a smaller jitter)", jitter, h + 1);
			else
				hex_err_set(err, HEX_EARG, "these parameters give a hex %zu that is not right-handed", h + 1);
			goto fail;
		}
	free(id), free(mintop), free(maxtop), free(hmin), free(onbnd), free(edges), free(qoff), free(qlist);
	*hex_quad = hq, *hex_layer = hl;
	return m;
nomem:
	hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
fail:
	free(id), free(mintop), free(maxtop), free(hmin), free(onbnd), free(edges), free(qoff), free(qlist);
	free(hq), free(hl);
	hex_mesh_free(m);
	return NULL;
}

/* Smooth boundaries turn by step degrees per segment, features by 90: split the difference. */
static double feature_threshold(int na) { return 0.5 * (90.0 + 90.0 / na); }

/* ---------------------------------------------------------------- O-grid pieces */

/* Rotate by quarter turns exactly, then translate. */
static void place(double x, double y, int quarter, const double c[2], double xy[2])
{
	for (int i = 0; i < quarter; i++) {
		double t = x;
		x = -y, y = t;
	}
	xy[0] = c[0] + x, xy[1] = c[1] + y;
}

/* cos and sin for |a| <= pi/4 by their Taylor series (Horner, terms to a^22 and a^23, below
 * 1e-19 there): plain IEEE arithmetic, so the samples are the same bits on every platform,
 * whatever the C library's cos and sin round to. */
static void sincos_quarter(double a, double *c, double *s)
{
	double x = a * a, cc = 0, ss = 0;
	for (int k = 11; k >= 1; k--) {
		cc = 1.0 - x * cc / ((2.0 * k - 1) * (2.0 * k));
		ss = 1.0 - x * ss / ((2.0 * k) * (2.0 * k + 1));
	}
	*c = cc, *s = a * ss;
}

/* Point at parameter t in [0, 1] of the arc from -45 to +45 degrees, radius r. */
static void arc(double r, double t, double p[2])
{
	double c, s;
	sincos_quarter((-45.0 + 90.0 * t) * (3.14159265358979323846 / 180.0), &c, &s);
	p[0] = r * c, p[1] = r * s;
}

/* Blend between the arc of radius r0 (s = 0) and either the arc of radius r1 or, when r1 is
 * 0, the square side x = half (s = 1); the patch faces +x before rotation.  u runs along the
 * side (counter-clockwise), v radially. */
struct ring_ctx {
	double c[2];
	int quarter;
	double r0, r1, half; /* r1 == 0: outer side is the square side at x = half */
	int inward;          /* the square is inside (the cylinder core): s = 0 at the square */
};

static void ring_map(const void *vc, double u, double v, double xy[2])
{
	const struct ring_ctx *c = vc;
	double a[2], b[2];
	if (c->inward) { /* core square side (v = 0) to the arc of radius r0 (v = 1) */
		a[0] = c->half, a[1] = c->half * (2.0 * u - 1.0);
		arc(c->r0, u, b);
	} else {
		arc(c->r0, u, a);
		if (c->r1 > 0)
			arc(c->r1, u, b);
		else
			b[0] = c->half, b[1] = c->half * (2.0 * u - 1.0);
	}
	place((1 - v) * a[0] + v * b[0], (1 - v) * a[1] + v * b[1], c->quarter, c->c, xy);
}

struct rect_ctx {
	double x0, y0, w, h;
};

static void rect_map(const void *vc, double u, double v, double xy[2])
{
	const struct rect_ctx *c = vc;
	xy[0] = c->x0 + c->w * u, xy[1] = c->y0 + c->h * v;
}

static int check_total(double hexes, struct hex_err *err)
{
	if (hexes > 2e8)
		return hex_err_set(err, HEX_EARG, "mesh too large (%.0f hexes; at most 2e8)", hexes);
	return HEX_OK;
}

static int check_jitter(double jitter, struct hex_err *err)
{
	if (!(jitter >= 0 && jitter < 0.5))
		return hex_err_set(err, HEX_EARG, "jitter %g out of range [0, 0.5)", jitter);
	return HEX_OK;
}

static double *uniform_levels(int n, double z0, double z1, double *z, int from)
{
	for (int k = 0; k <= n; k++)
		z[from + k] = k == n ? z1 : z0 + (z1 - z0) * k / n;
	return z;
}

static struct hex_mesh *finish_region(struct hex_mesh *m, const uint8_t *mask, struct hex_err *err)
{
	if (m && hex_mesh_set_from_mask(m, "region", mask)) {
		hex_mesh_free(m);
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		return NULL;
	}
	return m;
}

/* ---------------------------------------------------------------- cylinder */

#define CYL_CORE 0.45 /* half-size of the core square, as a fraction of the radius */

struct hex_mesh *hex_gen_cylinder(double radius, double height, int na, int nr, int nz, double jitter,
                                  uint64_t seed, struct hex_err *err)
{
	if (!(radius > 0 && height > 0 && isfinite(radius) && isfinite(height))) {
		hex_err_set(err, HEX_EARG, "cylinder radius %g and height %g must be positive", radius, height);
		return NULL;
	}
	if (na < 2 || nr < 1 || nz < 1 || na > 100000 || nr > 100000 || nz > 100000) {
		hex_err_set(err, HEX_EARG, "cylinder resolution %d,%d,%d out of range (angular >= 2, radial >= 1, axial >= 1)",
		            na, nr, nz);
		return NULL;
	}
	if (check_jitter(jitter, err) || check_total(((double)na * na + 4.0 * na * nr) * nz, err))
		return NULL;
	struct section s = {0};
	struct rect_ctx core = {-CYL_CORE * radius, -CYL_CORE * radius, 2 * CYL_CORE * radius, 2 * CYL_CORE * radius};
	int rc = sec_patch(&s, na, na, rect_map, &core, 0);
	for (int b = 0; b < 4 && !rc; b++) {
		struct ring_ctx c = {{0, 0}, b, radius, 0, CYL_CORE * radius, 1};
		rc = sec_patch(&s, na, nr, ring_map, &c, 1 + b);
	}
	if (!rc)
		rc = sec_merge(&s, 1e-9 * radius);
	int *top = rc ? NULL : malloc((s.nq + 1) * sizeof *top);
	double *z = malloc(((size_t)nz + 1) * sizeof *z);
	struct hex_mesh *m = NULL;
	int32_t *hq = NULL, *hl = NULL;
	uint8_t *mask = NULL;
	if (!top || !z) {
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		goto out;
	}
	for (size_t q = 0; q < s.nq; q++)
		top[q] = nz;
	uniform_levels(nz, 0, height, z, 0);
	struct sweep w = {&s, nz, z, top};
	m = sweep_build(&w, feature_threshold(na), jitter, seed, &hq, &hl, err);
	if (m && !(mask = malloc(m->nhexes + 1))) {
		hex_mesh_free(m), m = NULL;
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	}
	if (m) {
		/* Coarsening region: the middle half of the layers, the whole cross-section. */
		for (size_t h = 0; h < m->nhexes; h++)
			mask[h] = hl[h] >= nz / 4 && hl[h] < nz - nz / 4;
		m = finish_region(m, mask, err);
	}
out:
	sec_free(&s);
	free(top), free(z), free(hq), free(hl), free(mask);
	return m;
}

/* ---------------------------------------------------------------- mechanical part */

/* The plate is 7 x 3 square cells of width W.  Cells (1,1), (3,1) and (5,1) have a hole of
 * radius 0.2 W meshed by an O-grid of 4 blocks (NR/2 radial cells from the hole to radius
 * 0.35 W, the rest to the cell border); around the middle hole a round boss of radius 0.35 W
 * rises 0.2 W above the plate.  The other 18 cells are solid NA x NA grids, so each hole
 * cell's corners (where its O-grid has 2 quads) meet 3 solid cells: 5 quads, the only
 * irregular nodes (interior valence 5), and the plate's outer boundary is regular. */
#define PART_CX 7
#define PART_CY 3
#define PART_HOLE 0.2
#define PART_BOSS 0.35
#define PART_THICK 0.25 /* plate thickness / W */
#define PART_BOSS_H 0.2 /* boss height above the plate / W */

static int part_hole(int ci, int cj) { return cj == 1 && ci % 2 == 1; }
#define PART_BOSS_CELL (1 * PART_CX + 3)

struct hex_mesh *hex_gen_part(double width, int na, int nr, int nz, int nb, double jitter, uint64_t seed,
                              struct hex_err *err)
{
	if (!(width > 0 && isfinite(width))) {
		hex_err_set(err, HEX_EARG, "part cell width %g must be positive", width);
		return NULL;
	}
	if (na < 2 || nr < 2 || nz < 1 || nb < 1 || na > 100000 || nr > 100000 || nz > 100000 || nb > 100000) {
		hex_err_set(err, HEX_EARG,
		            "part resolution %d,%d,%d,%d out of range (angular >= 2, radial >= 2, layers >= 1, boss layers >= 1)",
		            na, nr, nz, nb);
		return NULL;
	}
	int nr1 = nr / 2, nr2 = nr - nr1;
	if (check_jitter(jitter, err) ||
	    check_total((12.0 * na * nr + 18.0 * na * na) * nz + 4.0 * na * nr1 * nb, err))
		return NULL;
	struct section s = {0};
	int rc = 0;
	for (int cj = 0; cj < PART_CY && !rc; cj++)
		for (int ci = 0; ci < PART_CX && !rc; ci++) {
			int cell = cj * PART_CX + ci;
			if (!part_hole(ci, cj)) {
				struct rect_ctx r = {ci * width, cj * width, width, width};
				rc = sec_patch(&s, na, na, rect_map, &r, 10 * cell + 2);
				continue;
			}
			for (int b = 0; b < 4 && !rc; b++) {
				struct ring_ctx in = {{(ci + 0.5) * width, (cj + 0.5) * width}, b, PART_HOLE * width,
				                      PART_BOSS * width, 0.5 * width, 0};
				struct ring_ctx out = in;
				out.r0 = PART_BOSS * width, out.r1 = 0;
				rc = sec_patch(&s, na, nr1, ring_map, &in, 10 * cell + 0);
				if (!rc)
					rc = sec_patch(&s, na, nr2, ring_map, &out, 10 * cell + 1);
			}
		}
	if (!rc)
		rc = sec_merge(&s, 1e-9 * width);
	int *top = rc ? NULL : malloc((s.nq + 1) * sizeof *top);
	double *z = malloc(((size_t)nz + nb + 1) * sizeof *z);
	struct hex_mesh *m = NULL;
	int32_t *hq = NULL, *hl = NULL;
	uint8_t *mask = NULL;
	if (!top || !z) {
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		goto out;
	}
	for (size_t q = 0; q < s.nq; q++)
		top[q] = s.tag[q] == 10 * PART_BOSS_CELL + 0 ? nz + nb : nz; /* the boss: inner ring of the middle hole */
	uniform_levels(nz, 0, PART_THICK * width, z, 0);
	uniform_levels(nb, PART_THICK * width, (PART_THICK + PART_BOSS_H) * width, z, nz);
	struct sweep w = {&s, nz + nb, z, top};
	m = sweep_build(&w, feature_threshold(na), jitter, seed, &hq, &hl, err);
	if (m && !(mask = malloc(m->nhexes + 1))) {
		hex_mesh_free(m), m = NULL;
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	}
	if (m) {
		/* Coarsening region: the left 3 columns of cells (the first hole and the solid
		 * cells around it), full thickness. */
		for (size_t h = 0; h < m->nhexes; h++)
			mask[h] = (s.tag[hq[h]] / 10) % PART_CX < 3;
		m = finish_region(m, mask, err);
	}
out:
	sec_free(&s);
	free(top), free(z), free(hq), free(hl), free(mask);
	return m;
}

/* ---------------------------------------------------------------- stacked blocks */

struct hex_mesh *hex_gen_blocks(int levels, int cells, double unit, int depth, double jitter, uint64_t seed,
                                struct hex_err *err)
{
	if (!(unit > 0 && isfinite(unit))) {
		hex_err_set(err, HEX_EARG, "blocks unit length %g must be positive", unit);
		return NULL;
	}
	if (levels < 1 || levels > 1000 || cells < 1 || cells > 100000) {
		hex_err_set(err, HEX_EARG, "blocks levels %d and cells %d out of range (1..1000, 1..100000)", levels, cells);
		return NULL;
	}
	int W = levels * cells, L = levels * cells;
	if (depth < 1 || depth > L) {
		hex_err_set(err, HEX_EARG, "region depth %d out of range 1..%d (the stack's layers)", depth, L);
		return NULL;
	}
	if (check_jitter(jitter, err) || check_total((double)W * W * L, err))
		return NULL;
	/* Block b (0 at the bottom) covers cells [lo_b, W - hi_b) in x and y, lo_b + hi_b = b*cells,
	 * and layers [b*cells, (b+1)*cells): each block is one unit shorter than the one below and
	 * sits on it, inset by half a unit on each side. */
	struct section s = {0};
	struct rect_ctx r = {0, 0, W * (unit / cells), W * (unit / cells)};
	int rc = sec_patch(&s, W, W, rect_map, &r, 0);
	if (!rc)
		rc = sec_merge(&s, 1e-9 * unit);
	int *top = rc ? NULL : malloc((s.nq + 1) * sizeof *top);
	double *z = malloc(((size_t)L + 1) * sizeof *z);
	struct hex_mesh *m = NULL;
	int32_t *hq = NULL, *hl = NULL;
	uint8_t *mask = NULL;
	if (!top || !z) {
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
		goto out;
	}
	for (int j = 0; j < W; j++)
		for (int i = 0; i < W; i++) {
			int t = 0;
			for (int b = 0; b < levels; b++) {
				int lo = b * cells / 2, hi = W - (b * cells - lo);
				if (i >= lo && i < hi && j >= lo && j < hi)
					t = (b + 1) * cells;
			}
			top[(size_t)j * W + i] = t;
		}
	uniform_levels(L, 0, levels * unit, z, 0);
	struct sweep w = {&s, L, z, top};
	m = sweep_build(&w, 45.0, jitter, seed, &hq, &hl, err);
	if (m && !(mask = malloc(m->nhexes + 1))) {
		hex_mesh_free(m), m = NULL;
		hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
	}
	if (m) {
		/* Merged volumes: block b's hexes form set "blockB" (1-based) and volume entity B;
		 * a node on the merged surface between two blocks belongs to the lower one. */
		struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
		for (size_t n = 0; n < m->nnodes; n++)
			if (g->i32[2 * n] == 3)
				g->i32[2 * n + 1] = INT32_MAX;
		for (size_t h = 0; h < m->nhexes; h++)
			for (int k = 0; k < 8; k++) {
				int32_t *d = g->i32 + 2 * (size_t)m->hex[8 * h + k], vol = hl[h] / cells + 1;
				if (d[0] == 3 && vol < d[1])
					d[1] = vol;
			}
		for (int b = 0; b < levels && m; b++) {
			char name[32];
			snprintf(name, sizeof name, "block%d", b + 1);
			for (size_t h = 0; h < m->nhexes; h++)
				mask[h] = hl[h] / cells == b;
			if (hex_mesh_set_from_mask(m, name, mask)) {
				hex_mesh_free(m), m = NULL;
				hex_err_set(err, HEX_ENOMEM, "out of memory generating the mesh");
			}
		}
		/* Coarsening region: the top DEPTH layers of the stack (crossing merged surfaces
		 * when DEPTH exceeds a block's layers, as in the thesis's blocks example). */
		if (m) {
			for (size_t h = 0; h < m->nhexes; h++)
				mask[h] = hl[h] >= L - depth;
			m = finish_region(m, mask, err);
		}
	}
out:
	sec_free(&s);
	free(top), free(z), free(hq), free(hl), free(mask);
	return m;
}
