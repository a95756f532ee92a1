/* Generators and feature classification: counts from first principles, orientation,
 * classification consistency, jitter that keeps nodes on their entities, determinism. */
#include <stdlib.h>

#include "hex.h"
#include "unit.h"

/* What the tests measure on a mesh, independently of how it was built. */
struct survey {
	size_t bfaces;          /* boundary quads */
	struct hex_valence v;   /* edge valence histogram */
	size_t not_positive;    /* hexes whose corner Jacobians are not all positive */
	size_t entities[3];     /* distinct entity ids of dimension 0, 1, 2 */
	size_t misclassified;   /* boundary node with dim 3 or interior node with dim < 3 */
	size_t invalid;         /* hex_mesh_validate: non-manifold, doublets, duplicates, inverted */
};

static void survey(const struct hex_mesh *m, struct survey *s)
{
	memset(s, 0, sizeof *s);
	struct hex_adj a;
	struct hex_topo t;
	struct hex_err err;
	CHECK(hex_adj_build(&a, m, &err) == HEX_OK);
	CHECK(hex_topo_build(&t, m, &a, &err) == HEX_OK);
	CHECK(hex_valence_count(m, &a, NULL, &s->v, &err) == HEX_OK);
	for (size_t f = 0; f < t.nfaces; f++)
		s->bfaces += t.face_nhex[f] == 1;
	for (size_t h = 0; h < m->nhexes; h++)
		s->not_positive += hex_orientation(m, (int32_t)h) != 1;
	uint8_t *seen = calloc(3 * (m->nnodes + 2), 1);
	for (size_t n = 0; n < m->nnodes; n++) {
		int32_t id;
		int d = hex_mesh_node_dim(m, (int32_t)n, &id);
		int bnd = (t.node_flag[n] & HEX_BOUNDARY) != 0;
		s->misclassified += bnd != (d < 3);
		if (d < 3 && id >= 1 && (size_t)id <= m->nnodes + 1 && !seen[(size_t)d * (m->nnodes + 2) + id]) {
			seen[(size_t)d * (m->nnodes + 2) + id] = 1;
			s->entities[d]++;
		}
	}
	free(seen);
	struct hex_validity val;
	CHECK(hex_mesh_validate(m, &val, &err) == HEX_OK);
	s->invalid = val.bad_ids + val.repeated_nodes + val.nonfinite + val.inverted + val.duplicates +
	             val.nonmanifold_faces + val.nonmanifold_edges + val.face_doublets + val.edge_doublets;
	hex_topo_free(&t);
	hex_adj_free(&a);
}

/* Hexes around an edge, summed over all edges, is 12 per hex: the identity that ties the
 * valence histogram to the hex count (valence k interior: k hexes; boundary: k-1). */
static size_t edge_hex_sum(const struct hex_valence *v)
{
	size_t s = 0;
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		s += (size_t)k * v->interior[k] + (size_t)(k > 0 ? k - 1 : 0) * v->boundary[k];
	return s;
}

static char *write_mem(const struct hex_mesh *m, size_t *len)
{
	char *buf = NULL;
	FILE *f = open_memstream(&buf, len);
	struct hex_err err;
	CHECK(hex_write(f, m, HEX_TEXT_VARIANT, &err) == HEX_OK);
	fclose(f);
	return buf;
}

static int32_t *dims_of(const struct hex_mesh *m)
{
	int32_t *d = malloc((2 * m->nnodes + 1) * sizeof *d);
	for (size_t n = 0; n < m->nnodes; n++)
		d[2 * n] = hex_mesh_node_dim(m, (int32_t)n, &d[2 * n + 1]);
	return d;
}

/* Strip the geometry, classify from dihedral angles, and compare: same dimension for every
 * node, and the entity partition equal up to renaming (a bijection of ids per dimension). */
static void check_reclassify(const struct hex_mesh *m, double angle)
{
	struct hex_mesh *c = hex_mesh_clone(m);
	hex_mesh_remove_section(c, hex_mesh_find(c, HEX_SEC_GEOMETRY, NULL));
	struct hex_err err;
	CHECK(hex_classify_features(c, angle, &err) == HEX_OK);
	int32_t *want = dims_of(m), *got = dims_of(c);
	size_t n = m->nnodes, bad = 0, badmap = 0;
	int32_t *fwd = calloc(4 * (n + 2), sizeof *fwd), *bwd = calloc(4 * (n + 2), sizeof *bwd);
	for (size_t i = 0; i < n; i++) {
		bad += want[2 * i] != got[2 * i];
		int d = want[2 * i];
		if (d == 3 || want[2 * i] != got[2 * i])
			continue;
		size_t w = (size_t)d * (n + 2) + (size_t)want[2 * i + 1], g = (size_t)d * (n + 2) + (size_t)got[2 * i + 1];
		if (!fwd[w])
			fwd[w] = got[2 * i + 1];
		if (!bwd[g])
			bwd[g] = want[2 * i + 1];
		badmap += fwd[w] != got[2 * i + 1] || bwd[g] != want[2 * i + 1];
	}
	CHECK_EQ(bad, 0);
	CHECK_EQ(badmap, 0);
	free(want), free(got), free(fwd), free(bwd);
	hex_mesh_free(c);
}

TEST(box_counts_and_classification)
{
	for (int n = 2; n <= 4; n++) { /* n >= 2: every entity has a node of its own */
		double size[3] = {2, 3, 4};
		struct hex_err err;
		struct hex_mesh *m = hex_gen_box(n, n + 1, n + 2, size, 0, 1, &err);
		int nx = n, ny = n + 1, nz = n + 2;
		CHECK_EQ(m->nnodes, (nx + 1) * (ny + 1) * (nz + 1));
		CHECK_EQ(m->nhexes, nx * ny * nz);
		struct survey s;
		survey(m, &s);
		CHECK_EQ(s.bfaces, 2 * (nx * ny + ny * nz + nx * nz));
		CHECK_EQ(s.not_positive, 0);
		CHECK_EQ(s.invalid, 0);
		CHECK_EQ(s.misclassified, 0);
		CHECK_EQ(s.entities[0], 8);
		CHECK_EQ(s.entities[1], 12);
		CHECK_EQ(s.entities[2], 6);
		check_reclassify(m, HEX_FEATURE_ANGLE_DEFAULT);
		hex_mesh_free(m);
	}
}

TEST(classify_threshold_and_replacement)
{
	double size[3] = {1, 1, 1};
	struct hex_err err;
	struct hex_mesh *m = hex_gen_box(3, 3, 3, size, 0, 1, &err);
	/* Right angles are not features above 90 degrees: one smooth closed surface. */
	CHECK(hex_classify_features(m, 95, &err) == HEX_OK);
	struct survey s;
	survey(m, &s);
	CHECK_EQ(s.entities[0], 0);
	CHECK_EQ(s.entities[1], 0);
	CHECK_EQ(s.entities[2], 1);
	CHECK_EQ(s.misclassified, 0);
	/* Replaced in place: still exactly one geometry section. */
	size_t ngeo = 0;
	for (size_t i = 0; i < m->nsections; i++)
		ngeo += strcmp(m->sections[i].keyword, HEX_SEC_GEOMETRY) == 0;
	CHECK_EQ(ngeo, 1);
	CHECK(hex_classify_features(m, 0, &err) == HEX_EARG);
	CHECK(hex_classify_features(m, 180, &err) == HEX_EARG);
	hex_mesh_free(m);
}

TEST(classify_nonmanifold_and_invalid)
{
	/* Two unit cubes sharing only the edge between nodes 3 and 7 (1-based): that edge has
	 * four boundary faces, so it is a feature; every corner is a vertex. */
	const char *txt = "hexmesh 1 text\n@nodes - node 14 f64x3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n"
	                  "0 1 1\n2 1 0\n2 2 0\n1 2 0\n2 1 1\n2 2 1\n1 2 1\n@hexes - nodeid 2 i32x8\n"
	                  "1 2 3 4 5 6 7 8\n3 9 10 11 7 12 13 14\n@end\n";
	struct hex_err err;
	struct hex_mesh *m = hex_read_buffer(txt, strlen(txt), "two", &err);
	CHECK(m != NULL);
	if (!m)
		return;
	CHECK(hex_classify_features(m, HEX_FEATURE_ANGLE_DEFAULT, &err) == HEX_OK);
	for (int32_t n = 0; n < 14; n++) {
		int32_t id;
		CHECK_EQ(hex_mesh_node_dim(m, n, &id), 0);
		CHECK_EQ(id, n + 1);
	}
	/* A hex with a repeated node is refused before any topology is built. */
	m->hex[7] = m->hex[0];
	CHECK(hex_classify_features(m, HEX_FEATURE_ANGLE_DEFAULT, &err) == HEX_EDATA);
	hex_mesh_free(m);
}

/* The O-grid section: core na x na plus 4 blocks na x nr.  V = (na+1)^2 + 4 na nr nodes,
 * F = na^2 + 4 na nr quads, E = V + F - 1 edges (Euler, a disk), 4 na on the circle. */
TEST(cylinder_counts_from_first_principles)
{
	static const int cases[][3] = {{2, 1, 2}, {4, 2, 3}, {8, 4, 16}, {5, 3, 2}};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int na = cases[c][0], nr = cases[c][1], nz = cases[c][2];
		struct hex_err err;
		struct hex_mesh *m = hex_gen_cylinder(1.5, 3, na, nr, nz, 0, 1, &err);
		CHECK(m != NULL);
		if (!m)
			continue;
		size_t V = (size_t)(na + 1) * (na + 1) + 4 * na * nr, F = (size_t)na * na + 4 * na * nr, E = V + F - 1;
		size_t B = 4 * (size_t)na;
		CHECK_EQ(m->nnodes, V * (nz + 1));
		CHECK_EQ(m->nhexes, F * nz);
		struct survey s;
		survey(m, &s);
		CHECK_EQ(s.bfaces, 2 * F + B * nz);
		/* The 4 core corners have 3 quads: their vertical edges are the valence-3 edges. */
		CHECK_EQ(s.v.interior[3], 4 * nz);
		CHECK_EQ(s.v.interior[4], nz * (V - B) - 4 * nz + (nz - 1) * (E - B));
		CHECK_EQ(s.v.boundary[2], 2 * B);
		CHECK_EQ(s.v.boundary[3], 2 * (E - B) + B * nz + B * (nz - 1));
		CHECK_EQ(s.v.nonmanifold, 0);
		CHECK_EQ(edge_hex_sum(&s.v), 12 * m->nhexes);
		CHECK_EQ(s.not_positive, 0);
		CHECK_EQ(s.invalid, 0);
		CHECK_EQ(s.misclassified, 0);
		CHECK_EQ(s.entities[0], 0);
		CHECK_EQ(s.entities[1], 2);
		CHECK_EQ(s.entities[2], 3);
		/* Side-wall nodes are on the circle of radius 1.5. */
		size_t off = 0;
		for (size_t n = 0; n < m->nnodes; n++) {
			int32_t id;
			int d = hex_mesh_node_dim(m, (int32_t)n, &id);
			double x = m->xyz[3 * n], y = m->xyz[3 * n + 1], z = m->xyz[3 * n + 2];
			int cap = z == 0 || z == 3;
			if (d == 1 || (d == 2 && !cap))
				off += fabs(sqrt(x * x + y * y) - 1.5) > 1e-12;
		}
		CHECK_EQ(off, 0);
		if (na >= 4) /* 90/na < 30 degrees: the default threshold sees the same features */
			check_reclassify(m, HEX_FEATURE_ANGLE_DEFAULT);
		struct hex_section *r = hex_mesh_find(m, HEX_SEC_SET, "region");
		CHECK(r != NULL);
		CHECK_EQ(r ? r->count : 0, F * (size_t)(nz - 2 * (nz / 4)));
		hex_mesh_free(m);
	}
}

/* The part: 7 x 3 cells, 3 with a hole (4 blocks of na x nr quads), 18 solid (na x na).
 * The section has 3 holes: V - E + F = 1 - 3; boundary edges: outer 20 na, holes 3 * 4 na;
 * 4F = 2E - B.  The boss: the inner ring (nr/2 radial) of the middle hole, nb more layers. */
TEST(part_counts_from_first_principles)
{
	static const int cases[][4] = {{8, 4, 4, 3}, {2, 2, 2, 1}, {4, 4, 2, 2}, {6, 5, 3, 2}};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int na = cases[c][0], nr = cases[c][1], nz = cases[c][2], nb = cases[c][3], nr1 = nr / 2;
		struct hex_err err;
		struct hex_mesh *m = hex_gen_part(2.0, na, nr, nz, nb, 0, 1, &err);
		CHECK(m != NULL);
		if (!m)
			continue;
		size_t F = 3 * 4 * (size_t)na * nr + 18 * (size_t)na * na, B = 32 * (size_t)na, E = (4 * F + B) / 2;
		size_t V = E - F - 2, Fb = 4 * (size_t)na * nr1, Vb = 4 * (size_t)na * (nr1 + 1), C = 4 * (size_t)na;
		CHECK_EQ(m->nhexes, F * nz + Fb * nb);
		CHECK_EQ(m->nnodes, V * (nz + 1) + Vb * nb);
		struct survey s;
		survey(m, &s);
		size_t nbf = 2 * F + B * nz + 2 * C * nb;
		CHECK_EQ(s.bfaces, nbf);
		CHECK_EQ(s.v.nonmanifold, 0);
		/* Irregular nodes: the 4 corners of each hole cell (2 O-grid quads + 3 solid cells). */
		CHECK_EQ(s.v.interior[5], 12 * (size_t)nz);
		/* Convex edges (1 hex): bottom rim, top rim but the bossed hole, the 4 vertical
		 * plate corners, the boss top's two circles.  Concave (3 hexes): the boss base. */
		size_t b2 = B + (B - C) + 4 * (size_t)nz + 2 * C, b4 = C;
		CHECK_EQ(s.v.boundary[2], b2);
		CHECK_EQ(s.v.boundary[4], b4);
		CHECK_EQ(s.v.boundary_edges, 2 * nbf);
		CHECK_EQ(s.v.interior[4], (12 * m->nhexes - 5 * 12 * (size_t)nz - b2 - 2 * (2 * nbf - b2 - b4) - 3 * b4) / 4);
		CHECK_EQ(s.v.interior_edges, s.v.interior[4] + s.v.interior[5]);
		CHECK_EQ(s.not_positive, 0);
		CHECK_EQ(s.invalid, 0);
		CHECK_EQ(s.misclassified, 0);
		if (na >= 4 && nr1 >= 2) { /* every entity has a node of its own dimension */
			CHECK_EQ(s.entities[0], 8);
			CHECK_EQ(s.entities[1], 20);
			CHECK_EQ(s.entities[2], 11);
		}
		if (na >= 4)
			check_reclassify(m, HEX_FEATURE_ANGLE_DEFAULT);
		struct hex_section *r = hex_mesh_find(m, HEX_SEC_SET, "region");
		CHECK_EQ(r ? r->count : 0, (4 * (size_t)na * nr + 8 * (size_t)na * na) * nz);
		hex_mesh_free(m);
	}
}

/* Blocks: K blocks, N cells per unit; block b is (K-b)N x (K-b)N x N cells. */
TEST(blocks_counts_from_first_principles)
{
	static const int cases[][3] = {{3, 4, 5}, {1, 2, 1}, {2, 3, 4}, {4, 4, 8}};
	for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
		int K = cases[c][0], N = cases[c][1], D = cases[c][2];
		struct hex_err err;
		struct hex_mesh *m = hex_gen_blocks(K, N, 0.5, D, 0, 1, &err);
		CHECK(m != NULL);
		if (!m)
			continue;
		size_t nh = 0, nn = 0, nbf = 2 * (size_t)(K * N) * (K * N), b2 = 8 * (size_t)K * N, b4 = 0;
		for (int b = 0; b < K; b++) {
			size_t w = (size_t)(K - b) * N;
			nh += w * w * N;
			nbf += 4 * w * N;
			b2 += 4 * w;         /* the top outer rim of block b */
			if (b > 0)
				b4 += 4 * w; /* the concave rim where block b stands on block b-1 */
			/* Levels b*N (the wider footprint below, or the bottom) up to the last interior. */
			size_t wide = (size_t)(K - (b > 0 ? b - 1 : 0)) * N;
			nn += (wide + 1) * (wide + 1) + (size_t)(N - 1) * (w + 1) * (w + 1);
		}
		nn += (size_t)(N + 1) * (N + 1); /* the top level */
		CHECK_EQ(m->nhexes, nh);
		CHECK_EQ(m->nnodes, nn);
		struct survey s;
		survey(m, &s);
		CHECK_EQ(s.bfaces, nbf);
		CHECK_EQ(s.v.boundary[2], b2);
		CHECK_EQ(s.v.boundary[4], b4);
		CHECK_EQ(s.v.boundary_edges, 2 * nbf); /* every boundary edge has 2 boundary quads */
		CHECK_EQ(s.v.boundary[3], 2 * nbf - b2 - b4);
		/* A lattice: every interior edge has 4 hexes. */
		CHECK_EQ(s.v.interior[4], (12 * nh - b2 - 2 * (2 * nbf - b2 - b4) - 3 * b4) / 4);
		CHECK_EQ(s.v.interior_edges, s.v.interior[4]);
		CHECK_EQ(s.not_positive, 0);
		CHECK_EQ(s.invalid, 0);
		CHECK_EQ(s.misclassified, 0);
		CHECK_EQ(s.entities[0], 8 * (size_t)K);
		CHECK_EQ(s.entities[1], 12 * (size_t)K);
		CHECK_EQ(s.entities[2], 1 + 5 * (size_t)K);
		check_reclassify(m, HEX_FEATURE_ANGLE_DEFAULT);
		/* Region: the top D layers; block sets; volume ids 1..K. */
		size_t want = 0;
		for (int l = K * N - D; l < K * N; l++) {
			size_t w = (size_t)(K - l / N) * N;
			want += w * w;
		}
		struct hex_section *r = hex_mesh_find(m, HEX_SEC_SET, "region");
		CHECK_EQ(r ? r->count : 0, want);
		char name[32];
		snprintf(name, sizeof name, "block%d", K);
		r = hex_mesh_find(m, HEX_SEC_SET, name);
		CHECK_EQ(r ? r->count : 0, (size_t)N * N * N);
		int32_t maxvol = 0;
		for (size_t n = 0; n < m->nnodes; n++) {
			int32_t id;
			if (hex_mesh_node_dim(m, (int32_t)n, &id) == 3 && id > maxvol)
				maxvol = id;
		}
		CHECK_EQ(maxvol, K);
		hex_mesh_free(m);
	}
}

/* Jitter: nodes move, hexes stay positive, dims on the moved mesh are the same from the
 * dihedral angles (planes stay planes), and every boundary node moves either within a
 * horizontal plane or vertically (walls), vertices not at all. */
static void check_jitter(struct hex_mesh *exact, struct hex_mesh *moved, double thr, const double *box)
{
	CHECK(exact && moved);
	if (!exact || !moved)
		return;
	CHECK_EQ(exact->nnodes, moved->nnodes);
	size_t nmoved = 0, bad = 0;
	for (size_t n = 0; n < exact->nnodes; n++) {
		const double *p = exact->xyz + 3 * n, *q = moved->xyz + 3 * n;
		int d = hex_mesh_node_dim(exact, (int32_t)n, NULL);
		int dxy = p[0] != q[0] || p[1] != q[1], dz = p[2] != q[2];
		nmoved += dxy || dz;
		if (d == 0)
			bad += dxy || dz;
		else if (box) /* a box node keeps every coordinate that puts it on a face */
			for (int c = 0; c < 3; c++)
				bad += (p[c] == 0 || p[c] == box[c]) && p[c] != q[c];
		else if (d < 3)
			bad += dxy && dz;
	}
	CHECK(nmoved > exact->nnodes / 4);
	CHECK_EQ(bad, 0);
	struct survey s;
	survey(moved, &s);
	CHECK_EQ(s.not_positive, 0);
	CHECK_EQ(s.invalid, 0);
	/* The moved mesh keeps the exact mesh's classification in its geometry section, and
	 * reclassifying the moved mesh from its angles gives the same partition. */
	check_reclassify(moved, thr);
	hex_mesh_free(exact), hex_mesh_free(moved);
}

TEST(jitter_keeps_nodes_on_their_entities)
{
	struct hex_err err;
	check_jitter(hex_gen_cylinder(1, 2, 8, 3, 6, 0, 5, &err), hex_gen_cylinder(1, 2, 8, 3, 6, 0.3, 5, &err), 30, NULL);
	check_jitter(hex_gen_part(1, 8, 4, 3, 2, 0, 5, &err), hex_gen_part(1, 8, 4, 3, 2, 0.3, 5, &err), 30, NULL);
	check_jitter(hex_gen_blocks(3, 4, 1, 5, 0, 5, &err), hex_gen_blocks(3, 4, 1, 5, 0.4, 5, &err), 30, NULL);
	double size[3] = {1, 2, 3};
	check_jitter(hex_gen_box(4, 5, 6, size, 0, 5, &err), hex_gen_box(4, 5, 6, size, 0.4, 5, &err), 30, size);
}

TEST(generators_are_deterministic)
{
	struct hex_err err;
	struct hex_mesh *a[4] = {hex_gen_cylinder(1, 2, 4, 2, 3, 0.2, 9, &err), hex_gen_part(1, 4, 2, 2, 1, 0.2, 9, &err),
	                         hex_gen_blocks(2, 2, 1, 3, 0.2, 9, &err), NULL};
	struct hex_mesh *b[4] = {hex_gen_cylinder(1, 2, 4, 2, 3, 0.2, 9, &err), hex_gen_part(1, 4, 2, 2, 1, 0.2, 9, &err),
	                         hex_gen_blocks(2, 2, 1, 3, 0.2, 9, &err), NULL};
	struct hex_mesh *c = hex_gen_cylinder(1, 2, 4, 2, 3, 0.2, 10, &err);
	for (int i = 0; a[i]; i++) {
		size_t la, lb;
		char *x = write_mem(a[i], &la), *y = write_mem(b[i], &lb);
		CHECK(la == lb && memcmp(x, y, la) == 0);
		if (i == 0) {
			size_t lc;
			char *z = write_mem(c, &lc);
			CHECK(la != lc || memcmp(x, z, la) != 0); /* another seed, another mesh */
			free(z);
		}
		free(x), free(y);
		hex_mesh_free(a[i]), hex_mesh_free(b[i]);
	}
	hex_mesh_free(c);
}

TEST(bad_arguments_are_refused)
{
	struct hex_err err;
	CHECK(hex_gen_cylinder(0, 1, 4, 2, 2, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_cylinder(1, 1, 1, 2, 2, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_cylinder(1, 1, 4, 2, 2, 0.5, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_part(1, 4, 1, 2, 2, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_part(1, 4, 2, 2, 0, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_blocks(2, 2, 1, 5, 0, 1, &err) == NULL && err.status == HEX_EARG); /* depth > 4 layers */
	CHECK(hex_gen_blocks(0, 2, 1, 1, 0, 1, &err) == NULL && err.status == HEX_EARG);
	CHECK(hex_gen_cylinder(1, 1, 100000, 100000, 100, 0, 1, &err) == NULL && err.status == HEX_EARG);
}

int main(void)
{
	RUN(box_counts_and_classification);
	RUN(classify_threshold_and_replacement);
	RUN(classify_nonmanifold_and_invalid);
	RUN(cylinder_counts_from_first_principles);
	RUN(part_counts_from_first_principles);
	RUN(blocks_counts_from_first_principles);
	RUN(jitter_keeps_nodes_on_their_entities);
	RUN(generators_are_deterministic);
	RUN(bad_arguments_are_refused);
	return DONE();
}
