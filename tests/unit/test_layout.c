/* libhex layout search: element accounting from first principles, rules, refusals. */
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

/* An interior n^3 region in an (n+2k)^3 box, pillowed. */
static struct hex_mesh *pillowed(int n, int k)
{
	int m = n + 2 * k;
	double size[3] = {m, m, m};
	struct hex_err err;
	struct hex_mesh *b = hex_gen_box(m, m, m, size, 0, 1, &err);
	uint8_t *mask = calloc(b->nhexes, 1);
	for (int z = k; z < k + n; z++)
		for (int y = k; y < k + n; y++)
			for (int x = k; x < k + n; x++)
				mask[(size_t)z * m * m + (size_t)y * m + x] = 1;
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	CHECK(hex_pillow(b, mask, &po, &err) == HEX_OK);
	free(mask);
	return b;
}

TEST(one_pass_every_other_sheet_removes_n3_over_2_minus_3n2_net)
{
	for (int n = 8; n <= 12; n += 4) {
		struct hex_mesh *m = pillowed(n, 2);
		struct hex_layout_opts o;
		hex_layout_defaults(&o);
		o.mode = HEX_LAYOUT_WOODBURY;
		struct hex_layout l;
		struct hex_layout_report r;
		struct hex_err err;
		CHECK(hex_layout_find(m, &o, &l, &r, &err) == HEX_OK);
		CHECK_EQ(r.nfamilies, 3);
		CHECK_EQ(r.npairs, (size_t)n / 4);
		CHECK_EQ(l.ncollapse, (size_t)n / 2);
		CHECK_EQ(l.nextract, (size_t)n / 4);
		CHECK_EQ(r.region_removed, (size_t)n * n * n / 2);
		/* per pair: 2 ring columns of 4n and an extraction sheet of 2n^2 + 4n */
		CHECK_EQ(r.mesh_removed, (size_t)(n / 4) * (2 * n * n + 12 * n));
		CHECK_EQ(r.pillow_now, (size_t)6 * n * n);
		/* applied, the mesh loses exactly that */
		size_t before = m->nhexes;
		CHECK(hex_layout_apply(m, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err) == HEX_OK);
		CHECK_EQ(m->nhexes, before - r.mesh_removed);
		CHECK_EQ((long)m->nhexes - (long)(n + 4) * (n + 4) * (n + 4), -(long)n * n * n / 2 + 3L * n * n);
		hex_layout_free(&l);
		hex_mesh_free(m);
	}
}

TEST(scored_search_is_accepted_by_the_predictor_and_deterministic)
{
	struct hex_mesh *m = pillowed(8, 2);
	struct hex_layout_opts o;
	hex_layout_defaults(&o);
	struct hex_layout a, b;
	struct hex_layout_report r, s;
	struct hex_err err;
	CHECK(hex_layout_find(m, &o, &a, &r, &err) == HEX_OK);
	CHECK(hex_layout_find(m, &o, &b, &s, &err) == HEX_OK);
	CHECK(r.predicted && r.prediction.accepted);
	CHECK_EQ(r.prediction.rejected_edges, 0);
	CHECK_EQ(a.ncollapse, b.ncollapse);
	CHECK(memcmp(a.collapse, b.collapse, 4 * a.ncollapse * sizeof(int32_t)) == 0);
	CHECK(memcmp(a.extract, b.extract, 2 * a.nextract * sizeof(int32_t)) == 0);
	struct hex_prediction p;
	struct hex_predict_opts po;
	hex_predict_defaults(&po);
	CHECK(hex_predict(m, &a, &po, &p, &err) == HEX_OK);
	CHECK(p.accepted);
	hex_prediction_free(&p);
	hex_layout_free(&a);
	hex_layout_free(&b);
	hex_mesh_free(m);
}

TEST(small_region_and_missing_sections_are_refused)
{
	struct hex_mesh *m = pillowed(4, 2);
	struct hex_layout_opts o;
	hex_layout_defaults(&o);
	struct hex_layout l;
	struct hex_layout_report r;
	struct hex_err err;
	CHECK_EQ(hex_layout_find(m, &o, &l, &r, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "region too small") != NULL);
	hex_mesh_free(m);
	double size[3] = {4, 4, 4};
	m = hex_gen_box(4, 4, 4, size, 0, 1, &err);
	CHECK_EQ(hex_layout_find(m, &o, &l, &r, &err), HEX_EDATA);
	o.ratio = 1.5;
	CHECK_EQ(hex_layout_find(m, &o, &l, &r, &err), HEX_EARG);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(one_pass_every_other_sheet_removes_n3_over_2_minus_3n2_net);
	RUN(scored_search_is_accepted_by_the_predictor_and_deterministic);
	RUN(small_region_and_missing_sections_are_refused);
	return DONE();
}
