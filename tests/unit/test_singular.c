/* Singularity structure: singular curves, nodes and the base complex on meshes whose structure
 * follows from their construction (counts derived by hand in the comments, not read back from
 * the code), plus the generators that are built to have it. */
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

/* Curves of a kind: boundary flag, valence (faces), length (-1: any), end kinds (-1: any;
 * the two ends in either order). */
static size_t curves(const struct hex_singularity *s, int boundary, int faces, int length, int end0, int end1)
{
	size_t n = 0;
	for (size_t i = 0; i < s->ncurves; i++) {
		const struct hex_sing_curve *c = &s->curves[i];
		if (c->boundary != boundary || c->faces != faces || (length >= 0 && c->nedges != length))
			continue;
		if (end0 >= 0 && !((c->end[0] == end0 && c->end[1] == end1) || (c->end[0] == end1 && c->end[1] == end0)))
			continue;
		n++;
	}
	return n;
}

/* The invariants every structure has: curve edges partition the singular edges, each curve's
 * edges are of its kind and chained end to end. */
static void check_consistent(const struct hex_mesh *m, const struct hex_singularity *s)
{
	size_t total = 0;
	uint8_t *seen = calloc(s->nedges + 1, 1);
	for (size_t i = 0; i < s->ncurves; i++) {
		const struct hex_sing_curve *c = &s->curves[i];
		total += (size_t)c->nedges;
		int32_t v = c->node[0];
		for (int32_t k = 0; k < c->nedges; k++) {
			int32_t e = s->curve_edge[c->first + k];
			CHECK(!seen[e]);
			seen[e] = 1;
			CHECK_EQ(s->edge_curve[e], (int32_t)i);
			CHECK_EQ(s->edge_faces[e], c->faces);
			CHECK(s->edge[2 * e] == v || s->edge[2 * e + 1] == v);
			v = s->edge[2 * e] == v ? s->edge[2 * e + 1] : s->edge[2 * e];
		}
		CHECK_EQ(v, c->node[1]);
	}
	CHECK_EQ(total, s->nedges);
	for (size_t e = 0; e < s->nedges; e++) {
		CHECK_EQ(hex_singularity_find_edge(s, s->edge[2 * e], s->edge[2 * e + 1]), (int32_t)e);
		CHECK_EQ(hex_singularity_find_edge(s, s->edge[2 * e + 1], s->edge[2 * e]), (int32_t)e);
		if (e)
			CHECK(s->edge[2 * e - 2] < s->edge[2 * e] || (s->edge[2 * e - 2] == s->edge[2 * e] && s->edge[2 * e - 1] < s->edge[2 * e + 1]));
	}
	CHECK_EQ(s->interior_edges + s->boundary_edges, s->nedges);
	for (size_t h = 0; h < m->nhexes; h++)
		CHECK(s->hex_component[h] >= 0 && (size_t)s->hex_component[h] < s->ncomponents);
	free(seen);
}

static void build(const struct hex_mesh *m, struct hex_singularity *s)
{
	struct hex_err err = {0};
	CHECK(m != NULL);
	CHECK(hex_singularity_build(m, NULL, s, &err) == HEX_OK);
	check_consistent(m, s);
	/* The same from a topology built by the caller. */
	struct hex_adj a;
	struct hex_topo t;
	struct hex_singularity u;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_topo_build(&t, m, &a, &err) == HEX_OK);
	CHECK(hex_singularity_build_topo(m, &t, &u, &err) == HEX_OK);
	CHECK_EQ(u.nedges, s->nedges);
	CHECK_EQ(u.ncurves, s->ncurves);
	CHECK_EQ(u.ncomponents, s->ncomponents);
	CHECK(memcmp(u.edge, s->edge, 2 * s->nedges * sizeof *s->edge) == 0);
	CHECK(memcmp(u.hex_component, s->hex_component, m->nhexes * sizeof *s->hex_component) == 0);
	hex_singularity_free(&u);
	hex_topo_free(&t);
	hex_adj_free(&a);
}

TEST(structured_box_has_no_singularities)
{
	double size[3] = {3, 4, 5};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(3, 4, 5, size, 0.2, 7, &err);
	struct hex_singularity s;
	build(m, &s);
	/* Interior edges have 4 hexes; faces 2 at 180 degrees, box edges 1 at 90. */
	CHECK_EQ(s.nedges, 0);
	CHECK_EQ(s.ncurves, 0);
	CHECK_EQ(s.nnodes, 0);
	CHECK_EQ(s.ncomponents, 1);
	CHECK_EQ(s.nsheets, 3);
	CHECK_EQ(s.nchords, 3);
	CHECK_EQ(s.separatrix_faces, 0);
	hex_singularity_free(&s);
	hex_mesh_free(m);
}

/* Three quads around a centre (a triangle cut into three kites from its centre to the
 * midpoints of its sides), extruded one layer: the centre edge is interior with 3 hexes; the
 * side midpoints are flat (2 hexes, 180 degrees), the triangle's corners 1 hex at 60 degrees
 * (ideal 1).  The centre edge's 3 faces separate the 3 hexes.  Sheets: the layer and the 3
 * in-plane ones (one per spoke); chords: 3 vertical columns, 3 in-plane ones (two quads each). */
TEST(three_hexes_around_an_edge)
{
	struct hex_mesh *m = hex_mesh_new();
	for (int z = 0; z < 2; z++) {
		hex_mesh_add_node(m, 0, 0, z);
		for (int k = 0; k < 6; k++) {
			static const double c[6][2] = {{0.5, 0}, {0.5, 0.866}, {-0.25, 0.433}, {-1, 0}, {-0.25, -0.433}, {0.5, -0.866}};
			hex_mesh_add_node(m, c[k][0], c[k][1], z);
		}
	}
	for (int q = 0; q < 3; q++) {
		int32_t b[4] = {0, 1 + 2 * q, 1 + (2 * q + 1) % 6, 1 + (2 * q + 2) % 6}, h[8];
		for (int i = 0; i < 4; i++)
			h[i] = b[i], h[i + 4] = b[i] + 7;
		hex_mesh_add_hex(m, h);
	}
	for (size_t h = 0; h < 3; h++)
		CHECK_EQ(hex_orientation(m, (int32_t)h), 1);
	struct hex_singularity s;
	build(m, &s);
	CHECK_EQ(s.nedges, 1);
	CHECK_EQ(s.interior_edges, 1);
	CHECK_EQ(s.ncurves, 1);
	CHECK_EQ(curves(&s, 0, 3, 1, HEX_SING_END_BOUNDARY, HEX_SING_END_BOUNDARY), 1);
	CHECK_EQ(s.edge[0], 0);
	CHECK_EQ(s.edge[1], 7);
	CHECK_EQ(hex_singularity_find_edge(&s, 0, 1), -1);
	CHECK_EQ(s.nnodes, 0);
	CHECK_EQ(s.ncomponents, 3);
	CHECK_EQ(s.separatrix_faces, 3);
	CHECK_EQ(s.nsheets, 4);
	CHECK_EQ(s.nchords, 6);
	hex_singularity_free(&s);
	hex_mesh_free(m);
}

/* Pillowing the centred k^3 region of an n^3 box (derived from the construction): each edge
 * of the shrunk region has 1 region hex + 2 pillow hexes (valence 3, length k); each edge of
 * the old interface has 3 outer hexes + 2 pillow hexes (valence 5, length k); the edge from a
 * corner to its twin has the 3 pillow hexes of the corner's quads (valence 3, length 1); other
 * twin edges have 4.  Curves meet at the 16 corners.  Components: the region, the 6 pillow
 * slabs (cut at the 12 edges), and the outside cut by the 6 planes of the region's faces
 * (separatrices from the valence-5 edges) into 3^3 - 1 = 26 blocks: 33.  Sheets: per axis the
 * two outer layers of 9 blocks and the middle one (8 blocks, 4 pillow slabs, the region),
 * plus the pillow sheet: 10.  Chords: per axis 8 rows of 3 outer blocks and the row through
 * the region (block, slab, region, slab, block), plus 3 rings of 4 slabs round the axes: 30. */
TEST(pillowed_box_curves_from_the_construction)
{
	static const int cases[][2] = {{5, 1}, {6, 2}, {7, 3}};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int n = cases[c][0], k = cases[c][1], lo = (n - k) / 2;
		double size[3] = {n, n, n};
		struct hex_err err;
		struct hex_mesh *m = hex_gen_box(n, n, n, size, 0, 1, &err);
		uint8_t *mask = calloc(m->nhexes, 1);
		for (int z = lo; z < lo + k; z++)
			for (int y = lo; y < lo + k; y++)
				for (int x = lo; x < lo + k; x++)
					mask[((size_t)z * n + y) * n + x] = 1;
		struct hex_pillow_opts po;
		hex_pillow_defaults(&po);
		CHECK(hex_pillow(m, mask, &po, &err) == HEX_OK);
		CHECK_EQ(m->nhexes, (size_t)n * n * n + 6 * (size_t)k * k);
		struct hex_singularity s;
		build(m, &s);
		CHECK_EQ(s.ncurves, 32);
		CHECK_EQ(curves(&s, 0, 3, k, HEX_SING_END_NODE, HEX_SING_END_NODE), 12 + (k == 1 ? 8 : 0));
		CHECK_EQ(curves(&s, 0, 3, 1, HEX_SING_END_NODE, HEX_SING_END_NODE), 8 + (k == 1 ? 12 : 0));
		CHECK_EQ(curves(&s, 0, 5, k, HEX_SING_END_NODE, HEX_SING_END_NODE), 12);
		CHECK_EQ(s.interior_edges, 24 * (size_t)k + 8);
		CHECK_EQ(s.boundary_edges, 0);
		CHECK_EQ(s.nnodes, 16);
		CHECK_EQ(s.ncomponents, 33);
		CHECK_EQ(s.nsheets, 10);
		CHECK_EQ(s.nchords, 30);
		/* The region's curves: only its 12 edges have a region hex (k edges each). */
		uint8_t *reg = hex_mesh_set_mask(m, "region", &err);
		struct hex_adj a;
		CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
		int32_t *cnt = calloc(s.ncurves + 1, sizeof *cnt);
		CHECK_EQ(hex_singularity_curves_in(&s, &a, reg, cnt), 12);
		for (size_t i = 0; i < s.ncurves; i++)
			CHECK(cnt[i] == 0 || (cnt[i] == k && s.curves[i].faces == 3));
		free(cnt), free(reg), free(mask);
		hex_adj_free(&a);
		hex_singularity_free(&s);
		hex_mesh_free(m);
	}
}

/* The swept O-grid cylinder: the core square's 4 corners have 3 quads, so 4 valence-3 curves
 * run the nz layers from end to end.  5 blocks; sheets: 2 through the core, the layers, the
 * ring; chords: 5 axial, 2 across the core, 1 round the ring. */
TEST(swept_cylinder)
{
	struct hex_err err;
	struct hex_mesh *m = hex_gen_cylinder(1, 2, 3, 2, 5, 0.1, 3, &err);
	struct hex_singularity s;
	build(m, &s);
	CHECK_EQ(s.ncurves, 4);
	CHECK_EQ(curves(&s, 0, 3, 5, HEX_SING_END_BOUNDARY, HEX_SING_END_BOUNDARY), 4);
	CHECK_EQ(s.nnodes, 0);
	CHECK_EQ(s.ncomponents, 5);
	CHECK_EQ(s.nsheets, 4);
	CHECK_EQ(s.nchords, 8);
	hex_singularity_free(&s);
	hex_mesh_free(m);
}

/* Cube-sphere: the inner cube's 12 edges have the cube's hex and one of each of the two
 * blocks on its faces (valence 3, length n, ending at corners); the 8 edges from its corners
 * out have one hex of each of the 3 blocks there (valence 3, length nr, corner to sphere).
 * Sphere edges have 2 hexes at about 180 degrees.  7 blocks; sheets: 3 through the cube and
 * the shell; chords: 3 straight through the cube, 3 rings of 4 blocks. */
TEST(cubesphere)
{
	/* n >= 3: at n = 2 the faceted sphere bends by more than 45 degrees across the blocks'
	 * outer edges, which the dihedral rule then counts as features with 2 hexes (singular). */
	static const int cases[][2] = {{3, 1}, {3, 2}, {4, 5}};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int n = cases[c][0], nr = cases[c][1];
		struct hex_err err;
		struct hex_mesh *m = hex_gen_cubesphere(2.0, n, nr, c == 2 ? 0.2 : 0, 5, &err);
		CHECK_EQ(m->nhexes, (size_t)n * n * n + 6 * (size_t)n * n * nr);
		struct hex_singularity s;
		build(m, &s);
		CHECK_EQ(s.ncurves, 20);
		if (n != nr) {
			CHECK_EQ(curves(&s, 0, 3, n, HEX_SING_END_NODE, HEX_SING_END_NODE), 12);
			CHECK_EQ(curves(&s, 0, 3, nr, HEX_SING_END_NODE, HEX_SING_END_BOUNDARY), 8);
		}
		CHECK_EQ(s.interior_edges, 12 * (size_t)n + 8 * (size_t)nr);
		CHECK_EQ(s.boundary_edges, 0);
		CHECK_EQ(s.nnodes, 8);
		CHECK_EQ(s.ncomponents, 7);
		CHECK_EQ(s.nsheets, 4);
		CHECK_EQ(s.nchords, 6);
		for (size_t h = 0; h < m->nhexes; h++)
			CHECK_EQ(hex_orientation(m, (int32_t)h), 1);
		hex_singularity_free(&s);
		hex_mesh_free(m);
	}
}

/* Butterfly cylinder: like the cube-sphere, but the box's 4 axial edges have length nz and
 * the 8 corner edges end on the rims, whose edges have 2 hexes at 90 degrees: each rim is cut
 * into 4 boundary-singular curves of n edges by the corner curves ending on it. */
TEST(butterfly)
{
	int n = 3, nz = 5, nr = 2;
	struct hex_err err;
	struct hex_mesh *m = hex_gen_butterfly(1, 3, n, nz, nr, 0, 1, &err);
	struct hex_singularity s;
	build(m, &s);
	CHECK_EQ(curves(&s, 0, 3, nz, HEX_SING_END_NODE, HEX_SING_END_NODE), 4);
	CHECK_EQ(curves(&s, 0, 3, n, HEX_SING_END_NODE, HEX_SING_END_NODE), 8);
	CHECK_EQ(curves(&s, 0, 3, nr, HEX_SING_END_NODE, HEX_SING_END_NODE), 8);
	CHECK_EQ(curves(&s, 1, 3, n, HEX_SING_END_NODE, HEX_SING_END_NODE), 8);
	CHECK_EQ(s.ncurves, 28);
	CHECK_EQ(s.nnodes, 16);
	CHECK_EQ(s.ncomponents, 7);
	hex_singularity_free(&s);
	hex_mesh_free(m);
}

/* Padded L of three n^3 cubes: the L prism has 5 convex vertical edges and 1 reentrant
 * (length n), and top and bottom outlines of 6 convex edges each (2 of length 2n, 4 of n).
 * Padding moves them inside: convex ones get 1 + 2 hexes (valence 3), the reentrant 3 + 2
 * (valence 5); the edge from each of the 12 corners to its twin has one hex per boundary quad
 * at the corner: 3 at the 10 convex corners, 5 (3 on the end face, 2 on the walls) at the 2
 * reentrant ones.  The 18 feature curves stay on the boundary with 2 hexes: singular. */
TEST(ljunction)
{
	for (int n = 1; n <= 3; n++) {
		struct hex_err err;
		struct hex_mesh *m = hex_gen_ljunction(n, 1, 0, 1, &err);
		struct hex_singularity s;
		build(m, &s);
		size_t v3n = curves(&s, 0, 3, n, HEX_SING_END_NODE, HEX_SING_END_NODE);
		size_t v32n = curves(&s, 0, 3, 2 * n, HEX_SING_END_NODE, HEX_SING_END_NODE);
		if (n > 1) {
			CHECK_EQ(v3n, 5 + 8);
			CHECK_EQ(v32n, 4);
			CHECK_EQ(curves(&s, 0, 3, 1, HEX_SING_END_NODE, HEX_SING_END_NODE), 10);
			CHECK_EQ(curves(&s, 0, 5, n, HEX_SING_END_NODE, HEX_SING_END_NODE), 1);
			CHECK_EQ(curves(&s, 0, 5, 1, HEX_SING_END_NODE, HEX_SING_END_NODE), 2);
		}
		CHECK_EQ(curves(&s, 0, 3, -1, -1, -1), 27);
		CHECK_EQ(curves(&s, 0, 5, -1, -1, -1), 3);
		CHECK_EQ(s.interior_edges, (size_t)(5 * n + 16 * n + n + 12));
		CHECK_EQ(curves(&s, 1, 3, -1, HEX_SING_END_NODE, HEX_SING_END_NODE), 18);
		CHECK_EQ(s.boundary_edges, (size_t)(6 * n + 16 * n));
		CHECK_EQ(s.nnodes, 24);
		hex_singularity_free(&s);
		hex_mesh_free(m);
	}
}

TEST(pillowbox_generator_matches_its_construction)
{
	struct hex_err err;
	struct hex_mesh *m = hex_gen_pillowbox(7, 3, 0.1, 2, &err);
	struct hex_singularity s;
	build(m, &s);
	CHECK_EQ(m->nhexes, 343 + 54);
	CHECK_EQ(curves(&s, 0, 3, 3, HEX_SING_END_NODE, HEX_SING_END_NODE), 12);
	CHECK_EQ(curves(&s, 0, 5, 3, HEX_SING_END_NODE, HEX_SING_END_NODE), 12);
	CHECK_EQ(curves(&s, 0, 3, 1, HEX_SING_END_NODE, HEX_SING_END_NODE), 8);
	CHECK_EQ(s.ncomponents, 33);
	CHECK(hex_mesh_find(m, HEX_SEC_SET, "pillow") == NULL);
	CHECK(hex_mesh_find(m, HEX_SEC_COARSENING, NULL) == NULL);
	uint8_t *reg = hex_mesh_set_mask(m, "region", &err);
	size_t nreg = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		nreg += reg[h] != 0;
	CHECK_EQ(nreg, 27 + 54);
	free(reg);
	hex_singularity_free(&s);
	hex_mesh_free(m);
	/* Refusals: region too large or of the wrong parity. */
	CHECK(hex_gen_pillowbox(6, 5, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_pillowbox(6, 3, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_cubesphere(1, 0, 1, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_ljunction(2, 1, 0.6, 1, &err) == NULL && err.status == HEX_EARG);
}

TEST(generators_are_deterministic_and_valid)
{
	struct hex_err err;
	for (int f = 0; f < 4; f++) {
		struct hex_mesh *a = NULL, *b = NULL;
		for (int r = 0; r < 2; r++) {
			struct hex_mesh *m = f == 0 ? hex_gen_cubesphere(1, 3, 2, 0.2, 9, &err)
			                   : f == 1 ? hex_gen_butterfly(1, 4, 3, 6, 2, 0.2, 9, &err)
			                   : f == 2 ? hex_gen_ljunction(3, 1, 0.2, 9, &err)
			                            : hex_gen_pillowbox(6, 2, 0.2, 9, &err);
			CHECK(m != NULL);
			if (r)
				b = m;
			else
				a = m;
		}
		CHECK_EQ(a->nnodes, b->nnodes);
		CHECK_EQ(a->nhexes, b->nhexes);
		CHECK(memcmp(a->xyz, b->xyz, 3 * a->nnodes * sizeof *a->xyz) == 0);
		CHECK(memcmp(a->hex, b->hex, 8 * a->nhexes * sizeof *a->hex) == 0);
		struct hex_validity v;
		CHECK(hex_mesh_validate(a, &v, &err) == HEX_OK);
		CHECK_EQ(v.inverted + v.nonmanifold_faces + v.nonmanifold_edges + v.face_doublets + v.edge_doublets + v.duplicates, 0);
		CHECK(hex_mesh_find(a, HEX_SEC_SET, "region") != NULL);
		hex_mesh_free(a), hex_mesh_free(b);
	}
}

int main(void)
{
	RUN(structured_box_has_no_singularities);
	RUN(three_hexes_around_an_edge);
	RUN(pillowed_box_curves_from_the_construction);
	RUN(swept_cylinder);
	RUN(cubesphere);
	RUN(butterfly);
	RUN(ljunction);
	RUN(pillowbox_generator_matches_its_construction);
	RUN(generators_are_deterministic_and_valid);
	return DONE();
}
