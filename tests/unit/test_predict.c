/* libhex edge-valence prediction: thesis worked examples, and predicted == actual for every
 * edge after carrying out random layouts on jittered boxes. */
#include <stdlib.h>

#include "hex.h"
#include "core_impl.h"
#include "unit.h"

static struct hex_mesh *boxn(int nx, int ny, int nz, double jitter, uint64_t seed)
{
	double size[3] = {nx, ny, nz};
	struct hex_err err;
	return hex_gen_box(nx, ny, nz, size, jitter, seed, &err);
}

static int32_t nid(int nx, int ny, int i, int j, int k)
{
	return (int32_t)(i + (nx + 1) * (j + (ny + 1) * k));
}

static const struct hex_pred_edge *find_edge(const struct hex_prediction *p, int32_t a, int32_t b)
{
	if (a > b) {
		int32_t t = a;
		a = b, b = t;
	}
	for (size_t i = 0; i < p->nedges; i++)
		if (p->edges[i].a == a && p->edges[i].b == b)
			return &p->edges[i];
	return NULL;
}

/* Every edge of the result against the prediction; returns the mismatches. */
static size_t compare_all(const struct hex_mesh *orig, const struct hex_mesh *res,
                          const struct hex_prediction *p)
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
		int32_t u = t.edge[2 * e], v = t.edge[2 * e + 1];
		int32_t ou = oid->i32[u], ov = oid->i32[v];
		int nh, b, f = hex_edge_valence(&ar, u, v, &nh, &b);
		const struct hex_pred_edge *pe = find_edge(p, ou, ov);
		int pf, ph, pb;
		if (pe)
			pf = pe->faces, ph = pe->hexes, pb = pe->boundary;
		else {
			pf = hex_edge_valence(&ao, ou, ov, &ph, &pb);
			if (ph == 0)
				pf = -1; /* not an edge before, yet not predicted */
		}
		if (pf != f || ph != nh || (pb != 0) != (b != 0))
			bad++;
	}
	hex_topo_free(&t);
	hex_adj_free(&ao);
	hex_adj_free(&ar);
	return bad;
}

static int same_hist(const struct hex_valence *a, const struct hex_mesh *m)
{
	struct hex_adj ad;
	struct hex_err err;
	struct hex_valence v;
	hex_adj_build(&ad, m, &err);
	hex_valence_count(m, &ad, NULL, &v, &err);
	hex_adj_free(&ad);
	return memcmp(a->interior, v.interior, sizeof v.interior) == 0 &&
	       memcmp(a->boundary, v.boundary, sizeof v.boundary) == 0 && a->nonmanifold == v.nonmanifold;
}

static void add_oid(struct hex_mesh *m)
{
	struct hex_section *s = hex_mesh_add_section(m, "oid", "-", HEX_ATTACH_NODE, HEX_I32, 1, m->nnodes);
	for (size_t i = 0; i < m->nnodes; i++)
		s->i32[i] = (int32_t)i;
}

TEST(thesis_worked_examples)
{
	/* Column collapse then the sheet through a merged cross-section edge: 2+2-2+1 = 3 at the
	 * boundary section, 4-1 = 3 for a surviving lateral edge, then 3+6-2*2+0 = 5. */
	int n = 4;
	struct hex_mesh *m = boxn(n, n, n, 0, 1);
	int32_t q[4] = {nid(n, n, 1, 1, 1), nid(n, n, 2, 1, 1), nid(n, n, 2, 2, 1), nid(n, n, 1, 2, 1)};
	int32_t e[2] = {nid(n, n, 2, 1, 0), nid(n, n, 1, 1, 0)};
	struct hex_layout l1 = {1, 0, q, NULL}, l2 = {1, 1, q, e};
	struct hex_prediction p;
	struct hex_err err;
	CHECK_EQ(hex_predict(m, &l1, NULL, &p, &err), HEX_OK);
	const struct hex_pred_edge *x;
	/* Boundary cross-section edge (1,1,0)-(2,1,0) merged with (2,2,0)-(2,1,0). */
	x = find_edge(&p, nid(n, n, 1, 1, 0), nid(n, n, 2, 1, 0));
	CHECK(x != NULL);
	if (x) {
		CHECK_EQ(x->faces, 3);
		CHECK_EQ(x->thesis_faces, 3);
		CHECK(x->merged);
	}
	/* Surviving lateral edge (2,1,1)-(2,1,2): 4 - 1 = 3. */
	x = find_edge(&p, nid(n, n, 2, 1, 1), nid(n, n, 2, 1, 2));
	CHECK(x != NULL);
	if (x) {
		CHECK_EQ(x->faces, 3);
		CHECK_EQ(x->thesis_faces, 3);
	}
	/* Merged lateral edge: 4+4-2 = 6: rejected alone. */
	x = find_edge(&p, nid(n, n, 1, 1, 1), nid(n, n, 1, 1, 2));
	CHECK(x != NULL);
	if (x)
		CHECK_EQ(x->faces, 6);
	CHECK(!p.accepted);
	CHECK_EQ(p.disagreements, 0);
	hex_prediction_free(&p);
	CHECK_EQ(hex_predict(m, &l2, NULL, &p, &err), HEX_OK);
	/* The merged lateral edge (6 hexes) meets the surviving one (3 hexes) across an interior
	 * face of the sheet: 3+6-2*2+0 = 5. */
	x = find_edge(&p, nid(n, n, 1, 1, 1), nid(n, n, 1, 1, 2));
	CHECK(x != NULL);
	if (x) {
		CHECK_EQ(x->faces, 5);
		CHECK_EQ(x->thesis_faces, 5);
	}
	CHECK_EQ(p.disagreements, 0);
	/* And the mesh agrees after carrying it out. */
	struct hex_mesh *r = hex_mesh_clone(m);
	add_oid(r);
	CHECK_EQ(hex_layout_apply(r, &l2, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err), HEX_OK);
	CHECK_EQ(compare_all(m, r, &p), 0);
	CHECK(same_hist(&p.after, r));
	hex_prediction_free(&p);
	hex_mesh_free(r);
	hex_mesh_free(m);
}

TEST(predicted_equals_actual_on_random_layouts)
{
	uint64_t rng = 12345;
	int done = 0, refused = 0, rejected_valid = 0;
	for (int trial = 0; trial < 120; trial++) {
		int n = 3 + (int)(hexi_random(&rng) % 3);
		struct hex_mesh *m = boxn(n, n, n, 0.2, (uint64_t)trial + 1);
		int nc = (int)(hexi_random(&rng) % 3), ne = 1 + (int)(hexi_random(&rng) % 2);
		int32_t q[8], e[4];
		for (int i = 0; i < nc; i++) {
			int32_t h = (int32_t)(hexi_random(&rng) % m->nhexes);
			int f = (int)(hexi_random(&rng) % 6), rot = (int)(hexi_random(&rng) % 2);
			for (int j = 0; j < 4; j++)
				q[4 * i + j] = m->hex[8 * (size_t)h + hex_face_nodes[f][(j + rot) % 4]];
		}
		for (int i = 0; i < ne; i++) {
			int32_t h = (int32_t)(hexi_random(&rng) % m->nhexes);
			int k = (int)(hexi_random(&rng) % 12);
			e[2 * i] = m->hex[8 * (size_t)h + hex_edge_nodes[k][0]];
			e[2 * i + 1] = m->hex[8 * (size_t)h + hex_edge_nodes[k][1]];
		}
		struct hex_layout l = {(size_t)nc, (size_t)ne, q, e};
		struct hex_prediction p;
		struct hex_err err;
		CHECK_EQ(hex_predict(m, &l, NULL, &p, &err), HEX_OK);
		size_t problems = p.doublets + p.pinches + p.groups + p.invalid;
		struct hex_mesh *r = hex_mesh_clone(m);
		add_oid(r);
		int rc = hex_layout_apply(r, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err);
		/* The predictor foresees exactly the refusals. */
		CHECK_EQ(rc == HEX_OK, problems == 0);
		if (rc == HEX_OK) {
			done++;
			rejected_valid += !p.accepted;
			size_t bad = compare_all(m, r, &p);
			if (bad)
				printf("# trial %d: %zu edges differ\n", trial, bad);
			CHECK_EQ(bad, 0);
			CHECK(same_hist(&p.after, r));
			if (p.disagreements) {
				printf("# trial %d: n %d nc %d ne %d\n", trial, n, nc, ne);
				for (int i = 0; i < nc; i++)
					printf("#  q %d %d %d %d\n", q[4*i], q[4*i+1], q[4*i+2], q[4*i+3]);
				for (int i = 0; i < ne; i++)
					printf("#  e %d %d\n", e[2*i], e[2*i+1]);
				for (size_t i = 0; i < p.nedges; i++)
					if (p.edges[i].thesis_faces != p.edges[i].faces)
						printf("#  edge %d-%d faces %d hexes %d bnd %d thesis %d before %d merged %d\n", p.edges[i].a, p.edges[i].b, p.edges[i].faces, p.edges[i].hexes, p.edges[i].boundary, p.edges[i].thesis_faces, p.edges[i].before_faces, p.edges[i].merged);
			}
			CHECK_EQ(p.disagreements, 0);
			struct hex_validity v;
			CHECK_EQ(hex_mesh_validate(r, &v, &err), HEX_OK);
			CHECK_EQ(v.repeated_nodes + v.duplicates + v.nonmanifold_faces + v.nonmanifold_edges +
			             v.face_doublets + v.edge_doublets,
			         0);
		} else
			refused++;
		hex_prediction_free(&p);
		hex_mesh_free(r);
		hex_mesh_free(m);
	}
	printf("# %d layouts carried out (%d of them rejected by valence), %d refused\n", done,
	       rejected_valid, refused);
	CHECK(done >= 20);
	CHECK(refused >= 5);
}

TEST(prediction_sections_round_trip)
{
	int n = 4;
	struct hex_mesh *m = boxn(n, n, n, 0, 1);
	int32_t e[2] = {nid(n, n, 1, 0, 0), nid(n, n, 2, 0, 0)};
	struct hex_layout l = {0, 1, NULL, e};
	struct hex_prediction p;
	struct hex_err err;
	CHECK_EQ(hex_predict(m, &l, NULL, &p, &err), HEX_OK);
	CHECK(p.accepted);
	CHECK_EQ(hex_prediction_to_mesh(m, &p, &err), HEX_OK);
	const struct hex_section *s = hex_mesh_find(m, HEX_SEC_PREDICTION, NULL);
	CHECK(s && s->count == p.nedges && s->ncomp == 5);
	s = hex_mesh_find(m, HEX_SEC_PREDICTED_VALENCE, NULL);
	size_t total = 0;
	for (size_t i = 0; s && i < s->count; i++)
		total += (size_t)s->i32[3 * i + 2];
	/* An N x N x (N-1) box has 3N(N+1)(N) - ... edges: count them directly. */
	struct hex_mesh *ref = boxn(n, n, n - 1, 0, 1);
	struct hex_adj a;
	struct hex_valence v;
	hex_adj_build(&a, ref, &err);
	hex_valence_count(ref, &a, NULL, &v, &err);
	CHECK_EQ(total, v.interior_edges + v.boundary_edges);
	CHECK(memcmp(v.interior, p.after.interior, sizeof v.interior) == 0);
	hex_adj_free(&a);
	hex_mesh_free(ref);
	hex_prediction_free(&p);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(thesis_worked_examples);
	RUN(predicted_equals_actual_on_random_layouts);
	RUN(prediction_sections_round_trip);
	return DONE();
}
