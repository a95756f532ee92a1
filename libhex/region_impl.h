/* region_impl.h - internal to libhex: the region a local stage acts on (region.c). */
#ifndef HEX_REGION_IMPL_H
#define HEX_REGION_IMPL_H

#include "hex.h"

/* Node-id ranges of blocks of HEXI_BLOCK consecutive hexes, for each half of the corners
 * (0-3 and 4-7: a hex's two opposite faces, whose ids are close in meshes numbered layer by
 * layer): a pass that looks for hexes at a few nodes skips every block whose ranges hold none
 * of them, and reads only the ranges there.  One linear pass over the connectivity to build;
 * valid until the connectivity changes. */
#define HEXI_BLOCK 64
struct hexi_blocks {
	size_t n;
	int32_t *range; /* 4 per block: lo and hi of corners 0-3, lo and hi of corners 4-7 */
};
int hexi_blocks_build(const struct hex_mesh *m, struct hexi_blocks *b); /* -1: out of memory */
void hexi_blocks_free(struct hexi_blocks *b);

/* Ring levels: on entry level[n] is 0 for the seed nodes and 255 elsewhere; on return every
 * node within `rings` (<= 254) rings of hexes of a seed has its ring distance.  One pass over
 * the connectivity per ring (b, when not NULL: over the blocks that can hold a node of the
 * previous ring). */
void hexi_region_levels(const struct hex_mesh *m, const struct hexi_blocks *b, uint8_t *level, int rings);
/* A node-to-hex adjacency with the lists of the nodes at level <= rings only (complete and
 * ascending, as hex_adj_build's), empty lists elsewhere: every query whose nodes are covered
 * answers as on the whole-mesh adjacency.  One pass (b as above); released with hex_adj_free. */
int hexi_adj_build_local(struct hex_adj *a, const struct hex_mesh *m, const struct hexi_blocks *b,
                        const uint8_t *level, int rings, struct hex_err *err);

/* hex_region_shape on the lists of `rings` (1..254) rings of the selection's nodes, redone on
 * the whole mesh's when a closure reads past them (*whole = 1, when whole is not NULL): the
 * same result (hex_region_shape_adj without an adjacency uses 8 rings). */
int hexi_region_shape_rings(const struct hex_mesh *m, int rings, const double *key, uint8_t *mask, int grow_only,
                            double size, struct hex_region_shaping *res, int *whole, struct hex_err *err);

#endif
