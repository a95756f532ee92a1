/* surface_impl.h - a smooth reconstruction of the classified mesh boundary (internal).
 *
 * Surface: every boundary quad of a surface entity becomes a curved patch, a Coons patch of
 * its four edges, each edge the quadratic (Nagata) curve that leaves both end nodes
 * perpendicular to their node normals; node normals are the area-weighted normals of the
 * node's boundary quads on the same surface.  Neighbouring patches share their edge curves,
 * so the reconstruction is continuous; it is exact for planes and within O(h^3) of a smooth
 * surface (a circle of 32 facets: 1.2e-5 of the radius, the facets 4.8e-3).
 * Curve: every boundary edge of a curve entity becomes a cubic Hermite segment whose end
 * tangents are those of the circle through the node and its two curve neighbours (at a curve
 * end, the mirror image of the other end's tangent).
 * Pieces are built from the coordinates at build time, so later moves do not change them. */
#ifndef HEX_SURFACE_IMPL_H
#define HEX_SURFACE_IMPL_H

#include "hex.h"

#define HEXI_PIECE 24 /* doubles a piece: quad corners + 4 edge deviations; segment ends + tangents */

/* The reconstructed piece of boundary quad q (outward order) on surface entity ent, or of
 * curve edge (n0, n1) on curve entity ent. */
void hexi_bnd_quad_piece(const struct hex_mesh *m, const struct hex_adj *a, const int32_t q[4], int32_t ent,
                        double out[HEXI_PIECE]);
void hexi_bnd_seg_piece(const struct hex_mesh *m, const struct hex_adj *a, int32_t n0, int32_t n1, int32_t ent,
                       double out[HEXI_PIECE]);
/* Move p to the closest point of the pieces (dim 2: quad patches, dim 1: segments). */
void hexi_bnd_project(const double *pieces, size_t n, int dim, double p[3]);

/* Surface entity of a boundary quad (that of its first surface node; 0 when it has none). */
int32_t hexi_bnd_face_entity(const struct hex_mesh *m, const int32_t q[4]);
/* Curve neighbours of n on curve c: nodes on c or vertices joined to n by a boundary edge. */
int hexi_bnd_curve_nbrs(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t c, int32_t out[8]);

/* Unit normal at node n of surface ent (area-weighted over its boundary quads on ent), unit
 * tangent at curve node n of curve ent (circle through it and its curve neighbours); 0 when
 * there is none (no such quads; a curve end or vertex). */
int hexi_bnd_node_normal(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t ent, double out[3]);
int hexi_bnd_node_tangent(const struct hex_mesh *m, const struct hex_adj *a, int32_t n, int32_t ent, double out[3]);

/* Project p onto the reconstruction of entity (dim, ent) around the given nodes: the
 * boundary quads of the surface at those nodes, or the curve edges at them.  Leaves p
 * alone when there is nothing to project on.  Returns -1 when out of memory. */
int hexi_bnd_project_near(const struct hex_mesh *m, const struct hex_adj *a, int dim, int32_t ent,
                         const int32_t *nodes, int nn, double p[3]);

#endif
