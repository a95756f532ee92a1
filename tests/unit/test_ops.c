/* libhex collapse and extraction: exact counts, valences, refusals, preserved data. */
#include <stdlib.h>

#include "hex.h"
#include "core_impl.h"
#include "ops_impl.h" /* internal: the overlay steps against the core traversals */
#include "unit.h"

static struct hex_mesh *boxn(int nx, int ny, int nz, double jitter)
{
	double size[3] = {nx, ny, nz};
	struct hex_err err;
	return hex_gen_box(nx, ny, nz, size, jitter, 7, &err);
}

static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

static int cmp_i64(const void *x, const void *y)
{
	int64_t p = *(const int64_t *)x, q = *(const int64_t *)y;
	return (p > q) - (p < q);
}

/* Node (i,j,k) of an NX x NY x NZ box. */
static int32_t nid(int nx, int ny, int i, int j, int k)
{
	return (int32_t)(i + (nx + 1) * (j + (ny + 1) * k));
}

static void valences(const struct hex_mesh *m, struct hex_valence *v)
{
	struct hex_adj a;
	struct hex_err err;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_valence_count(m, &a, NULL, v, &err) == HEX_OK);
	hex_adj_free(&a);
}

static int valid(const struct hex_mesh *m)
{
	struct hex_validity v;
	struct hex_err err;
	if (hex_mesh_validate(m, &v, &err))
		return 0;
	return v.bad_ids + v.repeated_nodes + v.duplicates + v.nonmanifold_faces + v.nonmanifold_edges +
	           v.face_doublets + v.edge_doublets + v.inverted ==
	       0;
}

static int same_valences(const struct hex_valence *a, const struct hex_valence *b)
{
	return memcmp(a->interior, b->interior, sizeof a->interior) == 0 &&
	       memcmp(a->boundary, b->boundary, sizeof a->boundary) == 0 && a->nonmanifold == b->nonmanifold;
}

TEST(extracting_an_x_sheet_gives_a_smaller_box)
{
	for (int n = 2; n <= 5; n++) {
		struct hex_mesh *m = boxn(n, n, n, 0), *ref = boxn(n, n, n - 1, 0);
		struct hex_mesh *orig = hex_mesh_clone(m);
		struct hex_err err;
		/* The x-direction edge (1,0,0)-(2,0,0) seeds the sheet of hexes with 1 <= x <= 2. */
		int i0 = n >= 3 ? 1 : 0;
		CHECK_EQ(hex_extract_sheet(m, nid(n, n, i0, 0, 0), nid(n, n, i0 + 1, 0, 0), &err), HEX_OK);
		CHECK_EQ(m->nhexes, orig->nhexes - (size_t)(n * n));
		CHECK_EQ(m->nnodes, orig->nnodes - (size_t)((n + 1) * (n + 1)));
		CHECK(valid(m));
		struct hex_valence va, vb;
		valences(m, &va);
		valences(ref, &vb);
		CHECK(same_valences(&va, &vb));
		/* Nodes outside the sheet: bit for bit, order kept; merged nodes at the midpoint. */
		size_t j = 0;
		int moved_ok = 1, kept_ok = 1;
		for (size_t i = 0; i < orig->nnodes; i++) {
			double *p = orig->xyz + 3 * i, *q = m->xyz + 3 * j;
			if (p[0] == i0 + 1)
				continue;
			if (p[0] == i0)
				moved_ok &= q[0] == (i0 ? i0 + 0.5 : 0.0) && q[1] == p[1] && q[2] == p[2];
			else
				kept_ok &= memcmp(p, q, 3 * sizeof *p) == 0;
			j++;
		}
		CHECK(moved_ok);
		CHECK(kept_ok);
		CHECK_EQ(j, m->nnodes);
		hex_mesh_free(m);
		hex_mesh_free(ref);
		hex_mesh_free(orig);
	}
}

TEST(extracting_a_boundary_sheet_keeps_the_corner)
{
	/* The sheet x in [0,1] of a 3-box: corners (0,..) are vertices and win over (1,..). */
	struct hex_mesh *m = boxn(3, 3, 3, 0);
	struct hex_err err;
	CHECK_EQ(hex_extract_sheet(m, nid(3, 3, 0, 0, 0), nid(3, 3, 1, 0, 0), &err), HEX_OK);
	CHECK_EQ(m->nhexes, 18);
	CHECK(valid(m));
	CHECK(m->xyz[0] == 0 && m->xyz[1] == 0 && m->xyz[2] == 0);
	int32_t ent;
	CHECK_EQ(hex_mesh_node_dim(m, 0, &ent), 0);
	hex_mesh_free(m);
}

TEST(a_column_collapse_removes_exactly_the_column)
{
	int n = 4;
	struct hex_mesh *m = boxn(n, n, n, 0);
	size_t nh = m->nhexes, nn = m->nnodes;
	struct hex_err err;
	int32_t q[4] = {nid(n, n, 1, 1, 1), nid(n, n, 2, 1, 1), nid(n, n, 2, 2, 1), nid(n, n, 1, 2, 1)};
	CHECK_EQ(hex_collapse_column(m, q, &err), HEX_OK);
	CHECK_EQ(m->nhexes, nh - (size_t)n);
	CHECK_EQ(m->nnodes, nn - (size_t)(n + 1));
	CHECK(valid(m));
	/* Lateral edges: merged 4+4-2 = 6, surviving 4-1 = 3; end sections (boundary) 2+2-2+1=3. */
	struct hex_adj a;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	int h, b;
	/* After renumbering, find nodes by position. */
	int32_t mid = -1, n1 = -1, n1b = -1, c0 = -1;
	for (size_t i = 0; i < m->nnodes; i++) {
		double *p = m->xyz + 3 * i;
		if (p[0] == 1.5 && p[1] == 1.5 && p[2] == 1)
			mid = (int32_t)i;
		if (p[0] == 1.5 && p[1] == 1.5 && p[2] == 2)
			c0 = (int32_t)i;
		if (p[0] == 2 && p[1] == 1 && p[2] == 1)
			n1 = (int32_t)i;
		if (p[0] == 2 && p[1] == 1 && p[2] == 2)
			n1b = (int32_t)i;
	}
	CHECK(mid >= 0 && c0 >= 0 && n1 >= 0 && n1b >= 0);
	CHECK_EQ(hex_edge_valence(&a, mid, c0, &h, &b), 6);
	CHECK_EQ(hex_edge_valence(&a, n1, n1b, &h, &b), 3);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

TEST(thesis_worked_example_boundary_column)
{
	/* Thesis eq. 3-4: a column ending on the boundary; cross-section edges on the boundary
	 * with 2 hexes each merge into 2+2-2*1+1 = 3 faces; eq. 3-5: an interior lateral edge of
	 * 4 hexes keeps 4-1 = 3. */
	int n = 3;
	struct hex_mesh *m = boxn(n, n, n, 0);
	struct hex_err err;
	int32_t q[4] = {nid(n, n, 1, 1, 0), nid(n, n, 2, 1, 0), nid(n, n, 2, 2, 0), nid(n, n, 1, 2, 0)};
	struct hex_adj a;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	int h1, h2, b;
	hex_edge_valence(&a, q[0], q[1], &h1, &b);
	hex_edge_valence(&a, q[1], q[2], &h2, &b);
	CHECK_EQ(h1 + h2 - 2 * 1 + 1, 3);
	hex_adj_free(&a);
	CHECK_EQ(hex_collapse_column(m, q, &err), HEX_OK);
	CHECK(valid(m));
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	int32_t mid = -1, n1 = -1, n1b = -1;
	for (size_t i = 0; i < m->nnodes; i++) {
		double *p = m->xyz + 3 * i;
		if (p[0] == 1.5 && p[1] == 1.5 && p[2] == 0)
			mid = (int32_t)i;
		if (p[0] == 2 && p[1] == 1 && p[2] == 0)
			n1 = (int32_t)i;
		if (p[0] == 2 && p[1] == 1 && p[2] == 1)
			n1b = (int32_t)i;
	}
	CHECK_EQ(hex_edge_valence(&a, mid, n1, &h1, &b), 3);
	CHECK_EQ(b, 1);
	CHECK_EQ(hex_edge_valence(&a, n1, n1b, &h1, &b), 3);
	CHECK_EQ(b, 0);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

TEST(refusals_leave_the_mesh_unchanged)
{
	struct hex_err err;
	/* Two box corner vertices: the column of a 1x1x1 box. */
	struct hex_mesh *m = boxn(1, 1, 1, 0), *c = hex_mesh_clone(m);
	int32_t q[4] = {0, 1, 3, 2};
	CHECK_EQ(hex_collapse_column(m, q, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "two vertices") != NULL);
	CHECK_EQ(m->nhexes, 1);
	CHECK(memcmp(m->xyz, c->xyz, 24 * sizeof(double)) == 0);
	hex_mesh_free(m);
	hex_mesh_free(c);
	/* Two different surfaces: the corner column of a 2x2x2 box by the other diagonal. */
	m = boxn(2, 2, 2, 0);
	int32_t q2[4] = {nid(2, 2, 1, 0, 1), nid(2, 2, 1, 1, 1), nid(2, 2, 0, 1, 1), nid(2, 2, 0, 0, 1)};
	CHECK_EQ(hex_collapse_column(m, q2, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "different") != NULL);
	CHECK_EQ(m->nhexes, 8);
	hex_mesh_free(m);
	/* Pinch: the vertical sheet of a one-layer slab. */
	m = boxn(3, 3, 1, 0);
	CHECK_EQ(hex_extract_sheet(m, nid(3, 3, 1, 1, 0), nid(3, 3, 1, 1, 1), &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "pinch") != NULL);
	CHECK_EQ(m->nhexes, 9);
	hex_mesh_free(m);
	/* Not an edge / not a quad: argument errors. */
	m = boxn(2, 2, 2, 0);
	CHECK_EQ(hex_extract_sheet(m, 0, 4, &err), HEX_EARG);
	int32_t bad[4] = {0, 1, 3, 4}; /* not in cyclic order */
	CHECK_EQ(hex_collapse_column(m, bad, &err), HEX_EARG);
	hex_mesh_free(m);
}

TEST(sets_fields_and_unknown_sections_survive)
{
	int n = 3;
	struct hex_mesh *m = boxn(n, n, n, 0.2);
	struct hex_section *f = hex_mesh_add_section(m, "field", "t", HEX_ATTACH_NODE, HEX_F64, 1, m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		f->f64[i] = (double)i;
	struct hex_section *u = hex_mesh_add_section(m, "mystery", "-", HEX_ATTACH_GLOBAL, HEX_I32, 1, 1);
	u->i32[0] = 42;
	uint8_t mask[27] = {0};
	for (int i = 0; i < 27; i++)
		mask[i] = i % 3 == 2; /* hexes with x index 2 */
	hex_mesh_set_from_mask(m, "region", mask);
	hex_mesh_add_history(m, "test", 0, NULL);
	int32_t a = nid(n, n, 1, 0, 0), b = nid(n, n, 2, 0, 0);
	struct hex_err err;
	CHECK_EQ(hex_extract_sheet(m, a, b, &err), HEX_OK);
	f = hex_mesh_find(m, "field", "t");
	CHECK(f && f->count == m->nnodes);
	CHECK(f->f64[a] == 0.5 * (a + b)); /* merged: the average, at the lower id */
	CHECK(hex_mesh_find(m, "mystery", NULL) && hex_mesh_find(m, "mystery", NULL)->i32[0] == 42);
	CHECK(hex_mesh_find(m, "history", NULL) != NULL);
	uint8_t *rm = hex_mesh_set_mask(m, "region", &err);
	CHECK(rm != NULL);
	size_t cnt = 0;
	for (size_t h = 0; rm && h < m->nhexes; h++)
		cnt += rm[h];
	CHECK_EQ(cnt, 9); /* x index 2 hexes are not in the sheet x in [1,2] */
	free(rm);
	CHECK(valid(m));
	hex_mesh_free(m);
}

TEST(a_layout_runs_in_order_on_one_overlay)
{
	/* Two x-sheets in sequence, given by ids of the original mesh: the second seed's nodes
	 * are untouched by the first, so the result is the 4 x 4 x 2... box: valences equal. */
	int n = 4;
	struct hex_mesh *m = boxn(n, n, n, 0), *ref = boxn(n, n, n - 2, 0);
	int32_t e[4] = {nid(n, n, 0, 0, 0), nid(n, n, 1, 0, 0), nid(n, n, 2, 0, 0), nid(n, n, 3, 0, 0)};
	struct hex_layout l = {0, 2, NULL, e};
	struct hex_err err;
	CHECK_EQ(hex_layout_apply(m, &l, HEX_LAYOUT_EXTRACT, &err), HEX_OK);
	CHECK_EQ(m->nhexes, (size_t)(n * n * (n - 2)));
	CHECK(valid(m));
	struct hex_valence va, vb;
	valences(m, &va);
	valences(ref, &vb);
	CHECK(same_valences(&va, &vb));
	/* The same sheet twice: the second seed edge has collapsed. */
	hex_mesh_free(m);
	m = boxn(n, n, n, 0);
	int32_t e2[4] = {nid(n, n, 1, 0, 0), nid(n, n, 2, 0, 0), nid(n, n, 1, 0, 0), nid(n, n, 2, 0, 0)};
	struct hex_layout l2 = {0, 2, NULL, e2};
	CHECK_EQ(hex_layout_apply(m, &l2, HEX_LAYOUT_EXTRACT, &err), HEX_EDATA);
	CHECK(strstr(err.msg, "extract record 2") != NULL);
	CHECK_EQ(m->nhexes, 64);
	hex_mesh_free(m);
	hex_mesh_free(ref);
}

TEST(layout_sections_round_trip)
{
	struct hex_mesh *m = boxn(2, 2, 2, 0);
	int32_t c[4] = {0, 1, 4, 3}, e[2] = {0, 1};
	struct hex_layout l = {1, 1, c, e}, r;
	struct hex_err err;
	CHECK_EQ(hex_layout_to_mesh(m, &l, &err), HEX_OK);
	CHECK_EQ(hex_layout_from_mesh(m, &r, &err), HEX_OK);
	CHECK_EQ(r.ncollapse, 1);
	CHECK_EQ(r.nextract, 1);
	CHECK(memcmp(r.collapse, c, sizeof c) == 0 && memcmp(r.extract, e, sizeof e) == 0);
	hex_layout_free(&r);
	struct hex_layout empty = {0};
	CHECK_EQ(hex_layout_to_mesh(m, &empty, &err), HEX_OK);
	CHECK(hex_mesh_find(m, HEX_SEC_COLLAPSE, NULL) == NULL);
	hex_mesh_free(m);
}

TEST(overlay_steps_match_the_core_traversals)
{
	/* On the unmodified mesh, the overlay's sheet and column are hex_sheet_find's and
	 * hex_column_find's, for every seed tried. */
	struct hex_mesh *m = boxn(5, 4, 3, 0.2);
	struct hex_adj a;
	struct hex_err err;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	struct hexi_vmesh vm;
	CHECK(hexi_vm_init(&vm, m, &a, &err) == HEX_OK);
	uint64_t rng = 99;
	for (int t = 0; t < 40; t++) {
		int32_t h = (int32_t)(hexi_random(&rng) % m->nhexes);
		const int32_t *hn = m->hex + 8 * (size_t)h;
		int e = (int)(hexi_random(&rng) % 12), f = (int)(hexi_random(&rng) % 6);
		struct hex_sheet sh;
		struct hexi_step st;
		struct hexi_check c = {0};
		int32_t x = hn[hex_edge_nodes[e][0]], y = hn[hex_edge_nodes[e][1]];
		CHECK(hex_sheet_find(m, &a, x, y, &sh, &err) == HEX_OK);
		CHECK(hexi_vm_sheet_step(&vm, x, y, &st, &c, &err) == HEX_OK);
		CHECK_EQ(st.remove.n, sh.nhexes);
		CHECK_EQ(st.pair.n / 2, sh.nedges);
		qsort(st.remove.v, st.remove.n, sizeof *st.remove.v, cmp_i32);
		CHECK(memcmp(st.remove.v, sh.hexes, sh.nhexes * sizeof *sh.hexes) == 0);
		CHECK_EQ(c.self != 0, sh.self_intersecting || sh.self_touching);
		hex_sheet_free(&sh);
		hexi_step_free(&st);
		int32_t q[4];
		for (int i = 0; i < 4; i++)
			q[i] = hn[hex_face_nodes[f][i]];
		struct hex_column col;
		struct hexi_check c2 = {0};
		CHECK(hex_column_find(m, &a, q, &col, &err) == HEX_OK);
		CHECK(hexi_vm_column_step(&vm, q, &st, &c2, &err) == HEX_OK);
		CHECK_EQ(st.remove.n, col.nhexes);
		CHECK_EQ(st.pair.n / 2, col.nsections);
		/* The same merged pairs (labels 0 and 2 of every section), in any order. */
		int64_t pa[64], pb[64];
		size_t np = col.nsections < 64 ? col.nsections : 64;
		for (size_t k = 0; k < np && 2 * k + 1 < st.pair.n; k++) {
			pa[k] = (int64_t)st.pair.v[2 * k] << 32 | st.pair.v[2 * k + 1];
			pb[k] = (int64_t)col.quad[4 * k] << 32 | col.quad[4 * k + 2];
		}
		qsort(pa, np, sizeof *pa, cmp_i64);
		qsort(pb, np, sizeof *pb, cmp_i64);
		CHECK(memcmp(pa, pb, np * sizeof *pa) == 0);
		hex_column_free(&col);
		hexi_step_free(&st);
	}
	hexi_vm_free(&vm);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(extracting_an_x_sheet_gives_a_smaller_box);
	RUN(extracting_a_boundary_sheet_keeps_the_corner);
	RUN(a_column_collapse_removes_exactly_the_column);
	RUN(thesis_worked_example_boundary_column);
	RUN(refusals_leave_the_mesh_unchanged);
	RUN(sets_fields_and_unknown_sections_survive);
	RUN(a_layout_runs_in_order_on_one_overlay);
	RUN(layout_sections_round_trip);
	RUN(overlay_steps_match_the_core_traversals);
	return DONE();
}
