/* The validity check of hexquality --check, shared by the tools' input and output gates:
 * inverted and degenerate hexes (hex_metrics_eval's classification), duplicate hexes, face
 * and edge doublets, non-manifold faces and edges (hex_mesh_validate_adj, then
 * hex_mesh_offenders to name them), and distinct nodes at the same position. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "alloc_impl.h"
#include "core_impl.h"

const char *const hex_check_names[HEX_CK_NKINDS] = {
	"inverted", "degenerate", "duplicate", "in a face doublet", "in an edge doublet", "non-manifold",
	"coinciding"};

static void note(struct hex_gate_check *c, int kind, size_t id)
{
	if (c->count[kind] < HEX_CHECK_IDS)
		c->first[kind][c->count[kind]] = (int32_t)id;
	c->count[kind]++;
}

static void check_clear(struct hex_gate_check *c)
{
	memset(c, 0, sizeof *c);
	for (int k = 0; k < HEX_CK_NKINDS; k++)
		for (int i = 0; i < HEX_CHECK_IDS; i++)
			c->first[k][i] = -1;
	c->pair[0] = c->pair[1] = -1;
}

/* hex_metrics_eval's flags of every hex, on all cores, as the hex's offence bit. */
struct geom_ctx {
	const struct hex_mesh *m;
	uint8_t *hb;
};

static void geom_range(void *vc, size_t b, size_t e, size_t chunk)
{
	(void)chunk;
	struct geom_ctx *c = vc;
	for (size_t h = b; h < e; h += HEXI_METRIC_LANES) {
		int32_t hs[HEXI_METRIC_LANES];
		unsigned st[HEXI_METRIC_LANES];
		int n = e - h < HEXI_METRIC_LANES ? (int)(e - h) : HEXI_METRIC_LANES;
		for (int i = 0; i < n; i++)
			hs[i] = (int32_t)(h + (size_t)i);
		hexi_metrics_status(c->m, hs, n, st);
		for (int i = 0; i < n; i++)
			c->hb[h + (size_t)i] =
				st[i] ? (uint8_t)(1u << (st[i] & HEX_DEGENERATE ? HEX_CK_DEGENERATE : HEX_CK_INVERTED)) : 0;
	}
}

static uint64_t coord_bits(double v)
{
	v += 0.0; /* -0 and +0 are the same position */
	uint64_t u;
	memcpy(&u, &v, sizeof u);
	return u;
}

static uint64_t node_hash(const double *p)
{
	uint64_t h = 0x9e3779b97f4a7c15u;
	for (int x = 0; x < 3; x++) {
		h ^= coord_bits(p[x]);
		h *= 0xff51afd7ed558ccdu;
		h ^= h >> 33;
	}
	return h;
}

static int cmp_face(const void *x, const void *y)
{
	const int32_t *a = x, *b = y;
	for (int i = 0; i < 5; i++)
		if (a[i] != b[i])
			return a[i] < b[i] ? -1 : 1;
	return 0;
}

/* The position hash in COINC_PARTS parts by the hash's top bits, each its own table, one task
 * each: a position belongs to one part, whose nodes are met in id order, so every node gets
 * the lowest node at its position as when one table took them all (whatever the threads). */
enum { COINC_PARTS = 2 };
struct coinc_ctx {
	const struct hex_mesh *m;
	int32_t *rep, *slot; /* slot: COINC_PARTS tables of cap entries */
	uint8_t *used;
	size_t cap, n[COINC_PARTS];
};

static void coinc_part(void *vc, size_t b, size_t e, size_t part)
{
	(void)b, (void)e;
	struct coinc_ctx *c = vc;
	const struct hex_mesh *m = c->m;
	size_t cap = c->cap, ncoinc = 0;
	int32_t *slot = c->slot + part * cap, *rep = c->rep;
	uint8_t *used = c->used;
	memset(slot, 0xff, cap * sizeof *slot);
	for (size_t n = 0; n < m->nnodes; n++) {
		const double *p = m->xyz + 3 * n;
		uint64_t hash = node_hash(p);
		if ((size_t)(hash >> 63) != part) /* the top bit: COINC_PARTS == 2 */
			continue;
		rep[n] = (int32_t)n;
		if (!used[n])
			continue;
		for (size_t s = hash & (cap - 1);; s = (s + 1) & (cap - 1)) {
			if (slot[s] < 0) {
				slot[s] = (int32_t)n;
				break;
			}
			const double *q = m->xyz + 3 * (size_t)slot[s];
			if (p[0] == q[0] && p[1] == q[1] && p[2] == q[2]) {
				rep[n] = slot[s], used[slot[s]] = 2, used[n] = 2, ncoinc++;
				break;
			}
		}
	}
	c->n[part] = ncoinc;
}

/* Unmerged coinciding nodes: boundary faces of two hexes whose nodes sit at the same four
 * positions, so the face between them is not shared (a crack the mesh does not mean: the
 * repair is to merge the nodes).  Bodies that only touch at a node or along an edge are
 * left alone.  Positions are hashed (open addressing on the coordinate bits: linear); only
 * the boundary faces all of whose nodes coincide with another node are sorted.  on[n] (nnodes,
 * -1 on entry) gets the node that node n coincides with. */
static int check_coincident(const struct hex_mesh *m, const struct hex_adj *given, int32_t *on)
{
	struct hex_adj own = {0};
	const struct hex_adj *a = given;
	size_t nn = m->nnodes, cap = 16, k = 0, nf = 0;
	while (COINC_PARTS * cap < 2 * nn)
		cap *= 2;
	int32_t *rep = hexi_big_alloc((nn + 1) * sizeof *rep), *faces = NULL;
	int32_t *slot = hexi_big_alloc(COINC_PARTS * cap * sizeof *slot);
	uint8_t *used = a ? hexi_big_alloc(nn + 1) : hexi_big_calloc(nn + 1, 1);
	int rc = -1;
	if (!rep || !slot || !used)
		goto out;
	/* The nodes some hex has: from the adjacency's offsets when there is one. */
	if (a)
		for (size_t n = 0; n < nn; n++)
			used[n] = a->off[n + 1] > a->off[n];
	else
		for (size_t i = 0; i < 8 * m->nhexes; i++)
			used[m->hex[i]] = 1;
	struct coinc_ctx cc = {m, rep, slot, used, cap, {0}};
	hexi_parallel_for(COINC_PARTS * (size_t)HEXI_CHUNK, coinc_part, &cc);
	size_t ncoinc = 0;
	for (int i = 0; i < COINC_PARTS; i++)
		ncoinc += cc.n[i];
	if (!ncoinc) {
		rc = 0;
		goto out;
	}
	if (!a) { /* only now: a mesh without coinciding nodes needs no adjacency */
		if (hex_adj_build(&own, m, NULL))
			goto out;
		a = &own;
	}
	/* Boundary faces on coinciding nodes only, keyed by their sorted representatives. */
	for (int pass = 0; pass < 2; pass++) {
		for (size_t h = 0; h < m->nhexes; h++)
			for (int f = 0; f < 6; f++) {
				const int32_t *hn = m->hex + 8 * h;
				int all = 1;
				for (int j = 0; j < 4; j++)
					all &= used[hn[hex_face_nodes[f][j]]] == 2;
				if (!all || hex_adj_neighbor(a, (int32_t)h, f) != -1)
					continue;
				if (pass) {
					int32_t *r = faces + 6 * k++;
					for (int j = 0; j < 4; j++)
						r[j] = rep[hn[hex_face_nodes[f][j]]];
					for (int i = 1; i < 4; i++) /* insertion sort of 4 */
						for (int j = i; j > 0 && r[j - 1] > r[j]; j--) {
							int32_t t = r[j];
							r[j] = r[j - 1], r[j - 1] = t;
						}
					r[4] = 0, r[5] = (int32_t)(6 * h + (size_t)f);
				} else
					nf++;
			}
		if (!pass && !(faces = malloc((6 * nf + 1) * sizeof *faces)))
			goto out;
	}
	qsort(faces, nf, 6 * sizeof *faces, cmp_face);
	/* Nodes of the faces that meet another face at the same positions: flagged in used (3). */
	for (size_t i = 0; i + 1 < nf; i++)
		if (!memcmp(faces + 6 * i, faces + 6 * (i + 1), 4 * sizeof *faces))
			for (size_t t = i; t <= i + 1; t++) {
				int32_t h = faces[6 * t + 5] / 6, f = faces[6 * t + 5] % 6;
				for (int j = 0; j < 4; j++) {
					int32_t v = m->hex[8 * (size_t)h + (size_t)hex_face_nodes[f][j]];
					if (rep[v] != v)
						used[v] = 3;
				}
			}
	for (size_t n = 0; n < nn; n++)
		if (used[n] == 3)
			on[n] = rep[n];
	rc = 0;
out:
	hexi_big_free(rep), hexi_big_free(slot), hexi_big_free(used), free(faces);
	if (a == &own)
		hex_adj_free(&own);
	return rc;
}

/* Offence bits of every hex (1 << HEX_CK_* for the hex kinds, OVERLAP for a duplicate or a hex
 * on a face shared by more than two hexes) into hb, and for every node the node it coincides
 * with (-1: none) into on. */
#define OVERLAP 0x80u
static int collect(const struct hex_mesh *m, const struct hex_adj *given, unsigned what, int basic_done, uint8_t *hb,
                   int32_t *on, struct hex_err *err)
{
	memset(hb, 0, m->nhexes);
	for (size_t n = 0; n < m->nnodes; n++)
		on[n] = -1;
	int brc = basic_done ? HEX_OK : hex_mesh_check_basic(m, "mesh", err);
	if (brc)
		return brc;
	if (what & HEX_CHECK_GEOMETRY) {
		struct geom_ctx g = {m, hb}; /* the first bits set in hb */
		if (hexi_parallel_for(m->nhexes, geom_range, &g))
			return hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
	}
	if (what & HEX_CHECK_NODES && !(what & HEX_CHECK_TOPOLOGY))
		return check_coincident(m, given, on) ? hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh") : HEX_OK;
	if (!(what & HEX_CHECK_TOPOLOGY))
		return HEX_OK;
	struct hex_adj own;
	const struct hex_adj *a = given;
	if (!a) {
		if (hex_adj_build(&own, m, err))
			return err ? err->status : HEX_ENOMEM;
		a = &own;
	}
	int rc = HEX_OK;
	if (what & HEX_CHECK_NODES && check_coincident(m, a, on))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
	struct hex_validity v;
	memset(&v, 0, sizeof v);
	if (!rc && hexi_topo_offences(m, a, &v))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory validating the mesh");
	/* The offender search costs more than the counts: only when there is something to name. */
	if (!rc && v.duplicates + v.face_doublets + v.edge_doublets + v.nonmanifold_faces + v.nonmanifold_edges) {
		uint8_t *flags = malloc(m->nhexes + 1);
		if (!flags || hex_mesh_offenders(m, a, flags, err))
			rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
		for (size_t h = 0; !rc && h < m->nhexes; h++) {
			if (flags[h] & HEX_OFFENCE_DUPLICATE)
				hb[h] |= 1u << HEX_CK_DUPLICATE | OVERLAP;
			if (flags[h] & HEX_OFFENCE_FACE_DOUBLET)
				hb[h] |= 1u << HEX_CK_FACE_DOUBLET;
			if (flags[h] & HEX_OFFENCE_EDGE_DOUBLET)
				hb[h] |= 1u << HEX_CK_EDGE_DOUBLET;
			if (flags[h] & HEX_OFFENCE_NONMANIFOLD) {
				hb[h] |= 1u << HEX_CK_NONMANIFOLD;
				/* a face of more than two hexes overlaps volume; an edge where two parts
				 * touch does not */
				const int32_t *hn = m->hex + 8 * h;
				for (int f = 0; f < 6; f++) {
					int32_t q[4], tmp[3];
					for (int j = 0; j < 4; j++)
						q[j] = hn[hex_face_nodes[f][j]];
					if (hex_adj_face_hexes(a, q, tmp, 3) > 2)
						hb[h] |= OVERLAP;
				}
			}
		}
		free(flags);
	}
	if (a == &own)
		hex_adj_free(&own);
	return rc;
}

/* The key of an offence: its kind and where it is (the hex's centroid, the node's position),
 * exact bits, so that it survives renumbering and a hex nobody moved keeps it. */
static uint64_t offence_key(int kind, const double *p)
{
	uint64_t h = 0x243f6a8885a308d3u ^ (uint64_t)kind;
	for (int x = 0; x < 3; x++) {
		h ^= coord_bits(p[x]);
		h *= 0xff51afd7ed558ccdu;
		h ^= h >> 33;
		h *= 0xc4ceb9fe1a85ec53u;
		h ^= h >> 29;
	}
	return h;
}

static uint64_t mix64(uint64_t x)
{
	x ^= x >> 30;
	x *= 0xbf58476d1ce4e5b9u;
	x ^= x >> 27;
	x *= 0x94d049bb133111ebu;
	return x ^ (x >> 31);
}

/* The key of a pair offence (a duplicate, a face or an edge doublet) of hex h: the positions of
 * the nodes it shares with each hex it makes that kind of bad pair with (topo.c's rule, kept in
 * step with it here).  Those nodes are where the defect is: an operation that changes the
 * hex's other nodes (a pillow that puts a new layer on one of its faces, a smoothing of the
 * far side) leaves the defect the input had, and it is not called new.  0: no partner found. */
static uint64_t pair_key(const struct hex_mesh *m, const struct hex_adj *a, size_t h, int kind)
{
	const int32_t *hn = m->hex + 8 * h;
	uint64_t key = 0;
	for (int c = 0; c < 8; c++)
		for (int32_t i = a->off[hn[c]]; i < a->off[hn[c] + 1]; i++) {
			int32_t g = a->list[i];
			const int32_t *gn = m->hex + 8 * (size_t)g;
			/* each other hex once: at the first corner of h that it has */
			int first = g != (int32_t)h;
			for (int d = 0; d < c && first; d++)
				first = hex_local_node(gn, hn[d]) < 0;
			if (!first)
				continue;
			int shared = 0, faces = 0, edges = 0;
			uint64_t sk = 0;
			for (int x = 0; x < 8; x++)
				for (int y = 0; y < 8; y++)
					if (hn[x] == gn[y]) {
						shared++;
						sk += offence_key(kind, m->xyz + 3 * (size_t)hn[x]);
					}
			if (shared < 3)
				continue;
			for (int f = 0; f < 6; f++) {
				int32_t q[4];
				for (int j = 0; j < 4; j++)
					q[j] = hn[hex_face_nodes[f][j]];
				faces += hex_local_face(gn, q) >= 0;
			}
			/* An edge doublet at an edge where two parts touch (more than two boundary faces)
			 * is where that edge is: keyed by the positions of its ends, as a non-manifold
			 * hex is (below).  Its hexes' other common nodes may lie on a boundary curve that
			 * a smoothing slides them along (the HexDom fertility's doublets: two touching
			 * edges' ends are vertices, a third common node is on a curve). */
			uint64_t tk = 0;
			for (int e = 0; e < 12; e++) {
				int32_t n0 = hn[hex_edge_nodes[e][0]], n1 = hn[hex_edge_nodes[e][1]];
				if (hex_local_edge(gn, n0, n1) < 0)
					continue;
				edges++;
				int bnd = 0;
				hex_edge_valence(a, n0, n1, NULL, &bnd);
				if (bnd == 2)
					tk += offence_key(kind, m->xyz + 3 * (size_t)n0) + offence_key(kind, m->xyz + 3 * (size_t)n1);
			}
			int k = shared == 8 ? HEX_CK_DUPLICATE
			      : faces >= 2  ? HEX_CK_FACE_DOUBLET
			      : faces == 0 && edges >= 2 ? HEX_CK_EDGE_DOUBLET : -1;
			if (k == HEX_CK_EDGE_DOUBLET && tk)
				sk = tk;
			if (k == kind)
				key ^= mix64(sk);
		}
	return key;
}

static void hex_centroid8(const struct hex_mesh *m, size_t h, double c[3])
{
	c[0] = c[1] = c[2] = 0;
	for (int k = 0; k < 8; k++)
		for (int x = 0; x < 3; x++)
			c[x] += m->xyz[3 * (size_t)m->hex[8 * h + (size_t)k] + (size_t)x];
}

static int cmp_u64(const void *x, const void *y)
{
	uint64_t a = *(const uint64_t *)x, b = *(const uint64_t *)y;
	return a < b ? -1 : a > b;
}

static int in_base(const struct hex_check_base *b, uint64_t k)
{
	return b && b->n && bsearch(&k, b->key, b->n, sizeof k, cmp_u64) != NULL;
}

void hex_check_base_free(struct hex_check_base *b)
{
	free(b->key);
	b->key = NULL;
	b->n = 0;
}

int hex_mesh_check_split(const struct hex_mesh *m, const struct hex_adj *a, unsigned what,
                         const struct hex_check_policy *policy, struct hex_gate_check *c,
                         struct hex_gate_check *tolerated, struct hex_check_base *base_out, struct hex_err *err)
{
	struct hex_gate_check sink;
	check_clear(c);
	check_clear(&sink);
	if (!tolerated)
		tolerated = &sink;
	else
		check_clear(tolerated);
	if (base_out)
		base_out->n = 0, base_out->key = NULL;
	uint8_t *hb = hexi_big_alloc(m->nhexes + 1), *reach = NULL;
	int32_t *on = hexi_big_alloc((m->nnodes + 1) * sizeof *on);
	if (!hb || !on) {
		hexi_big_free(hb), hexi_big_free(on);
		return hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
	}
	struct hex_adj own = {0};
	int rc = HEX_OK;
	int basic_done = 0;
	if (!a && what & HEX_CHECK_TOPOLOGY) {
		rc = hex_mesh_check_basic(m, "mesh", err);
		basic_done = 1;
		if (!rc && hex_adj_build(&own, m, err))
			rc = err ? err->status : HEX_ENOMEM;
		if (!rc)
			a = &own;
	}
	if (!rc)
		rc = collect(m, a, what, basic_done, hb, on, err);
	size_t nbad = 0;
	for (size_t h = 0; !rc && h < m->nhexes; h++)
		nbad += hb[h] != 0;
	for (size_t n = 0; !rc && n < m->nnodes; n++)
		nbad += on[n] >= 0;
	if (rc || !nbad)
		goto out;
	const struct hex_check_base *base = policy ? policy->base : NULL;
	/* The reach: the given hexes and policy->rings rings of hexes around them (sharing a node);
	 * a node is in reach when a hex in reach has it.  Grown node by node: linear per ring. */
	uint8_t *nreach = NULL;
	if (policy && policy->reach) {
		reach = malloc(m->nhexes + 1);
		nreach = calloc(m->nnodes + 1, 1);
		if (!reach || !nreach) {
			free(nreach);
			rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
			goto out;
		}
		memcpy(reach, policy->reach, m->nhexes);
		for (int r = 0; r <= policy->rings; r++) {
			for (size_t h = 0; h < m->nhexes; h++)
				if (reach[h])
					for (int k = 0; k < 8; k++)
						nreach[m->hex[8 * h + (size_t)k]] = 1;
			if (r == policy->rings)
				break;
			for (size_t h = 0; h < m->nhexes; h++)
				for (int k = 0; k < 8 && !reach[h]; k++)
					reach[h] = nreach[m->hex[8 * h + (size_t)k]];
		}
	}
	if (base_out && !(base_out->key = malloc(nbad * HEX_CK_NKINDS * sizeof *base_out->key))) {
		free(nreach);
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
		goto out;
	}
	for (size_t h = 0; h < m->nhexes; h++) {
		if (!hb[h])
			continue;
		double p[3];
		hex_centroid8(m, h, p);
		for (int k = 0; k < HEX_CK_NKINDS; k++) {
			if (k == HEX_CK_COINCIDENT || !(hb[h] & 1u << k))
				continue;
			uint64_t key = offence_key(k, p);
			/* Two parts touching along an edge are where that edge is, whatever a smoothing
			 * did to the hexes' other nodes: keyed by the positions of its ends. */
			if (k == HEX_CK_NONMANIFOLD && !(hb[h] & OVERLAP) && a) {
				uint64_t ek = 0;
				const int32_t *hn = m->hex + 8 * h;
				for (int e = 0; e < 12; e++) {
					int bnd = 0;
					int32_t n0 = hn[hex_edge_nodes[e][0]], n1 = hn[hex_edge_nodes[e][1]];
					hex_edge_valence(a, n0, n1, NULL, &bnd);
					if (bnd == 2)
						ek ^= offence_key(k, m->xyz + 3 * (size_t)n0) + offence_key(k, m->xyz + 3 * (size_t)n1);
				}
				if (ek)
					key = ek;
			}
			if ((k == HEX_CK_DUPLICATE || k == HEX_CK_FACE_DOUBLET || k == HEX_CK_EDGE_DOUBLET) && a) {
				uint64_t pk = pair_key(m, a, h, k);
				if (pk)
					key = pk;
			}
			if (base_out)
				base_out->key[base_out->n++] = key;
			int away = policy && !(hb[h] & OVERLAP) && ((reach && !reach[h]) || policy->handled & 1u << k);
			note(away || in_base(base, key) ? tolerated : c, k, h);
		}
	}
	for (size_t n = 0; n < m->nnodes; n++) {
		if (on[n] < 0)
			continue;
		uint64_t key = offence_key(HEX_CK_COINCIDENT, m->xyz + 3 * n);
		if (base_out)
			base_out->key[base_out->n++] = key;
		int away = policy && ((nreach && !nreach[n]) || policy->handled & 1u << HEX_CK_COINCIDENT);
		struct hex_gate_check *to = away || in_base(base, key) ? tolerated : c;
		if (!to->count[HEX_CK_COINCIDENT])
			to->pair[0] = on[n], to->pair[1] = (int32_t)n;
		note(to, HEX_CK_COINCIDENT, n);
	}
	free(nreach);
	if (base_out)
		qsort(base_out->key, base_out->n, sizeof *base_out->key, cmp_u64);
out:
	hexi_big_free(hb), hexi_big_free(on), free(reach);
	if (a == &own)
		hex_adj_free(&own);
	if (rc && base_out)
		hex_check_base_free(base_out);
	return rc;
}

int hex_mesh_check(const struct hex_mesh *m, const struct hex_adj *given, unsigned what, struct hex_gate_check *c,
                   struct hex_err *err)
{
	return hex_mesh_check_split(m, given, what, NULL, c, NULL, NULL, err);
}

size_t hex_check_total(const struct hex_gate_check *c)
{
	size_t n = 0;
	for (int k = 0; k < HEX_CK_NKINDS; k++)
		n += c->count[k];
	return n;
}

void hex_check_describe(const struct hex_gate_check *c, char *buf, size_t cap)
{
	size_t len = 0;
	if (cap)
		buf[0] = 0;
	for (int k = 0; k < HEX_CK_NKINDS && len + 1 < cap; k++) {
		size_t n = c->count[k];
		if (!n)
			continue;
		const char *what = k == HEX_CK_COINCIDENT ? (n > 1 ? "nodes" : "node") : (n > 1 ? "hexes" : "hex");
		len += (size_t)snprintf(buf + len, cap - len, "%s%zu %s %s:", len ? "; " : "", n, what, hex_check_names[k]);
		if (k == HEX_CK_COINCIDENT) { /* name the first pair: the node and the one it sits on */
			if (len < cap)
				len += (size_t)snprintf(buf + len, cap - len, " %ld (at node %ld)", (long)c->first[k][0] + 1,
				                        (long)c->pair[0] + 1);
			if (n > 1 && len < cap)
				len += (size_t)snprintf(buf + len, cap - len, " ...");
			continue;
		}
		for (size_t i = 0; i < n && i < HEX_CHECK_IDS && len < cap; i++)
			len += (size_t)snprintf(buf + len, cap - len, " %ld", (long)c->first[k][i] + 1);
		if (n > HEX_CHECK_IDS && len < cap)
			len += (size_t)snprintf(buf + len, cap - len, " ...");
	}
	if (len >= cap && cap > 4)
		memcpy(buf + cap - 4, "...", 4);
}

/* ---------------------------------------------------------------- untangling in reach */

static size_t bad_in(const struct hex_mesh *m, const uint8_t *in, uint8_t *bad, int32_t *first, size_t nfirst)
{
	size_t n = 0;
	double p[24];
	for (size_t h = 0; h < m->nhexes; h++) {
		struct hex_metrics x;
		int sel = in[h] != 0; /* (bad may be in itself) */
		bad[h] = 0;
		if (!sel)
			continue;
		hex_corners(m, (int32_t)h, p);
		if (hex_metrics_eval(p, 0, &x)) {
			if (n < nfirst)
				first[n] = (int32_t)h;
			bad[h] = 1, n++;
		}
	}
	return n;
}

int hex_untangle_near(struct hex_mesh *m, const uint8_t *reach, int rings, int apply, struct hex_untangle_report *r,
                      struct hex_err *err)
{
	memset(r, 0, sizeof *r);
	for (int i = 0; i < HEX_CHECK_IDS; i++)
		r->first[i] = r->left_first[i] = -1;
	uint8_t *in = malloc(m->nhexes + 1), *bad = malloc(m->nhexes + 1), *lev = calloc(m->nnodes + 1, 1);
	int rc = HEX_OK;
	if (!in || !bad || !lev) {
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory untangling the mesh");
		goto out;
	}
	/* The reach as the input gate grows it: the hexes, then rings rings sharing a node. */
	for (size_t h = 0; h < m->nhexes; h++)
		in[h] = reach ? reach[h] != 0 : 1;
	for (int ring = 0; reach && ring < rings; ring++) {
		for (size_t h = 0; h < m->nhexes; h++)
			if (in[h])
				for (int k = 0; k < 8; k++)
					lev[m->hex[8 * h + (size_t)k]] = 1;
		for (size_t h = 0; h < m->nhexes; h++)
			for (int k = 0; k < 8 && !in[h]; k++)
				in[h] = lev[m->hex[8 * h + (size_t)k]];
	}
	r->found = bad_in(m, in, bad, r->first, HEX_CHECK_IDS);
	r->left = r->found;
	memcpy(r->left_first, r->first, sizeof r->first);
	if (!r->found || !apply)
		goto out;
	/* hex_smooth untangles first; wider rings only while hexes stay folded: 1, 2, then 4. */
	struct hex_smooth_opts so;
	hex_smooth_defaults(&so);
	struct hex_smooth_stats ss = {0};
	ss.inverted_after = r->found;
	for (so.layers = 1; ss.inverted_after && so.layers <= 4; so.layers *= 2) {
		if ((rc = hex_smooth(m, bad, &so, &ss, err)))
			goto out;
		r->layers = so.layers, r->moved += ss.moved;
	}
	/* what stays folded (in is the mask it reuses: only counts are wanted now) */
	r->left = bad_in(m, in, in, r->left_first, HEX_CHECK_IDS);
	/* the lowest scaled Jacobian of the hexes it untangled */
	r->min_after = 1;
	double p[24];
	for (size_t h = 0; h < m->nhexes; h++) {
		if (!bad[h])
			continue;
		struct hex_metrics x;
		hex_corners(m, (int32_t)h, p);
		hex_metrics_eval(p, 0, &x);
		if (x.scaled_jacobian < r->min_after)
			r->min_after = x.scaled_jacobian;
	}
out:
	free(in), free(bad), free(lev);
	return rc;
}
