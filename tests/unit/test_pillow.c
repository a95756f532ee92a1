/* Pillowing: exact counts, validity, valences from counting, locality, data, refusals. */
#include <stdlib.h>

#include "hex.h"
#include "core_impl.h"
#include "unit.h"

static struct hex_mesh *box(int n, double jitter)
{
	double size[3] = {n, n, n};
	struct hex_err err;
	return hex_gen_box(n, n, n, size, jitter, 11, &err);
}

/* Mask of the cells [i0,i1) x [j0,j1) x [k0,k1) of an n^3 box. */
static uint8_t *block(int n, int i0, int i1, int j0, int j1, int k0, int k1)
{
	uint8_t *m = calloc((size_t)n * n * n, 1);
	for (int k = k0; k < k1; k++)
		for (int j = j0; j < j1; j++)
			for (int i = i0; i < i1; i++)
				m[((size_t)k * n + j) * n + i] = 1;
	return m;
}

static void check_valid(const struct hex_mesh *m)
{
	struct hex_validity v;
	struct hex_err err;
	CHECK(hex_mesh_validate(m, &v, &err) == HEX_OK);
	CHECK_EQ(v.inverted, 0);
	CHECK_EQ(v.repeated_nodes, 0);
	CHECK_EQ(v.duplicates, 0);
	CHECK_EQ(v.face_doublets, 0);
	CHECK_EQ(v.edge_doublets, 0);
	CHECK_EQ(v.nonmanifold_faces, 0);
	CHECK_EQ(v.nonmanifold_edges, 0);
}

/* Nothing outside the set moved: original nodes keep their coordinates, hexes outside the
 * set keep their nodes, bit for bit. */
static void check_outside(const struct hex_mesh *before, const struct hex_mesh *after, const uint8_t *mask)
{
	CHECK(memcmp(before->xyz, after->xyz, 3 * before->nnodes * sizeof(double)) == 0);
	size_t diff = 0;
	for (size_t h = 0; h < before->nhexes; h++)
		if (!mask[h])
			diff += memcmp(before->hex + 8 * h, after->hex + 8 * h, 8 * sizeof(int32_t)) != 0;
	CHECK_EQ(diff, 0);
}

static size_t set_size(const struct hex_mesh *m, const char *name)
{
	const struct hex_section *s = hex_mesh_find(m, HEX_SEC_SET, name);
	return s ? s->count : (size_t)-1;
}

TEST(interior_block_adds_6k2_hexes_and_the_block_surface_nodes)
{
	for (int k = 1; k <= 3; k++) {
		int n = k + 4;
		struct hex_mesh *m = box(n, 0.2), *orig = hex_mesh_clone(m);
		uint8_t *mask = block(n, 2, 2 + k, 2, 2 + k, 2, 2 + k);
		struct hex_err err;
		int rc = hex_pillow(m, mask, NULL, &err);
		CHECK_EQ(rc, HEX_OK);
		if (rc)
			printf("# %s\n", err.msg);
		CHECK_EQ(m->nhexes, orig->nhexes + 6 * k * k);
		CHECK_EQ(m->nnodes, orig->nnodes + (size_t)((k + 1) * (k + 1) * (k + 1) - (k - 1) * (k - 1) * (k - 1)));
		check_valid(m);
		check_outside(orig, m, mask);
		CHECK_EQ(set_size(m, "region"), k * k * k);
		CHECK_EQ(set_size(m, "pillow"), 6 * k * k);
		const struct hex_section *c = hex_mesh_find(m, HEX_SEC_COARSENING, NULL);
		CHECK(c && c->count == 1 && c->ncomp == 2);
		if (c) {
			CHECK_EQ(c->i32[0], k * k * k);
			CHECK_EQ(c->i32[1], n * n * n);
		}
		/* Valences from counting: the 12k outer ring edges gain one pillow hex between the
		 * set hex's two faces (4 -> 5); the 12k inner ring (twin) edges have the set hex and
		 * two pillow hexes (3); the 8 corner connectors have three pillow hexes (3); every
		 * other interior edge keeps 4. */
		struct hex_adj a;
		struct hex_valence v;
		CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
		CHECK(hex_valence_count(m, &a, NULL, &v, &err) == HEX_OK);
		CHECK_EQ(v.interior[3], 12 * k + 8);
		CHECK_EQ(v.interior[5], 12 * k);
		CHECK_EQ(v.interior[4] + v.interior[3] + v.interior[5], v.interior_edges);
		CHECK_EQ(v.nonmanifold, 0);
		hex_adj_free(&a);
		free(mask);
		hex_mesh_free(m), hex_mesh_free(orig);
	}
}

TEST(block_through_the_top_adds_5k2_hexes_and_keeps_twins_on_the_surface)
{
	int k = 3, n = 6;
	struct hex_mesh *m = box(n, 0.25), *orig = hex_mesh_clone(m);
	uint8_t *mask = block(n, 1, 1 + k, 2, 2 + k, n - k, n);
	struct hex_err err;
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, orig->nhexes + 5 * k * k);
	CHECK_EQ(m->nnodes, orig->nnodes + (size_t)((k + 1) * (k + 1) * (k + 1) - (k - 1) * (k - 1) * (k - 1) -
	                                            (k - 1) * (k - 1)));
	check_valid(m);
	check_outside(orig, m, mask);
	/* Twins of top-surface nodes stay exactly on z = n and are classified on that surface. */
	size_t on_top = 0;
	for (size_t i = orig->nnodes; i < m->nnodes; i++) {
		int32_t ent, d = hex_mesh_node_dim(m, (int32_t)i, &ent);
		if (d == 2) {
			CHECK_EQ(ent, 6);
			CHECK(m->xyz[3 * i + 2] == n);
			on_top++;
		} else
			CHECK_EQ(d, 3);
	}
	CHECK_EQ(on_top, 4 * k);
	/* Valences: the 8 interior ring edges of the block (4 around the bottom, 4 up the sides)
	 * go to 5 and their twins have 3, as do the 4 bottom corner connectors: 8k, 8k + 4. */
	struct hex_adj a;
	struct hex_valence v;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_valence_count(m, &a, NULL, &v, &err) == HEX_OK);
	CHECK_EQ(v.interior[5], 8 * k);
	CHECK_EQ(v.interior[3], 8 * k + 4);
	CHECK_EQ(v.nonmanifold, 0);
	hex_adj_free(&a);
	free(mask);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(corner_block_through_moves_curve_twins_along_their_curve)
{
	int k = 2, n = 5;
	struct hex_mesh *m = box(n, 0.2), *orig = hex_mesh_clone(m);
	uint8_t *mask = block(n, 0, k, 0, k, 0, k);
	struct hex_err err;
	int rc = hex_pillow(m, mask, NULL, &err);
	CHECK_EQ(rc, HEX_OK);
	if (rc)
		printf("# %s\n", err.msg);
	CHECK_EQ(m->nhexes, orig->nhexes + 3 * k * k);
	check_valid(m);
	check_outside(orig, m, mask);
	/* The 3 twins on the box's corner curves move along them: two coordinates stay 0. */
	size_t curve = 0;
	for (size_t i = orig->nnodes; i < m->nnodes; i++) {
		int32_t ent, d = hex_mesh_node_dim(m, (int32_t)i, &ent);
		const double *p = m->xyz + 3 * i;
		int zeros = (p[0] == 0) + (p[1] == 0) + (p[2] == 0);
		CHECK_EQ(zeros, 3 - d);
		curve += d == 1;
	}
	CHECK_EQ(curve, 3);
	free(mask);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(along_boundary_closes_the_pillow_with_interior_twins)
{
	int k = 2, n = 4;
	struct hex_mesh *m = box(n, 0.0), *orig = hex_mesh_clone(m);
	uint8_t *mask = block(n, 0, k, 0, k, 0, k);
	/* Node set: the box corner (on the boundary; its twin goes inside, so it does not join)
	 * and lattice node (2,1,1) (interior; its twin does join). */
	struct hex_section *ns = hex_mesh_add_section(m, HEX_SEC_SET, "bc", HEX_ATTACH_NODEID, HEX_I32, 1, 2);
	ns->i32[0] = 0;
	ns->i32[1] = (1 * (n + 1) + 1) * (n + 1) + 2;
	struct hex_pillow_opts o;
	hex_pillow_defaults(&o);
	o.along_boundary = 1;
	o.region_name = "inner", o.pillow_name = "layer";
	struct hex_err err;
	CHECK_EQ(hex_pillow(m, mask, &o, &err), HEX_OK);
	CHECK_EQ(m->nhexes, orig->nhexes + 6 * k * k);
	CHECK_EQ(m->nnodes, orig->nnodes + (size_t)((k + 1) * (k + 1) * (k + 1) - (k - 1) * (k - 1) * (k - 1)));
	check_valid(m);
	check_outside(orig, m, mask);
	for (size_t i = orig->nnodes; i < m->nnodes; i++)
		CHECK_EQ(hex_mesh_node_dim(m, (int32_t)i, NULL), 3);
	CHECK_EQ(set_size(m, "inner"), k * k * k);
	CHECK_EQ(set_size(m, "layer"), 6 * k * k);
	CHECK(hex_mesh_find(m, HEX_SEC_SET, "region") == NULL);
	ns = hex_mesh_find(m, HEX_SEC_SET, "bc");
	CHECK(ns && ns->count == 3);
	if (ns && ns->count == 3)
		CHECK((size_t)ns->i32[2] >= orig->nnodes);
	free(mask);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(attached_data_is_carried_to_twins_and_new_hexes)
{
	int n = 5;
	struct hex_mesh *m = box(n, 0.1);
	struct hex_section *nf = hex_mesh_add_section(m, HEX_SEC_FIELD, "t", HEX_ATTACH_NODE, HEX_F64, 1, m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		nf->f64[i] = (double)i * 0.5;
	struct hex_section *hf = hex_mesh_add_section(m, HEX_SEC_FIELD, "q", HEX_ATTACH_HEX, HEX_F64, 1, m->nhexes);
	for (size_t i = 0; i < m->nhexes; i++)
		hf->f64[i] = (double)i + 0.25;
	struct hex_section *ns = hex_mesh_add_section(m, HEX_SEC_SET, "corner", HEX_ATTACH_NODEID, HEX_I32, 1, 1);
	ns->i32[0] = (int32_t)((2 * (n + 1) + 2) * (n + 1) + 2); /* lattice node (2,2,2) */
	struct hex_section *u = hex_mesh_add_section(m, "mystuff", "x", HEX_ATTACH_GLOBAL, HEX_I32, 3, 1);
	u->i32[0] = 7;
	size_t nn0 = m->nnodes, nh0 = m->nhexes;
	int32_t corner = ns->i32[0];
	uint8_t *mask = block(n, 2, 4, 2, 4, 2, 4);
	struct hex_err err;
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	nf = hex_mesh_find(m, HEX_SEC_FIELD, "t");
	hf = hex_mesh_find(m, HEX_SEC_FIELD, "q");
	ns = hex_mesh_find(m, HEX_SEC_SET, "corner");
	CHECK(nf && nf->count == m->nnodes && hf && hf->count == m->nhexes && ns);
	CHECK(hex_mesh_find(m, "mystuff", "x") && hex_mesh_find(m, "mystuff", "x")->i32[0] == 7);
	if (nf && hf && ns) {
		/* A twin copies its original's value: the original is the top node of the same column
		 * of the new hex. */
		size_t bad = 0;
		for (size_t h = nh0; h < m->nhexes; h++)
			for (int c = 0; c < 4; c++)
				bad += nf->f64[m->hex[8 * h + c]] != nf->f64[m->hex[8 * h + 4 + c]];
		CHECK_EQ(bad, 0);
		/* A new hex copies the value of the set hex it borders (the one with its twin quad). */
		bad = 0;
		for (size_t h = nh0; h < m->nhexes; h++) {
			int32_t q[4] = {m->hex[8 * h], m->hex[8 * h + 1], m->hex[8 * h + 2], m->hex[8 * h + 3]};
			int found = 0;
			for (size_t g = 0; g < nh0; g++)
				if (mask[g] && hex_local_face(m->hex + 8 * g, q) >= 0)
					found = 1, bad += hf->f64[h] != hf->f64[g];
			bad += !found;
		}
		CHECK_EQ(bad, 0);
		/* The node set gains the twin of its node. */
		CHECK_EQ(ns->count, 2);
		CHECK_EQ(ns->i32[0], corner);
		CHECK(ns->count == 2 && (size_t)ns->i32[1] >= nn0 && nf->f64[ns->i32[1]] == nf->f64[corner]);
	}
	free(mask);
	hex_mesh_free(m);
}

TEST(two_cubes_sharing_an_edge_are_refused_and_the_mesh_is_unchanged)
{
	int n = 4;
	struct hex_mesh *m = box(n, 0.0), *orig = hex_mesh_clone(m);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[(1 * n + 1) * n + 1] = 1; /* cell (1,1,1) */
	mask[(1 * n + 2) * n + 2] = 1; /* cell (2,2,1): shares the z edge at (2,2) */
	struct hex_err err = {0};
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "edge") != NULL);
	/* The edge is lattice nodes (2,2,1)-(2,2,2), 1-based ids. */
	char want[64];
	int32_t a = (1 * (n + 1) + 2) * (n + 1) + 2 + 1, b = (2 * (n + 1) + 2) * (n + 1) + 2 + 1;
	snprintf(want, sizeof want, "edge %d,%d", a, b);
	CHECK(strstr(err.msg, want) != NULL);
	CHECK_EQ(m->nnodes, orig->nnodes);
	CHECK_EQ(m->nhexes, orig->nhexes);
	CHECK_EQ(m->nsections, orig->nsections);
	CHECK(memcmp(m->hex, orig->hex, 8 * m->nhexes * sizeof(int32_t)) == 0);
	/* Filling adds the two other hexes around that edge, and then the pillow is valid. */
	size_t added = 0;
	CHECK_EQ(hex_pillow_repair(m, mask, 0, 16, &added, &err), HEX_OK);
	CHECK_EQ(added, 2);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	check_valid(m);
	free(mask);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(two_cubes_sharing_a_node_are_refused_as_pinched)
{
	int n = 4;
	struct hex_mesh *m = box(n, 0.0);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[(1 * n + 1) * n + 1] = 1;
	mask[(2 * n + 2) * n + 2] = 1;
	struct hex_err err = {0};
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_EREFUSED);
	char want[64];
	snprintf(want, sizeof want, "pinched at node %d", (2 * (n + 1) + 2) * (n + 1) + 2 + 1);
	CHECK(strstr(err.msg, want) != NULL);
	CHECK_EQ(m->nhexes, (size_t)n * n * n);
	size_t added = 0;
	CHECK_EQ(hex_pillow_repair(m, mask, 0, 16, &added, &err), HEX_OK);
	CHECK_EQ(added, 6); /* the 8 hexes around the node make a 2x2x2 block */
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, (size_t)n * n * n + 24);
	check_valid(m);
	free(mask);
	hex_mesh_free(m);
}

TEST(a_staircase_that_folds_at_a_node_is_refused_then_filled)
{
	/* Cells (1,1,1), (2,1,1), (2,2,1), (2,2,2) of a 4^3 box: a manifold interface, but at
	 * lattice node (2,2,2) its quads face both up and down, so no twin position keeps the new
	 * hexes positive.  Filling adds the other 4 hexes at the node: the 2x2x2 block. */
	int n = 4;
	struct hex_mesh *m = box(n, 0.0), *orig = hex_mesh_clone(m);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[21] = mask[22] = mask[26] = mask[42] = 1;
	struct hex_err err = {0};
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "folds at node") != NULL);
	CHECK_EQ(m->nhexes, orig->nhexes);
	CHECK_EQ(m->nnodes, orig->nnodes);
	size_t added = 0;
	CHECK_EQ(hex_pillow_repair(m, mask, 0, 16, &added, &err), HEX_OK);
	CHECK_EQ(added, 4);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, orig->nhexes + 24);
	check_valid(m);
	free(mask);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(random_sets_filled_then_pillowed_are_valid)
{
	/* Random dense subsets of a jittered box: after filling, every pillow is valid and the
	 * counts add up (one new hex per interface quad). */
	for (uint64_t seed = 1; seed <= 12; seed++) {
		int n = 6;
		struct hex_mesh *m = box(n, 0.25);
		uint64_t st = seed;
		uint8_t *mask = calloc((size_t)n * n * n, 1);
		for (size_t h = 0; h < (size_t)n * n * n; h++)
			mask[h] = hexi_random_unit(&st) < 0.4;
		struct hex_err err = {0};
		for (int along = 0; along < 2; along++) {
			struct hex_mesh *c = hex_mesh_clone(m);
			uint8_t *mk = malloc((size_t)n * n * n);
			memcpy(mk, mask, (size_t)n * n * n);
			struct hex_pillow_opts o;
			hex_pillow_defaults(&o);
			o.along_boundary = along;
			int rc = hex_pillow_repair(c, mk, along, 16, NULL, &err);
			if (rc == HEX_OK)
				rc = hex_pillow(c, mk, &o, &err);
			CHECK_EQ(rc, HEX_OK);
			if (rc)
				printf("# seed %d along %d: %s\n", (int)seed, along, err.msg);
			else {
				check_valid(c);
				check_outside(m, c, mk);
				CHECK_EQ(c->nhexes - m->nhexes, set_size(c, "pillow"));
			}
			free(mk);
			hex_mesh_free(c);
		}
		free(mask);
		hex_mesh_free(m);
	}
}

TEST(an_empty_or_whole_mesh_set_is_an_error)
{
	struct hex_mesh *m = box(3, 0);
	uint8_t mask[27] = {0};
	struct hex_err err;
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_EARG);
	memset(mask, 1, sizeof mask);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_EREFUSED);
	struct hex_pillow_opts o;
	hex_pillow_defaults(&o);
	o.along_boundary = 1;
	CHECK_EQ(hex_pillow(m, mask, &o, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 27 + 54);
	check_valid(m);
	hex_mesh_free(m);
}

static size_t adj_total(const struct hex_pillow_adjustment *a, int dropped)
{
	size_t t = 0;
	for (int r = 0; r < HEX_PILLOW_NREASONS; r++)
		t += dropped ? a->dropped[r] : a->added[r];
	return t;
}

TEST(adjusting_two_cubes_sharing_an_edge_adds_the_other_two_hexes_at_it)
{
	/* Cells (1,1,1) and (2,2,1) of a 4^3 box share the edge x = y = 2: 4 hexes around it, 2
	 * in the set, so adding 2 (a tie with dropping 2 goes to adding) makes the 2x2x1 block,
	 * whose pillow has 2*4 + 4*2 = 16 quads. */
	int n = 4;
	struct hex_mesh *m = box(n, 0.0);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[21] = mask[26] = 1;
	struct hex_err err = {0};
	struct hex_pillow_adjustment a;
	CHECK_EQ(hex_pillow_adjust(m, mask, NULL, 0, &a, &err), HEX_OK);
	CHECK_EQ(a.added[HEX_PILLOW_NONMANIFOLD], 2);
	CHECK_EQ(adj_total(&a, 0), 2);
	CHECK_EQ(adj_total(&a, 1), 0);
	CHECK(mask[22] && mask[25]);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 64 + 16);
	check_valid(m);
	free(mask);
	hex_mesh_free(m);
}

TEST(adjusting_a_hex_pinched_to_a_block_drops_the_two_hexes_at_the_node)
{
	/* The 2x2x2 block of cells [1,3)^3 of a 6^3 box and cell (3,3,3) touching it at node
	 * (3,3,3) only: the interface is pinched there.  2 of the 8 hexes at the node are in the
	 * set: dropping 2 beats adding 6.  What is left, the block without its corner cell, has
	 * 24 - 3 + 3 = 24 interface quads and needs nothing else (a concave corner pillows). */
	int n = 6;
	struct hex_mesh *m = box(n, 0.0);
	uint8_t *mask = block(n, 1, 3, 1, 3, 1, 3);
	mask[(3 * 6 + 3) * 6 + 3] = 1;
	struct hex_err err = {0};
	struct hex_pillow_adjustment a;
	CHECK_EQ(hex_pillow_adjust(m, mask, NULL, 0, &a, &err), HEX_OK);
	CHECK_EQ(a.dropped[HEX_PILLOW_PINCHED], 2);
	CHECK_EQ(adj_total(&a, 1), 2);
	CHECK_EQ(adj_total(&a, 0), 0);
	CHECK(!mask[(3 * 6 + 3) * 6 + 3] && !mask[(2 * 6 + 2) * 6 + 2]);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 216 + 24);
	check_valid(m);
	free(mask);
	/* fill_only: the other 6 hexes at the node join instead: two blocks sharing a 2x2x2
	 * corner block... (8 + 1 + 6 = 15 hexes). */
	hex_mesh_free(m);
}

TEST(a_concave_region_pillows_as_given)
{
	/* A 3x3x3 block without one corner cell: at the notch the interface is concave, and the
	 * twins still have a direction into the set, so nothing is adjusted: 54 - 3 + 3 = 54
	 * new hexes. */
	int n = 7;
	struct hex_mesh *m = box(n, 0.0);
	uint8_t *mask = block(n, 2, 5, 2, 5, 2, 5);
	mask[(4 * 7 + 4) * 7 + 4] = 0;
	struct hex_err err = {0};
	struct hex_pillow_adjustment a;
	CHECK_EQ(hex_pillow_adjust(m, mask, NULL, 0, &a, &err), HEX_OK);
	CHECK_EQ(adj_total(&a, 0) + adj_total(&a, 1), 0);
	CHECK_EQ(a.rounds, 0);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 343 + 54);
	check_valid(m);
	free(mask);
	hex_mesh_free(m);
}

TEST(adjusting_a_staircase_fills_the_fold)
{
	/* The staircase of a_staircase_that_folds...: 4 of the 8 hexes at the folding node are
	 * in the set; adding the other 4 (the tie goes to adding) gives the 2x2x2 block.  The
	 * node is found before the placement: of its 12 faces, the 3 between hexes of the
	 * staircase and the 3 between the other 4 hexes (a staircase too) are not interface
	 * quads, so 6 are, and the pillow would join the node to its twin by an edge of 6 hexes. */
	int n = 4;
	struct hex_mesh *m = box(n, 0.0);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[21] = mask[22] = mask[26] = mask[42] = 1;
	struct hex_err err = {0};
	struct hex_pillow_adjustment a;
	CHECK_EQ(hex_pillow_adjust(m, mask, NULL, 0, &a, &err), HEX_OK);
	CHECK_EQ(a.added[HEX_PILLOW_VALENCE], 4);
	CHECK_EQ(adj_total(&a, 0), 4);
	CHECK_EQ(adj_total(&a, 1), 0);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 64 + 24);
	check_valid(m);
	free(mask);
	hex_mesh_free(m);
}

TEST(random_sets_adjusted_then_pillowed_are_valid_with_positive_new_hexes)
{
	/* Random sparse subsets of a strongly jittered box (isolated hexes, hexes touching at
	 * edges and nodes, folds everywhere): the adjustment makes each pillow; the result is
	 * valid, the counts add up, the region is the set plus what was added minus what was
	 * dropped, and every new hex has a scaled Jacobian above 0. */
	int done = 0;
	for (uint64_t seed = 1; seed <= 12; seed++) {
		int n = 6;
		struct hex_mesh *m = box(n, 0.35);
		uint64_t st = seed + 100;
		uint8_t *mask = calloc((size_t)n * n * n, 1);
		size_t given = 0;
		for (size_t h = 0; h < (size_t)n * n * n; h++)
			given += mask[h] = hexi_random_unit(&st) < 0.25;
		struct hex_err err = {0};
		struct hex_pillow_adjustment a;
		struct hex_mesh *c = hex_mesh_clone(m);
		int rc = hex_pillow_adjust(c, mask, NULL, 0, &a, &err);
		if (rc == HEX_OK) {
			size_t k = 0;
			for (size_t h = 0; h < (size_t)n * n * n; h++)
				k += mask[h] != 0;
			CHECK_EQ(k, given + adj_total(&a, 0) - adj_total(&a, 1));
			CHECK_EQ(hex_pillow(c, mask, NULL, &err), HEX_OK);
			check_valid(c);
			check_outside(m, c, mask);
			CHECK_EQ(c->nhexes - m->nhexes, set_size(c, "pillow"));
			double worst = 1;
			for (size_t h = m->nhexes; h < c->nhexes; h++) {
				double p[24];
				struct hex_metrics x;
				hex_corners(c, (int32_t)h, p);
				hex_metrics_compute(p, 0, &x);
				worst = x.scaled_jacobian < worst ? x.scaled_jacobian : worst;
			}
			CHECK(worst > 0);
			done++;
		} else {
			CHECK_EQ(rc, HEX_EREFUSED); /* a refusal names what blocks it */
			CHECK(strstr(err.msg, "node ") != NULL || strstr(err.msg, "edge ") != NULL);
		}
		hex_mesh_free(c);
		free(mask);
		hex_mesh_free(m);
	}
	CHECK(done >= 9); /* three in four at least */
}

/* ---------------------------------------------------------------- edge valences, counted */

struct ecount {
	uint64_t key;
	int hexes;
};

static uint64_t ekey(int32_t a, int32_t b)
{
	return a < b ? (uint64_t)(uint32_t)a << 32 | (uint32_t)b : (uint64_t)(uint32_t)b << 32 | (uint32_t)a;
}

static int cmp_ecount(const void *x, const void *y)
{
	const struct ecount *p = x, *q = y;
	if (p->key != q->key)
		return p->key < q->key ? -1 : 1;
	return (p->hexes > q->hexes) - (p->hexes < q->hexes);
}

static int cmp_u64(const void *x, const void *y)
{
	uint64_t p = *(const uint64_t *)x, q = *(const uint64_t *)y;
	return (p > q) - (p < q);
}

/* The distinct edges of m, sorted; *n their number. */
static uint64_t *mesh_edges(const struct hex_mesh *m, size_t *n)
{
	uint64_t *e = malloc(12 * m->nhexes * sizeof *e + 1);
	for (size_t h = 0; h < m->nhexes; h++)
		for (int k = 0; k < 12; k++)
			e[12 * h + k] = ekey(m->hex[8 * h + hex_edge_nodes[k][0]], m->hex[8 * h + hex_edge_nodes[k][1]]);
	qsort(e, 12 * m->nhexes, sizeof *e, cmp_u64);
	size_t k = 0;
	for (size_t i = 0; i < 12 * m->nhexes; i++)
		if (k == 0 || e[i] != e[k - 1])
			e[k++] = e[i];
	*n = k;
	return e;
}

/* Check every edge of the pillow `after` of the set `mask` of `before` (through the boundary)
 * against counts made on `before`: an edge a,b with k_in hexes of the set, k_out outside and
 * c interface faces (faces of the set shared with a hex outside it) becomes a,b with
 * k_out + c hexes and its twin with k_in + c; an interface node and its twin are joined by
 * an edge with one hex per interface face at the node; every other edge keeps its hexes
 * (on twins where all its hexes are in the set).  Returns the edges that differ. */
static size_t check_counted_edges(const struct hex_mesh *before, const uint8_t *mask, const struct hex_mesh *after)
{
	struct hex_err err;
	struct hex_adj a0, a1;
	CHECK(hex_adj_build(&a0, before, &err) == HEX_OK);
	CHECK(hex_adj_build(&a1, after, &err) == HEX_OK);
	size_t nn = before->nnodes, ne0, ne1, nx = 0, bad = 0;
	/* interface faces at each node, from the faces of the set with a neighbour outside it */
	int *nface = calloc(nn, sizeof *nface);
	for (size_t h = 0; h < before->nhexes; h++)
		for (int f = 0; mask[h] && f < 6; f++) {
			int32_t nb = hex_adj_neighbor(&a0, (int32_t)h, f);
			if (nb >= 0 && !mask[nb])
				for (int c = 0; c < 4; c++)
					nface[before->hex[8 * h + hex_face_nodes[f][c]]]++;
		}
	/* the twins: the nodes the set's hexes have now in place of their originals */
	int32_t *twin = malloc(nn * sizeof *twin);
	for (size_t n = 0; n < nn; n++)
		twin[n] = -1;
	for (size_t h = 0; h < before->nhexes; h++)
		for (int c = 0; mask[h] && c < 8; c++)
			if (after->hex[8 * h + c] != before->hex[8 * h + c])
				twin[before->hex[8 * h + c]] = after->hex[8 * h + c];
	for (size_t n = 0; n < nn; n++)
		bad += (twin[n] >= 0) != (nface[n] > 0); /* twins exactly at the interface nodes */
	uint64_t *e0 = mesh_edges(before, &ne0);
	struct ecount *want = malloc((2 * ne0 + nn + 1) * sizeof *want);
	for (size_t i = 0; i < ne0; i++) {
		int32_t u = (int32_t)(e0[i] >> 32), v = (int32_t)(e0[i] & 0xffffffffu), hs[64];
		int k = hex_adj_edge_hexes(&a0, u, v, hs, 64), kin = 0, c = 0;
		for (int j = 0; j < k; j++) {
			if (!mask[hs[j]])
				continue;
			kin++;
			for (int f = 0; f < 6; f++) {
				int32_t q[4], nb = hex_adj_neighbor(&a0, hs[j], f);
				for (int x = 0; x < 4; x++)
					q[x] = before->hex[8 * (size_t)hs[j] + hex_face_nodes[f][x]];
				int hu = 0, hv = 0;
				for (int x = 0; x < 4; x++)
					hu |= q[x] == u, hv |= q[x] == v;
				c += hu && hv && nb >= 0 && !mask[nb];
			}
		}
		if (c) {
			want[nx++] = (struct ecount){ekey(u, v), k - kin + c};
			want[nx++] = (struct ecount){ekey(twin[u], twin[v]), kin + c};
		} else if (kin == k) {
			want[nx++] = (struct ecount){ekey(twin[u] >= 0 ? twin[u] : u, twin[v] >= 0 ? twin[v] : v), k};
		} else {
			want[nx++] = (struct ecount){ekey(u, v), k};
		}
	}
	for (size_t n = 0; n < nn; n++)
		if (twin[n] >= 0)
			want[nx++] = (struct ecount){ekey((int32_t)n, twin[n]), nface[n]};
	qsort(want, nx, sizeof *want, cmp_ecount);
	uint64_t *e1 = mesh_edges(after, &ne1);
	CHECK_EQ(ne1, nx);
	for (size_t i = 0; i < ne1 && i < nx; i++) {
		int32_t u = (int32_t)(e1[i] >> 32), v = (int32_t)(e1[i] & 0xffffffffu), hs[64];
		int k = hex_adj_edge_hexes(&a1, u, v, hs, 64);
		bad += e1[i] != want[i].key || k != want[i].hexes;
	}
	free(nface), free(twin), free(e0), free(e1), free(want);
	hex_adj_free(&a0), hex_adj_free(&a1);
	return bad;
}

/* Interior edges of valence outside 3..5. */
static size_t bad_valences(const struct hex_mesh *m)
{
	struct hex_err err;
	struct hex_adj a;
	struct hex_valence v;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_valence_count(m, &a, NULL, &v, &err) == HEX_OK);
	size_t bad = v.interior[0] + v.interior[1] + v.interior[2];
	for (int k = 6; k < HEX_VALENCE_MAX; k++)
		bad += v.interior[k];
	hex_adj_free(&a);
	return bad;
}

/* Unstructured test meshes: a jittered box, the pillowed box (valence-3 and -5 curves
 * inside) and the cube-sphere (valence-3 curves). */
static struct hex_mesh *test_mesh(int which)
{
	static struct hex_mesh *made[3];
	struct hex_err err;
	if (!made[which])
		made[which] = which == 0 ? box(6, 0.25)
		              : which == 1 ? hex_gen_pillowbox(6, 2, 0.1, 5, &err)
		                           : hex_gen_cubesphere(1.0, 3, 3, 0.1, 5, &err);
	return made[which] ? hex_mesh_clone(made[which]) : NULL;
}

TEST(a_tripod_set_makes_a_valence_6_edge_and_the_adjustment_fills_it)
{
	/* Cell (1,1,1) of a 4^3 box and its three neighbours at lattice node (2,2,2): 24 - 2*3 =
	 * 18 interface quads.  At (2,2,2) every one of the node's 12 faces parts a hex of the set
	 * from one outside but the 6 between the corner cell and its neighbours: 6 quads, so the
	 * node and its twin are joined by an edge with 6 hexes.  The set's concave edges (3 of
	 * 4 hexes in it) give 5 and 3, its convex ones (1 of 4) 3 and 5.  Adjusting adds the
	 * other 4 hexes at the node (a tie with dropping 4): the 2x2x2 block, 24 quads. */
	int n = 4;
	struct hex_mesh *m = box(n, 0.0), *orig = hex_mesh_clone(m);
	uint8_t *mask = calloc((size_t)n * n * n, 1);
	mask[21] = mask[22] = mask[25] = mask[37] = 1;
	uint8_t *given = malloc((size_t)n * n * n);
	memcpy(given, mask, (size_t)n * n * n);
	struct hex_err err = {0};
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 64 + 18);
	CHECK_EQ(bad_valences(m), 1);
	CHECK_EQ(check_counted_edges(orig, mask, m), 0);
	hex_mesh_free(m);
	m = hex_mesh_clone(orig);
	struct hex_pillow_adjustment a;
	CHECK_EQ(hex_pillow_adjust(m, mask, NULL, 0, &a, &err), HEX_OK);
	CHECK_EQ(a.added[HEX_PILLOW_VALENCE], 4);
	CHECK_EQ(adj_total(&a, 0), 4);
	CHECK_EQ(adj_total(&a, 1), 0);
	CHECK_EQ(a.valence_left, 0);
	CHECK_EQ(hex_pillow(m, mask, NULL, &err), HEX_OK);
	CHECK_EQ(m->nhexes, 64 + 24);
	CHECK_EQ(bad_valences(m), 0);
	check_valid(m);
	free(mask), free(given);
	hex_mesh_free(m), hex_mesh_free(orig);
}

TEST(a_set_filling_4_of_5_hexes_at_a_valence_5_edge_takes_the_fifth)
{
	/* Around a valence-5 interior edge of the pillowed box, a set of 4 of its 5 hexes would
	 * make that edge's twin an edge of 4 + 2 = 6 hexes; the adjustment adds the fifth hex
	 * (1 < 4), after which the pillow makes no interior edge outside 3..5. */
	struct hex_mesh *m = test_mesh(1);
	struct hex_err err;
	struct hex_adj a0;
	CHECK(m != NULL);
	CHECK(hex_adj_build(&a0, m, &err) == HEX_OK);
	size_t ne;
	uint64_t *e = mesh_edges(m, &ne);
	int found = 0;
	for (size_t i = 0; i < ne && !found; i++) {
		int32_t u = (int32_t)(e[i] >> 32), v = (int32_t)(e[i] & 0xffffffffu), hs[64];
		int bnd = 0, k = hex_adj_edge_hexes(&a0, u, v, hs, 64);
		hex_edge_valence(&a0, u, v, NULL, &bnd);
		if (k != 5 || bnd)
			continue;
		found = 1;
		uint8_t *mask = calloc(m->nhexes, 1);
		for (int j = 1; j < 5; j++)
			mask[hs[j]] = 1;
		struct hex_mesh *c = hex_mesh_clone(m);
		size_t bad0 = bad_valences(m);
		if (hex_pillow(c, mask, NULL, &err) == HEX_OK) {
			CHECK_EQ(check_counted_edges(m, mask, c), 0);
			CHECK(bad_valences(c) > bad0);
		}
		hex_mesh_free(c);
		c = hex_mesh_clone(m);
		struct hex_pillow_adjustment adj;
		CHECK_EQ(hex_pillow_adjust(c, mask, NULL, 0, &adj, &err), HEX_OK);
		CHECK(mask[hs[0]]);
		CHECK(adj.added[HEX_PILLOW_VALENCE] >= 1);
		CHECK_EQ(adj.valence_left, 0);
		CHECK_EQ(hex_pillow(c, mask, NULL, &err), HEX_OK);
		CHECK(bad_valences(c) <= bad0);
		check_valid(c);
		hex_mesh_free(c);
		free(mask);
	}
	CHECK(found);
	free(e);
	hex_adj_free(&a0);
	hex_mesh_free(m);
}

TEST(pillow_edge_valences_equal_the_counts_on_unstructured_meshes)
{
	/* Random sets (filled until they pillow, valences not considered) of a jittered box, the
	 * pillowed box and the cube-sphere: every edge of the result has the hexes counted from
	 * the input (check_counted_edges). */
	int done = 0;
	for (int which = 0; which < 3; which++)
		for (uint64_t seed = 1; seed <= 6; seed++) {
			struct hex_mesh *m = test_mesh(which);
			uint64_t st = seed + 40;
			uint8_t *mask = calloc(m->nhexes, 1);
			for (size_t h = 0; h < m->nhexes; h++)
				mask[h] = hexi_random_unit(&st) < 0.35;
			struct hex_err err = {0};
			struct hex_mesh *c = hex_mesh_clone(m);
			if (hex_pillow_repair(c, mask, 0, 16, NULL, &err) == HEX_OK && hex_pillow(c, mask, NULL, &err) == HEX_OK) {
				CHECK_EQ(check_counted_edges(m, mask, c), 0);
				done++;
			}
			hex_mesh_free(c);
			free(mask);
			hex_mesh_free(m);
		}
	CHECK(done >= 12);
}

TEST(adjusted_sets_pillow_without_new_valences_and_the_net_is_predicted)
{
	/* Random sets adjusted by default: the adjustment's predicted change of the number of
	 * interior edges outside 3..5 equals the pillow's, it is never positive where no place
	 * is left, and on most sets no place is left. */
	int done = 0, clean = 0;
	for (int which = 0; which < 3; which++)
		for (uint64_t seed = 1; seed <= 6; seed++) {
			struct hex_mesh *m = test_mesh(which);
			uint64_t st = seed + 70;
			uint8_t *mask = calloc(m->nhexes, 1);
			for (size_t h = 0; h < m->nhexes; h++)
				mask[h] = hexi_random_unit(&st) < 0.3;
			struct hex_err err = {0};
			struct hex_pillow_adjustment a;
			struct hex_mesh *c = hex_mesh_clone(m);
			if (hex_pillow_adjust(c, mask, NULL, 0, &a, &err) == HEX_OK && hex_pillow(c, mask, NULL, &err) == HEX_OK) {
				long d = (long)bad_valences(c) - (long)bad_valences(m);
				CHECK_EQ(d, a.valence_net);
				if (a.valence_left == 0) {
					CHECK(d <= 0);
					clean++;
				}
				check_valid(c);
				done++;
			}
			hex_mesh_free(c);
			free(mask);
			hex_mesh_free(m);
		}
	CHECK(done >= 12);
	CHECK(4 * clean >= 3 * done);
	printf("# %d of %d adjusted sets pillowed with no new interior valence outside 3..5\n", clean, done);
}

int main(void)
{
	RUN(interior_block_adds_6k2_hexes_and_the_block_surface_nodes);
	RUN(block_through_the_top_adds_5k2_hexes_and_keeps_twins_on_the_surface);
	RUN(corner_block_through_moves_curve_twins_along_their_curve);
	RUN(along_boundary_closes_the_pillow_with_interior_twins);
	RUN(attached_data_is_carried_to_twins_and_new_hexes);
	RUN(two_cubes_sharing_an_edge_are_refused_and_the_mesh_is_unchanged);
	RUN(two_cubes_sharing_a_node_are_refused_as_pinched);
	RUN(a_staircase_that_folds_at_a_node_is_refused_then_filled);
	RUN(random_sets_filled_then_pillowed_are_valid);
	RUN(an_empty_or_whole_mesh_set_is_an_error);
	RUN(adjusting_two_cubes_sharing_an_edge_adds_the_other_two_hexes_at_it);
	RUN(adjusting_a_hex_pinched_to_a_block_drops_the_two_hexes_at_the_node);
	RUN(a_concave_region_pillows_as_given);
	RUN(adjusting_a_staircase_fills_the_fold);
	RUN(random_sets_adjusted_then_pillowed_are_valid_with_positive_new_hexes);
	RUN(a_tripod_set_makes_a_valence_6_edge_and_the_adjustment_fills_it);
	RUN(a_set_filling_4_of_5_hexes_at_a_valence_5_edge_takes_the_fifth);
	RUN(pillow_edge_valences_equal_the_counts_on_unstructured_meshes);
	RUN(adjusted_sets_pillow_without_new_valences_and_the_net_is_predicted);
	return DONE();
}
