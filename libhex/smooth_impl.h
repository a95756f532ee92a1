/* smooth_impl.h - internal to libhex: the smoother's optimisation objective (smooth.c),
 * exposed for tests/unit/test_smooth.c, which checks its analytic derivatives against
 * finite differences. */
#ifndef HEX_SMOOTH_IMPL_H
#define HEX_SMOOTH_IMPL_H

/* The objective at one corner k (0..7) of a hex's corner positions p (VTK order): the
 * squared condition number of the corner's Jacobian [u v w],
 * (|u|^2+|v|^2+|w|^2)(|v x w|^2+|w x u|^2+|u x v|^2) / (9 det^2), +inf unless det > 0. */
double hexi_corner_cost(const double p[24], int k);

/* The gradient g and Hessian H of hexi_corner_cost(p, q) with respect to the position of
 * corner k (q is k or one of k's three edge neighbours), added to g and H; returns the
 * cost (+inf, nothing added, unless det > 0).  Exact: the corner's determinant is affine
 * in the moving node and its two norm sums are quadratic. */
double hexi_corner_cost_derivs(const double p[24], int q, int k, double g[3], double H[3][3]);

/* The objective's value *f, gradient g and Hessian H in the node's position summed over the
 * nh hexes p (the node at corner local[i] of hex i, the same position in each), over the
 * corners the node moves: as the smoother computes them (lanes != 0: the corner terms 8
 * hexes at a time) or by the scalar sum that version replaced; the same bits.  Returns 0
 * when a corner is not positive (f, g and H then not meaningful). */
int hexi_node_cost_derivs(int nh, const double (*p)[24], const int *local, int lanes, double *f, double g[3],
                          double H[3][3]);

/* The objective's value over the same corners, as the smoother computes it (lanes != 0) or
 * by the scalar sum that replaced; each corner's determinant and product of squared edge
 * lengths in det[i][0..3] (own corner, then its 3 neighbours').  The same bits. */
double hexi_node_cost(int nh, const double (*p)[24], const int *local, int lanes, double (*det)[4], double (*len2)[4]);

/* Whether a corner the node at x moves (its determinant det[i][j] and squared-length product
 * len2[i][j], j = 0..3 as hexi_node_cost gives them) or a hex's centre has a scaled Jacobian
 * below stop, as the Newton pass's line search asks it: -1 when none is (every value then in
 * mv[i], the 4 corners and the centre), else the first hex (in order) with one below.  As the
 * smoother does it (lanes != 0: the values in lanes) or by the scalar loop that replaced;
 * the same answers and values, bit for bit.  -2: out of memory. */
int hexi_moved_below(int nh, const double (*p)[24], const int *local, const double x[3], const double (*det)[4],
                     const double (*len2)[4], double stop, int lanes, double (*mv)[5]);

/* The minimum scaled Jacobian of the nh hexes p (as for hexi_pattern_trials) with the node at
 * x, or as soon as it is below stop some value below stop, as the Laplacian pass and the
 * Newton pass's unbounded line search ask it; *first: the hex it stopped at (which then goes
 * first in the visiting order), else 0.  As the smoother does it (lanes != 0: 4 hexes at a
 * time) or by the scalar loop that replaced; the same value when not below stop, and a value
 * below stop at the same hex when below.  NaN: out of memory. */
double hexi_min_below(int nh, const double (*p)[24], const int *local, const double *fixed, const double x[3],
                      double stop, int lanes, int *first);

/* One round of the pattern search at a node of nh hexes p (the node at corner local[i] of
 * hex i, fixed[i] the minimum of the corners it does not move): the 6 trial positions X in
 * order from the node's minimum cur, each taken when its minimum is above the best so far;
 * the trial taken last (-1: none), the best in *best.  As the smoother does it (lanes != 0:
 * the 6 trials in lanes) or by the scalar loop that replaced; the same answers, bit for bit.
 * -2: out of memory. */
int hexi_pattern_trials(int nh, const double (*p)[24], const int *local, const double *fixed, const double X[6][3],
                        double cur, int lanes, double *best);

#endif
