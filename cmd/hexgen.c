/* hexgen - generate sample all-hex meshes. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexgen box NX NY NZ [--size SX,SY,SZ] [--jitter FRACTION] [--seed N] [-a | -b] [-o FILE]\n");
}

static const struct opt opts[] = {
	{"size", 0, 1, 's'}, {"jitter", 0, 1, 'j'}, {"seed", 0, 1, 'S'}, {"text", 'a', 0, 'a'},
	{"binary", 'b', 0, 'b'}, {"output", 'o', 1, 'o'}, {"help", 'h', 0, 'h'}, {"version", 0, 0, 'V'},
	{NULL, 0, 0, 0}};

int main(int argc, char **argv)
{
	tool_init("hexgen");
	struct {
		double size[3];   /* --size SX,SY,SZ, default NX,NY,NZ (unit cells) */
		double jitter;    /* --jitter FRACTION of the cell size, default 0 */
		uint64_t seed;    /* --seed N, default 1 */
		int variant;      /* -a text (default) / -b binary */
		const char *out;  /* -o FILE, default stdout */
		int have_size;
	} o = {{0, 0, 0}, 0, 1, HEX_TEXT_VARIANT, NULL, 0};
	if (argc < 2) {
		usage(stderr);
		return EXIT_USAGE;
	}
	struct optstate st = {argc - 1, argv + 1, 0, NULL};
	const char *family = argv[1];
	if (strcmp(family, "--help") == 0 || strcmp(family, "-h") == 0) {
		usage(stdout);
		return EXIT_OK;
	}
	if (strcmp(family, "--version") == 0) {
		printf("hexgen %s\n", hex_version());
		return EXIT_OK;
	}
	if (strcmp(family, "box") != 0) {
		usage(stderr);
		die(EXIT_USAGE, "unknown family '%s' (want box)", family);
	}
	/* Operands NX NY NZ come first, then options. */
	if (argc < 5) {
		usage(stderr);
		die(EXIT_USAGE, "box needs NX NY NZ");
	}
	int n[3];
	for (int i = 0; i < 3; i++)
		n[i] = (int)parse_long(argv[2 + i], "cell count", 1, 1000000);
	st.argc = argc - 4, st.argv = argv + 4;
	for (int c; (c = opt_next(&st, opts, usage));) {
		switch (c) {
		case 's': parse_doubles(st.arg, o.size, 3, "size"); o.have_size = 1; break;
		case 'j': o.jitter = parse_double(st.arg, "jitter"); break;
		case 'S': o.seed = (uint64_t)parse_long(st.arg, "seed", 0, 0x7fffffffL); break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexgen %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < st.argc)
		die(EXIT_USAGE, "unexpected operand '%s'", st.argv[st.ind]);
	if (!o.have_size)
		for (int i = 0; i < 3; i++)
			o.size[i] = n[i];
	for (int i = 0; i < 3; i++)
		if (!(o.size[i] > 0))
			die(EXIT_USAGE, "bad size: every extent must be positive");
	if (!(o.jitter >= 0 && o.jitter < 0.5))
		die(EXIT_USAGE, "bad jitter %g (want 0 <= FRACTION < 0.5)", o.jitter);
	struct hex_err err = {0};
	struct hex_mesh *m = hex_gen_box(n[0], n[1], n[2], o.size, o.jitter, o.seed, &err);
	if (!m)
		die_err(&err);
	if (hex_mesh_add_history(m, "hexgen", argc, argv))
		die(EXIT_FAIL, "out of memory");
	write_output(m, o.variant, o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
