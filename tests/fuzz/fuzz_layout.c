/* libFuzzer target for the layout and prediction streams (make fuzz): a native stream whose
 * collapse and extract sections (and everything else) are fuzzed.  Reading the layout,
 * predicting it and carrying it out must each succeed or refuse with one line, never crash;
 * a layout that is carried out leaves a mesh that passes the basic checks. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hex.h"

static void one_line(const struct hex_err *err)
{
	if (err->status == HEX_OK || !err->msg[0] || strchr(err->msg, '\n'))
		abort();
}

int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size);
int LLVMFuzzerTestOneInput(const unsigned char *data, size_t size)
{
	struct hex_err err = {0};
	struct hex_mesh *m = hex_read_buffer((const char *)data, size, "fuzz", &err);
	if (!m)
		return 0;
	struct hex_layout l;
	if (m->nhexes > 4096 || hex_mesh_check_basic(m, "fuzz", &err) != HEX_OK ||
	    hex_layout_from_mesh(m, &l, &err) != HEX_OK) {
		hex_mesh_free(m);
		return 0;
	}
	struct hex_predict_opts po;
	hex_predict_defaults(&po);
	struct hex_prediction p;
	if (hex_predict(m, &l, &po, &p, &err) == HEX_OK)
		hex_prediction_free(&p);
	else
		one_line(&err);
	if (hex_layout_apply(m, &l, HEX_LAYOUT_COLLAPSE | HEX_LAYOUT_EXTRACT, &err) == HEX_OK) {
		if (hex_mesh_check_basic(m, "fuzz", &err) != HEX_OK)
			abort(); /* a layout carried out must leave a sound mesh */
	} else
		one_line(&err);
	hex_layout_free(&l);
	hex_mesh_free(m);
	return 0;
}
