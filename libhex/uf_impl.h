/* uf_impl.h - internal: a union-find over int32 ids (parent array, p[x] == x for a root),
 * shared by the classification, the singularity structure, the layout search and node merging.
 * Finding halves paths; the lower root wins a union, so the result does not depend on the
 * order of unions' arguments. */
#ifndef HEX_UF_IMPL_H
#define HEX_UF_IMPL_H

#include <stdint.h>

static inline int32_t uf_find(int32_t *p, int32_t x)
{
	while (p[x] != x)
		x = p[x] = p[p[x]];
	return x;
}

static inline void uf_union(int32_t *p, int32_t a, int32_t b)
{
	a = uf_find(p, a), b = uf_find(p, b);
	if (a < b)
		p[b] = a;
	else if (b < a)
		p[a] = b;
}

#endif
