/* Singularity structure: singular edges, curves and nodes, and the base complex (components
 * cut out by separatrix faces, base-complex sheets and chords).  Everything is built on the
 * derived topology (hex_topo) with flat arrays, counting sorts and union-finds: linear in the
 * mesh.  See hex.h for the definitions. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"
#include "uf_impl.h"

void hex_singularity_free(struct hex_singularity *s)
{
	free(s->edge), free(s->edge_faces), free(s->edge_hexes), free(s->edge_boundary), free(s->edge_curve);
	free(s->curves), free(s->curve_edge), free(s->node), free(s->hex_component);
	memset(s, 0, sizeof *s);
}

/* Local edge of corners i and j (-1 if none), and the class perpendicular to each face. */
static int8_t corner_edge[8][8];
static int face_perp[6];
static int tables_ready;

static void init_tables(void)
{
	if (tables_ready)
		return;
	memset(corner_edge, -1, sizeof corner_edge);
	for (int e = 0; e < 12; e++) {
		int i = hex_edge_nodes[e][0], j = hex_edge_nodes[e][1];
		corner_edge[i][j] = corner_edge[j][i] = (int8_t)e;
	}
	for (int f = 0; f < 6; f++) {
		int used = 0;
		for (int c = 0; c < 4; c++)
			used |= 1 << hex_edge_class[corner_edge[hex_face_nodes[f][c]][hex_face_nodes[f][(c + 1) % 4]]];
		face_perp[f] = used == 3 ? 2 : used == 5 ? 1 : 0;
	}
	tables_ready = 1;
}

/* The angle of hex h at its local edge le, between its two faces there, in degrees. */
static double hex_edge_angle(const struct hex_mesh *m, int32_t h, int le)
{
	const int32_t *hn = m->hex + 8 * (size_t)h;
	int ca = hex_edge_nodes[le][0], cb = hex_edge_nodes[le][1];
	/* The other two edges at corner ca leave along the two faces. */
	int other[2], k = 0;
	for (int e = 0; e < 12 && k < 2; e++) {
		if (e == le)
			continue;
		if (hex_edge_nodes[e][0] == ca)
			other[k++] = hex_edge_nodes[e][1];
		else if (hex_edge_nodes[e][1] == ca)
			other[k++] = hex_edge_nodes[e][0];
	}
	const double *a = m->xyz + 3 * (size_t)hn[ca], *b = m->xyz + 3 * (size_t)hn[cb];
	const double *p = m->xyz + 3 * (size_t)hn[other[0]], *q = m->xyz + 3 * (size_t)hn[other[1]];
	double t[3], u[3], w[3], tt = 0, ut = 0, wt = 0;
	for (int c = 0; c < 3; c++) {
		t[c] = b[c] - a[c], u[c] = p[c] - a[c], w[c] = q[c] - a[c];
		tt += t[c] * t[c];
	}
	if (!(tt > 0))
		return 90.0;
	for (int c = 0; c < 3; c++)
		ut += u[c] * t[c], wt += w[c] * t[c];
	for (int c = 0; c < 3; c++) /* project both onto the plane normal to the edge */
		u[c] -= ut / tt * t[c], w[c] -= wt / tt * t[c];
	double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
	double sn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]), cs = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
	return atan2(sn, cs) * (180.0 / 3.14159265358979323846);
}

/* Kind of a singular edge: curves hold edges of one kind. */
static int64_t edge_kind(const struct hex_singularity *s, int32_t i)
{
	return (int64_t)s->edge_faces[i] << 32 | (int64_t)s->edge_hexes[i] << 1 | s->edge_boundary[i];
}

/* Singular edges from the topology: interior valence != 4, boundary hex count != ideal. */
static int find_singular_edges(const struct hex_mesh *m, const struct hex_topo *t, struct hex_singularity *s,
                               uint8_t *sing)
{
	double *angle = calloc(t->nedges + 1, sizeof *angle);
	if (!angle)
		return HEX_ENOMEM;
	for (size_t h = 0; h < m->nhexes; h++)
		for (int le = 0; le < 12; le++) {
			int32_t e = t->hex_edge[12 * h + le];
			if (t->edge_flag[e] == HEX_BOUNDARY)
				angle[e] += hex_edge_angle(m, (int32_t)h, le);
		}
	size_t n = 0;
	for (size_t e = 0; e < t->nedges; e++) {
		sing[e] = 0;
		if (t->edge_flag[e] & HEX_NONMANIFOLD) {
			s->nonmanifold_edges++;
			continue;
		}
		if (t->edge_flag[e] & HEX_BOUNDARY) {
			long ideal = lround(angle[e] / 90.0);
			if (ideal < 1)
				ideal = 1;
			sing[e] = t->edge_nhex[e] != ideal;
		} else
			sing[e] = t->edge_nhex[e] != 4;
		n += sing[e];
	}
	free(angle);
	s->nedges = n;
	s->edge = malloc((2 * n + 1) * sizeof *s->edge);
	s->edge_faces = malloc((n + 1) * sizeof *s->edge_faces);
	s->edge_hexes = malloc((n + 1) * sizeof *s->edge_hexes);
	s->edge_boundary = malloc(n + 1);
	s->edge_curve = malloc((n + 1) * sizeof *s->edge_curve);
	if (!s->edge || !s->edge_faces || !s->edge_hexes || !s->edge_boundary || !s->edge_curve)
		return HEX_ENOMEM;
	n = 0;
	for (size_t e = 0; e < t->nedges; e++)
		if (sing[e]) {
			s->edge[2 * n] = t->edge[2 * e], s->edge[2 * n + 1] = t->edge[2 * e + 1];
			s->edge_faces[n] = t->edge_nface[e], s->edge_hexes[n] = t->edge_nhex[e];
			s->edge_boundary[n] = (t->edge_flag[e] & HEX_BOUNDARY) != 0;
			s->interior_edges += !s->edge_boundary[n];
			s->boundary_edges += s->edge_boundary[n];
			n++;
		}
	return HEX_OK;
}

/* Chain singular edges into curves.  nflag: boundary nodes. */
static int chain_curves(size_t nnodes, const uint8_t *nflag, struct hex_singularity *s)
{
	size_t ne = s->nedges;
	int32_t *off = calloc(nnodes + 2, sizeof *off), *list = malloc((2 * ne + 1) * sizeof *list);
	uint8_t *stop = calloc(nnodes + 1, 1), *used = calloc(ne + 1, 1);
	s->curves = malloc((ne + 1) * sizeof *s->curves);
	s->curve_edge = malloc((ne + 1) * sizeof *s->curve_edge);
	int rc = HEX_ENOMEM;
	if (!off || !list || !stop || !used || !s->curves || !s->curve_edge)
		goto out;
	for (size_t i = 0; i < 2 * ne; i++)
		off[s->edge[i] + 1]++;
	for (size_t v = 0; v < nnodes; v++)
		off[v + 1] += off[v];
	for (size_t i = 0; i < ne; i++) /* ascending edges per node */
		for (int k = 0; k < 2; k++)
			list[off[s->edge[2 * i + k]]++] = (int32_t)i;
	for (size_t v = nnodes; v > 0; v--)
		off[v] = off[v - 1];
	off[0] = 0;
	/* Stops: singular nodes (not 2 edges of one kind) and curve ends. */
	size_t nsing = 0;
	for (size_t v = 0; v < nnodes; v++) {
		int deg = off[v + 1] - off[v];
		if (!deg)
			continue;
		int node = deg > 2 || (deg == 2 && edge_kind(s, list[off[v]]) != edge_kind(s, list[off[v] + 1]));
		stop[v] = node ? 2 : deg == 1 ? 1 : 0;
		nsing += node;
	}
	s->nnodes = nsing;
	s->node = malloc((nsing + 1) * sizeof *s->node);
	if (!s->node)
		goto out;
	nsing = 0;
	for (size_t v = 0; v < nnodes; v++)
		if (stop[v] == 2)
			s->node[nsing++] = (int32_t)v;
	size_t nc = 0, pos = 0;
	/* Open curves from every stop in node order, then the loops left over in edge order. */
	for (int pass = 0; pass < 2; pass++)
		for (size_t start = 0; start < (pass ? ne : nnodes); start++) {
			int32_t v0, e0;
			if (pass == 0) {
				if (!stop[start])
					continue;
				v0 = (int32_t)start, e0 = -1;
			} else {
				if (used[start])
					continue;
				e0 = (int32_t)start, v0 = s->edge[2 * start];
			}
			for (int32_t j = pass ? 0 : off[v0]; pass ? j < 1 : j < off[v0 + 1]; j++) {
				int32_t e = pass ? e0 : list[j];
				if (used[e])
					continue;
				struct hex_sing_curve *c = &s->curves[nc];
				c->first = (int32_t)pos, c->nedges = 0;
				c->faces = s->edge_faces[e], c->hexes = s->edge_hexes[e], c->boundary = s->edge_boundary[e];
				c->node[0] = v0;
				int32_t v = v0;
				for (;;) {
					used[e] = 1;
					s->edge_curve[e] = (int32_t)nc;
					s->curve_edge[pos++] = e;
					c->nedges++;
					v = s->edge[2 * e] == v ? s->edge[2 * e + 1] : s->edge[2 * e];
					if (stop[v] || v == v0)
						break;
					int32_t next = list[off[v]] == e ? list[off[v] + 1] : list[off[v]];
					if (used[next])
						break;
					e = next;
				}
				c->node[1] = v;
				c->closed = pass == 1 && v == v0;
				for (int k = 0; k < 2; k++) {
					int32_t x = c->node[k];
					c->end[k] = c->closed           ? HEX_SING_END_LOOP
					          : stop[x] == 2        ? HEX_SING_END_NODE
					          : c->boundary || (nflag[x] & HEX_BOUNDARY) ? HEX_SING_END_BOUNDARY
					                                                      : HEX_SING_END_FREE;
				}
				s->interior_curves += !c->boundary;
				s->boundary_curves += (size_t)c->boundary;
				s->closed_curves += (size_t)c->closed;
				nc++;
			}
		}
	s->ncurves = nc;
	rc = HEX_OK;
out:
	free(off), free(list), free(stop), free(used);
	return rc;
}

/* Separatrix faces, components and base-complex sheets and chords. */
static int base_complex(const struct hex_mesh *m, const struct hex_topo *t, const uint8_t *sing,
                        struct hex_singularity *s)
{
	size_t nf = t->nfaces, ne = t->nedges, nh = m->nhexes;
	int32_t *fedge = malloc((4 * nf + 1) * sizeof *fedge), *eoff = calloc(ne + 2, sizeof *eoff);
	int32_t *elist = malloc((4 * nf + 1) * sizeof *elist), *stack = malloc((nf + nh + 1) * sizeof *stack);
	uint8_t *sep = calloc(nf + 1, 1), *dir = malloc(3 * nh + 1);
	int32_t *comp = malloc((nh + 1) * sizeof *comp), *uf = NULL, *first = NULL;
	int rc = HEX_ENOMEM;
	if (!fedge || !eoff || !elist || !stack || !sep || !dir || !comp)
		goto out;
	/* The 4 edges of every face (from the hex that owns it), and faces around each edge. */
	for (size_t h = 0; h < nh; h++)
		for (int lf = 0; lf < 6; lf++) {
			int32_t f = t->hex_face[6 * h + lf];
			if (t->face_hex[2 * f] != (int32_t)h)
				continue;
			for (int c = 0; c < 4; c++)
				fedge[4 * f + c] = t->hex_edge[12 * h + corner_edge[hex_face_nodes[lf][c]][hex_face_nodes[lf][(c + 1) % 4]]];
		}
	for (size_t i = 0; i < 4 * nf; i++)
		eoff[fedge[i] + 1]++;
	for (size_t e = 0; e < ne; e++)
		eoff[e + 1] += eoff[e];
	for (size_t i = 0; i < 4 * nf; i++)
		elist[eoff[fedge[i]]++] = (int32_t)(i / 4);
	for (size_t e = ne; e > 0; e--)
		eoff[e] = eoff[e - 1];
	eoff[0] = 0;
	/* Seeds: interior faces at singular edges and at boundary edges with 3 or more hexes. */
	size_t top = 0;
	for (size_t e = 0; e < ne; e++) {
		if (!sing[e] && !((t->edge_flag[e] & HEX_BOUNDARY) && t->edge_nhex[e] >= 3))
			continue;
		if (t->edge_flag[e] & HEX_NONMANIFOLD)
			continue;
		for (int32_t j = eoff[e]; j < eoff[e + 1]; j++) {
			int32_t f = elist[j];
			if (t->face_nhex[f] == 2 && !sep[f])
				sep[f] = 1, stack[top++] = f;
		}
	}
	/* Trace through regular interior edges to the face sharing no hex. */
	while (top) {
		int32_t f = stack[--top];
		for (int c = 0; c < 4; c++) {
			int32_t e = fedge[4 * f + c];
			if (sing[e] || t->edge_flag[e] || t->edge_nhex[e] != 4 || eoff[e + 1] - eoff[e] != 4)
				continue;
			for (int32_t j = eoff[e]; j < eoff[e + 1]; j++) {
				int32_t g = elist[j];
				const int32_t *a = t->face_hex + 2 * f, *b = t->face_hex + 2 * g;
				if (g == f || a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1])
					continue;
				if (!sep[g] && t->face_nhex[g] == 2)
					sep[g] = 1, stack[top++] = g;
			}
		}
	}
	for (size_t f = 0; f < nf; f++)
		s->separatrix_faces += sep[f];
	/* Components by flood fill, matching the three directions of the hexes across faces. */
	for (size_t h = 0; h < nh; h++)
		comp[h] = -1;
	size_t ncomp = 0;
	for (size_t h0 = 0; h0 < nh; h0++) {
		if (comp[h0] >= 0)
			continue;
		comp[h0] = (int32_t)ncomp;
		dir[3 * h0] = 0, dir[3 * h0 + 1] = 1, dir[3 * h0 + 2] = 2;
		top = 0;
		stack[top++] = (int32_t)h0;
		while (top) {
			int32_t h = stack[--top];
			const int32_t *hn = m->hex + 8 * (size_t)h;
			for (int lf = 0; lf < 6; lf++) {
				int32_t f = t->hex_face[6 * (size_t)h + lf];
				if (t->face_nhex[f] != 2 || sep[f])
					continue;
				int32_t g = t->face_hex[2 * f] == h ? t->face_hex[2 * f + 1] : t->face_hex[2 * f];
				const int32_t *gn = m->hex + 8 * (size_t)g;
				uint8_t d[3];
				int cg[2] = {0, 0};
				for (int k = 0; k < 2; k++) {
					int32_t x = hn[hex_face_nodes[lf][k]], y = hn[hex_face_nodes[lf][k + 1]];
					int ch = hex_edge_class[corner_edge[hex_face_nodes[lf][k]][hex_face_nodes[lf][k + 1]]];
					cg[k] = hex_edge_class[hex_local_edge(gn, x, y)];
					d[cg[k]] = dir[3 * (size_t)h + ch];
				}
				d[3 - cg[0] - cg[1]] = dir[3 * (size_t)h + face_perp[lf]];
				if (comp[g] >= 0) {
					s->twisted += memcmp(d, dir + 3 * (size_t)g, 3) != 0 && g > h;
					continue;
				}
				comp[g] = (int32_t)ncomp;
				memcpy(dir + 3 * (size_t)g, d, 3);
				stack[top++] = g;
			}
		}
		ncomp++;
	}
	s->ncomponents = ncomp;
	/* Sheets: (component, direction) joined by the hexes around every edge; chords: joined
	 * across every interior face. */
	uf = malloc((3 * ncomp + 1) * sizeof *uf);
	first = malloc((ne + 1) * sizeof *first);
	if (!uf || !first)
		goto out;
	for (int pass = 0; pass < 2; pass++) {
		for (size_t i = 0; i < 3 * ncomp; i++)
			uf[i] = (int32_t)i;
		if (pass == 0) {
			for (size_t e = 0; e < ne; e++)
				first[e] = -1;
			for (size_t h = 0; h < nh; h++)
				for (int le = 0; le < 12; le++) {
					int32_t e = t->hex_edge[12 * h + le], lab = 3 * comp[h] + dir[3 * h + hex_edge_class[le]];
					if (first[e] < 0)
						first[e] = lab;
					else
						uf_union(uf, first[e], lab);
				}
		} else
			for (size_t h = 0; h < nh; h++)
				for (int lf = 0; lf < 6; lf++) {
					int32_t f = t->hex_face[6 * h + lf];
					if (t->face_nhex[f] != 2 || t->face_hex[2 * f] != (int32_t)h)
						continue;
					int32_t g = t->face_hex[2 * f + 1];
					int32_t q[4];
					for (int c = 0; c < 4; c++)
						q[c] = t->face[4 * f + c];
					int lg = hex_local_face(m->hex + 8 * (size_t)g, q);
					uf_union(uf, 3 * comp[h] + dir[3 * h + face_perp[lf]], 3 * comp[g] + dir[3 * (size_t)g + face_perp[lg]]);
				}
		size_t n = 0;
		for (size_t i = 0; i < 3 * ncomp; i++)
			n += uf_find(uf, (int32_t)i) == (int32_t)i;
		if (pass == 0)
			s->nsheets = n;
		else
			s->nchords = n;
	}
	s->hex_component = comp, comp = NULL;
	rc = HEX_OK;
out:
	free(fedge), free(eoff), free(elist), free(stack), free(sep), free(dir), free(comp), free(uf), free(first);
	return rc;
}

int hex_singularity_build_topo(const struct hex_mesh *m, const struct hex_topo *t, struct hex_singularity *s,
                               struct hex_err *err)
{
	init_tables();
	memset(s, 0, sizeof *s);
	uint8_t *sing = malloc(t->nedges + 1);
	int rc = sing ? find_singular_edges(m, t, s, sing) : HEX_ENOMEM;
	if (!rc)
		rc = chain_curves(m->nnodes, t->node_flag, s);
	if (!rc)
		rc = base_complex(m, t, sing, s);
	free(sing);
	if (rc) {
		hex_singularity_free(s);
		return hex_err_set(err, HEX_ENOMEM, "out of memory building the singularity structure");
	}
	return HEX_OK;
}

int hex_singularity_build(const struct hex_mesh *m, const struct hex_adj *given, struct hex_singularity *s,
                          struct hex_err *err)
{
	memset(s, 0, sizeof *s);
	struct hex_adj own;
	const struct hex_adj *a = given;
	if (!a) {
		if (hex_adj_build(&own, m, err))
			return err ? err->status : HEX_ENOMEM;
		a = &own;
	}
	struct hex_topo t;
	int rc = hex_topo_build(&t, m, a, err);
	if (a == &own)
		hex_adj_free(&own);
	if (rc)
		return rc;
	rc = hex_singularity_build_topo(m, &t, s, err);
	hex_topo_free(&t);
	return rc;
}

size_t hex_singularity_curves_in(const struct hex_singularity *s, const struct hex_adj *a, const uint8_t *mask,
                                 int32_t *counts)
{
	for (size_t c = 0; c < s->ncurves; c++)
		counts[c] = 0;
	for (size_t i = 0; i < s->nedges; i++) {
		int32_t hs[64];
		int k = hex_adj_edge_hexes(a, s->edge[2 * i], s->edge[2 * i + 1], hs, 64);
		int in = 0;
		for (int j = 0; j < k && j < 64 && !in; j++)
			in = mask[hs[j]] != 0;
		counts[s->edge_curve[i]] += in;
	}
	size_t n = 0;
	for (size_t c = 0; c < s->ncurves; c++)
		n += counts[c] > 0;
	return n;
}

int32_t hex_singularity_find_edge(const struct hex_singularity *s, int32_t a, int32_t b)
{
	if (a > b) {
		int32_t t = a;
		a = b, b = t;
	}
	size_t lo = 0, hi = s->nedges;
	while (lo < hi) { /* edges ascend by (a, b): topology numbers them so */
		size_t mid = lo + (hi - lo) / 2;
		const int32_t *e = s->edge + 2 * mid;
		if (e[0] < a || (e[0] == a && e[1] < b))
			lo = mid + 1;
		else
			hi = mid;
	}
	return lo < s->nedges && s->edge[2 * lo] == a && s->edge[2 * lo + 1] == b ? (int32_t)lo : -1;
}
