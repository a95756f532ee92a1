/*
 * AVS UCD ASCII (the other .inp): a header "nodes cells node-data cell-data model-data", node
 * lines "id x y z", cell lines "id material type n1 ...".  Hex cells ("hex") list the top face
 * first (AVS order), so corners are taken as 4 5 6 7 0 1 2 3.  Materials become hex sets
 * "material<N>".  Node and cell data blocks after the cells are skipped with a warning.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "fmt_impl.h"

static const int avs_order[8] = {4, 5, 6, 7, 0, 1, 2, 3};

struct hex_mesh *hexfmt_read_ucd(struct hexfmt_lex *l, struct hexfmt_extra *x)
{
	struct hex_mesh *m = hex_mesh_new();
	long long hdr[5], *tags = NULL;
	int32_t *mat = NULL;
	struct hexfmt_idmap map = {0};
	if (!m) {
		hexfmt_nomem(l);
		return NULL;
	}
	while (hexfmt_skip(l) == '#')
		hexfmt_line(l, NULL);
	for (int i = 0; i < 5; i++)
		if (hexfmt_i64(l, &hdr[i], "a header count"))
			goto fail;
	if (hdr[0] < 0 || hdr[1] < 0 || hdr[0] > 2000000000 || hdr[1] > 2000000000) {
		hexfmt_fail(l, "bad node or cell count");
		goto fail;
	}
	size_t nn = (size_t)hdr[0], nc = (size_t)hdr[1];
	/* A node is an id and 3 coordinates, a cell at least "id mat pt id". */
	if (hexfmt_claim(l, nn, 8, "nodes") || hexfmt_claim(l, nc, 8, "cells") || hexfmt_claim(l, nn + nc, 8, "nodes and cells"))
		goto fail;
	if (hex_mesh_reserve(m, nn, nc) || !(tags = malloc((nn + 1) * sizeof *tags)) || !(mat = malloc((nc + 1) * sizeof *mat))) {
		hexfmt_nomem(l);
		goto fail;
	}
	for (size_t i = 0; i < nn; i++) {
		double *p = m->xyz + 3 * i;
		if (hexfmt_i64(l, &tags[i], "a node id"))
			goto fail;
		for (int c = 0; c < 3; c++)
			if (hexfmt_f64(l, &p[c], "a coordinate"))
				goto fail;
		if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2])) {
			hexfmt_fail(l, "node %lld has a non-finite coordinate", tags[i]);
			goto fail;
		}
	}
	m->nnodes = nn;
	long long dup;
	int rc = hexfmt_idmap_build(&map, tags, nn, &dup);
	if (rc) {
		if (rc == -2)
			hexfmt_nomem(l);
		else
			hexfmt_fail(l, "node id %lld appears twice", dup);
		goto fail;
	}
	static const struct {
		const char *name;
		int n;
	} types[] = {{"pt", 1}, {"line", 2}, {"tri", 3}, {"quad", 4}, {"tet", 4}, {"pyr", 5}, {"prism", 6}, {"hex", 8}};
	for (size_t i = 0; i < nc; i++) {
		long long id, mt, v;
		char t[32];
		if (hexfmt_i64(l, &id, "a cell id") || hexfmt_i64(l, &mt, "a material id"))
			goto fail;
		if (hexfmt_word(l, t, sizeof t)) {
			if (!l->err->status)
				hexfmt_fail(l, "truncated: cell %lld has no type", id);
			goto fail;
		}
		int k = -1;
		for (size_t j = 0; j < sizeof types / sizeof *types; j++)
			if (strcmp(t, types[j].name) == 0)
				k = (int)j;
		if (k < 0) {
			hexfmt_fail(l, "cell %lld: unknown cell type '%.20s'", id, t);
			goto fail;
		}
		int32_t nv[8];
		for (int j = 0; j < types[k].n; j++) {
			if (hexfmt_i64(l, &v, "a node id"))
				goto fail;
			if ((nv[j] = hexfmt_idmap_get(&map, v)) < 0) {
				hexfmt_fail(l, "cell %lld refers to node %lld, which is not defined", id, v);
				goto fail;
			}
		}
		if (types[k].n == 8) {
			int32_t h[8];
			for (int j = 0; j < 8; j++)
				h[j] = nv[avs_order[j]];
			mat[m->nhexes] = (int32_t)mt;
			hex_mesh_add_hex(m, h);
		} else if (k == 3 || k == 1 || k == 0) {
			if (hexfmt_low(x, k == 3 ? 2 : k == 1 ? 1 : 0, (int32_t)mt, nv, types[k].n)) {
				hexfmt_nomem(l);
				goto fail;
			}
		} else
			hexfmt_nonhex(x, t);
	}
	if (hexfmt_skip(l) >= 0)
		hexfmt_warn(l, "node and cell data blocks skipped");
	if (hexfmt_sets_from_refs(m, mat, HEX_ATTACH_HEXID, "material", NULL, 0)) {
		hexfmt_nomem(l);
		goto fail;
	}
	free(tags), free(mat);
	hexfmt_idmap_free(&map);
	return m;
fail:
	free(tags), free(mat);
	hexfmt_idmap_free(&map);
	hex_mesh_free(m);
	return NULL;
}

static int ucd_handled(const struct hex_section *s) { return hexfmt_is_set(s, HEX_ATTACH_HEXID); }

int hexfmt_write_ucd(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *opts, struct hex_err *err)
{
	struct hexfmt_loss loss = {opts, "UCD", "", 0};
	int32_t *ref = NULL;
	hexfmt_lose_others(m, &loss, ucd_handled);
	if (hexfmt_hex_refs(m, "material", &ref, NULL, &loss, err))
		return err->status;
	int rc = hexfmt_loss_finish(&loss, err);
	struct hexfmt_out o;
	if (rc || hexfmt_out_init(&o, f)) {
		free(ref);
		return rc ? rc : hex_err_set(err, HEX_ENOMEM, "out of memory");
	}
	hexfmt_out_printf(&o, "# written by hexkit %s\n%zu %zu 0 0 0\n", HEX_VERSION, m->nnodes, m->nhexes);
	for (size_t i = 0; i < m->nnodes; i++) {
		hexfmt_out_i64(&o, (long long)i + 1);
		for (int c = 0; c < 3; c++) {
			hexfmt_out_char(&o, ' ');
			hexfmt_out_f64(&o, m->xyz[3 * i + (size_t)c]);
		}
		hexfmt_out_char(&o, '\n');
	}
	for (size_t h = 0; h < m->nhexes; h++) {
		hexfmt_out_i64(&o, (long long)h + 1);
		hexfmt_out_char(&o, ' ');
		hexfmt_out_i64(&o, ref[h]);
		hexfmt_out_str(&o, " hex");
		for (int k = 0; k < 8; k++) {
			hexfmt_out_char(&o, ' ');
			hexfmt_out_i64(&o, m->hex[8 * h + (size_t)avs_order[k]] + 1);
		}
		hexfmt_out_char(&o, '\n');
	}
	free(ref);
	return hexfmt_out_close(&o, err);
}
