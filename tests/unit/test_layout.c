/* libhex layout search: element accounting from first principles, rules, refusals. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

/* Every edge of the result against the prediction (nodes carry their pre-layout ids in the
 * "oid" section); returns the mismatches. */
static size_t compare_all(const struct hex_mesh *orig, const struct hex_mesh *res, const struct hex_prediction *p)
{
	struct hex_adj ao, ar;
	struct hex_topo t;
	struct hex_err err;
	size_t bad = 0;
	hex_adj_build(&ao, orig, &err);
	hex_adj_build(&ar, res, &err);
	hex_topo_build(&t, res, &ar, &err);
	const struct hex_section *oid = hex_mesh_find(res, "oid", NULL);
	for (size_t e = 0; e < t.nedges; e++) {
		int32_t u = oid->i32[t.edge[2 * e]], v = oid->i32[t.edge[2 * e + 1]];
		int nh, b, f = hex_edge_valence(&ar, t.edge[2 * e], t.edge[2 * e + 1], &nh, &b);
		const struct hex_pred_edge *pe = NULL;
		int32_t a = u < v ? u : v, c = u < v ? v : u;
		for (size_t i = 0; i < p->nedges && !pe; i++)
			if (p->edges[i].a == a && p->edges[i].b == c)
				pe = &p->edges[i];
		int pf, ph, pb;
		if (pe)
			pf = pe->faces, ph = pe->hexes, pb = pe->boundary;
		else if ((pf = hex_edge_valence(&ao, u, v, &ph, &pb)), ph == 0)
			pf = -1;
		bad += pf != f || ph != nh || (pb != 0) != (b != 0);
	}
	hex_topo_free(&t);
	hex_adj_free(&ao);
	hex_adj_free(&ar);
	return bad;
}

/* A region [x0, x0+n) x [k, k+n)^2 of an (n+2k)-cube box, pillowed (x0 = 0: it touches the
 * boundary face x = 0 and the pillow passes through it). */
static struct hex_mesh *pillowed_at(int n, int k, int x0)
{
	int m = n + 2 * k;
	double size[3] = {m, m, m};
	struct hex_err err;
	struct hex_mesh *b = hex_gen_box(m, m, m, size, 0, 1, &err);
	uint8_t *mask = calloc(b->nhexes, 1);
	for (int z = k; z < k + n; z++)
		for (int y = k; y < k + n; y++)
			for (int x = x0; x < x0 + n; x++)
				mask[(size_t)z * m * m + (size_t)y * m + x] = 1;
	struct hex_pillow_opts po;
	hex_pillow_defaults(&po);
	CHECK(hex_pillow(b, mask, &po, &err) == HEX_OK);
	free(mask);
	return b;
}

TEST(chords_and_pieces_of_a_pillowed_box)
{
	/* Interior n^3 region: Q is a cube of 6n^2 quads; its chords are the 3n rings of 4n quads
	 * (one per layer and direction), every pillow hex on two; each piece is one layer of n^2
	 * region hexes bounded by its one ring. */
	for (int n = 6; n <= 8; n += 2) {
		struct hex_mesh *m = pillowed(n, 2);
		struct hex_layout_opts o;
		hex_layout_defaults(&o);
		o.chords_only = 1;
		struct hex_layout l;
		struct hex_layout_report r;
		struct hex_err err;
		int rc = hex_layout_find(m, &o, &l, &r, &err);
		CHECK(rc == HEX_OK || rc == HEX_EREFUSED);
		CHECK_EQ(r.nchords, 3 * n);
		CHECK_EQ(r.nchords_ok, 3 * n);
		CHECK_EQ(r.nrings, 3 * n);
		CHECK_EQ(r.chord_hexes, 2 * 6 * n * n);
		CHECK_EQ(r.npieces, 3 * n);
		CHECK_EQ(r.npieces_ok, 3 * n);
		if (rc == HEX_OK)
			hex_layout_free(&l);
		hex_mesh_free(m);
	}
	/* A region on the boundary face x = 0: Q has 5n^2 quads; the n x-layers still give rings
	 * of 4n, the y- and z-layers open chords of 3n ending on the boundary.  The ring of the
	 * layer on the boundary runs along it (its hexes have boundary faces): not usable. */
	int n = 6;
	struct hex_mesh *m = pillowed_at(n, 2, 0);
	struct hex_layout_opts o;
	hex_layout_defaults(&o);
	o.chords_only = 1;
	struct hex_layout l;
	struct hex_layout_report r;
	struct hex_err err;
	int rc = hex_layout_find(m, &o, &l, &r, &err);
	CHECK(rc == HEX_OK || rc == HEX_EREFUSED);
	CHECK_EQ(r.pillow_now, 5 * n * n);
	CHECK_EQ(r.nchords, 3 * n);
	CHECK_EQ(r.nrings, n);
	CHECK_EQ(r.chord_hexes, n * 4 * n + 2 * n * 3 * n);
	CHECK_EQ(r.nchords_ok, 3 * n - 1);
	CHECK_EQ(r.npieces, 3 * n);
	CHECK_EQ(r.npieces_ok, 3 * n - 1);
	if (rc == HEX_OK)
		hex_layout_free(&l);
	hex_mesh_free(m);
}

TEST(a_chord_layout_is_exact_predicted_equals_actual)
{
	/* The chord search alone on an interior 8^3 region: what it removes is what the mesh
	 * loses, and the predictor's valence for every edge is the result's. */
	struct hex_mesh *m = pillowed(8, 2);
	struct hex_section *s = hex_mesh_add_section(m, "oid", "-", HEX_ATTACH_NODE, HEX_I32, 1, m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		s->i32[i] = (int32_t)i;
	struct hex_layout_opts o;
	hex_layout_defaults(&o);
	o.chords_only = 1;
	struct hex_layout l;
	struct hex_layout_report r;
	struct hex_err err;
	CHECK(hex_layout_find(m, &o, &l, &r, &err) == HEX_OK);
	CHECK(r.chord_layout && r.predicted && r.prediction.accepted);
	CHECK(r.npieces_chosen >= 1);
	CHECK(r.net_coarsening > 0);
	/* every piece is a layer of 64, every chord a ring of 32 */
	CHECK_EQ(r.region_removed % 64, 0);
	CHECK_EQ(l.ncollapse, r.npieces_chosen);
	CHECK_EQ(r.region_removed, 64 * r.npieces_chosen);
	struct hex_prediction p;
	struct hex_predict_opts po;
	hex_predict_defaults(&po);
	CHECK(hex_predict(m, &l, &po, &p, &err) == HEX_OK);
	CHECK(p.accepted);
	struct hex_mesh *c = hex_mesh_clone(m);
	size_t before = c->nhexes;
	CHECK(hex_layout_apply(c, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err) == HEX_OK);
	CHECK_EQ(c->nhexes, before - r.mesh_removed);
	CHECK_EQ(c->nhexes, 12 * 12 * 12 - (size_t)lround(r.net_coarsening * 512));
	CHECK_EQ(compare_all(m, c, &p), 0);
	hex_prediction_free(&p);
	hex_mesh_free(c);
	hex_layout_free(&l);
	hex_mesh_free(m);
}

/* The sheets through the region's edges, counted with hex_sheet_find (distinct edge sets:
 * keyed by their least edge), against the search's count: the search walks each sheet
 * itself, keeping only its region and pillow hexes and its edges (layout.c, sheet_walk). */
static size_t sheets_through_region(const struct hex_mesh *m, int *self)
{
	struct hex_err err;
	struct hex_adj a;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	uint8_t *rm = hex_mesh_set_mask(m, "region", &err);
	CHECK(rm != NULL);
	uint64_t *key = NULL;
	size_t n = 0;
	*self = 0;
	for (size_t h = 0; h < m->nhexes; h++) {
		if (!rm[h])
			continue;
		const int32_t *hn = m->hex + 8 * h;
		for (int c = 0; c < 3; c++) {
			int e = 0;
			while (hex_edge_class[e] != c)
				e++;
			struct hex_sheet s;
			CHECK(hex_sheet_find(m, &a, hn[hex_edge_nodes[e][0]], hn[hex_edge_nodes[e][1]], &s, &err) == HEX_OK);
			uint64_t k = UINT64_MAX;
			for (size_t i = 0; i < s.nedges; i++) {
				uint64_t x = (uint64_t)(uint32_t)s.edges[2 * i] << 32 | (uint32_t)s.edges[2 * i + 1];
				k = x < k ? x : k;
			}
			*self |= s.self_intersecting;
			hex_sheet_free(&s);
			size_t j = 0;
			while (j < n && key[j] != k)
				j++;
			if (j == n) {
				key = realloc(key, (n + 1) * sizeof *key);
				key[n++] = k;
			}
		}
	}
	free(key);
	free(rm);
	hex_adj_free(&a);
	return n;
}

TEST(the_search_finds_every_sheet_hex_sheet_find_finds)
{
	struct hex_err err;
	struct hex_mesh *ms[2];
	ms[0] = pillowed(8, 2);
	/* a cube-sphere's region: its sheets leave the region and wrap around the sphere */
	ms[1] = hex_gen_cubesphere(1.0, 4, 4, 0, 1, &err);
	CHECK(ms[1] != NULL);
	{
		uint8_t *rm = hex_mesh_set_mask(ms[1], "region", &err);
		struct hex_pillow_opts po;
		hex_pillow_defaults(&po);
		CHECK(rm != NULL && hex_pillow(ms[1], rm, &po, &err) == HEX_OK);
		free(rm);
	}
	for (int i = 0; i < 2; i++) {
		int self;
		size_t want = sheets_through_region(ms[i], &self);
		CHECK(!self); /* a sheet crossing itself in the region is found once per crossing hex */
		struct hex_layout_opts o;
		hex_layout_defaults(&o);
		o.mode = HEX_LAYOUT_WOODBURY;
		struct hex_layout l;
		struct hex_layout_report r;
		int rc = hex_layout_find(ms[i], &o, &l, &r, &err);
		CHECK(rc == HEX_OK || rc == HEX_EREFUSED);
		CHECK(want > 0);
		CHECK_EQ(r.nsheets, want);
		hex_layout_free(&l);
		hex_mesh_free(ms[i]);
	}
}

int main(void)
{
	RUN(one_pass_every_other_sheet_removes_n3_over_2_minus_3n2_net);
	RUN(scored_search_is_accepted_by_the_predictor_and_deterministic);
	RUN(small_region_and_missing_sections_are_refused);
	RUN(chords_and_pieces_of_a_pillowed_box);
	RUN(a_chord_layout_is_exact_predicted_equals_actual);
	RUN(the_search_finds_every_sheet_hex_sheet_find_finds);
	return DONE();
}

