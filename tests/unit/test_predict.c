/* libhex edge-valence prediction: thesis worked examples, and predicted == actual for every
 * edge after carrying out random layouts on jittered boxes. */
#include <stdlib.h>

#include <string.h>

#include "hex.h"
#include "core_impl.h"
#include "predict_impl.h"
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

/* Two predictions equal in every field and on every edge; returns the differences. */
static int same_prediction(const struct hex_prediction *x, const struct hex_prediction *y)
{
	int d = 0;
	d += x->nedges != y->nedges;
	for (size_t i = 0; i < x->nedges && i < y->nedges; i++) {
		const struct hex_pred_edge *a = &x->edges[i], *b = &y->edges[i];
		d += a->a != b->a || a->b != b->b || a->faces != b->faces || a->hexes != b->hexes ||
		     a->boundary != b->boundary || a->before_faces != b->before_faces ||
		     a->before_hexes != b->before_hexes || a->thesis_faces != b->thesis_faces ||
		     a->merged != b->merged || a->angle != b->angle || a->bad != b->bad;
	}
	d += memcmp(&x->before, &y->before, sizeof x->before) != 0;
	d += memcmp(&x->after, &y->after, sizeof x->after) != 0;
	d += x->rejected != y->rejected || x->disagreements != y->disagreements ||
	     x->thesis_undefined != y->thesis_undefined || x->doublets != y->doublets ||
	     x->pinches != y->pinches || x->groups != y->groups || x->invalid != y->invalid ||
	     x->accepted != y->accepted || strcmp(x->msg, y->msg) != 0;
	return d;
}

/* hex_predict counts the whole mesh on a thread beside the prediction and adds the count to
 * the prediction's histogram after: at 1, 2 and 3 threads the same prediction in every field,
 * its histogram before the layout the count's, on random layouts (refused ones included). */
TEST(prediction_with_the_count_beside_it_equals_at_every_thread_count)
{
	uint64_t rng = 4242;
	const char *threads[] = {"1", "2", "3"};
	int changed = 0;
	for (int trial = 0; trial < 24; trial++) {
		int n = 3 + (int)(hexi_random(&rng) % 3);
		struct hex_mesh *m = boxn(n, n, n, 0.2, (uint64_t)trial + 50);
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
		struct hex_prediction p[3];
		struct hex_err err;
		struct hex_valence v;
		CHECK_EQ(hex_valence_count(m, NULL, NULL, &v, &err), HEX_OK);
		for (int t = 0; t < 3; t++) {
			setenv("HEXKIT_THREADS", threads[t], 1);
			CHECK_EQ(hex_predict(m, &l, NULL, &p[t], &err), HEX_OK);
			CHECK(memcmp(&p[t].before, &v, sizeof v) == 0);
		}
		unsetenv("HEXKIT_THREADS");
		CHECK_EQ(same_prediction(&p[0], &p[1]), 0);
		CHECK_EQ(same_prediction(&p[0], &p[2]), 0);
		changed += memcmp(&p[0].after, &p[0].before, sizeof v) != 0;
		for (int t = 0; t < 3; t++)
			hex_prediction_free(&p[t]);
		hex_mesh_free(m);
	}
	CHECK(changed >= 10); /* most layouts change the histogram */
}

/* The kept predictor (hexlayout's search) against a fresh hex_predict for every candidate:
 * candidates that share leading collapse records with earlier ones resume from the kept
 * overlay, and must give the same prediction on every edge.  Candidates are the prefixes and
 * orderings of the collapse records of the layouts hex_layout_find gives on pillowed boxes,
 * with each subset of their extractions, and random records on a jittered pillowed box. */
TEST(kept_predictor_equals_a_full_prediction_on_every_edge)
{
	uint64_t rng = 777;
	size_t ncand = 0, reused = 0;
	for (int t = 0; t < 4; t++) {
		int n = t < 2 ? 8 : 6, k = 2;
		int mm = n + 2 * k;
		double size[3] = {mm, mm, mm};
		struct hex_err err;
		struct hex_mesh *m = hex_gen_box(mm, mm, mm, size, t & 1 ? 0.15 : 0, (uint64_t)t + 3, &err);
		uint8_t *mask = calloc(m->nhexes, 1);
		for (int z = k; z < k + n; z++)
			for (int y = k; y < k + n - (t == 3); y++)
				for (int x = k; x < k + n; x++)
					mask[(size_t)z * mm * mm + (size_t)y * mm + x] = 1;
		struct hex_pillow_opts po;
		hex_pillow_defaults(&po);
		CHECK_EQ(hex_pillow(m, mask, &po, &err), HEX_OK);
		free(mask);
		struct hex_layout_opts o;
		hex_layout_defaults(&o);
		o.mode = HEX_LAYOUT_WOODBURY;
		struct hex_layout g;
		struct hex_layout_report r;
		CHECK_EQ(hex_layout_find(m, &o, &g, &r, &err), HEX_OK);
		struct hexi_predictor P;
		CHECK_EQ(hexi_predictor_init(&P, m, 3, &err), HEX_OK);
		size_t nc = g.ncollapse, ne = g.nextract;
		int32_t *q = malloc((4 * nc + 8 * 4) * sizeof *q), *e = malloc((2 * ne + 2) * sizeof *e);
		for (int c = 0; c < 60; c++) {
			/* the first kc records of the layout (sometimes two swapped, sometimes a random
			 * quad of the mesh after them), then some of its extractions */
			size_t kc = (size_t)(hexi_random(&rng) % (nc + 1)), kq = kc;
			memcpy(q, g.collapse, 4 * kc * sizeof *q);
			if (kc >= 2 && hexi_random(&rng) % 4 == 0)
				for (int j = 0; j < 4; j++) {
					int32_t s = q[j];
					q[j] = q[4 + j], q[4 + j] = s;
				}
			if (hexi_random(&rng) % 4 == 0) {
				int32_t h = (int32_t)(hexi_random(&rng) % m->nhexes);
				int f = (int)(hexi_random(&rng) % 6);
				for (int j = 0; j < 4; j++)
					q[4 * kq + j] = m->hex[8 * (size_t)h + hex_face_nodes[f][j]];
				kq++;
			}
			size_t ke = 0;
			for (size_t i = 0; i < ne; i++)
				if (hexi_random(&rng) % 3) {
					e[2 * ke] = g.extract[2 * i], e[2 * ke + 1] = g.extract[2 * i + 1];
					ke++;
				}
			struct hex_layout l = {kq, ke, q, e};
			struct hex_prediction full, kept;
			struct hex_err e1, e2;
			int r1 = hex_predict(m, &l, NULL, &full, &e1), r2 = hexi_predictor_run(&P, &l, NULL, &kept, &e2);
			CHECK_EQ(r1, r2);
			if (r1 == HEX_OK && r2 == HEX_OK) {
				int d = same_prediction(&full, &kept);
				if (d)
					printf("# mesh %d candidate %d (%zu collapses, %zu extractions): %d differences\n", t, c,
					       kq, ke, d);
				CHECK_EQ(d, 0);
				hex_prediction_free(&full);
				hex_prediction_free(&kept);
			}
			ncand++;
		}
		reused += P.steps_reused;
		hexi_predictor_free(&P);
		free(q), free(e);
		hex_layout_free(&g);
		hex_mesh_free(m);
	}
	printf("# %zu candidates, %zu collapse steps resumed from a kept overlay\n", ncand, reused);
	CHECK(reused > ncand); /* the reuse is exercised, not bypassed */
}

/* Prediction by parts against a whole hex_predict: the same on every edge, histogram and
 * count (the message: present or not), whether the parts are united (apart by more than two
 * rings) or predicted whole.  Parts far apart on a box (two columns and a sheet between them),
 * the same records in one part each with a column moved next to the sheet, and random
 * partitions of the layouts hex_layout_find gives on pillowed boxes. */
static int same_but_msg(const struct hex_prediction *x, const struct hex_prediction *y)
{
	struct hex_prediction a = *x, b = *y;
	int d = (x->msg[0] != 0) != (y->msg[0] != 0);
	a.msg[0] = b.msg[0] = 0;
	return d + same_prediction(&a, &b);
}

TEST(prediction_by_parts_equals_a_whole_prediction)
{
	struct hex_err err;
	int n = 14;
	struct hex_mesh *m = boxn(n, n, n, 0.1, 5);
	struct hexi_predictor P;
	CHECK_EQ(hexi_predictor_init(&P, m, 0, &err), HEX_OK);
	/* columns along z at (2,2) and at (11, c); the sheet of x-edges at i = 6 between them */
	for (int c = 11; c >= 7; c -= 4) {
		int32_t q[8] = {nid(n, n, 2, 2, 0), nid(n, n, 3, 2, 0), nid(n, n, 3, 3, 0), nid(n, n, 2, 3, 0),
		                nid(n, n, c, 5, 0), nid(n, n, c + 1, 5, 0), nid(n, n, c + 1, 6, 0), nid(n, n, c, 6, 0)};
		int32_t e[2] = {nid(n, n, 6, 5, 5), nid(n, n, 7, 5, 5)};
		struct hex_layout l = {2, 1, q, e};
		int32_t part[3] = {7, 3, 9};
		size_t united = P.parts_united;
		struct hex_prediction full, parts;
		CHECK_EQ(hex_predict(m, &l, NULL, &full, &err), HEX_OK);
		CHECK_EQ(hexi_predictor_run_parts(&P, &l, part, NULL, &parts, &err), HEX_OK);
		CHECK(full.nedges > 0);
		CHECK_EQ(same_but_msg(&full, &parts), 0);
		/* apart: united; the column at 7 is within two rings of the sheet: whole */
		CHECK_EQ(P.parts_united - united, (size_t)(c == 11));
		hex_prediction_free(&full);
		hex_prediction_free(&parts);
	}
	CHECK(P.parts_reused >= 2); /* the first column and the sheet were kept */
	hexi_predictor_free(&P);
	hex_mesh_free(m);

	uint64_t rng = 99;
	size_t ncand = 0, united = 0;
	for (int t = 0; t < 3; t++) {
		int k = 2, nn = 8, mm = nn + 2 * k;
		double size[3] = {mm, mm, mm};
		m = hex_gen_box(mm, mm, mm, size, t ? 0.15 : 0, (uint64_t)t + 11, &err);
		uint8_t *mask = calloc(m->nhexes, 1);
		for (int z = k; z < k + nn; z++)
			for (int y = k; y < k + nn; y++)
				for (int x = k; x < k + nn - (t == 2); x++)
					mask[(size_t)z * mm * mm + (size_t)y * mm + x] = 1;
		struct hex_pillow_opts po;
		hex_pillow_defaults(&po);
		CHECK_EQ(hex_pillow(m, mask, &po, &err), HEX_OK);
		free(mask);
		struct hex_layout_opts o;
		hex_layout_defaults(&o);
		o.mode = HEX_LAYOUT_WOODBURY;
		struct hex_layout g;
		struct hex_layout_report r;
		CHECK_EQ(hex_layout_find(m, &o, &g, &r, &err), HEX_OK);
		CHECK_EQ(hexi_predictor_init(&P, m, 2, &err), HEX_OK);
		size_t nr = g.ncollapse + g.nextract;
		int32_t *part = malloc((nr + 1) * sizeof *part);
		for (int c = 0; c < 10; c++) {
			int np = 1 + (int)(hexi_random(&rng) % 4);
			for (size_t i = 0; i < nr; i++)
				part[i] = (int32_t)(hexi_random(&rng) % (uint64_t)np);
			struct hex_prediction full, parts;
			struct hex_err e1, e2;
			int r1 = hex_predict(m, &g, NULL, &full, &e1), r2 = hexi_predictor_run_parts(&P, &g, part, NULL, &parts, &e2);
			CHECK_EQ(r1, r2);
			if (r1 == HEX_OK && r2 == HEX_OK) {
				int d = same_but_msg(&full, &parts);
				if (d)
					printf("# mesh %d partition %d into %d: %d differences\n", t, c, np, d);
				CHECK_EQ(d, 0);
				hex_prediction_free(&full);
				hex_prediction_free(&parts);
			}
			ncand++;
		}
		united += P.parts_united;
		free(part);
		hexi_predictor_free(&P);
		hex_layout_free(&g);
		hex_mesh_free(m);
	}
	printf("# %zu partitions of real layouts, %zu predicted as a union of parts\n", ncand, united);
}

TEST(merged_boundary_edge_keeping_its_sources_hex_count_is_judged_as_unchanged)
{
	/* A 3x1x1 box whose bottom face is a trough: the bottom nodes at x = 1 and x = 2 lowered
	 * by d, so the bottom edges along y there have 2 hexes over 180 - atan(d) degrees (130
	 * for d = tan 50): 65 per hex, outside the band 72..120 before any layout.  Extracting
	 * the middle sheet merges each such pair into one edge, again of 2 hexes (the hexes at
	 * x 0..1 and 2..3): the layout keeps the hex count of both sources, so like an unmerged
	 * edge with an unchanged count it does not reject the layout, whatever its angle. */
	struct hex_mesh *m = boxn(3, 1, 1, 0, 1);
	double d = 1.19175359259421; /* tan 50 degrees */
	for (int i = 1; i <= 2; i++)
		for (int j = 0; j <= 1; j++)
			m->xyz[3 * (size_t)nid(3, 1, i, j, 0) + 2] -= d;
	int32_t e[2] = {nid(3, 1, 1, 0, 1), nid(3, 1, 2, 0, 1)}; /* an x edge of the middle sheet */
	struct hex_layout l = {0, 1, NULL, e};
	struct hex_prediction p;
	struct hex_err err;
	CHECK_EQ(hex_predict(m, &l, NULL, &p, &err), HEX_OK);
	const struct hex_pred_edge *x = NULL;
	for (int i = 1; i <= 2 && !x; i++)
		x = find_edge(&p, nid(3, 1, i, 0, 0), nid(3, 1, i, 1, 0));
	CHECK(x != NULL);
	if (x) {
		CHECK(x->merged);
		CHECK(x->boundary);
		CHECK_EQ(x->hexes, 2);
		CHECK(x->angle / 2 < HEX_BAND_LO_DEFAULT); /* outside the band */
		CHECK(!x->bad);
	}
	CHECK(p.accepted);
	CHECK_EQ(p.rejected, 0);
	/* and the mesh agrees after carrying it out */
	struct hex_mesh *r = hex_mesh_clone(m);
	add_oid(r);
	CHECK_EQ(hex_layout_apply(r, &l, HEX_LAYOUT_EXTRACT, &err), HEX_OK);
	CHECK_EQ(compare_all(m, r, &p), 0);
	CHECK(same_hist(&p.after, r));
	hex_prediction_free(&p);
	hex_mesh_free(r);
	hex_mesh_free(m);
}

int main(void)
{
	RUN(thesis_worked_examples);
	RUN(predicted_equals_actual_on_random_layouts);
	RUN(prediction_sections_round_trip);
	RUN(prediction_with_the_count_beside_it_equals_at_every_thread_count);
	RUN(kept_predictor_equals_a_full_prediction_on_every_edge);
	RUN(prediction_by_parts_equals_a_whole_prediction);
	RUN(merged_boundary_edge_keeping_its_sources_hex_count_is_judged_as_unchanged);
	return DONE();
}
