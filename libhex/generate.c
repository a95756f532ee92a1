/* Sample generators: structured boxes (the other families live beside this one). */
#include <stdlib.h>

#include "hex.h"
#include "core_impl.h"

uint64_t hexi_random(uint64_t *state)
{
	uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
	z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
	z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
	return z ^ (z >> 31);
}

double hexi_random_unit(uint64_t *state) { return (double)(hexi_random(state) >> 11) * 0x1.0p-53; }

/* Geometric entity of a box lattice point: dimension = number of free coordinates. */
static void box_entity(int i, int j, int k, int nx, int ny, int nz, int32_t *dim, int32_t *id)
{
	int on[3] = {i == 0 ? 0 : i == nx ? 1 : -1, j == 0 ? 0 : j == ny ? 1 : -1, k == 0 ? 0 : k == nz ? 1 : -1};
	int fixed = (on[0] >= 0) + (on[1] >= 0) + (on[2] >= 0);
	*dim = 3 - fixed;
	if (fixed == 3) /* vertices 1..8 in Exodus corner order */
		*id = 1 + (on[2] ? 4 : 0) + (on[1] ? (on[0] ? 2 : 3) : (on[0] ? 1 : 0));
	else if (fixed == 2) { /* curves 1..12: 4 along x, 4 along y, 4 along z */
		int free_axis = on[0] < 0 ? 0 : on[1] < 0 ? 1 : 2;
		int a = on[(free_axis + 1) % 3], b = on[(free_axis + 2) % 3];
		*id = 1 + 4 * free_axis + 2 * b + a;
	} else if (fixed == 1) { /* surfaces 1..6: x=0, x=1, y=0, y=1, z=0, z=1 */
		int axis = on[0] >= 0 ? 0 : on[1] >= 0 ? 1 : 2;
		*id = 1 + 2 * axis + on[axis];
	} else
		*id = 1;
}

struct hex_mesh *hex_gen_box(int nx, int ny, int nz, const double size[3], double jitter,
                             uint64_t seed, struct hex_err *err)
{
	if (nx < 1 || ny < 1 || nz < 1 || (double)nx * ny * nz > 2e8) {
		hex_err_set(err, HEX_EARG, "box size %dx%dx%d out of range (1 or more cells, at most 2e8)", nx, ny, nz);
		return NULL;
	}
	if (!(jitter >= 0 && jitter < 0.5)) {
		hex_err_set(err, HEX_EARG, "jitter %g out of range [0, 0.5)", jitter);
		return NULL;
	}
	struct hex_mesh *m = hex_mesh_new();
	size_t nn = (size_t)(nx + 1) * (ny + 1) * (nz + 1), nh = (size_t)nx * ny * nz;
	if (!m || hex_mesh_reserve(m, nn, nh))
		goto nomem;
	struct hex_section *g = hex_mesh_add_section(m, HEX_SEC_GEOMETRY, "-", HEX_ATTACH_NODE, HEX_I32, 2, nn);
	if (!g)
		goto nomem;
	double h[3] = {size[0] / nx, size[1] / ny, size[2] / nz};
	uint64_t state = seed;
	for (int k = 0; k <= nz; k++)
		for (int j = 0; j <= ny; j++)
			for (int i = 0; i <= nx; i++) {
				int idx[3] = {i, j, k}, n[3] = {nx, ny, nz};
				double x[3];
				for (int c = 0; c < 3; c++) {
					x[c] = idx[c] * h[c];
					/* Draw always, so the pattern does not depend on which nodes move. */
					double r = hexi_random_unit(&state) - 0.5;
					if (idx[c] > 0 && idx[c] < n[c])
						x[c] += jitter * r * h[c];
				}
				size_t id = (size_t)hex_mesh_add_node(m, x[0], x[1], x[2]);
				box_entity(i, j, k, nx, ny, nz, &g->i32[2 * id], &g->i32[2 * id + 1]);
			}
	for (int k = 0; k < nz; k++)
		for (int j = 0; j < ny; j++)
			for (int i = 0; i < nx; i++) {
				int32_t b = (int32_t)(((size_t)k * (ny + 1) + j) * (nx + 1) + i);
				int32_t sx = 1, sy = nx + 1, sz = (nx + 1) * (ny + 1);
				int32_t v[8] = {b, b + sx, b + sx + sy, b + sy, b + sz, b + sx + sz, b + sx + sy + sz, b + sy + sz};
				hex_mesh_add_hex(m, v);
			}
	return m;
nomem:
	hex_mesh_free(m);
	hex_err_set(err, HEX_ENOMEM, "out of memory");
	return NULL;
}
