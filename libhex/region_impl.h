/* region_impl.h - internal to libhex: the region a local stage acts on (region.c). */
#ifndef HEX_REGION_IMPL_H
#define HEX_REGION_IMPL_H

#include "hex.h"

/* Ring levels: on entry level[n] is 0 for the seed nodes and 255 elsewhere; on return every
 * node within `rings` (<= 254) rings of hexes of a seed has its ring distance.  One linear
 * pass over the connectivity per ring. */
void hexi_region_levels(const struct hex_mesh *m, uint8_t *level, int rings);
/* A node-to-hex adjacency with the lists of the nodes at level <= rings only (complete and
 * ascending, as hex_adj_build's), empty lists elsewhere: every query whose nodes are covered
 * answers as on the whole-mesh adjacency.  One linear pass; released with hex_adj_free. */
int hexi_adj_build_local(struct hex_adj *a, const struct hex_mesh *m, const uint8_t *level, int rings,
                        struct hex_err *err);

#endif
