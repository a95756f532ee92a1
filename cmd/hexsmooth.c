/* hexsmooth - improve node positions on a hex set and its neighbours without lowering quality. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexsmooth [--set NAME ... | --all] [--layers N] [--iterations N] [--untangle | --no-check] [-v]\n"
	           "                 [-a | -b] [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"set", 0, 1, 's'},  {"all", 0, 0, 'A'}, {"layers", 0, 1, 'l'}, {"iterations", 0, 1, 'i'}, {"untangle", 0, 0, 'U'}, {"no-check", 0, 0, 'C'}, {"verbose", 'v', 0, 'v'},
	{"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'}, {"output", 'o', 1, 'o'}, {"help", 'h', 0, 'h'},
	{"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

#define MAXSETS 64

/* --untangle with a set: the inverted and degenerate hexes join it, so smoothing reaches them. */
static void add_invalid_hexes(const struct hex_mesh *m, uint8_t *mask)
{
	double p[24];
	for (size_t h = 0; h < m->nhexes; h++) {
		struct hex_metrics x;
		hex_corners(m, (int32_t)h, p);
		if (hex_metrics_eval(p, 0, &x))
			mask[h] = 1;
	}
}

int main(int argc, char **argv)
{
	tool_init("hexsmooth");
	struct {
		const char *sets[MAXSETS]; /* --set NAME (repeatable: the union), default region + pillow
		                              when present, else the whole mesh */
		int nsets;
		int all;                   /* --all: the whole mesh even when region/pillow exist */
		struct hex_smooth_opts so; /* --layers N (1), --iterations N (10) */
		int untangle;              /* --untangle: accept inverted and degenerate hexes and smooth them too */
		int nocheck;               /* --no-check: skip the validity gates on input and output */
		int verbose;               /* -v: one summary line on stderr */
		int variant;               /* -a / -b, default the input's variant */
		const char *out;           /* -o FILE, default stdout */
	} o;
	memset(&o, 0, sizeof o);
	hex_smooth_defaults(&o.so);
	o.variant = -1;
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 's':
			if (o.nsets == MAXSETS)
				die(EXIT_USAGE, "too many --set options (at most %d)", MAXSETS);
			o.sets[o.nsets++] = st.arg;
			break;
		case 'A': o.all = 1; break;
		case 'l': o.so.layers = (int)parse_long(st.arg, "layers", 0, 1000); break;
		case 'i': o.so.iterations = (int)parse_long(st.arg, "iterations", 0, 100000); break;
		case 'U': o.untangle = 1; break;
		case 'C': o.nocheck = 1; break;
		case 'v': o.verbose = 1; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexsmooth %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (o.untangle && o.nocheck)
		die(EXIT_USAGE, "--untangle and --no-check exclude each other");
	if (o.all && o.nsets)
		die(EXIT_USAGE, "--all and --set exclude each other");
	if (st.ind < argc - 1)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind + 1]);
	const char *in = st.ind < argc ? argv[st.ind] : NULL;
	const char *inname = input_name(in);

	struct hex_mesh *m = read_input(in);
	/* --untangle takes inverted and degenerate hexes (and smooths them).  Smoothing moves nodes
	 * and keeps the connectivity: doublets and non-manifold edges (parts touching along an
	 * edge) are the input's own and pass; overlapping hexes do not (gate_input_near). */
	if (!o.nocheck)
		gate_input_near(m, inname, o.untangle ? HEX_CHECK_TOPOLOGY | HEX_CHECK_NODES : HEX_CHECK_ALL, EXIT_FAIL, NULL, 0,
		                1u << HEX_CK_FACE_DOUBLET | 1u << HEX_CK_EDGE_DOUBLET | 1u << HEX_CK_NONMANIFOLD);
	struct hex_err err = {0};
	uint8_t *mask = NULL;
	const char *defaults[2] = {"region", "pillow"};
	int nuse = o.nsets;
	const char **use = o.sets;
	if (!o.nsets) {
		nuse = 0;
		use = defaults;
		for (int i = 0; i < 2 && !o.all; i++)
			if (hex_mesh_find(m, HEX_SEC_SET, defaults[i]))
				defaults[nuse++] = defaults[i];
	}
	for (int i = 0; i < nuse; i++) {
		uint8_t *s = hex_mesh_set_mask(m, use[i], &err);
		if (!s)
			die(EXIT_FAIL, "%s: %s", inname, err.msg);
		if (!mask)
			mask = s;
		else {
			for (size_t h = 0; h < m->nhexes; h++)
				mask[h] |= s[h];
			free(s);
		}
	}
	if (o.untangle && mask)
		add_invalid_hexes(m, mask);
	struct hex_smooth_stats ss;
	int32_t *moved = NULL;
	size_t nmoved = 0;
	if (hex_smooth_moved(m, mask, &o.so, &ss, &moved, &nmoved, &err))
		die_err(&err);
	free(mask);
	if (o.verbose)
		warn_msg("%zu hexes, %zu free nodes, %zu moved; min scaled Jacobian %.6g -> %.6g, inverted %zu -> %zu",
		      ss.hexes, ss.free_nodes, ss.moved, ss.min_before, ss.min_after, ss.inverted_before,
		      ss.inverted_after);
	/* Smoothing moves nodes only: the geometry is what can go wrong. */
	if (!o.nocheck) /* only the hexes at the moved nodes changed */
		gate_output_local(m, inname, HEX_CHECK_GEOMETRY | HEX_CHECK_NODES, moved, nmoved);
	free(moved);
	if (hex_mesh_add_history(m, "hexsmooth", argc, argv))
		die(EXIT_FAIL, "out of memory");
	write_output(m, output_variant(o.variant, m), o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
