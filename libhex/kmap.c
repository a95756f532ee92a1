/* The open-addressing hash map shared by the local traversals (see kmap_impl.h). */
#include <stdlib.h>
#include <string.h>

#include "kmap_impl.h"

uint64_t hexi_hash64(uint64_t x)
{
	x ^= x >> 33;
	x *= 0xff51afd7ed558ccdULL;
	x ^= x >> 33;
	return x;
}

static int kmap_grow(struct hexi_kmap *s)
{
	size_t cap = s->cap ? 2 * s->cap : 64;
	uint64_t *k = malloc(cap * sizeof *k);
	int32_t *v = malloc(cap * sizeof *v);
	if (!k || !v) {
		free(k);
		free(v);
		return -1;
	}
	memset(k, 0xff, cap * sizeof *k);
	for (size_t i = 0; i < s->cap; i++)
		if (s->key[i] != UINT64_MAX) {
			size_t j = hexi_hash64(s->key[i]) & (cap - 1);
			while (k[j] != UINT64_MAX)
				j = (j + 1) & (cap - 1);
			k[j] = s->key[i], v[j] = s->val[i];
		}
	free(s->key);
	free(s->val);
	s->key = k, s->val = v, s->cap = cap;
	return 0;
}

int32_t *hexi_kmap_put(struct hexi_kmap *s, uint64_t key, int32_t init, int *added)
{
	if (2 * (s->n + 1) > s->cap && kmap_grow(s))
		return NULL;
	size_t j = hexi_hash64(key) & (s->cap - 1);
	while (s->key[j] != UINT64_MAX && s->key[j] != key)
		j = (j + 1) & (s->cap - 1);
	*added = s->key[j] == UINT64_MAX;
	if (*added) {
		s->key[j] = key, s->val[j] = init;
		s->n++;
	}
	return &s->val[j];
}

int32_t *hexi_kmap_get(const struct hexi_kmap *s, uint64_t key)
{
	if (!s->cap)
		return NULL;
	size_t j = hexi_hash64(key) & (s->cap - 1);
	while (s->key[j] != UINT64_MAX) {
		if (s->key[j] == key)
			return &s->val[j];
		j = (j + 1) & (s->cap - 1);
	}
	return NULL;
}

int32_t hexi_kmap_find(const struct hexi_kmap *s, uint64_t key)
{
	const int32_t *v = hexi_kmap_get(s, key);
	return v ? *v : -1;
}

void hexi_kmap_clear(struct hexi_kmap *s)
{
	if (s->cap)
		memset(s->key, 0xff, s->cap * sizeof *s->key);
	s->n = 0;
}

void hexi_kmap_free(struct hexi_kmap *s)
{
	free(s->key);
	free(s->val);
	memset(s, 0, sizeof *s);
}

uint64_t hexi_edge_key(int32_t a, int32_t b)
{
	if (a > b) {
		int32_t t = a;
		a = b, b = t;
	}
	return (uint64_t)(uint32_t)a << 32 | (uint32_t)b;
}
