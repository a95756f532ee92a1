/* The hexmesh format beyond the core round trip: every section kind, lenient syntax, hostile
 * input (huge counts, long lines, NUL bytes, many sections), located messages, and a writer
 * that refuses what it could not read back. */
#include <stdint.h>
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

static char *write_mem(const struct hex_mesh *m, int variant, size_t *len, int *rc)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err;
	*rc = hex_write(f, m, variant, &err);
	fclose(f);
	return buf;
}

static char *must_write(const struct hex_mesh *m, int variant, size_t *len)
{
	int rc;
	char *b = write_mem(m, variant, len, &rc);
	CHECK_EQ(rc, HEX_OK);
	return b;
}

/* A jittered box with more nodes than the reader's first allocation, and one section of every
 * attach kind and layout, with awkward values. */
static struct hex_mesh *rich_mesh(void)
{
	double size[3] = {1, 2, 3};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(16, 16, 18, size, 0.3, 11, &err);
	if (!m)
		return NULL;
	uint8_t *mask = calloc(m->nhexes, 1);
	for (size_t h = 0; h < m->nhexes; h += 3)
		mask[h] = 1;
	hex_mesh_set_from_mask(m, "thirds", mask);
	free(mask);
	struct hex_section *s = hex_mesh_add_section(m, "set", "corner_nodes", HEX_ATTACH_NODEID, HEX_I32, 1, 3);
	s->i32[0] = 0, s->i32[1] = 5, s->i32[2] = (int32_t)m->nnodes - 1;
	s = hex_mesh_add_section(m, "field", "disp", HEX_ATTACH_NODE, HEX_F64, 3, m->nnodes);
	for (size_t i = 0; i < 3 * m->nnodes; i++)
		s->f64[i] = 1.0 / (double)(i + 7) - 0.01 * (double)i;
	s->f64[0] = -0.0, s->f64[1] = 4.9e-324, s->f64[2] = 1.7976931348623157e308;
	s->f64[3] = 0.1, s->f64[4] = NAN, s->f64[5] = -INFINITY;
	s = hex_mesh_add_section(m, "field", "h", HEX_ATTACH_HEX, HEX_F64, 1, m->nhexes);
	for (size_t i = 0; i < m->nhexes; i++)
		s->f64[i] = (double)i * 1e-17;
	s = hex_mesh_add_section(m, HEX_SEC_COARSENING, "-", HEX_ATTACH_GLOBAL, HEX_I32, 2, 1);
	s->i32[0] = 12, s->i32[1] = (int32_t)m->nhexes;
	s = hex_mesh_add_section(m, HEX_SEC_COLLAPSE, "-", HEX_ATTACH_NODEID, HEX_I32, 4, 2);
	for (int i = 0; i < 8; i++)
		s->i32[i] = i * 3;
	s = hex_mesh_add_section(m, HEX_SEC_EXTRACT, "-", HEX_ATTACH_NODEID, HEX_I32, 2, 1);
	s->i32[0] = 1, s->i32[1] = 2;
	s = hex_mesh_add_section(m, "predicted_valence", "-", HEX_ATTACH_EDGE, HEX_I32, 3, 2);
	s->i32[0] = 0, s->i32[1] = 1, s->i32[2] = -3, s->i32[3] = 4, s->i32[4] = 9, s->i32[5] = INT32_MIN;
	s = hex_mesh_add_section(m, "per_hex_tags", "x", HEX_ATTACH_HEX, HEX_I32, 2, m->nhexes);
	for (size_t i = 0; i < 2 * m->nhexes; i++)
		s->i32[i] = (int32_t)(i * 2654435761u);
	s = hex_mesh_add_section(m, "hexlist", "-", HEX_ATTACH_HEXID, HEX_I32, 3, 1);
	s->i32[0] = 0, s->i32[1] = 1, s->i32[2] = (int32_t)m->nhexes - 1;
	s = hex_mesh_add_section(m, "notes", "odd\"name\\", HEX_ATTACH_GLOBAL, HEX_TEXT, 1, 5);
	const char *t[5] = {"", "# not a comment", "@end", "  leading and trailing  ", "tab\there \xc3\xa9"};
	for (int i = 0; i < 5; i++) {
		s->text[i] = malloc(strlen(t[i]) + 1);
		strcpy(s->text[i], t[i]);
	}
	hex_mesh_add_section(m, "empty", "-", HEX_ATTACH_GLOBAL, HEX_F64, 64, 0);
	hex_mesh_add_section(m, "empty_ids", "-", HEX_ATTACH_NODEID, HEX_I32, 1, 0);
	char *argv[] = {"tool", "a b", "c\nd", NULL};
	hex_mesh_add_history(m, "test_format", 3, argv);
	return m;
}

static int same_bits(const void *a, const void *b, size_t n) { return n == 0 || memcmp(a, b, n) == 0; }

static int same_mesh(const struct hex_mesh *a, const struct hex_mesh *b)
{
	if (a->nnodes != b->nnodes || a->nhexes != b->nhexes || a->nsections != b->nsections)
		return 0;
	if (!same_bits(a->xyz, b->xyz, 24 * a->nnodes) || !same_bits(a->hex, b->hex, 32 * a->nhexes))
		return 0;
	for (size_t i = 0; i < a->nsections; i++) {
		const struct hex_section *s = &a->sections[i], *t = &b->sections[i];
		if (strcmp(s->keyword, t->keyword) || strcmp(s->name, t->name) || s->attach != t->attach ||
		    s->type != t->type || s->ncomp != t->ncomp || s->count != t->count)
			return 0;
		size_t n = s->count * (size_t)s->ncomp;
		if (s->type == HEX_F64 && !same_bits(s->f64, t->f64, 8 * n))
			return 0;
		if (s->type == HEX_I32 && !same_bits(s->i32, t->i32, 4 * n))
			return 0;
		if (s->type == HEX_TEXT)
			for (size_t r = 0; r < s->count; r++)
				if (strcmp(s->text[r], t->text[r]))
					return 0;
	}
	return 1;
}

TEST(every_section_kind_round_trips)
{
	struct hex_mesh *m = rich_mesh();
	CHECK(m != NULL);
	if (!m)
		return;
	CHECK(m->nnodes > 4096);
	size_t tl, bl, tl2, bl2;
	struct hex_err err;
	char *t = must_write(m, HEX_TEXT_VARIANT, &tl);
	struct hex_mesh *a = hex_read_buffer(t, tl, "t", &err);
	CHECK(a != NULL);
	if (!a)
		return;
	char *b = must_write(a, HEX_BINARY_VARIANT, &bl);
	struct hex_mesh *c = hex_read_buffer(b, bl, "b", &err);
	CHECK(c != NULL);
	if (!c)
		return;
	char *t2 = must_write(c, HEX_TEXT_VARIANT, &tl2);
	CHECK_EQ(tl, tl2);
	CHECK(tl == tl2 && memcmp(t, t2, tl) == 0);
	/* Text is exact too: the read-back mesh equals the original bit for bit (NaN included,
	 * as its bits here are the default quiet NaN). */
	CHECK(same_mesh(m, a));
	CHECK(same_mesh(m, c));
	struct hex_mesh *d = hex_read_buffer(t2, tl2, "t2", &err);
	char *b2 = must_write(d, HEX_BINARY_VARIANT, &bl2);
	CHECK(bl == bl2 && memcmp(b, b2, bl) == 0);
	/* The binary payload is the in-memory arrays, little-endian, ids 1-based. */
	const char *nodes = strstr(b, "f64x3\n");
	CHECK(nodes && memcmp(nodes + 6, m->xyz, 24 * m->nnodes) == 0);
	free(t), free(b), free(t2), free(b2);
	hex_mesh_free(m), hex_mesh_free(a), hex_mesh_free(c), hex_mesh_free(d);
}

static struct hex_mesh *read_str(const char *s, struct hex_err *err)
{
	return hex_read_buffer(s, strlen(s), "s", err);
}

static const char *unit_cube = "hexmesh 1 text\n@nodes - node 8 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n"
                               "1 0 1\n1 1 1\n0 1 1\n@hexes - nodeid 1 i32x8\n1 2 3 4 5 6 7 8\n";

TEST(lenient_whitespace_comments_crlf)
{
	const char *s = "hexmesh 1 text\r\n# a comment\r\n\r\n@nodes  -\tnode 8   f64x3\r\n0 0 0\r\n  # inside\r\n"
	                "1 0 0\r\n\t1 1 0  \r\n0 1 0\r\n\r\n0 0 1\r\n1 0 1\r\n1.0e0 1 1\r\n0 1 1\r\n"
	                "@hexes - nodeid 1 i32x8\r\n1 2 3 4 5 6 7 8\r\n@notes - global 2 text\r\n\r\n# kept\r\n"
	                "@end\r\n\r\n# trailing comment\r\n";
	struct hex_err err;
	struct hex_mesh *m = read_str(s, &err);
	CHECK(m != NULL);
	if (!m) {
		printf("# %s\n", err.msg);
		return;
	}
	CHECK_EQ(m->nnodes, 8);
	CHECK_EQ(m->hex[7], 7);
	struct hex_section *n = hex_mesh_find(m, "notes", "-");
	CHECK(n && n->count == 2 && strcmp(n->text[0], "") == 0 && strcmp(n->text[1], "# kept") == 0);
	size_t len;
	char *out = must_write(m, HEX_TEXT_VARIANT, &len);
	const char *canon = "@notes - global 2 text\n\n# kept\n@end\n";
	CHECK(len > strlen(canon) && strcmp(out + len - strlen(canon), canon) == 0);
	CHECK(strncmp(out, unit_cube, strlen(unit_cube)) == 0);
	free(out);
	hex_mesh_free(m);
}

/* A failing read: NULL, HEX_EDATA and a message starting with want. */
static void expect_fail(const char *buf, size_t len, const char *want)
{
	struct hex_err err = {0};
	struct hex_mesh *m = hex_read_buffer(buf, len, "s", &err);
	CHECK(m == NULL);
	CHECK_EQ(err.status, HEX_EDATA);
	if (strncmp(err.msg, want, strlen(want)) != 0) {
		printf("#   message '%s'\n#   wanted  '%s...'\n", err.msg, want);
		CHECK(0);
	}
	hex_mesh_free(m);
}

static void expect_fail_str(const char *s, const char *want) { expect_fail(s, strlen(s), want); }

TEST(huge_counts_fail_without_allocating_them)
{
	/* 2e9 nodes would be 48 GB; the reader must find the data missing, not allocate it. */
	expect_fail_str("hexmesh 1 text\n@nodes - node 2000000000 f64x3\n1 2 3\n",
	                "s:3: truncated stream: section @nodes - ends after 1 of 2000000000 records");
	const char bin[] = "hexmesh 1 binary\n@nodes - node 2000000000 f64x3\n\0\0\0\0\0\0\0\0\0\0";
	expect_fail(bin, sizeof bin - 1, "s: byte 58: truncated stream: section @nodes - ends after 0 of");
	char buf[512];
	snprintf(buf, sizeof buf, "%s@notes - global 2147483646 text\nx\n", unit_cube);
	expect_fail_str(buf, "s:14: truncated stream: section @notes - ends after 1 of 2147483646");
	snprintf(buf, sizeof buf, "%s@x - global 2147483647 i32x1\n", unit_cube);
	expect_fail_str(buf, "s:13: malformed section header: count too large");
	snprintf(buf, sizeof buf, "%s@x - global 99999999999999999999999 i32x1\n", unit_cube);
	expect_fail_str(buf, "s:13: malformed section header: count too large");
}

TEST(long_lines_and_nul_bytes)
{
	size_t n = (1u << 24) + 100;
	char *big = malloc(strlen(unit_cube) + n + 64);
	int k = sprintf(big, "%s@notes - global 1 text\n", unit_cube);
	memset(big + k, 'x', n);
	strcpy(big + k + n, "\n@end\n");
	expect_fail_str(big, "s:14: line longer than 16777216 bytes");
	/* Just under the limit is fine. */
	strcpy(big + k + (1u << 24) - 10, "\n@end\n");
	struct hex_err err;
	struct hex_mesh *m = read_str(big, &err);
	CHECK(m != NULL);
	hex_mesh_free(m);
	free(big);
	char s[] = "hexmesh 1 text\n@nodes - node 1 f64x3\n0 0 0X\n@hexes - nodeid 0 i32x8\n@end\n";
	*strchr(s, 'X') = 0;
	expect_fail(s, sizeof s - 1, "s:3: NUL byte in a text line");
	char e[] = "hexmesh 1 text\n@nodes - node 0 f64x3\n@hexes - nodeid 0 i32x8\n@end\nX";
	*strchr(e, 'X') = 0;
	expect_fail(e, sizeof e - 1, "s:5: data after @end");
}

TEST(located_messages)
{
	char buf[1024];
	snprintf(buf, sizeof buf, "%s@set a hexid 1 i32x1\n1\n@set a hexid 1 i32x1\n1\n@end\n", unit_cube);
	expect_fail_str(buf, "s:15: duplicate section");
	snprintf(buf, sizeof buf, "%s@end\n", unit_cube);
	strstr(buf, "7 8\n@end")[2] = '9';
	expect_fail_str(buf, "s:12: id 9 out of range 1..8 in record 1 of @hexes -");
	snprintf(buf, sizeof buf, "%s@end\n", unit_cube);
	*strstr(buf, "1 1 0") = 'z';
	expect_fail_str(buf, "s:5: expected 3 real values in record 3 of @nodes -");
	snprintf(buf, sizeof buf, "%s@x y edge 1 i32x2\n1 9\n@end\n", unit_cube);
	expect_fail_str(buf, "s:14: id 9 out of range 1..8 in record 1 of @x y");
	snprintf(buf, sizeof buf, "%s@x y edge 1 i32x3\n1 2 9\n@end\n", unit_cube);
	struct hex_err err;
	struct hex_mesh *m = read_str(buf, &err); /* only the first two values of edge records are ids */
	CHECK(m && hex_mesh_find(m, "x", "y")->i32[2] == 9 && hex_mesh_find(m, "x", "y")->i32[1] == 1);
	hex_mesh_free(m);
	snprintf(buf, sizeof buf, "%s@collapse - nodeid 1 i32x2\n1 2\n@end\n", unit_cube);
	expect_fail_str(buf, "s:13: a collapse section must be 'nodeid' with layout i32x4");
	snprintf(buf, sizeof buf, "%s@x - global 1 i32x08\n1\n@end\n", unit_cube);
	expect_fail_str(buf, "s:13: unknown record layout");
	snprintf(buf, sizeof buf, "%s@x - global 1 text\na\rb\n@end\n", unit_cube);
	expect_fail_str(buf, "s:14: a text record holds a CR byte");
	/* Binary: located by byte offset.  Ids are checked record by record. */
	const char b[] = "hexmesh 1 binary\n@nodes - node 0 f64x3\n@hexes - nodeid 0 i32x8\n@x - global 1 text\n"
	                 "\2\0\0\0a";
	expect_fail(b, sizeof b - 1, "s: byte 87: truncated stream: section @x - ends after 0 of 1 records");
}

TEST(many_sections_and_duplicates)
{
	/* 20000 distinct sections read quickly (hashed duplicate check), then a duplicate of an
	 * early one is found. */
	size_t cap = 40 * 20001 + 512, len = 0;
	char *s = malloc(cap);
	len += (size_t)sprintf(s, "%s", unit_cube);
	for (int i = 0; i < 20000; i++)
		len += (size_t)sprintf(s + len, "@k%d n%d global 0 i32x1\n", i % 7, i);
	strcpy(s + len, "@end\n");
	struct hex_err err;
	struct hex_mesh *m = read_str(s, &err);
	CHECK(m && m->nsections == 20000);
	hex_mesh_free(m);
	sprintf(s + len, "@k5 n12 global 0 i32x1\n@end\n");
	expect_fail_str(s, "s:20013: duplicate section");
	sprintf(s + len, "@k5 n13 global 0 i32x1\n@end\n"); /* n13 was k6 */
	m = read_str(s, &err);
	CHECK(m != NULL);
	hex_mesh_free(m);
	free(s);
}

TEST(writer_refuses_unreadable_sections)
{
	struct hex_err err;
	struct hex_mesh *m = read_str("hexmesh 1 text\n@nodes - node 0 f64x3\n@hexes - nodeid 0 i32x8\n@end\n", &err);
	CHECK(m != NULL);
	if (!m)
		return;
	struct hex_section *s = hex_mesh_add_section(m, "notes", "two words", HEX_ATTACH_GLOBAL, HEX_TEXT, 1, 0);
	size_t len;
	int rc;
	char *out = write_mem(m, HEX_TEXT_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_EARG);
	free(out);
	free(s->name);
	s->name = malloc(300);
	memset(s->name, 'n', 299);
	s->name[299] = 0;
	out = write_mem(m, HEX_BINARY_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_EARG);
	free(out);
	s->name[255] = 0;
	hex_section_resize(s, 1);
	s->text[0] = malloc(8);
	strcpy(s->text[0], "a\nb");
	out = write_mem(m, HEX_TEXT_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_EARG);
	free(out);
	strcpy(s->text[0], "a b");
	out = write_mem(m, HEX_TEXT_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_OK);
	struct hex_mesh *back = hex_read_buffer(out, len, "o", &err);
	CHECK(back && same_mesh(m, back));
	free(out);
	hex_mesh_free(back);
	hex_mesh_free(m);
}

/* The writer applies the reader's rules (one place): a global f64x3 "set", a geometry with
 * dimension 7, a set with an id past the end, a node field of the wrong length are refused
 * before anything is written; each was written before and then refused by hex_read. */
TEST(writer_applies_the_readers_rules)
{
	struct hex_err err;
	double size[3] = {1, 1, 1};
	struct hex_mesh *m = hex_gen_box(2, 1, 1, size, 0, 1, &err);
	CHECK(m != NULL);
	if (!m)
		return;
	size_t len;
	int rc;
	char *out = write_mem(m, HEX_TEXT_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_OK);
	struct hex_mesh *back = hex_read_buffer(out, len, "o", &err);
	CHECK(back != NULL);
	hex_mesh_free(back);
	free(out);
	struct hex_section *g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
	CHECK(g != NULL);
	if (!g)
		return;
	for (int k = 0; k < 4; k++) {
		struct hex_section *s = NULL;
		if (k == 0)
			s = hex_mesh_add_section(m, HEX_SEC_SET, "s", HEX_ATTACH_GLOBAL, HEX_F64, 3, 1);
		else if (k == 1) {
			s = hex_mesh_add_section(m, HEX_SEC_SET, "t", HEX_ATTACH_HEXID, HEX_I32, 1, 1);
			s->i32[0] = 2; /* the hexes are 0 and 1 */
		} else if (k == 2)
			s = hex_mesh_add_section(m, HEX_SEC_FIELD, "f", HEX_ATTACH_NODE, HEX_F64, 1, m->nnodes - 1);
		else
			g->i32[0] = 7;
		for (int t = 0; t < 2; t++) {
			out = write_mem(m, t, &len, &rc);
			CHECK_EQ(rc, HEX_EARG);
			free(out);
		}
		if (s)
			hex_mesh_remove_section(m, s);
		g = hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL);
		g->i32[0] = 0;
	}
	out = write_mem(m, HEX_BINARY_VARIANT, &len, &rc);
	CHECK_EQ(rc, HEX_OK);
	back = hex_read_buffer(out, len, "o", &err);
	CHECK(back != NULL);
	hex_mesh_free(back);
	free(out);
	hex_mesh_free(m);
}

TEST(numbers_shortest_exact)
{
	struct hex_err err;
	struct hex_mesh *m = read_str("hexmesh 1 text\n@nodes - node 1 f64x3\n0.1 0.30000000000000004 -0\n"
	                              "@hexes - nodeid 0 i32x8\n@end\n",
	                              &err);
	CHECK(m != NULL);
	if (!m)
		return;
	size_t len;
	char *out = must_write(m, HEX_TEXT_VARIANT, &len);
	CHECK(strstr(out, "\n0.1 0.30000000000000004 -0\n") != NULL);
	m->xyz[0] = 1.0 / 3.0, m->xyz[1] = 2.0 / 3.0, m->xyz[2] = 1e-310;
	free(out);
	out = must_write(m, HEX_TEXT_VARIANT, &len);
	CHECK(strstr(out, "\n0.3333333333333333 0.6666666666666666 9.99999999999997e-311\n") != NULL);
	struct hex_mesh *b = hex_read_buffer(out, len, "o", &err);
	CHECK(b && same_mesh(m, b));
	free(out);
	hex_mesh_free(b);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(every_section_kind_round_trips);
	RUN(lenient_whitespace_comments_crlf);
	RUN(huge_counts_fail_without_allocating_them);
	RUN(long_lines_and_nul_bytes);
	RUN(located_messages);
	RUN(many_sections_and_duplicates);
	RUN(writer_refuses_unreadable_sections);
	RUN(writer_applies_the_readers_rules);
	RUN(numbers_shortest_exact);
	return DONE();
}
