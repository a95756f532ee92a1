/* hexgen - generate sample all-hex meshes. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexgen box NX NY NZ [--size SX,SY,SZ] [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen cylinder [--radius R] [--height H] [--angular NA] [--radial NR] [--axial NZ]\n"
	           "              [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen part [--size W] [--angular NA] [--radial NR] [--layers NZ] [--boss-layers NB]\n"
	           "              [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen blocks [--levels K] [--cells N] [--size L] [--region-depth D]\n"
	           "              [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen cubesphere [--radius R] [--cells N] [--radial NR]\n"
	           "              [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen butterfly [--radius R] [--height H] [--cells N] [--axial NZ] [--radial NR]\n"
	           "              [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen ljunction [--cells N] [--size L] [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n"
	           "       hexgen pillowbox [--cells N] [--inner K] [--jitter FRACTION] [--seed N] [--no-check] [-a | -b] [-o FILE]\n");
}

static const struct opt opts[] = {
	{"size", 0, 1, 's'}, {"jitter", 0, 1, 'j'}, {"seed", 0, 1, 'S'}, {"radius", 0, 1, 'r'},
	{"height", 0, 1, 'H'}, {"angular", 0, 1, 'A'}, {"radial", 0, 1, 'R'}, {"axial", 0, 1, 'Z'},
	{"layers", 0, 1, 'L'}, {"boss-layers", 0, 1, 'B'}, {"levels", 0, 1, 'K'}, {"cells", 0, 1, 'N'},
	{"region-depth", 0, 1, 'D'}, {"inner", 0, 1, 'I'}, {"text", 'a', 0, 'a'}, {"binary", 'b', 0, 'b'}, {"output", 'o', 1, 'o'},
	{"no-check", 0, 0, 'C'}, {"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

/* Family-specific options (keys); the rest (jitter, seed, --no-check, -a, -b, -o) apply to all. */
static const struct {
	const char *name;
	const char *keys;
} families[] = {{"box", "s"},          {"cylinder", "rHARZ"}, {"part", "sARLB"},  {"blocks", "KNsD"},
                {"cubesphere", "rNR"}, {"butterfly", "rHNZR"}, {"ljunction", "Ns"}, {"pillowbox", "NI"}};
#define NFAMILIES (sizeof families / sizeof families[0])
#define FAMILY_LIST "box, cylinder, part, blocks, cubesphere, butterfly, ljunction or pillowbox"

static const char *opt_name(int key)
{
	for (const struct opt *p = opts; p->key; p++)
		if (p->key == key)
			return p->name;
	return "?";
}

int main(int argc, char **argv)
{
	tool_init("hexgen");
	struct {
		double size[3];   /* box --size SX,SY,SZ, default NX,NY,NZ (unit cells); part --size W
		                     (cell width, default 1); blocks --size L (unit length, default 1) */
		double jitter;    /* --jitter FRACTION of the local cell size, default 0 */
		uint64_t seed;    /* --seed N, default 1 */
		double radius;    /* cylinder --radius R, default 1 */
		double height;    /* cylinder --height H, default 4 */
		int angular;      /* --angular NA: cylinder 8, part 8 (cells per quarter circle) */
		int radial;       /* --radial NR: cylinder 4, part 4 */
		int axial;        /* cylinder --axial NZ, default 16 */
		int layers;       /* part --layers NZ (plate), default 4 */
		int boss_layers;  /* part --boss-layers NB, default 3 */
		int levels;       /* blocks --levels K, default 3 */
		int cells;        /* blocks --cells N per unit length, default 4 */
		int depth;        /* blocks --region-depth D, default 5 */
		int inner;        /* pillowbox --inner K, cells of the pillowed region, default 2 */
		int variant;      /* -a text (default) / -b binary */
		const char *out;  /* -o FILE, default stdout */
		int have_size, have_cells;
		int nocheck;      /* --no-check: write the mesh without the whole check and its stamp */
	} o = {{0, 0, 0}, 0, 1, 1, 4, 8, 4, 16, 4, 3, 3, 4, 5, 2, HEX_TEXT_VARIANT, NULL, 0, 0, 0};
	if (argc < 2) {
		die(EXIT_USAGE, "missing family (" FAMILY_LIST ")");
	}
	const char *family = argv[1];
	if (strcmp(family, "--help") == 0 || strcmp(family, "-h") == 0) {
		usage(stdout);
		return EXIT_OK;
	}
	if (strcmp(family, "--version") == 0) {
		printf("hexgen %s\n", hex_version());
		return EXIT_OK;
	}
	int fam = -1;
	for (int i = 0; i < (int)NFAMILIES; i++)
		if (strcmp(family, families[i].name) == 0)
			fam = i;
	if (fam < 0) {
		die(EXIT_USAGE, "unknown family '%s' (want " FAMILY_LIST ")", family);
	}
	/* Box operands NX NY NZ come first, then options. */
	int n[3] = {0, 0, 0}, first = 2;
	if (fam == 0) {
		if (argc < 5) {
			die(EXIT_USAGE, "box needs NX NY NZ");
		}
		for (int i = 0; i < 3; i++)
			n[i] = (int)parse_long(argv[2 + i], "cell count", 1, 1000000);
		first = 5;
	}
	struct optstate st = {argc - first + 1, argv + first - 1, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		if (strchr("srHARZLBKNDI", c) && !strchr(families[fam].keys, c))
			die(EXIT_USAGE, "option '--%s' does not apply to %s", opt_name(c), family);
		switch (c) {
		case 's':
			if (fam == 0)
				parse_doubles(st.arg, o.size, 3, "size");
			else
				o.size[0] = parse_double(st.arg, "size");
			o.have_size = 1;
			break;
		case 'j': o.jitter = parse_double(st.arg, "jitter"); break;
		case 'S': o.seed = (uint64_t)parse_long(st.arg, "seed", 0, 0x7fffffffL); break;
		case 'r': o.radius = parse_double(st.arg, "radius"); break;
		case 'H': o.height = parse_double(st.arg, "height"); break;
		case 'A': o.angular = (int)parse_long(st.arg, "angular resolution", 2, 100000); break;
		case 'R': o.radial = (int)parse_long(st.arg, "radial resolution", fam == 2 ? 2 : 1, 100000); break;
		case 'Z': o.axial = (int)parse_long(st.arg, "axial resolution", 1, 100000); break;
		case 'L': o.layers = (int)parse_long(st.arg, "layers", 1, 100000); break;
		case 'B': o.boss_layers = (int)parse_long(st.arg, "boss layers", 1, 100000); break;
		case 'K': o.levels = (int)parse_long(st.arg, "levels", 1, 1000); break;
		case 'N': o.cells = (int)parse_long(st.arg, "cells", 1, 100000), o.have_cells = 1; break;
		case 'I': o.inner = (int)parse_long(st.arg, "inner cells", 1, 100000); break;
		case 'D': o.depth = (int)parse_long(st.arg, "region depth", 1, 100000000); break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'C': o.nocheck = 1; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexgen %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < st.argc)
		die(EXIT_USAGE, "unexpected operand '%s'", st.argv[st.ind]);
	if (!o.have_size) {
		for (int i = 0; i < 3; i++)
			o.size[i] = fam == 0 ? n[i] : 1;
	}
	for (int i = 0; i < (fam == 0 ? 3 : 1); i++)
		if (!(o.size[i] > 0))
			die(EXIT_USAGE, "bad size: every extent must be positive");
	if (!(o.radius > 0) || !(o.height > 0))
		die(EXIT_USAGE, "bad cylinder: radius and height must be positive");
	if (!(o.jitter >= 0 && o.jitter < 0.5))
		die(EXIT_USAGE, "bad jitter %g (want 0 <= FRACTION < 0.5)", o.jitter);
	if (fam == 3 && o.depth > o.levels * o.cells)
		die(EXIT_USAGE, "bad region depth %d (the stack has %d layers)", o.depth, o.levels * o.cells);
	struct hex_err err = {0};
	struct hex_mesh *m = NULL;
	switch (fam) {
	case 0: m = hex_gen_box(n[0], n[1], n[2], o.size, o.jitter, o.seed, &err); break;
	case 1:
		m = hex_gen_cylinder(o.radius, o.height, o.angular, o.radial, o.axial, o.jitter, o.seed, &err);
		break;
	case 2:
		m = hex_gen_part(o.size[0], o.angular, o.radial, o.layers, o.boss_layers, o.jitter, o.seed, &err);
		break;
	case 3: m = hex_gen_blocks(o.levels, o.cells, o.size[0], o.depth, o.jitter, o.seed, &err); break;
	case 4: m = hex_gen_cubesphere(o.radius, o.cells, o.radial, o.jitter, o.seed, &err); break;
	case 5:
		m = hex_gen_butterfly(o.radius, o.height, o.cells, o.axial, o.radial, o.jitter, o.seed, &err);
		break;
	case 6: m = hex_gen_ljunction(o.cells, o.size[0], o.jitter, o.seed, &err); break;
	default: m = hex_gen_pillowbox(o.have_cells ? o.cells : 6, o.inner, o.jitter, o.seed, &err); break;
	}
	if (!m)
		die_err(&err);
	if (hex_mesh_add_history(m, "hexgen", argc, argv))
		die(EXIT_FAIL, "out of memory");
	/* The whole check, once, here: a valid mesh goes out stamped, so every stage after checks
	 * only where it acts (a jittered mesh may fail it: it is written as asked, unstamped). */
	if (!o.nocheck && !stamp_if_valid(m, "hexgen"))
		warn_msg("note: the mesh fails the validity check (hexquality --check says where): written unstamped");
	write_output(m, o.variant, o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
