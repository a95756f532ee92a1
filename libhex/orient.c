/*
 * Orientation by consistency.  Whether a hex is mis-numbered is decided from its neighbours,
 * not from its own Jacobian signs: two face neighbours agree when their numberings run the
 * shared quad in opposite directions.  Agreement propagates over each face-connected
 * component (breadth first from its lowest hex), splitting it into two classes numbered
 * alike within a class, opposite across.  The class whose hexes are mostly left-handed is
 * renumbered (top and bottom quads swapped): a whole component that way is mirrored, a
 * minority disagreeing with its neighbours is renumbered.  A folded hex (all 8 corner
 * Jacobians negative) numbered like its neighbours stays as it is and counts as inverted,
 * which is what VTK and Verdict see.  Linear in the mesh after the node-to-hex adjacency.
 */
#include <stdlib.h>
#include <string.h>

#include "hex.h"

/* 1 when hex k runs its quad shared with local face f of hex h opposite to h (agree). */
static int agree(const int32_t *hn, int f, const int32_t *kn)
{
	int32_t q[4], r[4];
	for (int i = 0; i < 4; i++)
		q[i] = hn[hex_face_nodes[f][i]];
	int g = hex_local_face(kn, q);
	if (g < 0)
		return 1;
	for (int i = 0; i < 4; i++)
		r[i] = kn[hex_face_nodes[g][i]];
	int i = 0;
	while (i < 4 && r[i] != q[0])
		i++;
	return i == 4 || r[(i + 1) & 3] == q[3];
}

static void swap_top_bottom(int32_t *n)
{
	int32_t t[4];
	memcpy(t, n, sizeof t);
	memcpy(n, n + 4, sizeof t);
	memcpy(n + 4, t, sizeof t);
}

int hex_mesh_orient(struct hex_mesh *m, int apply, struct hex_orient_stats *st, struct hex_err *err)
{
	memset(st, 0, sizeof *st);
	size_t nh = m->nhexes;
	if (!nh)
		return HEX_OK;
	struct hex_adj a = {0};
	int8_t *sign = malloc(nh), *cls = malloc(nh);
	int32_t *queue = malloc(nh * sizeof *queue);
	if (!sign || !cls || !queue) {
		free(sign), free(cls), free(queue);
		return hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	size_t left = 0;
	for (size_t h = 0; h < nh; h++)
		sign[h] = (int8_t)hex_orientation(m, (int32_t)h), cls[h] = -1, left += sign[h] < 0;
	/* Nothing left-handed: no renumbering could make more hexes right-handed. */
	if (left && hex_adj_build(&a, m, err)) {
		free(sign), free(cls), free(queue);
		return err ? err->status : HEX_ENOMEM;
	}
	for (size_t seed = 0; seed < nh && left; seed++) {
		if (cls[seed] >= 0)
			continue;
		/* One component: classes 0 and 1, and the votes of each class's own signs. */
		size_t head = 0, tail = 0, pos[2] = {0, 0}, neg[2] = {0, 0}, size[2] = {0, 0};
		cls[seed] = 0;
		queue[tail++] = (int32_t)seed;
		while (head < tail) {
			int32_t h = queue[head++];
			const int32_t *hn = m->hex + 8 * (size_t)h;
			int c = cls[h];
			size[c]++, pos[c] += sign[h] > 0, neg[c] += sign[h] < 0;
			for (int f = 0; f < 6; f++) {
				int32_t k = hex_adj_neighbor(&a, h, f);
				if (k < 0)
					continue; /* boundary or non-manifold face */
				int want = agree(hn, f, m->hex + 8 * (size_t)k) ? c : !c;
				if (cls[k] < 0) {
					cls[k] = (int8_t)want;
					queue[tail++] = k;
				} else if (cls[k] != want)
					st->conflicts++; /* seen from both hexes: halved below */
			}
		}
		st->components++;
		/* Renumber the class whose renumbering leaves the most hexes right-handed, and only
		 * when that is more than now (a right-handed hex is never made left-handed for
		 * agreement's sake); on a tie the class of the component's lowest hex keeps. */
		size_t keep = pos[0] + pos[1], flip1 = pos[0] + neg[1], flip0 = neg[0] + pos[1];
		if (keep >= flip1 && keep >= flip0)
			continue;
		int flip = flip0 > flip1 ? 0 : 1;
		if (!size[!flip])
			st->mirrored_components++, st->mirrored += size[flip];
		else
			st->renumbered += size[flip];
		for (size_t i = 0; i < tail; i++) {
			int32_t h = queue[i];
			if (cls[h] == flip) {
				sign[h] = (int8_t)-sign[h];
				if (apply)
					swap_top_bottom(m->hex + 8 * (size_t)h);
			}
		}
	}
	st->conflicts /= 2;
	for (size_t h = 0; h < nh; h++)
		st->inverted += sign[h] <= 0, st->folded += sign[h] < 0;
	free(sign), free(cls), free(queue);
	if (left)
		hex_adj_free(&a);
	return HEX_OK;
}
