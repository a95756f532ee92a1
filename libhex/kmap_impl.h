/* kmap_impl.h - internal to libhex: the open-addressing hash map (64-bit keys to int32
 * values) that every local traversal uses instead of mesh-sized arrays, so its cost follows
 * the touched region. */
#ifndef HEX_KMAP_IMPL_H
#define HEX_KMAP_IMPL_H

#include <stdint.h>

struct hexi_kmap {
	uint64_t *key; /* UINT64_MAX marks an empty slot */
	int32_t *val;
	size_t cap, n;
};
/* Value slot of key, inserted with init when absent (*added = 1); NULL when out of memory. */
int32_t *hexi_kmap_put(struct hexi_kmap *s, uint64_t key, int32_t init, int *added);
/* Value slot of key, NULL when absent. */
int32_t *hexi_kmap_get(const struct hexi_kmap *s, uint64_t key);
/* Value of key, or -1 when absent. */
int32_t hexi_kmap_find(const struct hexi_kmap *s, uint64_t key);
void hexi_kmap_clear(struct hexi_kmap *s); /* empty it, keeping the storage */
void hexi_kmap_free(struct hexi_kmap *s);
uint64_t hexi_hash64(uint64_t x);
/* Key of an undirected edge. */
uint64_t hexi_edge_key(int32_t a, int32_t b);

#endif
