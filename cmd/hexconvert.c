/* hexconvert - convert meshes between hexmesh and VTK, VTU, MEDIT, Gmsh, Abaqus, MFEM, OVM, UCD. */
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexconvert [-a | -b] [-f FORMAT] [-t FORMAT] [--merge-nodes TOL] [--keep-orientation]\n"
	           "                  [--drop-nonhex] [--drop-degenerate] [--strict] [--compress METHOD] [--check] [-q]\n"
	           "                  [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'}, {"from", 'f', 1, 'f'}, {"to", 't', 1, 't'},
	{"merge-nodes", 0, 1, 'm'}, {"keep-orientation", 0, 0, 'k'}, {"drop-nonhex", 0, 0, 'd'}, {"drop-degenerate", 0, 0, 'D'},
	{"strict", 0, 0, 's'}, {"quiet", 'q', 0, 'q'}, {"output", 'o', 1, 'o'}, {"help", 'h', 0, 'h'},
	{"version", 0, 0, 'V'}, {"compress", 0, 1, 'z'}, {"check", 0, 0, 'c'}, {NULL, 0, 0, 0}};

static void on_warn(void *ctx, const char *msg)
{
	if (!*(int *)ctx)
		warn_msg("%s", msg);
}

struct export_ctx {
	const struct hex_mesh *m;
	int format;
	const struct hex_io_opts *io;
};

static int export(FILE *f, void *ctx, struct hex_err *err)
{
	const struct export_ctx *c = ctx;
	return hex_export(f, c->m, c->format, c->io, err);
}

int main(int argc, char **argv)
{
	tool_init("hexconvert");
	struct {
		int variant;          /* -a text / -b binary; default: the input's (native), text (VTK) */
		int from;             /* -f FORMAT, default: detected from the content */
		int to;               /* -t FORMAT, default: from the -o extension, else native */
		double merge_tol;     /* --merge-nodes TOL, default off (-1) */
		int keep_orientation; /* --keep-orientation, default: reorder left-handed hexes */
		int drop_nonhex;      /* --drop-nonhex, default: refuse mixed meshes */
		int drop_degenerate;  /* --drop-degenerate, default: refuse hexes with a repeated node */
		int strict;           /* --strict: refuse what the target cannot hold, default warn */
		int quiet;            /* -q: no reports or warnings on stderr */
		const char *out;      /* -o FILE, default stdout */
		int compress;         /* --compress zlib|lz4|none (VTU), default none */
		int check;            /* --check: refuse an invalid mesh; stamp a valid native one */
	} o = {-1, HEX_FORMAT_AUTO, -1, -1, 0, 0, 0, 0, 0, NULL, -1, 0};
	struct optstate st = {argc, argv, 0, NULL};
	const char *in = NULL;
	/* Options may follow the operand (hexconvert in.vtk -o out.hexmesh); "--" ends them. */
	for (;;) {
		int c = opt_next(&st, opts);
		if (c == 0) {
			if (st.ind >= argc)
				break;
			int after_dashdash = strcmp(argv[st.ind - 1], "--") == 0 && st.ind > 1;
			if (in)
				die(EXIT_USAGE, "unexpected operand '%s' (one input at most)", argv[st.ind]);
			in = argv[st.ind++];
			if (after_dashdash) {
				if (st.ind < argc)
					die(EXIT_USAGE, "unexpected operand '%s' (one input at most)", argv[st.ind]);
				break;
			}
			continue;
		}
		switch (c) {
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'f':
		case 't': {
			int fmt = hex_format_parse(st.arg);
			if (fmt < 0)
				die(EXIT_USAGE, "unknown format '%s' (want native, vtk, vtu, medit, msh, msh22, msh41, abaqus, mfem, ovm or ucd)",
				    st.arg);
			if (c == 'f')
				o.from = fmt;
			else
				o.to = fmt;
			break;
		}
		case 'm':
			o.merge_tol = parse_double(st.arg, "tolerance");
			if (o.merge_tol < 0)
				die(EXIT_USAGE, "bad tolerance '%s' (want a number >= 0)", st.arg);
			break;
		case 'k': o.keep_orientation = 1; break;
		case 'd': o.drop_nonhex = 1; break;
		case 'D': o.drop_degenerate = 1; break;
		case 's': o.strict = 1; break;
		case 'q': o.quiet = 1; break;
		case 'o': o.out = st.arg; break;
		case 'c': o.check = 1; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexconvert %s\n", hex_version()); return EXIT_OK;
		case 'z':
			o.compress = strcmp(st.arg, "zlib") == 0  ? HEX_COMPRESS_ZLIB
			             : strcmp(st.arg, "lz4") == 0  ? HEX_COMPRESS_LZ4
			             : strcmp(st.arg, "none") == 0 ? HEX_COMPRESS_NONE
			                                           : -2;
			if (o.compress == -2)
				die(EXIT_USAGE, "unknown compression '%s' (want zlib, lz4 or none)", st.arg);
			break;
		}
	}
	if (o.to < 0)
		o.to = o.out ? hex_format_from_path(o.out) : HEX_FORMAT_NATIVE;
	if (o.to == HEX_FORMAT_UCD && o.variant == HEX_BINARY_VARIANT)
		die(EXIT_USAGE, "-b: UCD output is text only");
	if (o.compress >= 0 && o.to != HEX_FORMAT_VTU)
		die(EXIT_USAGE, "--compress: only VTU output is compressed");
	if (o.compress >= 0 && o.variant == HEX_TEXT_VARIANT)
		die(EXIT_USAGE, "--compress: VTU blocks are binary, not -a");

	struct hex_io_opts io;
	hex_io_defaults(&io);
	io.keep_orientation = o.keep_orientation;
	io.drop_nonhex = o.drop_nonhex;
	io.drop_degenerate = o.drop_degenerate;
	io.strict = o.strict;
	io.merge_tol = o.merge_tol;
	io.warn = on_warn;
	io.warn_ctx = &o.quiet;

	struct hex_err err = {0};
	FILE *f = open_input(in, EXIT_FAIL);
	const char *name = input_name(in);
	struct hex_mesh *m = hex_import(f, name, o.from, &io, &err);
	if (f != stdin)
		fclose(f);
	if (!m)
		die(EXIT_FAIL, "%s%s", err.msg, err.hint == HEX_HINT_DROP_NONHEX ? "; use --drop-nonhex to drop them" : "");
	/* History is a hexmesh notion: a foreign target would only have to drop it again. */
	if (o.to == HEX_FORMAT_NATIVE && hex_mesh_add_history(m, "hexconvert", argc, argv))
		die(EXIT_FAIL, "out of memory");
	/* After the import's repairs (--merge-nodes, orientation): the mesh as it is written.  The
	 * stamp lets the stages after check only where they act; other formats cannot carry it. */
	if (o.check)
		gate_check_stamp(m, name);
	int variant = output_variant(o.variant, m);
	if (o.to == HEX_FORMAT_NATIVE)
		write_output(m, variant, o.out);
	else {
		io.compress = o.compress > 0 ? o.compress : HEX_COMPRESS_NONE;
		io.binary = o.variant == HEX_BINARY_VARIANT || o.compress >= 0;
		struct export_ctx c = {m, o.to, &io};
		write_output_with(export, &c, io.binary, o.out);
	}
	hex_mesh_free(m);
	return EXIT_OK;
}
