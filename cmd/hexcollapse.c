/* hexcollapse - collapse hex columns (dual chords): one through a quad, or the layout's. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexcollapse [--quad A,B,C,D [--merge A,C | --merge B,D]] [--no-check] [-a | -b] [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"quad", 'q', 1, 'q'}, {"merge", 'm', 1, 'm'}, {"no-check", 0, 0, 'C'}, {"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'},
	{"output", 'o', 1, 'o'}, {"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

int main(int argc, char **argv)
{
	tool_init("hexcollapse");
	struct {
		int32_t quad[4];   /* --quad A,B,C,D (1-based), default: the stream's collapse records */
		int32_t merge[2];  /* --merge A,C or B,D: the diagonal merged, default A,C */
		int have_quad, have_merge;
		int nocheck;       /* --no-check: skip the validity gates on input and output */
		int variant;       /* -a text / -b binary, default the input's variant */
		const char *out;   /* -o FILE, default stdout */
		const char *in;    /* FILE operand, default stdin */
	} o = {{0}, {0}, 0, 0, 0, -1, NULL, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'q': parse_ids(st.arg, o.quad, 4, "quad"); o.have_quad = 1; break;
		case 'm': parse_ids(st.arg, o.merge, 2, "merge"); o.have_merge = 1; break;
		case 'C': o.nocheck = 1; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexcollapse %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < argc)
		o.in = argv[st.ind++];
	if (st.ind < argc)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind]);
	if (o.have_merge && !o.have_quad)
		die(EXIT_USAGE, "--merge needs --quad");
	int32_t q[4];
	memcpy(q, o.quad, sizeof q);
	if (o.have_merge) {
		int32_t x = o.merge[0], y = o.merge[1];
		int ac = (x == q[0] && y == q[2]) || (x == q[2] && y == q[0]);
		int bd = (x == q[1] && y == q[3]) || (x == q[3] && y == q[1]);
		if (!ac && !bd)
			die(EXIT_USAGE, "--merge %ld,%ld is not a diagonal of the quad (want A,C or B,D)",
			    (long)x + 1, (long)y + 1);
		if (bd) /* rotate so the merged diagonal is labels 0 and 2 */
			q[0] = o.quad[1], q[1] = o.quad[2], q[2] = o.quad[3], q[3] = o.quad[0];
	}
	struct hex_mesh *m = o.nocheck ? read_input(o.in) : read_input_gated(o.in, HEX_CHECK_ALL, EXIT_FAIL);
	const char *name = input_name(o.in);
	struct hex_layout one = {1, 0, q, NULL}; /* --quad: a layout of one collapse */
	finish_layout_tool(m, o.have_quad ? &one : NULL, HEX_LAYOUT_COLLAPSE, HEX_SEC_COLLAPSE, name, argc, argv,
	                   o.variant, o.out, !o.nocheck);
	return EXIT_OK;
}
