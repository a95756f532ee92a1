/* hexextract - extract hex sheets (dual surfaces): one through an edge, or the layout's. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexextract [--edge A,B] [-a | -b] [-o FILE] [FILE]\n");
}

/* A failure after reading: free the mesh (no leak under the sanitizers), then one line. */
static _Noreturn void fail(struct hex_mesh *m, int code, const char *fmt, const char *a, const char *b)
{
	char msg[1400];
	snprintf(msg, sizeof msg, fmt, a, b);
	hex_mesh_free(m);
	die(code, "%s", msg);
}

static const struct opt opts[] = {
	{"edge", 'e', 1, 'e'}, {"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'}, {"output", 'o', 1, 'o'},
	{"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

int main(int argc, char **argv)
{
	tool_init("hexextract");
	struct {
		int32_t edge[2];  /* --edge A,B (1-based), default: the stream's extract records */
		int have_edge;
		int variant;      /* -a text / -b binary, default the input's variant */
		const char *out;  /* -o FILE, default stdout */
		const char *in;   /* FILE operand, default stdin */
	} o = {{0}, 0, -1, NULL, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts, usage));) {
		switch (c) {
		case 'e': parse_ids(st.arg, o.edge, 2, "edge"); o.have_edge = 1; break;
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
	struct hex_mesh *m = read_input(o.in);
	const char *name = o.in && strcmp(o.in, "-") != 0 ? o.in : "<stdin>";
	struct hex_err err = {0};
	if (hex_mesh_check_basic(m, name, &err))
		fail(m, EXIT_FAIL, "%s%s", err.msg, "");
	int rc;
	if (o.have_edge) {
		rc = hex_extract_sheet(m, o.edge[0], o.edge[1], &err);
	} else {
		struct hex_layout l;
		if ((rc = hex_layout_from_mesh(m, &l, &err)) == HEX_OK) {
			rc = hex_layout_apply(m, &l, HEX_LAYOUT_EXTRACT, &err);
			hex_layout_free(&l);
		}
		struct hex_section *s;
		while (!rc && (s = hex_mesh_find(m, HEX_SEC_EXTRACT, NULL)))
			hex_mesh_remove_section(m, s);
	}
	if (rc)
		fail(m, rc == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s", name, err.msg);
	if (hex_mesh_add_history(m, "hexextract", argc, argv))
		die(EXIT_FAIL, "out of memory");
	write_output(m, output_variant(o.variant, m), o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
