/* Validation on a given adjacency and on all cores: hex_mesh_validate_adj must give exactly
 * what hex_mesh_validate gives, for any thread count, and the offender flags must name the
 * pairs the counts count (one pair rule for both). */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"
#include "unit.h"

static int same_validity(const struct hex_validity *x, const struct hex_validity *y)
{
	return x->bad_ids == y->bad_ids && x->repeated_nodes == y->repeated_nodes && x->nonfinite == y->nonfinite &&
	       x->left_handed == y->left_handed && x->inverted == y->inverted && x->duplicates == y->duplicates &&
	       x->nonmanifold_faces == y->nonmanifold_faces && x->nonmanifold_edges == y->nonmanifold_edges &&
	       x->face_doublets == y->face_doublets && x->edge_doublets == y->edge_doublets &&
	       x->first_bad == y->first_bad;
}

/* A box of more than two chunks of hexes, with duplicates of hexes `a` and `b` (in different
 * chunks) and a face doublet glued onto hex `c`, appended at the end. */
static struct hex_mesh *spoiled_box(int32_t a, int32_t b, int32_t c)
{
	double size[3] = {52, 52, 52};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(52, 52, 52, size, 0.2, 11, &err);
	int32_t q[8];
	memcpy(q, m->hex + 8 * (size_t)a, sizeof q);
	hex_mesh_add_hex(m, q);
	memcpy(q, m->hex + 8 * (size_t)b, sizeof q);
	hex_mesh_add_hex(m, q);
	/* c is at the box's corner (hex 0): a hex on its bottom and front faces, closed by two
	 * new nodes, shares two faces with it. */
	memcpy(q, m->hex + 8 * (size_t)c, sizeof q);
	q[6] = hex_mesh_add_node(m, 1, 1, 1.5);
	q[7] = hex_mesh_add_node(m, 0, 1, 1.5);
	hex_mesh_add_hex(m, q);
	return m;
}

TEST(validate_on_a_given_adjacency_equals_validate_for_any_thread_count)
{
	struct hex_mesh *m = spoiled_box(70000, 12, 0);
	CHECK(m->nhexes > 2 * HEXI_CHUNK);
	struct hex_err err;
	struct hex_validity v1, v2, vt;
	setenv("HEXKIT_THREADS", "1", 1);
	CHECK_EQ(hex_mesh_validate(m, &v1, &err), HEX_OK);
	setenv("HEXKIT_THREADS", "2", 1);
	CHECK_EQ(hex_mesh_validate(m, &v2, &err), HEX_OK);
	unsetenv("HEXKIT_THREADS");
	struct hex_adj a;
	CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
	CHECK_EQ(hex_mesh_validate_adj(m, &a, &vt, &err), HEX_OK);
	CHECK(same_validity(&v1, &v2));
	CHECK(same_validity(&v1, &vt));
	CHECK_EQ(v1.duplicates, 2);
	CHECK_EQ(v1.face_doublets, 1);
	CHECK_EQ(v1.inverted, 0);
	/* The offender flags: both hexes of every pair the counts count, nothing else. */
	uint8_t *flags = malloc(m->nhexes);
	CHECK_EQ(hex_mesh_offenders(m, &a, flags, &err), HEX_OK);
	size_t nh = m->nhexes, dup = 0, dbl = 0;
	for (size_t h = 0; h < nh; h++) {
		dup += (flags[h] & HEX_OFFENCE_DUPLICATE) != 0;
		dbl += (flags[h] & HEX_OFFENCE_FACE_DOUBLET) != 0;
	}
	CHECK_EQ(dup, 4);
	CHECK_EQ(dbl, 2);
	CHECK(flags[70000] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[12] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[nh - 3] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[nh - 2] & HEX_OFFENCE_DUPLICATE);
	CHECK(flags[0] & HEX_OFFENCE_FACE_DOUBLET);
	CHECK(flags[nh - 1] & HEX_OFFENCE_FACE_DOUBLET);
	free(flags);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

TEST(a_clean_box_validates_clean_on_its_adjacency)
{
	double size[3] = {5, 4, 3};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(5, 4, 3, size, 0.3, 2, &err);
	struct hex_adj a;
	CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
	struct hex_validity v;
	CHECK_EQ(hex_mesh_validate_adj(m, &a, &v, &err), HEX_OK);
	CHECK_EQ(v.duplicates + v.face_doublets + v.edge_doublets + v.nonmanifold_faces + v.nonmanifold_edges, 0);
	CHECK_EQ(v.inverted, 0);
	CHECK_EQ(v.first_bad, -1);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

/* The gate check (hex_mesh_check): counts and first ids from first principles on crafted
 * meshes, and the spoiled box's duplicates and doublet named as hex_mesh_offenders names them. */
TEST(the_gate_check_names_what_hexquality_check_names)
{
	double size[3] = {4, 4, 4};
	struct hex_err err;
	struct hex_gate_check c;
	struct hex_mesh *m = hex_gen_box(4, 4, 4, size, 0, 1, &err);
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	/* Node (2,2,2) (id 62) pushed to (2.9,2.9,2.9), near the far corner of hex (2,2,2) (id 42)
	 * whose corner 0 it is: that hex's corner Jacobian there turns negative. */
	m->xyz[3 * 62] = m->xyz[3 * 62 + 1] = m->xyz[3 * 62 + 2] = 2.9;
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_INVERTED], 1);
	CHECK_EQ(c.first[HEX_CK_INVERTED][0], 42);
	CHECK_EQ(hex_check_total(&c), 1);
	char msg[256];
	hex_check_describe(&c, msg, sizeof msg);
	CHECK(strcmp(msg, "1 hex inverted: 43") == 0);
	/* geometry only: the same; topology only: nothing */
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_TOPOLOGY, &c, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	hex_mesh_free(m);
	/* Two unit cubes side by side that do not share their face: 4 coinciding nodes, the first
	 * (node 9, 0-based 8) on node 2 (0-based 1); the same cubes touching at one corner only
	 * are valid. */
	for (int touch = 0; touch < 2; touch++) {
		m = hex_mesh_new();
		for (int k = 0; k < 2; k++)
			for (int z = 0; z < 2; z++)
				for (int y = 0; y < 2; y++)
					for (int x = 0; x < 2; x++)
						hex_mesh_add_node(m, x + k, y + (touch ? k : 0), z + (touch ? k : 0));
		for (int k = 0; k < 2; k++) {
			int32_t b = 8 * k, q[8] = {b, b + 1, b + 3, b + 2, b + 4, b + 5, b + 7, b + 6};
			hex_mesh_add_hex(m, q);
		}
		CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
		CHECK_EQ(c.count[HEX_CK_COINCIDENT], touch ? 0 : 4);
		if (!touch) {
			CHECK_EQ(c.first[HEX_CK_COINCIDENT][0], 8);
			CHECK_EQ(c.pair[0], 1);
			CHECK_EQ(c.pair[1], 8);
			/* nodes only: the adjacency is built for the crack faces on the way */
			CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_NODES, &c, &err), HEX_OK);
			CHECK_EQ(c.count[HEX_CK_COINCIDENT], 4);
		}
		CHECK_EQ(hex_check_total(&c) - c.count[HEX_CK_COINCIDENT], 0);
		hex_mesh_free(m);
	}
	/* The spoiled box: 2 duplicate pairs (4 hexes) and one face doublet (2 hexes). */
	m = spoiled_box(100, 90000, 0);
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_DUPLICATE], 4);
	CHECK_EQ(c.first[HEX_CK_DUPLICATE][0], 100);
	CHECK_EQ(c.count[HEX_CK_FACE_DOUBLET], 2);
	CHECK_EQ(c.first[HEX_CK_FACE_DOUBLET][0], 0);
	hex_mesh_free(m);
}

/* Node of m at (x, y, z), -1 when none. */
static int32_t node_at(const struct hex_mesh *m, double x, double y, double z)
{
	for (size_t n = 0; n < m->nnodes; n++)
		if (m->xyz[3 * n] == x && m->xyz[3 * n + 1] == y && m->xyz[3 * n + 2] == z)
			return (int32_t)n;
	return -1;
}

/* The gates' policy (hex_mesh_check_split): a 4x4x1 plate of unit cubes and one more cube
 * touching its corner hex (3,3) along the vertical edge at (4,4) only: that edge has 4 boundary
 * faces on 2 hexes, so exactly hexes 15 and 16 are non-manifold.  Refused with no policy or
 * when the operation reaches them; passed (tolerated) when the reach is the far corner, or
 * when the operation resolves non-manifold edges itself; a duplicate hex (overlapping volume)
 * is refused wherever it is.  Against the input's own offences (base), the same mesh has none
 * new, nor has it with the cube's far node moved (a touching edge is keyed by its ends); with
 * an end of the touching edge moved, both hexes' offence is new. */
TEST(the_gate_policy_tolerates_defects_away_from_the_region_and_names_new_ones)
{
	double size[3] = {4, 4, 1};
	struct hex_err err;
	struct hex_gate_check c, t;
	struct hex_mesh *m = hex_gen_box(4, 4, 1, size, 0, 1, &err);
	CHECK_EQ(m->nhexes, 16);
	int32_t q[8] = {node_at(m, 4, 4, 0), hex_mesh_add_node(m, 5, 4, 0), hex_mesh_add_node(m, 5, 5, 0),
	                hex_mesh_add_node(m, 4, 5, 0), node_at(m, 4, 4, 1), hex_mesh_add_node(m, 5, 4, 1),
	                hex_mesh_add_node(m, 5, 5, 1), hex_mesh_add_node(m, 4, 5, 1)};
	CHECK(q[0] >= 0 && q[4] >= 0);
	hex_mesh_add_hex(m, q);
	int32_t corner = -1; /* the plate's hex at (3,3): the one with node (4,4,0) */
	for (size_t h = 0; h < 16; h++)
		if (hex_local_node(m->hex + 8 * h, q[0]) >= 0)
			corner = (int32_t)h;
	CHECK(corner >= 0);
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 2);
	CHECK_EQ(c.count[HEX_CK_NONMANIFOLD], 2);
	CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][0], corner);
	CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][1], 16);
	uint8_t reach[17] = {0};
	int32_t far = -1; /* the plate's hex with node (0,0,0) */
	for (size_t h = 0; h < 16; h++)
		if (hex_local_node(m->hex + 8 * h, node_at(m, 0, 0, 0)) >= 0)
			far = (int32_t)h;
	reach[far] = 1;
	struct hex_check_policy pol = {reach, 1, NULL, 0};
	struct hex_check_base base = {0};
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, &t, &base, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 2);
	CHECK_EQ(base.n, 2);
	/* two rings from the far corner reach (2,2), which shares node (3,3) with (3,3)'s hex
	 * only at rings 3: still away; the corner's own hex in reach: refused */
	pol.rings = 2;
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	pol.rings = 3; /* (3,3) in reach, the touching cube one ring further: only its side passes */
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_NONMANIFOLD], 1);
	CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][0], corner);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 1);
	CHECK_EQ(t.first[HEX_CK_NONMANIFOLD][0], 16);
	pol.rings = 4;
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_NONMANIFOLD], 2);
	CHECK_EQ(hex_check_total(&t), 0);
	pol.handled = 1u << HEX_CK_NONMANIFOLD;
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 2);
	/* against the input's offences: nothing new; then hex 16 moved: it alone is new */
	struct hex_check_policy out = {NULL, 0, &base, 0};
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &out, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 2);
	/* the cube's far node moved: the touching edge is where it was, nothing new; the edge's
	 * upper end moved: the offence is elsewhere, new on both hexes */
	m->xyz[3 * (size_t)q[6]] += 0.25;
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &out, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(hex_check_total(&c), 0);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 2);
	m->xyz[3 * (size_t)q[4] + 2] += 0.125;
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &out, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_NONMANIFOLD], 2);
	CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][0], corner);
	CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][1], 16);
	CHECK_EQ(hex_check_total(&t), 0);
	hex_check_base_free(&base);
	/* a duplicate of the far hex, with only the other corner in reach: refused */
	memcpy(q, m->hex + 8 * (size_t)far, sizeof q);
	hex_mesh_add_hex(m, q);
	memset(reach, 0, sizeof reach);
	reach[corner] = 1;
	uint8_t reach18[18] = {0};
	memcpy(reach18, reach, sizeof reach);
	struct hex_check_policy pol2 = {reach18, 0, NULL, ~0u};
	CHECK_EQ(hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol2, &c, &t, NULL, &err), HEX_OK);
	CHECK_EQ(c.count[HEX_CK_DUPLICATE], 2);
	CHECK_EQ(c.first[HEX_CK_DUPLICATE][0], far);
	CHECK_EQ(c.first[HEX_CK_DUPLICATE][1], 17);
	/* the far hex, its duplicate and its face neighbours (1 and 4) are on faces of three
	 * hexes: refused; its diagonal neighbour (5, an edge of odd counts) and the touching pair
	 * are not: passed */
	CHECK_EQ(far, 0);
	CHECK_EQ(corner, 15);
	int32_t want_c[4] = {0, 1, 4, 17}, want_t[3] = {5, 15, 16};
	CHECK_EQ(c.count[HEX_CK_NONMANIFOLD], 4);
	CHECK_EQ(t.count[HEX_CK_NONMANIFOLD], 3);
	for (int i = 0; i < 4; i++)
		CHECK_EQ(c.first[HEX_CK_NONMANIFOLD][i], want_c[i]);
	for (int i = 0; i < 3; i++)
		CHECK_EQ(t.first[HEX_CK_NONMANIFOLD][i], want_t[i]);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(validate_on_a_given_adjacency_equals_validate_for_any_thread_count);
	RUN(a_clean_box_validates_clean_on_its_adjacency);
	RUN(the_gate_check_names_what_hexquality_check_names);
	RUN(the_gate_policy_tolerates_defects_away_from_the_region_and_names_new_ones);
	return DONE();
}
