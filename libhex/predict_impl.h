/* predict_impl.h - internal to libhex: a predictor kept over many layouts of one mesh (the
 * layout search predicts hundreds of candidates on one local copy).
 *
 * What does not depend on the layout is built once: the node-to-hex adjacency, the mesh's
 * valence histogram and the valences of the original edges met so far.  And what a layout
 * shares with one predicted before is reused: the overlay (merge map, removed hexes, thesis
 * counts) after a run of collapse records equal to the leading records of an earlier layout
 * is kept, and a later layout starting with those records resumes from it.  The steps are
 * applied in order and each depends only on the overlay before it, so resuming gives the
 * same overlay, and every result (each edge, histogram, count and message) is the one a full
 * hex_predict gives: tests/unit/test_predict.c compares them on every edge. */
#ifndef HEX_PREDICT_IMPL_H
#define HEX_PREDICT_IMPL_H

#include "hex.h"
#include "ops_impl.h"

struct hexi_pred_snap; /* predict.c */

struct hexi_predictor {
	const struct hex_mesh *m;
	struct hex_adj a;
	struct hex_valence before;
	struct hexi_kmap ev;          /* original edge key -> index into ev3 */
	struct hexi_vec ev3;          /* per original edge met: faces, hexes, boundary */
	struct hexi_pred_snap *snap;  /* kept overlays after the collapse records of a layout */
	size_t nsnap, tick;
	int keep;                    /* overlays to keep (0: none, every run from scratch) */
	size_t runs, steps_reused;   /* statistics: layouts predicted, steps not redone */
};

/* After hex_mesh_check_basic(m) passed; m must not change while the predictor lives. */
int hexi_predictor_init(struct hexi_predictor *P, const struct hex_mesh *m, int keep, struct hex_err *err);
/* As hex_predict(P->m, l, o, p, err). */
int hexi_predictor_run(struct hexi_predictor *P, const struct hex_layout *l, const struct hex_predict_opts *o,
                      struct hex_prediction *p, struct hex_err *err);
void hexi_predictor_free(struct hexi_predictor *P);

#endif
