/* Foreign formats: exact number parsing, round trips through every format, the real meshes of
 * ../shared/data against their MANIFEST, orientation repair, node merging, bad input. */
#include <stdlib.h>

#include "fmt_impl.h"
#include "hex.h"
#include "core_impl.h"
#include "unit.h"

static const char *data_dir(void)
{
	const char *d = getenv("HEXKIT_DATA");
	return d ? d : "../shared/data";
}

struct warnings {
	char text[8192];
	int n;
};

static void collect(void *ctx, const char *msg)
{
	struct warnings *w = ctx;
	size_t len = strlen(w->text);
	snprintf(w->text + len, sizeof w->text - len, "%s\n", msg);
	w->n++;
}

static struct hex_mesh *import_buf(const char *buf, size_t len, int format, struct hex_io_opts *o, struct hex_err *err)
{
	FILE *f = fmemopen((void *)buf, len, "rb");
	struct hex_mesh *m = hex_import(f, "buf", format, o, err);
	fclose(f);
	return m;
}

static char *export_buf(const struct hex_mesh *m, int format, struct hex_io_opts *o, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err = {0};
	int rc = hex_export(f, m, format, o, &err);
	fclose(f);
	if (rc) {
		printf("#   export %s: %s\n", hex_format_name(format), err.msg);
		free(buf);
		return NULL;
	}
	return buf;
}

static struct hex_mesh *sample(void)
{
	double size[3] = {3, 2, 2};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(3, 2, 2, size, 0.3, 11, &err);
	uint8_t mask[12] = {1, 1, 0, 0, 1, 0, 0, 0, 1, 1, 0, 0};
	hex_mesh_set_from_mask(m, "inner", mask);
	uint8_t rest[12];
	for (int i = 0; i < 12; i++)
		rest[i] = !mask[i];
	hex_mesh_set_from_mask(m, "outer", rest);
	hex_mesh_add_history(m, "test", 0, NULL);
	return m;
}

TEST(number_parser_is_exact)
{
	uint64_t st = 5;
	char buf[64];
	for (int i = 0; i < 300000; i++) {
		double v = (hexi_random_unit(&st) - 0.5) * pow(10, (int)(hexi_random_unit(&st) * 40) - 20);
		const char *fmt = i % 3 == 0 ? "%.17g" : i % 3 == 1 ? "%.15g" : "%.6e";
		snprintf(buf, sizeof buf, fmt, v);
		double a, b = strtod(buf, NULL);
		const char *e = hexfmt_parse_f64(buf, &a);
		CHECK(e && *e == 0);
		if (memcmp(&a, &b, sizeof a) != 0) {
			printf("#   %s parsed as %.17g, strtod %.17g\n", buf, a, b);
			CHECK(0);
			break;
		}
	}
	double v;
	CHECK(hexfmt_parse_f64("-0", &v) && signbit(v));
	CHECK(hexfmt_parse_f64("1.5E+3", &v) && v == 1500);
	CHECK(hexfmt_parse_f64("abc", &v) == NULL);
}

/* The bulk reader (8-digit steps, refills of the window) against strtod on 200k numbers. */
TEST(bulk_reader_is_exact)
{
	enum { N = 200000 };
	char *text = malloc((size_t)N * 32), *p = text;
	double *want = malloc(N * sizeof *want), *got = malloc(N * sizeof *got);
	uint64_t st = 9;
	for (int i = 0; i < N; i++) {
		double v = (hexi_random_unit(&st) - 0.3) * pow(10, (int)(hexi_random_unit(&st) * 12) - 6);
		p += sprintf(p, i % 4 == 3 ? "%.17g\n" : "%.17g ", v);
	}
	/* want from the text itself, token by token */
	char *q = text;
	for (int i = 0; i < N; i++)
		want[i] = strtod(q, &q);
	FILE *f = fmemopen(text, (size_t)(p - text), "rb");
	struct hexfmt_lex l;
	struct hex_err err = {0};
	CHECK(hexfmt_lex_init(&l, f, "bulk", &err) == HEX_OK);
	CHECK(hexfmt_f64s(&l, got, N, "a number") == 0);
	CHECK(memcmp(got, want, N * sizeof *got) == 0);
	CHECK_EQ(l.line, N / 4); /* the line of the last number: its newline is not consumed */
	hexfmt_lex_free(&l);
	fclose(f);
	free(text), free(want), free(got);
}

TEST(detection_by_content)
{
	static const struct {
		const char *text;
		int format;
	} cases[] = {{"# vtk DataFile Version 2.0\n", HEX_FORMAT_VTK},
	             {"<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\">", HEX_FORMAT_VTU},
	             {"$MeshFormat\n2.2 0 8\n", HEX_FORMAT_MSH22},
	             {"$MeshFormat\n4.1 0 8\n", HEX_FORMAT_MSH41},
	             {" MeshVersionFormatted 2\n", HEX_FORMAT_MEDIT},
	             {"MFEM mesh v1.0\n", HEX_FORMAT_MFEM},
	             {"OVM ASCII\n", HEX_FORMAT_OVM},
	             {"*Heading\n", HEX_FORMAT_ABAQUS},
	             {"# a UCD file\n8 1 0 0 0\n", HEX_FORMAT_UCD},
	             {"hexmesh 1 text\n", HEX_FORMAT_NATIVE},
	             {"hello world\n", -1}};
	for (size_t i = 0; i < sizeof cases / sizeof *cases; i++)
		CHECK_EQ(hex_format_detect(cases[i].text, strlen(cases[i].text)), cases[i].format);
	CHECK_EQ(hex_format_from_path("a/b.inp"), HEX_FORMAT_ABAQUS);
	CHECK_EQ(hex_format_from_path("a.d/b"), HEX_FORMAT_NATIVE);
	CHECK_EQ(hex_format_parse("msh"), HEX_FORMAT_MSH41);
}

/* Round trip through fmt: counts, coordinates and connectivity bit-exact, hex sets kept. */
static void round_trip(int format, int binary, int keeps_sets)
{
	struct hex_mesh *m = sample();
	struct warnings w = {"", 0};
	struct hex_io_opts o;
	hex_io_defaults(&o);
	o.binary = binary;
	o.warn = collect, o.warn_ctx = &w;
	size_t len;
	char *buf = export_buf(m, format, &o, &len);
	CHECK(buf != NULL);
	if (!buf) {
		hex_mesh_free(m);
		return;
	}
	struct hex_err err = {0};
	struct hex_mesh *r = import_buf(buf, len, HEX_FORMAT_AUTO, &o, &err);
	if (!r)
		printf("#   %s: %s\n", hex_format_name(format), err.msg);
	CHECK(r != NULL);
	if (r) {
		CHECK_EQ(r->nnodes, m->nnodes);
		CHECK_EQ(r->nhexes, m->nhexes);
		CHECK(memcmp(r->xyz, m->xyz, 3 * m->nnodes * sizeof *m->xyz) == 0);
		CHECK(memcmp(r->hex, m->hex, 8 * m->nhexes * sizeof *m->hex) == 0);
		if (keeps_sets) {
			const struct hex_section *a = NULL, *b = NULL;
			for (size_t i = 0; i < r->nsections; i++)
				if (hexfmt_is_set(&r->sections[i], HEX_ATTACH_HEXID)) {
					if (!a)
						a = &r->sections[i];
					else if (!b)
						b = &r->sections[i];
				}
			CHECK(a && b && strcmp(a->name, "inner") == 0 && strcmp(b->name, "outer") == 0);
			const struct hex_section *s = hex_mesh_find(m, "set", "inner");
			CHECK(a && a->count == s->count && memcmp(a->i32, s->i32, s->count * sizeof *s->i32) == 0);
		}
		/* Nothing dropped in silence: the history at least is named. */
		CHECK(w.n >= 1 && strstr(w.text, "history"));
	}
	free(buf);
	hex_mesh_free(m);
	hex_mesh_free(r);
}

TEST(round_trip_vtk) { round_trip(HEX_FORMAT_VTK, 0, 1); }
TEST(round_trip_vtk_binary) { round_trip(HEX_FORMAT_VTK, 1, 1); }
TEST(round_trip_vtu) { round_trip(HEX_FORMAT_VTU, 0, 1); }
TEST(round_trip_vtu_binary) { round_trip(HEX_FORMAT_VTU, 1, 1); }
TEST(round_trip_medit) { round_trip(HEX_FORMAT_MEDIT, 0, 1); }
TEST(round_trip_msh22) { round_trip(HEX_FORMAT_MSH22, 0, 1); }
TEST(round_trip_msh41) { round_trip(HEX_FORMAT_MSH41, 0, 1); }
TEST(round_trip_abaqus) { round_trip(HEX_FORMAT_ABAQUS, 0, 1); }
TEST(round_trip_mfem) { round_trip(HEX_FORMAT_MFEM, 0, 0); }
TEST(round_trip_ovm) { round_trip(HEX_FORMAT_OVM, 0, 0); }
TEST(round_trip_ucd) { round_trip(HEX_FORMAT_UCD, 0, 0); }

TEST(vtk_keeps_fields_and_geometry)
{
	struct hex_mesh *m = sample();
	struct hex_section *f = hex_mesh_add_section(m, "field", "temp", HEX_ATTACH_NODE, HEX_F64, 2, m->nnodes);
	for (size_t i = 0; i < 2 * m->nnodes; i++)
		f->f64[i] = 1.0 / (double)(i + 7);
	struct hex_section *g = hex_mesh_add_section(m, "field", "wide", HEX_ATTACH_HEX, HEX_F64, 6, m->nhexes);
	for (size_t i = 0; i < 6 * m->nhexes; i++)
		g->f64[i] = (double)i / 3;
	for (int fmt = HEX_FORMAT_VTK; fmt <= HEX_FORMAT_VTU; fmt++) {
		struct hex_io_opts o;
		hex_io_defaults(&o);
		size_t len;
		char *buf = export_buf(m, fmt, &o, &len);
		struct hex_err err;
		struct hex_mesh *r = buf ? import_buf(buf, len, HEX_FORMAT_AUTO, &o, &err) : NULL;
		CHECK(r != NULL);
		if (r) {
			const struct hex_section *a = hex_mesh_find(r, "field", "temp"), *b = hex_mesh_find(r, "field", "wide");
			const struct hex_section *ga = hex_mesh_find(m, "geometry", NULL), *gb = hex_mesh_find(r, "geometry", NULL);
			CHECK(a && a->ncomp == 2 && memcmp(a->f64, f->f64, 2 * m->nnodes * sizeof(double)) == 0);
			CHECK(b && b->ncomp == 6 && memcmp(b->f64, g->f64, 6 * m->nhexes * sizeof(double)) == 0);
			CHECK(gb && memcmp(ga->i32, gb->i32, 2 * m->nnodes * sizeof(int32_t)) == 0);
		}
		free(buf);
		hex_mesh_free(r);
	}
	hex_mesh_free(m);
}

TEST(strict_refuses_before_writing)
{
	struct hex_mesh *m = sample();
	hex_mesh_add_history(m, "test", 0, NULL);
	struct hex_io_opts o;
	hex_io_defaults(&o);
	o.strict = 1;
	char *buf = NULL;
	size_t len = 0;
	FILE *f = open_memstream(&buf, &len);
	struct hex_err err = {0};
	CHECK_EQ(hex_export(f, m, HEX_FORMAT_MEDIT, &o, &err), HEX_EREFUSED);
	fclose(f);
	CHECK_EQ(len, 0);
	CHECK(strstr(err.msg, "history") != NULL);
	free(buf);
	hex_mesh_free(m);
}

/* One MANIFEST row: file, nodes, hexes, left-handed hexes. */
struct row {
	char file[128];
	long nodes, hexes, left;
};

static int manifest(struct row *rows, int max)
{
	char path[512], line[4096];
	snprintf(path, sizeof path, "%s/real/MANIFEST.tsv", data_dir());
	FILE *f = fopen(path, "r");
	if (!f)
		return -1;
	int n = 0;
	while (fgets(line, sizeof line, f) && n < max) {
		char *col[9];
		int k = 0;
		for (char *p = line; k < 9; k++) {
			col[k] = p;
			char *t = strchr(p, '\t');
			if (!t)
				break;
			*t = 0;
			p = t + 1;
		}
		if (k < 8 || strcmp(col[0], "file") == 0)
			continue;
		snprintf(rows[n].file, sizeof rows[n].file, "%s", col[0]);
		rows[n].nodes = atol(col[6]);
		rows[n].hexes = atol(col[7]);
		const char *inv = strstr(col[8], "hex_inverted_all8=");
		rows[n].left = inv ? atol(inv + 18) : 0;
		n++;
	}
	fclose(f);
	return n;
}

static struct hex_mesh *import_file(const char *path, struct hex_io_opts *o, struct hex_err *err)
{
	FILE *f = fopen(path, "rb");
	if (!f)
		return NULL;
	struct hex_mesh *m = hex_import(f, path, HEX_FORMAT_AUTO, o, err);
	fclose(f);
	return m;
}

TEST(real_meshes_match_manifest)
{
	struct row rows[64];
	int n = manifest(rows, 64);
	if (n < 0) {
		SKIP("no %s/real/MANIFEST.tsv", data_dir());
		return;
	}
	CHECK(n >= 11);
	for (int i = 0; i < n; i++) {
		char path[512];
		snprintf(path, sizeof path, "%.300s/real/%.120s", data_dir(), rows[i].file);
		struct warnings w = {"", 0};
		struct hex_io_opts o;
		hex_io_defaults(&o);
		o.warn = collect, o.warn_ctx = &w;
		struct hex_err err = {0};
		struct hex_mesh *m = import_file(path, &o, &err);
		if (!m)
			printf("#   %s: %s\n", rows[i].file, err.msg);
		CHECK(m != NULL);
		if (!m)
			continue;
		CHECK_EQ(m->nnodes, rows[i].nodes);
		CHECK_EQ(m->nhexes, rows[i].hexes);
		/* Left-handed hexes are reported with the MANIFEST's count and all come out positive. */
		if (rows[i].left) {
			char want[64];
			snprintf(want, sizeof want, ": %ld left-handed hexes reordered", rows[i].left);
			CHECK(strstr(w.text, want) != NULL);
		} else
			CHECK(strstr(w.text, "left-handed") == NULL);
		size_t bad = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			bad += hex_orientation(m, (int32_t)h) <= 0;
		CHECK_EQ(bad, 0);
		hex_mesh_free(m);
	}
}

TEST(gmsh_meshes_in_every_format)
{
	static const struct {
		const char *base;
		size_t hexes;
	} g[] = {{"swept_cylinder", 6272}, {"plate_with_holes", 3860}, {"stacked_blocks", 1519}};
	static const char *const ext[] = {".mesh", ".vtk", "_v22.msh", "_v41.msh"};
	for (int i = 0; i < 3; i++) {
		size_t nodes = 0;
		for (int e = 0; e < 4; e++) {
			char path[512];
			snprintf(path, sizeof path, "%s/gmsh/%s%s", data_dir(), g[i].base, ext[e]);
			struct hex_err err = {0};
			struct hex_io_opts o;
			hex_io_defaults(&o);
			struct hex_mesh *m = import_file(path, &o, &err);
			if (!m && !err.msg[0]) {
				SKIP("no %s", path);
				return;
			}
			CHECK(m != NULL);
			if (!m)
				continue;
			CHECK_EQ(m->nhexes, g[i].hexes);
			if (e == 0)
				nodes = m->nnodes;
			CHECK_EQ(m->nnodes, nodes); /* the four files agree */
			hex_mesh_free(m);
		}
	}
}

TEST(merge_nodes_of_gmds)
{
	char path[512];
	snprintf(path, sizeof path, "%s/real/gmds_hexa.vtk", data_dir());
	struct hex_io_opts o;
	hex_io_defaults(&o);
	struct hex_err err = {0};
	struct hex_mesh *m = import_file(path, &o, &err);
	if (!m) {
		SKIP("no %s", path);
		return;
	}
	struct hex_mesh *c = hex_mesh_clone(m);
	size_t merged = 0;
	CHECK(hex_mesh_merge_nodes(m, 1e-9, &merged, &err) == HEX_OK);
	CHECK_EQ(merged, 666);
	CHECK_EQ(m->nnodes, 5307 - 666);
	/* Every surviving hex corner keeps its coordinates (the lowest id's). */
	size_t moved = 0;
	for (size_t i = 0; i < 8 * m->nhexes; i++)
		for (int k = 0; k < 3; k++)
			moved += fabs(m->xyz[3 * (size_t)m->hex[i] + (size_t)k] - c->xyz[3 * (size_t)c->hex[i] + (size_t)k]) > 1e-9;
	CHECK_EQ(moved, 0);
	/* A tolerance larger than a hex collapses it: refused, naming the hex. */
	CHECK_EQ(hex_mesh_merge_nodes(c, 1e6, &merged, &err), HEX_EREFUSED);
	CHECK(strstr(err.msg, "collapse hex") != NULL);
	hex_mesh_free(m);
	hex_mesh_free(c);
}

TEST(merge_nodes_synthetic)
{
	/* Two unit cubes side by side with their shared face duplicated (nodes 9..12 copy 2,3,6,7). */
	struct hex_mesh *m = hex_mesh_new();
	double p[12][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1},
	                   {1, 1, 1}, {0, 1, 1}, {2, 0, 0}, {2, 1, 0}, {2, 0, 1}, {2, 1, 1}};
	for (int i = 0; i < 12; i++)
		hex_mesh_add_node(m, p[i][0], p[i][1], p[i][2]);
	int dup[4] = {1, 2, 5, 6};
	for (int i = 0; i < 4; i++)
		hex_mesh_add_node(m, p[dup[i]][0] + 1e-12, p[dup[i]][1], p[dup[i]][2]);
	int32_t a[8] = {0, 1, 2, 3, 4, 5, 6, 7}, b[8] = {12, 8, 9, 13, 14, 10, 11, 15};
	hex_mesh_add_hex(m, a);
	hex_mesh_add_hex(m, b);
	size_t merged;
	struct hex_err err;
	CHECK(hex_mesh_merge_nodes(m, 1e-9, &merged, &err) == HEX_OK);
	CHECK_EQ(merged, 4);
	CHECK_EQ(m->nnodes, 12);
	int32_t want[8] = {1, 8, 9, 2, 5, 10, 11, 6};
	CHECK(memcmp(m->hex + 8, want, sizeof want) == 0);
	hex_mesh_free(m);
}

/* Each bad input fails with a located message "buf:LINE: ..." (or "buf: ..."). */
TEST(bad_inputs_fail_with_located_messages)
{
	static const char *const bad[] = {
		"# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0\n1 0 0\n",
		"# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
		"CELLS 1 9\n8 0 1 2 3 4 5 6 9\nCELL_TYPES 1\n12\n",
		"# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 2 float\n0 0 nan 1 0 0\n",
		"# vtk DataFile Version 2.0\nx\nASCII\nDATASET STRUCTURED_POINTS\n",
		"# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 8 float\n0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1\n"
		"CELLS 1 9\n8 0 1 2 3 4 5 6 7\nCELL_TYPES 2\n12 12\n",
		"MeshVersionFormatted 2\nDimension 3\nVertices\n2\n0 0 0 0\n",
		"MeshVersionFormatted 2\nDimension 3\nVertices\n1\n0 0 0 0\nHexahedra\n1\n1 2 3 4 5 6 7 8 0\n",
		"MeshVersionFormatted 2\nDimension 3\nBogus\n",
		"$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 1 1 1\n3 1 0 1\n1\n0 0 0\n$EndNodes\n$Elements\n1 1 1 1\n3 1 5 1\n1 1 2 3 4 5 6 7 8\n$EndElements\n",
		"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0\n",
		"$MeshFormat\n2.2 1 8\n$EndMeshFormat\n",
		"*Node\n1, 0, 0, 0\n*Element, type=C3D8\n1, 1, 2, 3, 4, 5, 6, 7, 8\n",
		"*Node\n1, 0, x, 0\n",
		"MFEM mesh v1.0\ndimension\n3\nelements\n1\n1 5 0 1 2 3 4 5 6 7\nboundary\n0\nvertices\n2\n3\n0 0 0\n1 0 0\n",
		"OVM ASCII\nVertices\n1\n0 0 0\nEdges\n1\n0 5\n",
		"2 1 0 0 0\n1 0 0 0\n2 1 0 0\n1 1 hex 1 2 3 4 5 6 7 8\n",
		"garbage\n"};
	for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
		struct hex_io_opts o;
		hex_io_defaults(&o);
		struct hex_err err = {0};
		struct hex_mesh *m = import_buf(bad[i], strlen(bad[i]), HEX_FORMAT_AUTO, &o, &err);
		CHECK(m == NULL);
		if (m)
			printf("#   case %zu accepted\n", i);
		else if (strncmp(err.msg, "buf", 3) != 0 || !strchr(err.msg, ':') || strchr(err.msg, '\n')) {
			printf("#   case %zu: unlocated message '%s'\n", i, err.msg);
			CHECK(0);
		}
		hex_mesh_free(m);
	}
}

TEST(mixed_meshes_refused_or_dropped)
{
	const char *s = "# vtk DataFile Version 2.0\nx\nASCII\nDATASET UNSTRUCTURED_GRID\nPOINTS 9 double\n"
	                "0 0 0 1 0 0 1 1 0 0 1 0 0 0 1 1 0 1 1 1 1 0 1 1 2 0 0\n"
	                "CELLS 3 19\n8 0 1 2 3 4 5 6 7\n4 1 8 2 5\n4 0 1 5 4\nCELL_TYPES 3\n12\n10\n9\n"
	                "CELL_DATA 3\nSCALARS mat int 1\nLOOKUP_TABLE default\n7\n8\n9\n";
	struct hex_io_opts o;
	hex_io_defaults(&o);
	struct warnings w = {"", 0};
	o.warn = collect, o.warn_ctx = &w;
	struct hex_err err = {0};
	struct hex_mesh *m = import_buf(s, strlen(s), HEX_FORMAT_AUTO, &o, &err);
	CHECK(m == NULL);
	CHECK_EQ(err.status, HEX_EREFUSED);
	CHECK(strstr(err.msg, "1 non-hex cells (1 tetra)") != NULL);
	o.drop_nonhex = 1; /* err still holds the refusal: a reader must not trip over it */
	m = import_buf(s, strlen(s), HEX_FORMAT_AUTO, &o, &err);
	if (!m)
		printf("#   %d %s\n", err.status, err.msg);
	CHECK(m != NULL);
	if (m) {
		CHECK_EQ(m->nhexes, 1);
		const struct hex_section *f = hex_mesh_find(m, "field", "mat");
		CHECK(f && f->count == 1 && f->f64[0] == 7);
		/* The quad became surface classification of its 4 nodes. */
		int32_t ent;
		CHECK_EQ(hex_mesh_node_dim(m, 0, &ent), 2);
		CHECK_EQ(hex_mesh_node_dim(m, 2, &ent), 3);
		CHECK(strstr(w.text, "dropped 1 non-hex cells") != NULL);
	}
	hex_mesh_free(m);
}

int main(void)
{
	RUN(number_parser_is_exact);
	RUN(bulk_reader_is_exact);
	RUN(detection_by_content);
	RUN(round_trip_vtk);
	RUN(round_trip_vtk_binary);
	RUN(round_trip_vtu);
	RUN(round_trip_vtu_binary);
	RUN(round_trip_medit);
	RUN(round_trip_msh22);
	RUN(round_trip_msh41);
	RUN(round_trip_abaqus);
	RUN(round_trip_mfem);
	RUN(round_trip_ovm);
	RUN(round_trip_ucd);
	RUN(vtk_keeps_fields_and_geometry);
	RUN(strict_refuses_before_writing);
	RUN(real_meshes_match_manifest);
	RUN(gmsh_meshes_in_every_format);
	RUN(merge_nodes_of_gmds);
	RUN(merge_nodes_synthetic);
	RUN(bad_inputs_fail_with_located_messages);
	RUN(mixed_meshes_refused_or_dropped);
	return DONE();
}
