/* Shaping a selection along the mesh's layers (hex_region_shape): the shaped set has no
 * concave interior edge, a structured grid's shaped ball is a box of about the ball's size,
 * a box is kept as given, growing a ball gives its bounding box, on unstructured meshes too. */
#include <math.h>
#include <stdlib.h>

#include <string.h>

#include "hex.h"
#include "region_impl.h"
#include "unit.h"

/* Concave interior edges of a set, counted from the adjacency: an edge not on the boundary
 * more than half of whose hexes are in the set, not all. */
static size_t concave_edges(const struct hex_mesh *m, const uint8_t *in)
{
	struct hex_adj a;
	struct hex_err err;
	if (hex_adj_build(&a, m, &err))
		return (size_t)-1;
	size_t n = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		const int32_t *hn = m->hex + 8 * h;
		for (int e = 0; e < 12; e++) {
			int32_t n0 = hn[hex_edge_nodes[e][0]], n1 = hn[hex_edge_nodes[e][1]];
			int32_t hs[64];
			int k = hex_adj_edge_hexes(&a, n0, n1, hs, 64), kin = 0, bnd = 0;
			if ((size_t)hs[0] != h) /* count each edge once, from its lowest hex */
				continue;
			for (int i = 0; i < k; i++)
				kin += in[hs[i]] != 0;
			hex_edge_valence(&a, n0, n1, NULL, &bnd);
			n += !bnd && kin < k && 2 * kin > k;
		}
	}
	hex_adj_free(&a);
	return n;
}

/* The ball of centroids around c (radius r) as keys and the selection mask. */
static void ball(const struct hex_mesh *m, const double c[3], double r, double *key, uint8_t *mask)
{
	for (size_t h = 0; h < m->nhexes; h++) {
		double x[3] = {0, 0, 0}, d = 0;
		for (int v = 0; v < 8; v++)
			for (int k = 0; k < 3; k++)
				x[k] += m->xyz[3 * (size_t)m->hex[8 * h + v] + k] / 8;
		for (int k = 0; k < 3; k++)
			d += (x[k] - c[k]) * (x[k] - c[k]);
		d /= r * r;
		mask[h] = d <= 1;
		key[h] = d <= 1 ? d : 2;
	}
}

static size_t count(const uint8_t *mask, size_t n)
{
	size_t k = 0;
	for (size_t i = 0; i < n; i++)
		k += mask[i] != 0;
	return k;
}

/* Cells of an n^3 grid in the set span [lo, hi] per axis; returns the bounding box's cells. */
static size_t bbox_cells(const uint8_t *mask, int n, int lo[3], int hi[3])
{
	for (int k = 0; k < 3; k++)
		lo[k] = n, hi[k] = -1;
	for (int z = 0; z < n; z++)
		for (int y = 0; y < n; y++)
			for (int x = 0; x < n; x++)
				if (mask[((size_t)z * n + y) * n + x]) {
					int p[3] = {x, y, z};
					for (int k = 0; k < 3; k++)
						lo[k] = p[k] < lo[k] ? p[k] : lo[k], hi[k] = p[k] > hi[k] ? p[k] : hi[k];
				}
	return (size_t)(hi[0] - lo[0] + 1) * (size_t)(hi[1] - lo[1] + 1) * (size_t)(hi[2] - lo[2] + 1);
}

TEST(a_grid_ball_becomes_a_box_of_about_its_size)
{
	const int n = 14;
	double size[3] = {n, n, n}, c[3] = {7, 7, 7};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(n, n, n, size, 0, 1, &err);
	double *key = malloc(m->nhexes * sizeof *key);
	uint8_t *mask = malloc(m->nhexes), *given = malloc(m->nhexes);
	for (double r = 2.5; r <= 5.0; r += 0.5) {
		ball(m, c, r, key, mask);
		memcpy(given, mask, m->nhexes);
		size_t n0 = count(mask, m->nhexes);
		CHECK(concave_edges(m, mask) > 0); /* a digital ball has steps */
		struct hex_region_shaping res;
		CHECK(hex_region_shape(m, key, mask, 0, 1, &res, &err) == HEX_OK);
		size_t n1 = count(mask, m->nhexes);
		CHECK_EQ(res.given, n0);
		CHECK_EQ(res.shaped, n1);
		CHECK_EQ(concave_edges(m, mask), 0);
		int lo[3], hi[3];
		CHECK_EQ(bbox_cells(mask, n, lo, hi), n1); /* a box of cells */
		/* about the ball's size: within the step from one box to the next larger one (at
		 * most one layer on three sides of a box inside the ball's bounding box) */
		size_t e = (size_t)(hi[0] - lo[0] + 2) * (size_t)(hi[1] - lo[1] + 2) * (size_t)(hi[2] - lo[2] + 2);
		CHECK(n1 <= 2 * n0 && n0 <= e);
		size_t added = 0, dropped = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			added += mask[h] && !given[h], dropped += !mask[h] && given[h];
		CHECK_EQ(res.added, added);
		CHECK_EQ(res.dropped, dropped);
		/* deterministic: the same selection shapes to the same set */
		uint8_t *again = malloc(m->nhexes);
		ball(m, c, r, key, again);
		CHECK(hex_region_shape(m, key, again, 0, 1, &res, &err) == HEX_OK);
		CHECK(memcmp(again, mask, m->nhexes) == 0);
		free(again);
	}
	free(key), free(mask), free(given);
	hex_mesh_free(m);
}

TEST(a_box_is_kept_and_a_grown_ball_is_its_bounding_box)
{
	const int n = 12;
	double size[3] = {n, n, n}, c[3] = {5.3, 6.1, 6.7};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(n, n, n, size, 0, 1, &err);
	double *key = malloc(m->nhexes * sizeof *key);
	uint8_t *mask = malloc(m->nhexes), *given = malloc(m->nhexes);
	/* cells [3,8) x [2,9) x [4,7): no concave edge, kept */
	for (size_t h = 0; h < m->nhexes; h++) {
		int x = (int)(h % n), y = (int)(h / n % n), z = (int)(h / n / n);
		mask[h] = x >= 3 && x < 8 && y >= 2 && y < 9 && z >= 4 && z < 7;
		key[h] = mask[h] ? 0.5 : 2;
	}
	memcpy(given, mask, m->nhexes);
	struct hex_region_shaping res;
	CHECK(hex_region_shape(m, key, mask, 0, 1, &res, &err) == HEX_OK);
	CHECK(memcmp(mask, given, m->nhexes) == 0);
	CHECK_EQ(res.shaped, 5 * 7 * 3);
	CHECK_EQ(res.added + res.dropped, 0);
	/* at half its size: a smaller box inside it, as near half as a layer of the box allows
	 * (the closure of the first k of the box's hexes fills whole rows, then whole slabs) */
	CHECK(hex_region_shape(m, key, mask, 0, 0.5, &res, &err) == HEX_OK);
	size_t half = count(mask, m->nhexes);
	CHECK_EQ(res.shaped, half);
	CHECK_EQ(concave_edges(m, mask), 0);
	{
		int lo2[3], hi2[3];
		CHECK_EQ(bbox_cells(mask, n, lo2, hi2), half);
	}
	CHECK(res.added == 0 && res.dropped == 5 * 7 * 3 - half);
	CHECK(2 * half + 2 * 5 * 7 >= 5 * 7 * 3 && 2 * half <= 5 * 7 * 3 + 2 * 5 * 7);
	memcpy(mask, given, m->nhexes);
	ball(m, c, 3.4, key, mask);
	int lo[3], hi[3];
	size_t box = bbox_cells(mask, n, lo, hi);
	CHECK(hex_region_shape(m, key, mask, 1, 1, &res, &err) == HEX_OK);
	CHECK_EQ(count(mask, m->nhexes), box);
	CHECK_EQ(res.dropped, 0);
	int lo1[3], hi1[3];
	CHECK_EQ(bbox_cells(mask, n, lo1, hi1), box);
	for (int k = 0; k < 3; k++)
		CHECK(lo1[k] == lo[k] && hi1[k] == hi[k]);
	free(key), free(mask), free(given);
	hex_mesh_free(m);
}

TEST(shaped_sets_of_unstructured_meshes_have_no_concave_edge)
{
	struct hex_err err;
	struct hex_mesh *ms[3] = {hex_gen_cubesphere(1, 6, 6, 0, 1, &err), hex_gen_ljunction(6, 1, 0, 1, &err),
	                          hex_gen_butterfly(1, 2, 4, 10, 4, 0, 1, &err)};
	int shaped = 0;
	for (int i = 0; i < 3; i++) {
		struct hex_mesh *m = ms[i];
		CHECK(m != NULL);
		if (!m)
			continue;
		double lo[3], hi[3], c[3];
		for (int k = 0; k < 3; k++)
			lo[k] = hi[k] = m->xyz[k];
		for (size_t v = 0; v < m->nnodes; v++)
			for (int k = 0; k < 3; k++) {
				double x = m->xyz[3 * v + k];
				lo[k] = x < lo[k] ? x : lo[k], hi[k] = x > hi[k] ? x : hi[k];
			}
		for (int k = 0; k < 3; k++)
			c[k] = (lo[k] + hi[k]) / 2 + 0.013 * (hi[k] - lo[k]);
		double *key = malloc(m->nhexes * sizeof *key);
		uint8_t *mask = malloc(m->nhexes);
		for (double f = 0.2; f <= 0.41; f += 0.1) {
			ball(m, c, f * (hi[0] - lo[0]), key, mask);
			size_t n0 = count(mask, m->nhexes);
			struct hex_region_shaping res;
			CHECK(hex_region_shape(m, key, mask, 0, 1, &res, &err) == HEX_OK);
			size_t n1 = count(mask, m->nhexes);
			CHECK_EQ(res.shaped, n1);
			shaped += res.seeds > 0;
			if (res.seeds) /* shaped (not kept as given): no concave edge, at most twice the size */
				CHECK(concave_edges(m, mask) == 0 && n1 <= 2 * n0 + 16);
			else
				CHECK(n1 == n0);
		}
		free(key), free(mask);
		hex_mesh_free(m);
	}
	CHECK(shaped >= 6); /* balls in these meshes have steps: most are shaped */
}

/* The first, local try (the lists of a few rings of the selection) gives the whole mesh
 * adjacency's result, and falls back to it when a closure reads past its rings: with 1 and
 * 2 rings most shapings fall back, with 8 most do not; every result is the whole one's. */
TEST(shaping_on_rings_of_the_selection_equals_shaping_on_the_whole_mesh)
{
	struct hex_err err;
	double bsize[3] = {14, 14, 14};
	struct hex_mesh *ms[3] = {hex_gen_box(14, 14, 14, bsize, 0.2, 5, &err), hex_gen_cubesphere(1, 6, 6, 0, 1, &err),
	                          hex_gen_ljunction(6, 1, 0, 1, &err)};
	int local = 0, fell = 0, runs = 0;
	for (int i = 0; i < 3; i++) {
		struct hex_mesh *m = ms[i];
		CHECK(m != NULL);
		if (!m)
			continue;
		struct hex_adj a;
		CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
		double c[3] = {0, 0, 0};
		for (size_t v = 0; v < m->nnodes; v++)
			for (int k = 0; k < 3; k++)
				c[k] += m->xyz[3 * v + k] / (double)m->nnodes;
		double span = 0;
		for (size_t v = 0; v < m->nnodes; v++)
			span = fabs(m->xyz[3 * v] - c[0]) > span ? fabs(m->xyz[3 * v] - c[0]) : span;
		double *key = malloc(m->nhexes * sizeof *key);
		uint8_t *want = malloc(m->nhexes), *got = malloc(m->nhexes);
		for (double f = 0.15; f <= 0.46; f += 0.1)
			for (int g = 0; g < 2; g++)
				for (int z = 0; z < 3; z++) {
					double size = z == 0 ? 1 : z == 1 ? 0.5 : 1.5;
					struct hex_region_shaping rw, rg;
					ball(m, c, f * span, key, want);
					CHECK(hex_region_shape_adj(m, &a, key, want, g, size, &rw, &err) == HEX_OK);
					int rings[4] = {1, 2, 3, 8};
					for (int r = 0; r < 4; r++) {
						int whole = -1;
						ball(m, c, f * span, key, got);
						CHECK(hexi_region_shape_rings(m, rings[r], key, got, g, size, &rg, &whole, &err) == HEX_OK);
						CHECK(memcmp(got, want, m->nhexes) == 0);
						CHECK(rg.given == rw.given && rg.shaped == rw.shaped && rg.added == rw.added &&
						      rg.dropped == rw.dropped && rg.seeds == rw.seeds);
						local += whole == 0, fell += whole == 1, runs++;
					}
				}
		hex_adj_free(&a);
		free(key), free(want), free(got);
		hex_mesh_free(m);
	}
	CHECK(local > runs / 4 && fell > runs / 8); /* both paths taken, often */
}

int main(void)
{
	RUN(a_grid_ball_becomes_a_box_of_about_its_size);
	RUN(a_box_is_kept_and_a_grown_ball_is_its_bounding_box);
	RUN(shaped_sets_of_unstructured_meshes_have_no_concave_edge);
	RUN(shaping_on_rings_of_the_selection_equals_shaping_on_the_whole_mesh);
	return DONE();
}
