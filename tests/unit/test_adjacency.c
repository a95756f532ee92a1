/* Adjacency, basic checks and valence counting against brute-force references built by
 * sorting (an independent path from the node-local code in libhex). */
#include <math.h>
#include <stdlib.h>

#include "hex.h"
#include "core_impl.h"
#include "unit.h"

static struct hex_mesh *box(int nx, int ny, int nz, double jitter)
{
	double size[3] = {nx, ny, nz};
	struct hex_err err;
	return hex_gen_box(nx, ny, nz, size, jitter, 3, &err);
}

/* Keep only hexes with keep[h]; nodes are kept (unused ones are harmless). */
static void drop_hexes(struct hex_mesh *m, const uint8_t *keep)
{
	size_t k = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (keep[h])
			memmove(m->hex + 8 * k++, m->hex + 8 * h, 8 * sizeof *m->hex);
	m->nhexes = k;
	while (m->nsections)
		hex_mesh_remove_section(m, &m->sections[0]);
}

TEST(check_basic_names_the_first_offender_across_chunks)
{
	struct hex_mesh *m = box(60, 60, 40, 0);
	CHECK(m->nhexes > 2 * HEXI_CHUNK);
	struct hex_err err;
	CHECK_EQ(hex_mesh_check_basic(m, "m", &err), HEX_OK);
	m->hex[8 * 140000 + 3] = m->hex[8 * 140000 + 6];
	m->hex[8 * 70000 + 7] = (int32_t)m->nnodes;
	CHECK_EQ(hex_mesh_check_basic(m, "m", &err), HEX_EDATA);
	char want[80];
	snprintf(want, sizeof want, "m: hex 70001: node id %zu out of range 1..%zu", m->nnodes + 1, m->nnodes);
	CHECK(strcmp(err.msg, want) == 0);
	m->hex[8 * 5 + 0] = m->hex[8 * 5 + 1];
	CHECK_EQ(hex_mesh_check_basic(m, "m", &err), HEX_EDATA);
	snprintf(want, sizeof want, "m: hex 6: node %ld appears twice", (long)m->hex[8 * 5 + 1] + 1);
	CHECK(strcmp(err.msg, want) == 0);
	m->xyz[3 * 9 + 1] = NAN;
	CHECK_EQ(hex_mesh_check_basic(m, "m", &err), HEX_EDATA);
	CHECK(strcmp(err.msg, "m: node 10 has a non-finite coordinate") == 0);
	hex_mesh_free(m);
}

TEST(adjacency_lists_every_hex_once_ascending)
{
	struct hex_mesh *m = box(6, 5, 4, 0.2);
	m->hex[8 * 7 + 5] = m->hex[8 * 7 + 4]; /* a repeated node is listed once */
	struct hex_adj a;
	struct hex_err err;
	CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
	size_t total = 0;
	for (size_t n = 0; n < m->nnodes; n++) {
		size_t want = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			want += hex_local_node(m->hex + 8 * h, (int32_t)n) >= 0;
		CHECK_EQ(a.off[n + 1] - a.off[n], want);
		for (int32_t i = a.off[n]; i < a.off[n + 1]; i++) {
			CHECK(hex_local_node(m->hex + 8 * (size_t)a.list[i], (int32_t)n) >= 0);
			if (i > a.off[n])
				CHECK(a.list[i - 1] < a.list[i]);
		}
		total += want;
	}
	CHECK_EQ(a.off[0], 0);
	CHECK_EQ(a.off[m->nnodes], total);
	CHECK_EQ(total, 8 * m->nhexes - 1);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

static int cmp_quad(const void *x, const void *y) { return memcmp(x, y, 4 * sizeof(int32_t)); }
static int cmp_pair(const void *x, const void *y)
{
	const int32_t *p = x, *q = y;
	return p[0] != q[0] ? (p[0] > q[0]) - (p[0] < q[0]) : (p[1] > q[1]) - (p[1] < q[1]);
}
static int cmp_i32(const void *x, const void *y)
{
	int32_t p = *(const int32_t *)x, q = *(const int32_t *)y;
	return (p > q) - (p < q);
}

static size_t find_face(const int32_t *faces, size_t nf, const int32_t q[4])
{
	size_t lo = 0, hi = nf;
	while (lo < hi) {
		size_t mid = (lo + hi) / 2;
		if (cmp_quad(faces + 4 * mid, q) < 0)
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo;
}

/* Reference valences: faces as sorted node quads counted by sorting; an edge's valence is the
 * number of distinct faces containing it, boundary when one of them has a single hex. */
static void reference_valence(const struct hex_mesh *m, struct hex_valence *v)
{
	memset(v, 0, sizeof *v);
	size_t nf = 6 * m->nhexes, ne = 12 * m->nhexes;
	int32_t *faces = malloc(4 * nf * sizeof *faces), *edges = malloc(3 * ne * sizeof *edges);
	for (size_t h = 0; h < m->nhexes; h++)
		for (int f = 0; f < 6; f++) {
			int32_t *q = faces + 4 * (6 * h + f);
			for (int c = 0; c < 4; c++)
				q[c] = m->hex[8 * h + hex_face_nodes[f][c]];
			qsort(q, 4, sizeof *q, cmp_i32);
		}
	qsort(faces, nf, 4 * sizeof *faces, cmp_quad);
	/* Unique faces with multiplicity. */
	size_t nu = 0;
	int32_t *mult = malloc((nf + 1) * sizeof *mult);
	for (size_t i = 0; i < nf; i++) {
		if (nu && cmp_quad(faces + 4 * (nu - 1), faces + 4 * i) == 0) {
			mult[nu - 1]++;
			continue;
		}
		memmove(faces + 4 * nu, faces + 4 * i, 4 * sizeof *faces);
		mult[nu++] = 1;
	}
	/* (edge, face) incidences: each unique face's 4 sides. */
	size_t k = 0;
	int32_t *inc = malloc(3 * 4 * nu * sizeof *inc);
	for (size_t h = 0; h < m->nhexes; h++)
		for (int f = 0; f < 6; f++) {
			int32_t q[4], s[4];
			for (int c = 0; c < 4; c++)
				q[c] = s[c] = m->hex[8 * h + hex_face_nodes[f][c]];
			qsort(s, 4, sizeof *s, cmp_i32);
			size_t id = find_face(faces, nu, s);
			if (mult[id] < 0)
				continue; /* counted already */
			for (int c = 0; c < 4; c++) {
				int32_t a = q[c], b = q[(c + 1) % 4];
				inc[3 * k] = a < b ? a : b, inc[3 * k + 1] = a < b ? b : a;
				inc[3 * k + 2] = mult[id] == 1;
				k++;
			}
			mult[id] = -mult[id];
		}
	qsort(inc, k, 3 * sizeof *inc, cmp_pair);
	for (size_t i = 0; i < k;) {
		size_t j = i;
		int bnd = 0;
		while (j < k && inc[3 * j] == inc[3 * i] && inc[3 * j + 1] == inc[3 * i + 1])
			bnd += inc[3 * j + 2], j++;
		size_t val = j - i;
		size_t bin = val < HEX_VALENCE_MAX ? val : HEX_VALENCE_MAX - 1;
		if (bnd) {
			v->boundary[bin]++, v->boundary_edges++;
			v->nonmanifold += bnd != 2;
		} else
			v->interior[bin]++, v->interior_edges++;
		i = j;
	}
	free(faces), free(edges), free(mult), free(inc);
}

/* hex_adj_build_at: the lists within 0, 1 and 2 rings of the given nodes equal hex_adj_build's
 * (a node repeated in a hex listed once, holes, repeats in the node list), every other list
 * empty; rings found independently (a node is in ring r+1 when it shares a hex with ring r);
 * with 1 ring an edge's valence is the whole adjacency's; bad ids and rings refused. */
TEST(adjacency_at_given_nodes_equals_the_whole_one_there)
{
	struct hex_mesh *m = box(12, 9, 7, 0.2);
	CHECK(m != NULL);
	if (!m)
		return;
	uint8_t *keep = malloc(m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++)
		keep[h] = h % 7 != 3; /* holes */
	drop_hexes(m, keep);
	free(keep);
	m->hex[8 * 5 + 6] = m->hex[8 * 5 + 7]; /* a repeated corner */
	struct hex_err err = {0};
	struct hex_adj whole, at;
	CHECK(hex_adj_build(&whole, m, &err) == HEX_OK);
	int32_t nodes[] = {0, 17, 17, m->hex[8 * 5 + 7], (int32_t)m->nnodes - 1, 250, 3, 0};
	size_t nn = sizeof nodes / sizeof *nodes;
	for (int rings = 0; rings <= 2; rings++) {
		/* the covered nodes, ring by ring over the hexes */
		uint8_t *in = calloc(m->nnodes, 1), *next = calloc(m->nnodes, 1);
		for (size_t i = 0; i < nn; i++)
			in[nodes[i]] = 1;
		for (int r = 0; r < rings; r++) {
			memcpy(next, in, m->nnodes);
			for (size_t h = 0; h < m->nhexes; h++) {
				int any = 0;
				for (int k = 0; k < 8; k++)
					any |= in[m->hex[8 * h + k]];
				for (int k = 0; any && k < 8; k++)
					next[m->hex[8 * h + k]] = 1;
			}
			memcpy(in, next, m->nnodes);
		}
		CHECK(hex_adj_build_at(&at, m, nodes, nn, rings, &err) == HEX_OK);
		size_t listed = 0, covered = 0;
		for (size_t n = 0; n < m->nnodes; n++) {
			int32_t c = at.off[n + 1] - at.off[n], w = whole.off[n + 1] - whole.off[n];
			covered += in[n];
			if (!in[n]) {
				CHECK_EQ(c, 0);
				continue;
			}
			CHECK_EQ(c, w);
			if (c == w)
				CHECK(memcmp(at.list + at.off[n], whole.list + whole.off[n], (size_t)c * sizeof *at.list) == 0);
			listed += (size_t)c;
		}
		CHECK(listed > 0);
		CHECK(rings == 0 ? covered == 6 : covered > 6);
		if (rings == 1) {
			int32_t e0 = m->hex[8 * 5 + 7], e1 = m->hex[8 * 5 + 3]; /* an edge of hex 5 */
			int32_t ends[] = {e0, e1};
			hex_adj_free(&at);
			CHECK(hex_adj_build_at(&at, m, ends, 2, 1, &err) == HEX_OK);
			int nh = -1, bd = -1, nh2 = -2, bd2 = -2;
			CHECK_EQ(hex_edge_valence(&at, e0, e1, &nh, &bd), hex_edge_valence(&whole, e0, e1, &nh2, &bd2));
			CHECK_EQ(nh, nh2);
			CHECK_EQ(bd, bd2);
		}
		hex_adj_free(&at);
		free(in), free(next);
	}
	int32_t bad[] = {4, (int32_t)m->nnodes};
	CHECK(hex_adj_build_at(&at, m, bad, 2, 1, &err) == HEX_EARG);
	CHECK(at.off == NULL && at.list == NULL);
	CHECK(hex_adj_build_at(&at, m, nodes, nn, 255, &err) == HEX_EARG);
	hex_adj_free(&whole);
	hex_mesh_free(m);
}

TEST(valence_matches_a_sorting_reference_on_meshes_with_holes)
{
	for (int trial = 0; trial < 4; trial++) {
		struct hex_mesh *m = box(9, 7, 6, 0.25);
		uint64_t seed = 100 + (uint64_t)trial;
		uint8_t *keep = malloc(m->nhexes);
		for (size_t h = 0; h < m->nhexes; h++)
			keep[h] = hexi_random_unit(&seed) >= 0.1 * trial;
		drop_hexes(m, keep);
		free(keep);
		struct hex_adj a;
		struct hex_err err;
		struct hex_valence v, r;
		CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
		CHECK_EQ(hex_valence_count(m, &a, NULL, &v, &err), HEX_OK);
		reference_valence(m, &r);
		for (int b = 0; b < HEX_VALENCE_MAX; b++) {
			CHECK_EQ(v.interior[b], r.interior[b]);
			CHECK_EQ(v.boundary[b], r.boundary[b]);
		}
		CHECK_EQ(v.interior_edges, r.interior_edges);
		CHECK_EQ(v.boundary_edges, r.boundary_edges);
		CHECK_EQ(v.nonmanifold, r.nonmanifold);
		/* Without an adjacency (the count lists each node's corners itself): the same. */
		struct hex_valence w;
		CHECK_EQ(hex_valence_count(m, NULL, NULL, &w, &err), HEX_OK);
		CHECK(memcmp(&v, &w, sizeof v) == 0);
		CHECK_EQ(w.interior_edges, r.interior_edges);
		if (trial == 3)
			CHECK(v.nonmanifold > 0); /* holes this dense leave edges touching twice */
		/* The full topology agrees on the counts. */
		struct hex_topo t;
		CHECK_EQ(hex_topo_build(&t, m, &a, &err), HEX_OK);
		CHECK_EQ(t.nedges, r.interior_edges + r.boundary_edges);
		size_t bnd = 0;
		for (size_t e = 0; e < t.nedges; e++)
			bnd += (t.edge_flag[e] & HEX_BOUNDARY) != 0;
		CHECK_EQ(bnd, r.boundary_edges);
		/* One edge at a time: the same face counts as the whole-mesh topology. */
		size_t agree = 0;
		for (size_t e = 0; e < t.nedges; e++) {
			int nhex, onb;
			int val = hex_edge_valence(&a, t.edge[2 * e], t.edge[2 * e + 1], &nhex, &onb);
			agree += val == t.edge_nface[e] && nhex == t.edge_nhex[e] && (onb != 0) == ((t.edge_flag[e] & HEX_BOUNDARY) != 0);
		}
		CHECK_EQ(agree, t.nedges);
		hex_topo_free(&t);
		hex_adj_free(&a);
		hex_mesh_free(m);
	}
}

/* A pie of n hexes around the edge (c0, c1) placed at x0: the ends of that edge have n hexes
 * each and the edge n faces. */
static void add_fan(struct hex_mesh *m, int n, double x0)
{
	int32_t c0 = hex_mesh_add_node(m, x0, 0, 0), c1 = hex_mesh_add_node(m, x0, 0, 1);
	int32_t p[2][64], q[2][64];
	for (int i = 0; i < n; i++)
		for (int z = 0; z < 2; z++) {
			double t = 6.283185307179586 * i / n, u = 6.283185307179586 * (i + 0.5) / n;
			p[z][i] = hex_mesh_add_node(m, x0 + cos(t), sin(t), z);
			q[z][i] = hex_mesh_add_node(m, x0 + 1.5 * cos(u), 1.5 * sin(u), z);
		}
	for (int i = 0; i < n; i++) {
		int j = (i + 1) % n;
		int32_t h[8] = {c0, p[0][i], q[0][i], p[0][j], c1, p[1][i], q[1][i], p[1][j]};
		hex_mesh_add_hex(m, h);
	}
}

/* The stressed meshes of valence_matches_the_references_on_stressed_meshes (trials 0..4) on
 * an nx x ny x nz box. */
static struct hex_mesh *stressed_mesh(int trial, int nx, int ny, int nz)
{
	struct hex_mesh *m = box(nx, ny, nz, 0.2);
	uint64_t seed = 300 + (uint64_t)trial;
	uint8_t *keep = malloc(m->nhexes);
	for (size_t h = 0; h < m->nhexes; h++)
		keep[h] = hexi_random_unit(&seed) >= 0.08 * trial;
	drop_hexes(m, keep);
	free(keep);
	add_fan(m, 20, 20);
	add_fan(m, 12, 30);
	if (trial & 1) { /* the second fan's first hex duplicated: faces of 3 hexes */
		int32_t copy[8];
		memcpy(copy, m->hex + 8 * (m->nhexes - 12), sizeof copy);
		hex_mesh_add_hex(m, copy);
	}
	/* Beside a free hex A: B shares A's bottom and front faces; C shares A's nodes 0, 4
	 * and 7 and its bottom face, so at the edge (0, 1) C's and A's front faces share
	 * the node next to 0 and differ next to 1. */
	int32_t A[8];
	for (int k = 0; k < 8; k++)
		A[k] = hex_mesh_add_node(m, 40 + (k & 1), (k >> 1) & 1, k >> 2);
	int32_t e0 = hex_mesh_add_node(m, 40, 2, 1), e1 = hex_mesh_add_node(m, 41, 2, 1);
	int32_t f0 = hex_mesh_add_node(m, 41, -1, 1), f1 = hex_mesh_add_node(m, 41, -1, 2);
	int32_t B[8] = {A[0], A[1], A[2], A[3], A[4], A[5], e1, e0};
	int32_t C[8] = {A[0], A[1], A[2], A[3], A[4], f0, f1, A[7]};
	hex_mesh_add_hex(m, A);
	if (trial >= 2)
		hex_mesh_add_hex(m, B);
	if (trial != 1)
		hex_mesh_add_hex(m, C);
	if (trial == 4) { /* repeated corners: in a box hex, at the 20-hex fan's centre, and 6
	                   * hexes whose corner 0's 3 neighbours are one node (an edge of 18
	                   * incidences at a node of 6 hexes) */
		m->hex[8 * 5 + 6] = m->hex[8 * 5 + 7];
		m->hex[8 * (m->nhexes - 40) + 2] = m->hex[8 * (m->nhexes - 40) + 1];
		int32_t n0 = hex_mesh_add_node(m, 50, 0, 0), n1 = hex_mesh_add_node(m, 51, 0, 0);
		for (int i = 0; i < 6; i++) {
			int32_t h[8] = {n0, n1, 0, n1, n1, 0, 0, 0};
			for (int k = 0; k < 8; k++)
				if (k == 2 || k >= 5)
					h[k] = hex_mesh_add_node(m, 50 + k, 1 + i, 1);
			hex_mesh_add_hex(m, h);
		}
	}
	return m;
}

/* The valence count, its strict and face counts against independent references (sorted quads;
 * the whole-mesh topology) on meshes that stress the node-local grouping: nodes with more
 * hexes than the short-list path takes (a pie of 20 hexes: an edge of 20 faces, binned last)
 * and fewer (12), hexes sharing two faces, two faces at an edge sharing the node next to one
 * end, duplicated hexes (faces of 3 hexes), holes and boundary edges; with repeated corners
 * (whose degenerate faces the sorted quads name differently) the edge count by sorting. */
TEST(valence_matches_the_references_on_stressed_meshes)
{
	for (int trial = 0; trial < 5; trial++) {
		struct hex_mesh *m = stressed_mesh(trial, 7, 6, 5);
		struct hex_adj a;
		struct hex_err err;
		struct hex_valence v, w, r;
		CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
		CHECK_EQ(hex_valence_count(m, &a, NULL, &v, &err), HEX_OK);
		CHECK_EQ(hex_valence_count(m, NULL, NULL, &w, &err), HEX_OK);
		CHECK(memcmp(&v, &w, sizeof v) == 0);
		if (trial == 4) {
			/* Degenerate faces are named differently by the sorted quads; the edge count
			 * by sorting: distinct pairs of distinct nodes joined by a hex edge, a node
			 * repeated in a hex seen at its first corner only (as the adjacency lists the
			 * hex once, so an edge met only at a later repeat is not counted). */
			int32_t *pairs = malloc(24 * m->nhexes * sizeof *pairs);
			size_t np = 0, nedges = 0;
			for (size_t h = 0; h < m->nhexes; h++)
				for (int e = 0; e < 12; e++) {
					const int32_t *hn = m->hex + 8 * h;
					int c0 = hex_edge_nodes[e][0], c1 = hex_edge_nodes[e][1];
					int32_t p0 = hn[c0], p1 = hn[c1];
					int low = p0 < p1 ? c0 : c1; /* the edge is seen from its lower node */
					if (hex_local_node(hn, hn[low]) != low)
						continue;
					if (p0 != p1)
						pairs[2 * np] = p0 < p1 ? p0 : p1, pairs[2 * np + 1] = p0 < p1 ? p1 : p0, np++;
				}
			qsort(pairs, np, 2 * sizeof *pairs, cmp_pair);
			for (size_t i = 0; i < np; i++)
				nedges += i == 0 || memcmp(pairs + 2 * i, pairs + 2 * (i - 1), 2 * sizeof *pairs) != 0;
			free(pairs);
			CHECK_EQ(v.interior_edges + v.boundary_edges, nedges);
			CHECK(v.nonmanifold > 0);
			hex_adj_free(&a);
			hex_mesh_free(m);
			continue;
		}
		reference_valence(m, &r);
		for (int b = 0; b < HEX_VALENCE_MAX; b++) {
			CHECK_EQ(v.interior[b], r.interior[b]);
			CHECK_EQ(v.boundary[b], r.boundary[b]);
		}
		CHECK_EQ(v.interior_edges, r.interior_edges);
		CHECK_EQ(v.boundary_edges, r.boundary_edges);
		CHECK_EQ(v.nonmanifold, r.nonmanifold);
		CHECK(r.interior[HEX_VALENCE_MAX - 1] + r.boundary[HEX_VALENCE_MAX - 1] > 0); /* the 20-face edge */
		CHECK(r.interior[12] > 0);
		/* Strict (hex_topo_build's HEX_NONMANIFOLD) and face counts: the topology's. */
		struct hex_validity val;
		struct hex_topo t;
		CHECK_EQ(hex_mesh_validate(m, &val, &err), HEX_OK);
		CHECK_EQ(hex_topo_build(&t, m, &a, &err), HEX_OK);
		size_t nf = 0, ne = 0;
		for (size_t f = 0; f < t.nfaces; f++)
			nf += t.face_nhex[f] > 2;
		for (size_t e = 0; e < t.nedges; e++)
			ne += (t.edge_flag[e] & HEX_NONMANIFOLD) != 0;
		CHECK_EQ(val.nonmanifold_faces, nf);
		CHECK_EQ(val.nonmanifold_edges, ne);
		/* Trial 0 is clean; then the duplicate or the hexes sharing A's bottom face. */
		CHECK(trial ? nf > 0 && ne > 0 && v.nonmanifold > 0 : nf == 0 && ne == 0 && v.nonmanifold == 0);
		hex_topo_free(&t);
		hex_adj_free(&a);
		hex_mesh_free(m);
	}
}

/* hex_valence_count without an adjacency equals the count from hex_adj_build's, with masks,
 * hexes with a repeated node; ids out of range are refused. */
TEST(valence_without_adjacency_equals_valence_with_it)
{
	struct hex_mesh *m = box(8, 6, 5, 0.2);
	/* Hex 3 gets corner 6 = corner 0 (a repeated node), hex 10 corners 2 = 5 = 7. */
	m->hex[8 * 3 + 6] = m->hex[8 * 3 + 0];
	m->hex[8 * 10 + 5] = m->hex[8 * 10 + 2], m->hex[8 * 10 + 7] = m->hex[8 * 10 + 2];
	uint8_t *mask = malloc(m->nhexes);
	uint64_t seed = 7;
	for (size_t h = 0; h < m->nhexes; h++)
		mask[h] = hexi_random_unit(&seed) < 0.3;
	struct hex_adj a;
	struct hex_err err;
	CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
	for (int withmask = 0; withmask < 2; withmask++) {
		struct hex_valence v, w;
		CHECK_EQ(hex_valence_count(m, &a, withmask ? mask : NULL, &v, &err), HEX_OK);
		CHECK_EQ(hex_valence_count(m, NULL, withmask ? mask : NULL, &w, &err), HEX_OK);
		CHECK(memcmp(&v, &w, sizeof v) == 0);
		CHECK(v.interior_edges + v.boundary_edges > 0);
	}
	m->hex[8 * 4 + 1] = (int32_t)m->nnodes;
	struct hex_valence w;
	CHECK_EQ(hex_valence_count(m, NULL, NULL, &w, &err), HEX_EDATA);
	free(mask);
	hex_adj_free(&a);
	hex_mesh_free(m);
}

/* hexi_node_lists_split (the node lists by node ranges on threads) against the serial counting
 * sort (hex_adj_build at 1 thread): the same offsets and lists, hex ids or corner codes (the
 * code's corner the node's first in its hex), for any number of parts, block size and thread
 * count; on the stressed meshes (repeated corners, duplicated hexes, fans), a box of them large
 * enough for hexi_node_lists to take the threads, and a box with its node ids shuffled (where
 * it leaves the sort to the serial path).  Then the count, hex_adj_build and the first id out
 * of range at 1, 2 and 3 threads: the 1-thread results. */
static void lists_equal_serial(const struct hex_mesh *m, const struct hex_adj *ref)
{
	static const size_t parts[] = {1, 2, 3, 5}, blocks[] = {1, 3, 64, 1024};
	int32_t *off = malloc((m->nnodes + 1) * sizeof *off), *list = malloc((8 * m->nhexes + 1) * sizeof *list);
	size_t total = (size_t)ref->off[m->nnodes];
	const char *threads[] = {"1", "2", "3"};
	for (int t = 0; t < 3; t++) {
		setenv("HEXKIT_THREADS", threads[t], 1);
		for (int codes = 0; codes < 2; codes++)
			for (int p = 0; p < 4; p++)
				for (int b = 0; b < 4; b++) {
					size_t bad = 0;
					memset(off, 0, (m->nnodes + 1) * sizeof *off);
					memset(list, 0xa5, (8 * m->nhexes + 1) * sizeof *list);
					CHECK_EQ(hexi_node_lists_split(m, codes, off, list, &bad, parts[p], blocks[b], 1), 0);
					CHECK(memcmp(off, ref->off, (m->nnodes + 1) * sizeof *off) == 0);
					size_t same = 0;
					for (size_t n = 0; n < m->nnodes; n++)
						for (int32_t i = ref->off[n]; i < ref->off[n + 1]; i++) {
							int32_t h = ref->list[i];
							same += codes ? list[i] >> 3 == h &&
							                    (list[i] & 7) == hex_local_node(m->hex + 8 * (size_t)h, (int32_t)n)
							              : list[i] == h;
						}
					CHECK_EQ(same, total);
				}
	}
	unsetenv("HEXKIT_THREADS");
	free(off), free(list);
}

static void count_equal_serial(struct hex_mesh *m, const struct hex_adj *ref)
{
	struct hex_err err;
	struct hex_valence v1, w1;
	setenv("HEXKIT_THREADS", "1", 1);
	CHECK_EQ(hex_valence_count(m, NULL, NULL, &v1, &err), HEX_OK);
	CHECK_EQ(hex_valence_count(m, ref, NULL, &w1, &err), HEX_OK);
	CHECK(memcmp(&v1, &w1, sizeof v1) == 0);
	const char *threads[] = {"2", "3"};
	for (int t = 0; t < 2; t++) {
		setenv("HEXKIT_THREADS", threads[t], 1);
		struct hex_valence v, w;
		struct hex_adj a;
		memset(&v, 0xa5, sizeof v), memset(&w, 0xa5, sizeof w);
		CHECK_EQ(hex_valence_count(m, NULL, NULL, &v, &err), HEX_OK);
		CHECK(memcmp(&v, &v1, sizeof v) == 0);
		CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
		CHECK(memcmp(a.off, ref->off, (m->nnodes + 1) * sizeof *a.off) == 0);
		CHECK(memcmp(a.list, ref->list, (size_t)ref->off[m->nnodes] * sizeof *a.list) == 0);
		CHECK_EQ(hex_valence_count(m, &a, NULL, &w, &err), HEX_OK);
		CHECK(memcmp(&w, &v1, sizeof w) == 0);
		hex_adj_free(&a);
		for (int nt = 1; nt <= 3; nt++) { /* on fewer threads, as beside the prediction */
			CHECK_EQ(hexi_valence_count_at(m, t ? ref : NULL, NULL, &v, &err, nt), HEX_OK);
			CHECK(memcmp(&v, &v1, sizeof v) == 0);
		}
	}
	/* Two ids out of range, the first (a negative one) named, as at 1 thread. */
	size_t at = 8 * (m->nhexes / 2) + 5, later = 8 * (m->nhexes - 3) + 2;
	int32_t keep = m->hex[at], keep2 = m->hex[later];
	m->hex[at] = -3, m->hex[later] = (int32_t)m->nnodes;
	char want[sizeof err.msg];
	setenv("HEXKIT_THREADS", "1", 1);
	CHECK_EQ(hex_valence_count(m, NULL, NULL, &v1, &err), HEX_EDATA);
	memcpy(want, err.msg, sizeof want);
	CHECK(strstr(want, "node id -2 out of range") != NULL);
	for (int t = 0; t < 2; t++) {
		setenv("HEXKIT_THREADS", threads[t], 1);
		struct hex_valence v;
		struct hex_adj a;
		CHECK_EQ(hex_valence_count(m, NULL, NULL, &v, &err), HEX_EDATA);
		CHECK(strcmp(err.msg, want) == 0);
		int32_t *off = calloc(m->nnodes + 1, sizeof *off), *list = malloc(8 * m->nhexes * sizeof *list);
		size_t bad = 0;
		CHECK_EQ(hexi_node_lists_split(m, 1, off, list, &bad, 3, 64, 1), 1);
		CHECK_EQ(bad, at);
		free(off), free(list);
		if (m->nhexes >= 32768) { /* the threaded sort refuses the ids too (the serial one cannot) */
			CHECK_EQ(hex_adj_build(&a, m, &err), HEX_EDATA);
			CHECK(strstr(err.msg, "node id -2 out of range") != NULL);
		}
	}
	unsetenv("HEXKIT_THREADS");
	m->hex[at] = keep, m->hex[later] = keep2;
}

TEST(node_lists_on_threads_equal_the_serial_sort)
{
	struct hex_err err;
	for (int trial = 0; trial < 7; trial++) {
		struct hex_mesh *m = trial < 5 ? stressed_mesh(trial, 7, 6, 5)
		                     : trial == 5 ? stressed_mesh(4, 44, 40, 36) : box(34, 34, 34, 0);
		if (trial == 6) { /* node ids shuffled: every block spans the whole id range */
			int32_t *perm = malloc(m->nnodes * sizeof *perm);
			uint64_t seed = 11;
			for (size_t n = 0; n < m->nnodes; n++)
				perm[n] = (int32_t)n;
			for (size_t n = m->nnodes; n-- > 1;) {
				size_t j = (size_t)(hexi_random_unit(&seed) * (double)(n + 1));
				int32_t x = perm[n];
				perm[n] = perm[j], perm[j] = x;
			}
			for (size_t i = 0; i < 8 * m->nhexes; i++)
				m->hex[i] = perm[m->hex[i]];
			free(perm);
		}
		struct hex_adj ref;
		setenv("HEXKIT_THREADS", "1", 1);
		CHECK_EQ(hex_adj_build(&ref, m, &err), HEX_OK);
		/* hexi_node_lists takes the threads on the large stressed mesh only */
		setenv("HEXKIT_THREADS", "2", 1);
		int32_t *off = calloc(m->nnodes + 1, sizeof *off), *list = malloc((8 * m->nhexes + 1) * sizeof *list);
		size_t bad = 0;
		CHECK_EQ(hexi_node_lists(m, 1, off, list, &bad), trial == 5 ? 0 : -1);
		free(off), free(list);
		lists_equal_serial(m, &ref);
		count_equal_serial(m, &ref);
		hex_adj_free(&ref);
		hex_mesh_free(m);
	}
}

/* hex_mesh_validate counts non-manifold faces and edges without the whole-mesh topology;
 * they must equal what hex_topo_build finds. */
TEST(validate_nonmanifold_counts_match_the_full_topology)
{
	for (int trial = 0; trial < 4; trial++) {
		struct hex_mesh *m = box(8, 6, 5, 0.2);
		uint64_t seed = 200 + (uint64_t)trial;
		uint8_t *keep = malloc(m->nhexes);
		for (size_t h = 0; h < m->nhexes; h++)
			keep[h] = hexi_random_unit(&seed) >= 0.12 * trial;
		drop_hexes(m, keep);
		free(keep);
		if (trial >= 2) { /* duplicated hexes: faces with 3 hexes */
			int32_t copy[8];
			memcpy(copy, m->hex + 8 * 40, sizeof copy);
			hex_mesh_add_hex(m, copy);
			memcpy(copy, m->hex + 8 * 3, sizeof copy);
			hex_mesh_add_hex(m, copy);
		}
		struct hex_validity v;
		struct hex_err err;
		CHECK_EQ(hex_mesh_validate(m, &v, &err), HEX_OK);
		struct hex_adj a;
		struct hex_topo t;
		CHECK_EQ(hex_adj_build(&a, m, &err), HEX_OK);
		CHECK_EQ(hex_topo_build(&t, m, &a, &err), HEX_OK);
		size_t nf = 0, ne = 0;
		int32_t first = -1;
		for (size_t f = 0; f < t.nfaces; f++)
			if (t.face_nhex[f] > 2) {
				nf++;
				if (first < 0)
					first = t.face_hex[2 * f];
			}
		for (size_t e = 0; e < t.nedges; e++)
			ne += (t.edge_flag[e] & HEX_NONMANIFOLD) != 0;
		CHECK_EQ(v.nonmanifold_faces, nf);
		CHECK_EQ(v.nonmanifold_edges, ne);
		if (trial >= 2) {
			CHECK(nf > 0);
			CHECK(v.duplicates == 2);
		}
		if (trial == 3)
			CHECK(ne > 0);
		if (v.inverted == 0 && nf)
			CHECK_EQ(v.first_bad, first);
		hex_topo_free(&t);
		hex_adj_free(&a);
		hex_mesh_free(m);
	}
}

/* hex_local_face against its definition (the first face with 4 equal (corner, q node) pairs
 * of the 16), on random corners from a small alphabet: repeated nodes in the hex and in q. */
TEST(local_face_matches_its_pairwise_definition)
{
	uint64_t r = 12345;
	int found = 0;
	for (int t = 0; t < 200000; t++) {
		int32_t hn[8], q[4];
		for (int i = 0; i < 12; i++) {
			r = r * 6364136223846793005ull + 1442695040888963407ull;
			int32_t v = (int32_t)((r >> 33) % (t % 3 == 0 ? 5 : 12));
			if (i < 8)
				hn[i] = v;
			else
				q[i - 8] = v;
		}
		if (t % 4 == 1) /* a real face of the hex, its corners rotated */
			for (int i = 0; i < 4; i++)
				q[i] = hn[hex_face_nodes[t % 6][(i + t) % 4]];
		int want = -1;
		for (int f = 0; f < 6 && want < 0; f++) {
			int hit = 0;
			for (int i = 0; i < 4; i++)
				for (int j = 0; j < 4; j++)
					hit += hn[hex_face_nodes[f][i]] == q[j];
			if (hit == 4)
				want = f;
		}
		CHECK_EQ(hex_local_face(hn, q), want);
		found += want >= 0;
	}
	CHECK(found > 50000);
}

int main(void)
{
	RUN(check_basic_names_the_first_offender_across_chunks);
	RUN(adjacency_lists_every_hex_once_ascending);
	RUN(adjacency_at_given_nodes_equals_the_whole_one_there);
	RUN(valence_matches_a_sorting_reference_on_meshes_with_holes);
	RUN(valence_matches_the_references_on_stressed_meshes);
	RUN(node_lists_on_threads_equal_the_serial_sort);
	RUN(valence_without_adjacency_equals_valence_with_it);
	RUN(validate_nonmanifold_counts_match_the_full_topology);
	RUN(local_face_matches_its_pairwise_definition);
	return DONE();
}
