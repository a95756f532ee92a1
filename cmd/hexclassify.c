/* hexclassify - classify boundary nodes (vertices, curves, surfaces) from dihedral angles. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexclassify [--angle DEG] [--force] [--no-check] [-a | -b] [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"angle", 0, 1, 'A'}, {"force", 'f', 0, 'f'}, {"no-check", 0, 0, 'C'}, {"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'},
	{"output", 'o', 1, 'o'}, {"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

int main(int argc, char **argv)
{
	tool_init("hexclassify");
	struct {
		double angle;     /* --angle DEG: feature threshold, default HEX_FEATURE_ANGLE_DEFAULT (30) */
		int force;        /* --force: replace an existing geometry section, default refuse */
		int nocheck;      /* --no-check: skip the input validity gate */
		int variant;      /* -a text / -b binary, default the input's variant */
		const char *out;  /* -o FILE, default stdout */
		const char *in;   /* FILE operand, default stdin */
	} o = {HEX_FEATURE_ANGLE_DEFAULT, 0, 0, -1, NULL, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'A': o.angle = parse_double(st.arg, "angle"); break;
		case 'f': o.force = 1; break;
		case 'C': o.nocheck = 1; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexclassify %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < st.argc)
		o.in = st.argv[st.ind++];
	if (st.ind < st.argc)
		die(EXIT_USAGE, "unexpected operand '%s' (one input at most)", st.argv[st.ind]);
	if (!(o.angle > 0 && o.angle < 180))
		die(EXIT_USAGE, "bad angle %g (want 0 < DEG < 180)", o.angle);
	struct hex_mesh *m = read_input(o.in);
	const char *name = o.in && strcmp(o.in, "-") != 0 ? o.in : "<stdin>";
	if (!o.nocheck)
		gate_input(m, name, HEX_CHECK_ALL, EXIT_FAIL);
	struct hex_err err = {0};
	if (hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL) && !o.force)
		die(EXIT_FAIL, "%s: the stream already has a geometry section (use --force to replace it)", name);
	if (hex_classify_features(m, o.angle, &err))
		die(err.status == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s", name, err.msg);
	if (hex_mesh_add_history(m, "hexclassify", argc, argv))
		die(EXIT_FAIL, "out of memory");
	write_output(m, output_variant(o.variant, m), o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
