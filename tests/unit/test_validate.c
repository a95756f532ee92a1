/* Validation on a given adjacency and on all cores: hex_mesh_validate_adj must give exactly
 * what hex_mesh_validate gives, for any thread count, and the offender flags must name the
 * pairs the counts count (one pair rule for both). */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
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
	CHECK(m->nhexes > 2 * HEX_CHUNK);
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

int main(void)
{
	RUN(validate_on_a_given_adjacency_equals_validate_for_any_thread_count);
	RUN(a_clean_box_validates_clean_on_its_adjacency);
	return DONE();
}
