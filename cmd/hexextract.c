/* hexextract - extract hex sheets (dual surfaces): one through an edge, or the layout's. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexextract [--edge A,B] [--no-check] [-a | -b] [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"edge", 'e', 1, 'e'}, {"no-check", 0, 0, 'C'}, {"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'}, {"output", 'o', 1, 'o'},
	{"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

int main(int argc, char **argv)
{
	tool_init("hexextract");
	struct {
		int32_t edge[2];  /* --edge A,B (1-based), default: the stream's extract records */
		int have_edge;
		int nocheck;      /* --no-check: skip the validity gates on input and output */
		int variant;      /* -a text / -b binary, default the input's variant */
		const char *out;  /* -o FILE, default stdout */
		const char *in;   /* FILE operand, default stdin */
	} o = {{0}, 0, 0, -1, NULL, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'e': parse_ids(st.arg, o.edge, 2, "edge"); o.have_edge = 1; break;
		case 'C': o.nocheck = 1; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexextract %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < argc)
		o.in = argv[st.ind++];
	if (st.ind < argc)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind]);
	if (o.have_edge && o.edge[0] == o.edge[1])
		die(EXIT_USAGE, "--edge %ld,%ld: the two nodes must differ", (long)o.edge[0] + 1, (long)o.edge[1] + 1);
	struct hex_mesh *m = o.nocheck ? read_input(o.in) : read_input_gated(o.in, HEX_CHECK_ALL, EXIT_FAIL);
	const char *name = input_name(o.in);
	struct hex_layout one = {0, 1, NULL, o.edge}; /* --edge: a layout of one extraction */
	finish_layout_tool(m, o.have_edge ? &one : NULL, HEX_LAYOUT_EXTRACT, HEX_SEC_EXTRACT, name, argc, argv,
	                   o.variant, o.out, !o.nocheck);
	return EXIT_OK;
}
