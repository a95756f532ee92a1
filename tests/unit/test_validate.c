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

int main(void)
{
	RUN(validate_on_a_given_adjacency_equals_validate_for_any_thread_count);
	RUN(a_clean_box_validates_clean_on_its_adjacency);
	RUN(the_gate_check_names_what_hexquality_check_names);
	return DONE();
}
