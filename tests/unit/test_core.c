/* libhex core: container, native format round trips, adjacency, topology, valence. */
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

static struct hex_mesh *box(int n, double jitter)
{
	double size[3] = {n, n, n};
	struct hex_err err;
	return hex_gen_box(n, n, n, size, jitter, 7, &err);
}

static char *write_mem(const struct hex_mesh *m, int variant, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err;
	CHECK(hex_write(f, m, variant, &err) == HEX_OK);
	fclose(f);
	return buf;
}

TEST(text_binary_text_is_byte_identical)
{
	struct hex_mesh *m = box(3, 0.3);
	hex_mesh_add_history(m, "test", 0, NULL);
	struct hex_section *f = hex_mesh_add_section(m, "field", "t", HEX_ATTACH_NODE, HEX_F64, 2, m->nnodes);
	for (size_t i = 0; i < 2 * m->nnodes; i++)
		f->f64[i] = 1.0 / (double)(i + 3);
	uint8_t mask[27] = {1, 0, 1};
	hex_mesh_set_from_mask(m, "region", mask);
	size_t tl, bl, tl2;
	char *t = write_mem(m, HEX_TEXT_VARIANT, &tl);
	struct hex_err err;
	struct hex_mesh *a = hex_read_buffer(t, tl, "t", &err);
	CHECK(a != NULL);
	char *b = write_mem(a, HEX_BINARY_VARIANT, &bl);
	struct hex_mesh *c = hex_read_buffer(b, bl, "b", &err);
	CHECK(c != NULL);
	CHECK_EQ(c->variant, HEX_BINARY_VARIANT);
	char *t2 = write_mem(c, HEX_TEXT_VARIANT, &tl2);
	CHECK_EQ(tl, tl2);
	CHECK(memcmp(t, t2, tl) == 0);
	/* Binary is exact: coordinates survive bit for bit. */
	CHECK(memcmp(m->xyz, c->xyz, 3 * m->nnodes * sizeof(double)) == 0);
	CHECK(memcmp(m->hex, c->hex, 8 * m->nhexes * sizeof(int32_t)) == 0);
	free(t), free(b), free(t2);
	hex_mesh_free(m), hex_mesh_free(a), hex_mesh_free(c);
}

TEST(unknown_sections_survive)
{
	const char *s = "hexmesh 1 text\n@nodes - node 8 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
	                "@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n@mystuff foo global 2 i32x3\n1 2 3\n-4 5 6\n"
	                "@notes - global 1 text\nhello world\n@end\n";
	struct hex_err err;
	struct hex_mesh *m = hex_read_buffer(s, strlen(s), "s", &err);
	CHECK(m != NULL);
	if (!m)
		return;
	size_t len;
	char *out = write_mem(m, HEX_TEXT_VARIANT, &len);
	CHECK_EQ(len, strlen(s));
	CHECK(memcmp(out, s, len) == 0);
	free(out);
	hex_mesh_free(m);
}

TEST(box_valence_closed_form)
{
	/* N^3 box: 3N(N-1)^2 interior edges, all of valence 4; boundary edges: face-interior
	 * edges have 3 faces, the 12 box edges' segments 2. */
	for (int n = 1; n <= 5; n++) {
		struct hex_mesh *m = box(n, 0.2);
		struct hex_adj a;
		struct hex_err err;
		CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
		struct hex_valence v;
		CHECK(hex_valence_count(m, &a, NULL, &v, &err) == HEX_OK);
		CHECK_EQ(v.interior[4], 3 * n * (n - 1) * (n - 1));
		CHECK_EQ(v.interior_edges, 3 * n * (n - 1) * (n - 1));
		CHECK_EQ(v.boundary[2], 12 * n);
		CHECK_EQ(v.boundary[3], 6 * 2 * n * (n - 1));
		CHECK_EQ(v.nonmanifold, 0);
		struct hex_topo t;
		CHECK(hex_topo_build(&t, m, &a, &err) == HEX_OK);
		CHECK_EQ(t.nedges, 3 * n * (n + 1) * (n + 1));
		CHECK_EQ(t.nfaces, 3 * n * n * (n + 1));
		size_t bfaces = 0, ehist[8] = {0};
		for (size_t f = 0; f < t.nfaces; f++)
			bfaces += t.face_nhex[f] == 1;
		CHECK_EQ(bfaces, 6 * n * n);
		for (size_t e = 0; e < t.nedges; e++) {
			CHECK((t.edge_flag[e] & HEX_NONMANIFOLD) == 0);
			if (t.edge_nface[e] < 8)
				ehist[t.edge_nface[e]]++;
			int nh, bnd;
			int val = hex_edge_valence(&a, t.edge[2 * e], t.edge[2 * e + 1], &nh, &bnd);
			CHECK_EQ(val, t.edge_nface[e]);
			CHECK_EQ(nh, t.edge_nhex[e]);
			CHECK_EQ(bnd, (t.edge_flag[e] & HEX_BOUNDARY) ? 1 : 0);
		}
		CHECK_EQ(ehist[4], v.interior[4]);
		struct hex_validity val;
		CHECK(hex_mesh_validate(m, &val, &err) == HEX_OK);
		CHECK_EQ(val.inverted + val.duplicates + val.face_doublets + val.edge_doublets + val.nonmanifold_faces, 0);
		hex_topo_free(&t);
		hex_adj_free(&a);
		hex_mesh_free(m);
	}
}

TEST(sheet_and_column_of_a_box)
{
	struct hex_mesh *m = box(4, 0);
	struct hex_adj a;
	struct hex_err err;
	hex_adj_build(&a, m, &err);
	/* Edge from node (1,1,1) to (2,1,1): the x-sheet at i=1 has 4x4 hexes, 5x5 edges. */
	int32_t n0 = 1 + 5 + 25, n1 = n0 + 1;
	struct hex_sheet s;
	CHECK(hex_sheet_find(m, &a, n0, n1, &s, &err) == HEX_OK);
	CHECK_EQ(s.nhexes, 16);
	CHECK_EQ(s.nedges, 25);
	CHECK(!s.self_intersecting && !s.self_touching && !s.closed);
	hex_sheet_free(&s);
	/* Column through the bottom face of hex 0: 4 hexes, 5 sections, open. */
	int32_t q[4] = {0, 1, 6, 5};
	struct hex_column c;
	CHECK(hex_column_find(m, &a, q, &c, &err) == HEX_OK);
	CHECK_EQ(c.nhexes, 4);
	CHECK_EQ(c.nsections, 5);
	CHECK(!c.ring && !c.self_intersecting && !c.self_touching);
	/* Labels follow the column: label 0 of section k is node 0 + 25k. */
	for (size_t k = 0; k < c.nsections; k++)
		CHECK(c.quad[4 * k] == (int32_t)(25 * k) || c.quad[4 * k] == (int32_t)(25 * (4 - k)));
	hex_column_free(&c);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

TEST(renumber_remaps_sections)
{
	struct hex_mesh *m = box(2, 0);
	uint8_t mask[8] = {0, 1, 0, 0, 0, 0, 0, 1};
	hex_mesh_set_from_mask(m, "s", mask);
	int32_t hmap[8] = {-1, 0, 1, 2, 3, 4, 5, 6};
	struct hex_err err;
	CHECK(hex_mesh_renumber(m, NULL, m->nnodes, hmap, 7, &err) == HEX_OK);
	struct hex_section *s = hex_mesh_find(m, "set", "s");
	CHECK(s && s->count == 2 && s->i32[0] == 0 && s->i32[1] == 6);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(text_binary_text_is_byte_identical);
	RUN(unknown_sections_survive);
	RUN(box_valence_closed_form);
	RUN(sheet_and_column_of_a_box);
	RUN(renumber_remaps_sections);
	return DONE();
}
