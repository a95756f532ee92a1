/* The region of a local stage (libhex/region.c) against brute-force references: ring levels
 * by repeated whole-mesh sweeps over explicit node pairs, local adjacency lists against the
 * whole-mesh ones, the local check against hex_mesh_check, the digest against single-bit
 * changes, and hex_layout_apply_touched against hex_layout_apply. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "core_impl.h"
#include "region_impl.h"
#include "unit.h"

static struct hex_mesh *box(int nx, int ny, int nz, double jitter)
{
	double size[3] = {nx, ny, nz};
	struct hex_err err;
	return hex_gen_box(nx, ny, nz, size, jitter, 3, &err);
}

/* Distance in hex rings from node s, by relaxing over every pair of nodes sharing a hex. */
static void ring_distance(const struct hex_mesh *m, int32_t s, int *d)
{
	for (size_t n = 0; n < m->nnodes; n++)
		d[n] = 1000;
	d[s] = 0;
	for (int changed = 1; changed;) {
		changed = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			for (int i = 0; i < 8; i++)
				for (int j = 0; j < 8; j++) {
					int32_t a = m->hex[8 * h + i], b = m->hex[8 * h + j];
					if (d[a] + 1 < d[b])
						d[b] = d[a] + 1, changed = 1;
				}
	}
}

/* Levels from node seed, with and without the blocks' node ranges, against ring_distance;
 * the local lists against the whole-mesh ones; returns the nodes covered. */
static size_t check_levels(struct hex_mesh *m, int32_t seed, int use_blocks)
{
	int *d = malloc(m->nnodes * sizeof *d);
	uint8_t *level = malloc(m->nnodes);
	struct hexi_blocks blk = {0, NULL};
	if (use_blocks)
		CHECK_EQ(hexi_blocks_build(m, &blk), 0);
	ring_distance(m, seed, d);
	memset(level, 0xff, m->nnodes);
	level[seed] = 0;
	hexi_region_levels(m, use_blocks ? &blk : NULL, level, 3);
	int ok = 1;
	for (size_t n = 0; n < m->nnodes; n++)
		ok &= d[n] <= 3 ? level[n] == d[n] : level[n] == 0xff;
	CHECK(ok);
	struct hex_adj whole, local;
	struct hex_err err;
	CHECK_EQ(hex_adj_build(&whole, m, &err), HEX_OK);
	CHECK_EQ(hexi_adj_build_local(&local, m, use_blocks ? &blk : NULL, level, 3, &err), HEX_OK);
	size_t covered = 0;
	ok = 1;
	for (size_t n = 0; n < m->nnodes; n++) {
		int32_t len = local.off[n + 1] - local.off[n];
		if (level[n] > 3) {
			ok &= len == 0;
			continue;
		}
		covered++;
		ok &= len == whole.off[n + 1] - whole.off[n];
		ok &= len == 0 || !memcmp(local.list + local.off[n], whole.list + whole.off[n], (size_t)len * sizeof *local.list);
	}
	CHECK(ok);
	hex_adj_free(&whole), hex_adj_free(&local);
	hexi_blocks_free(&blk);
	free(d), free(level);
	return covered;
}

TEST(levels_are_ring_distances_and_local_lists_equal_whole_ones)
{
	/* An interior node's 3 rings: a 7^3 block of nodes.  A box of 188 blocks of hexes
	 * (most skipped), the same box with its hexes in a shuffled order (wide ranges: few
	 * skipped), and a small box. */
	struct hex_mesh *m = box(9, 8, 7, 0.2);
	int32_t seed = 4 * 90 + 4 * 10 + 4; /* node (4,4,4) of the 10x9x8 nodes */
	for (int b = 0; b < 2; b++)
		CHECK_EQ(check_levels(m, seed, b), (size_t)7 * 7 * 7);
	hex_mesh_free(m);
	m = box(30, 20, 20, 0.1);
	seed = 10 * 31 * 21 + 10 * 31 + 15; /* node (15,10,10) */
	for (int b = 0; b < 2; b++)
		CHECK_EQ(check_levels(m, seed, b), (size_t)7 * 7 * 7);
	uint64_t st = 11;
	for (size_t h = m->nhexes; h > 1; h--) {
		size_t k = (size_t)(hexi_random_unit(&st) * (double)h);
		int32_t t[8];
		memcpy(t, m->hex + 8 * (h - 1), sizeof t);
		memcpy(m->hex + 8 * (h - 1), m->hex + 8 * k, sizeof t);
		memcpy(m->hex + 8 * k, t, sizeof t);
	}
	for (int b = 0; b < 2; b++)
		CHECK_EQ(check_levels(m, seed, b), (size_t)7 * 7 * 7);
	hex_mesh_free(m);
}

TEST(digest_changes_with_one_bit_of_a_position_or_an_id)
{
	struct hex_mesh *m = box(5, 4, 3, 0.1);
	uint64_t d0 = hex_mesh_digest(m);
	CHECK(d0 == hex_mesh_digest(m));
	uint64_t bits;
	memcpy(&bits, &m->xyz[3 * 17 + 2], sizeof bits);
	bits ^= 1;
	memcpy(&m->xyz[3 * 17 + 2], &bits, sizeof bits);
	uint64_t d1 = hex_mesh_digest(m);
	CHECK(d1 != d0);
	bits ^= 1;
	memcpy(&m->xyz[3 * 17 + 2], &bits, sizeof bits);
	CHECK(hex_mesh_digest(m) == d0);
	int32_t t = m->hex[8 * 9 + 1]; /* two ids of a hex swapped */
	m->hex[8 * 9 + 1] = m->hex[8 * 9 + 2], m->hex[8 * 9 + 2] = t;
	CHECK(hex_mesh_digest(m) != d0);
	hex_mesh_free(m);
}

/* The local check finds what the whole check finds when the change is at the given nodes. */
TEST(local_check_finds_an_inverted_hex_at_a_moved_node_and_passes_a_valid_move)
{
	struct hex_mesh *m = box(6, 6, 6, 0.1);
	struct hex_err err;
	struct hex_gate_check c;
	int32_t n = (int32_t)(3 * 49 + 3 * 7 + 3); /* interior node (3,3,3) */
	int clean = 0;
	m->xyz[3 * n] += 0.05; /* a small move: still valid */
	CHECK_EQ(hex_mesh_check_local(m, &n, 1, HEX_CHECK_ALL, &clean, &err), HEX_OK);
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK_EQ(clean, hex_check_total(&c) == 0);
	CHECK(clean);
	m->xyz[3 * n] += 2.5; /* through its hexes' far faces: inverted */
	CHECK_EQ(hex_mesh_check_local(m, &n, 1, HEX_CHECK_ALL, &clean, &err), HEX_OK);
	CHECK_EQ(hex_mesh_check(m, NULL, HEX_CHECK_ALL, &c, &err), HEX_OK);
	CHECK(hex_check_total(&c) > 0);
	CHECK(!clean);
	m->xyz[3 * n] -= 2.5;
	/* onto another node's position: sent to the whole check */
	memcpy(m->xyz + 3 * n, m->xyz + 3 * (n + 1), 3 * sizeof *m->xyz);
	CHECK_EQ(hex_mesh_check_local(m, &n, 1, HEX_CHECK_NODES, &clean, &err), HEX_OK);
	CHECK(!clean);
	hex_mesh_free(m);
}

TEST(local_check_finds_a_duplicate_hex_made_at_the_touched_nodes)
{
	struct hex_mesh *m = box(5, 5, 5, 0);
	struct hex_err err;
	/* hex 62 becomes a copy of hex 63 (its nodes renamed): duplicates */
	memcpy(m->hex + 8 * 62, m->hex + 8 * 63, 8 * sizeof *m->hex);
	int32_t t[8];
	memcpy(t, m->hex + 8 * 63, sizeof t);
	int clean = 1;
	CHECK_EQ(hex_mesh_check_local(m, t, 8, HEX_CHECK_TOPOLOGY, &clean, &err), HEX_OK);
	CHECK(!clean);
	hex_mesh_free(m);
}

/* Layout steps carried out on the region's adjacency give the whole-mesh result, bit for
 * bit, also when the steps reach past the first region (a sheet across the whole box). */
TEST(apply_touched_equals_apply_and_lists_the_changed_nodes)
{
	for (int wide = 0; wide < 2; wide++) {
		struct hex_mesh *a = box(12, 12, 12, 0.2), *b = box(12, 12, 12, 0.2);
		struct hex_err err;
		int32_t n0 = (int32_t)(6 * 169 + 6 * 13 + 6), ext[2] = {n0, n0 + 1};
		struct hex_layout l = {0, 1, NULL, ext};
		if (!wide) { /* the set "region" holds the sheet: its 3 rings suffice */
			struct hex_section *s = hex_mesh_add_section(a, HEX_SEC_SET, "region", HEX_ATTACH_HEXID, HEX_I32, 1, 144);
			for (int i = 0; i < 144; i++)
				s->i32[i] = 12 * i + 6;
		} /* else only the edge's 3 rings: the sheet reaches past them, the region widens */
		CHECK_EQ(hex_extract_sheet(b, n0, n0 + 1, &err), HEX_OK);
		CHECK_EQ(hex_mesh_check_basic(a, "a", &err), HEX_OK);
		int32_t *t = NULL;
		size_t nt = 0;
		CHECK_EQ(hex_layout_apply_touched(a, &l, HEX_LAYOUT_EXTRACT, 1, &t, &nt, &err), HEX_OK);
		CHECK_EQ(a->nnodes, b->nnodes);
		CHECK_EQ(a->nhexes, b->nhexes);
		CHECK(!memcmp(a->xyz, b->xyz, 3 * a->nnodes * sizeof *a->xyz));
		CHECK(!memcmp(a->hex, b->hex, 8 * a->nhexes * sizeof *a->hex));
		CHECK_EQ(nt, (size_t)13 * 13); /* the merged nodes: one side of the sheet */
		int ok = 1;
		for (size_t i = 1; i < nt; i++)
			ok &= t[i - 1] < t[i];
		CHECK(ok);
		free(t);
		hex_mesh_free(a), hex_mesh_free(b);
	}
}

int main(void)
{
	RUN(levels_are_ring_distances_and_local_lists_equal_whole_ones);
	RUN(digest_changes_with_one_bit_of_a_position_or_an_id);
	RUN(local_check_finds_an_inverted_hex_at_a_moved_node_and_passes_a_valid_move);
	RUN(local_check_finds_a_duplicate_hex_made_at_the_touched_nodes);
	RUN(apply_touched_equals_apply_and_lists_the_changed_nodes);
	return DONE();
}
