/* The floor of one pipeline stage: read a hexmesh stream (file operand or stdin) with libhex
 * and write it back to stdout in the same variant, nothing else.  Built by tests/bench/run. */
#include <stdio.h>

#include "hex.h"

int main(int argc, char **argv)
{
	struct hex_err err;
	FILE *f = argc > 1 ? fopen(argv[1], "rb") : stdin;
	if (!f)
		return 1;
	struct hex_mesh *m = hex_read(f, argc > 1 ? argv[1] : "<stdin>", &err);
	if (!m || hex_write(stdout, m, m->variant, &err)) {
		fprintf(stderr, "copy: %s\n", err.msg);
		return 1;
	}
	hex_mesh_free(m);
	return 0;
}
