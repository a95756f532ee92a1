/* The validity check of hexquality --check, shared by the tools' input and output gates:
 * inverted and degenerate hexes (hex_metrics_eval's classification), duplicate hexes, face
 * and edge doublets, non-manifold faces and edges (hex_mesh_validate_adj, then
 * hex_mesh_offenders to name them), and distinct nodes at the same position. */
#include <stdlib.h>
#include <string.h>

#include "hex.h"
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

/* hex_metrics_eval's flags of every hex, on all cores. */
struct geom_ctx {
	const struct hex_mesh *m;
	uint8_t *st;
};

static void geom_range(void *vc, size_t b, size_t e, size_t chunk)
{
	(void)chunk;
	struct geom_ctx *c = vc;
	double p[24];
	for (size_t h = b; h < e; h++) {
		struct hex_metrics x;
		hex_corners(c->m, (int32_t)h, p);
		c->st[h] = (uint8_t)hex_metrics_eval(p, 0, &x);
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

/* Unmerged coinciding nodes: boundary faces of two hexes whose nodes sit at the same four
 * positions, so the face between them is not shared (a crack the mesh does not mean: the
 * repair is to merge the nodes).  Bodies that only touch at a node or along an edge are
 * left alone.  Positions are hashed (open addressing on the coordinate bits: linear); only
 * the boundary faces all of whose nodes coincide with another node are sorted. */
static int check_coincident(const struct hex_mesh *m, const struct hex_adj *given, struct hex_gate_check *c)
{
	struct hex_adj own = {0};
	const struct hex_adj *a = given;
	size_t nn = m->nnodes, cap = 16, k = 0, nf = 0;
	while (cap < 2 * nn)
		cap *= 2;
	int32_t *rep = malloc((nn + 1) * sizeof *rep), *slot = malloc(cap * sizeof *slot), *faces = NULL;
	uint8_t *used = calloc(nn + 1, 1);
	int rc = -1;
	if (!rep || !slot || !used)
		goto out;
	memset(slot, 0xff, cap * sizeof *slot);
	for (size_t i = 0; i < 8 * m->nhexes; i++)
		used[m->hex[i]] = 1;
	size_t ncoinc = 0;
	for (size_t n = 0; n < nn; n++) {
		rep[n] = (int32_t)n;
		if (!used[n])
			continue;
		const double *p = m->xyz + 3 * n;
		for (size_t s = node_hash(p) & (cap - 1);; s = (s + 1) & (cap - 1)) {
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
		if (used[n] == 3) {
			if (!c->count[HEX_CK_COINCIDENT])
				c->pair[0] = rep[n], c->pair[1] = (int32_t)n;
			note(c, HEX_CK_COINCIDENT, n);
		}
	rc = 0;
out:
	free(rep), free(slot), free(used), free(faces);
	if (a == &own)
		hex_adj_free(&own);
	return rc;
}

int hex_mesh_check(const struct hex_mesh *m, const struct hex_adj *given, unsigned what, struct hex_gate_check *c,
                   struct hex_err *err)
{
	memset(c, 0, sizeof *c);
	for (int k = 0; k < HEX_CK_NKINDS; k++)
		for (int i = 0; i < HEX_CHECK_IDS; i++)
			c->first[k][i] = -1;
	c->pair[0] = c->pair[1] = -1;
	int brc = hex_mesh_check_basic(m, "mesh", err);
	if (brc)
		return brc;
	if (what & HEX_CHECK_GEOMETRY) {
		struct geom_ctx g = {m, malloc(m->nhexes + 1)};
		if (!g.st || hexi_parallel_for(m->nhexes, geom_range, &g)) {
			free(g.st);
			return hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
		}
		for (size_t h = 0; h < m->nhexes; h++)
			if (g.st[h])
				note(c, g.st[h] & HEX_DEGENERATE ? HEX_CK_DEGENERATE : HEX_CK_INVERTED, h);
		free(g.st);
	}
	if (what & HEX_CHECK_NODES && !(what & HEX_CHECK_TOPOLOGY))
		return check_coincident(m, given, c) ? hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh") : HEX_OK;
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
	if (what & HEX_CHECK_NODES && check_coincident(m, a, c))
		rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
	struct hex_validity v;
	memset(&v, 0, sizeof v);
	if (!rc && what & HEX_CHECK_TOPOLOGY)
		rc = hex_mesh_validate_adj(m, a, &v, err);
	/* The offender search costs more than the counts: only when there is something to name. */
	if (!rc && v.duplicates + v.face_doublets + v.edge_doublets + v.nonmanifold_faces + v.nonmanifold_edges) {
		uint8_t *flags = malloc(m->nhexes + 1);
		if (!flags || hex_mesh_offenders(m, a, flags, err))
			rc = hex_err_set(err, HEX_ENOMEM, "out of memory checking the mesh");
		for (size_t h = 0; !rc && h < m->nhexes; h++) {
			if (flags[h] & HEX_OFFENCE_DUPLICATE)
				note(c, HEX_CK_DUPLICATE, h);
			if (flags[h] & HEX_OFFENCE_FACE_DOUBLET)
				note(c, HEX_CK_FACE_DOUBLET, h);
			if (flags[h] & HEX_OFFENCE_EDGE_DOUBLET)
				note(c, HEX_CK_EDGE_DOUBLET, h);
			if (flags[h] & HEX_OFFENCE_NONMANIFOLD)
				note(c, HEX_CK_NONMANIFOLD, h);
		}
		free(flags);
	}
	if (a == &own)
		hex_adj_free(&own);
	return rc;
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
