/* hexinfo - what a hexmesh stream holds: counts and the section list, checked. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexinfo [--json] [--topology] [FILE]\n");
}

static const struct opt opts[] = {{"json", 0, 0, 'j'}, {"topology", 0, 0, 't'}, {"help", 'h', 0, 'h'},
                                  {"version", 0, 0, 'V'}, {NULL, 0, 0, 0}};

static const char *const attach_word[] = {"global", "node", "hex", "nodeid", "hexid", "edge"};

static void layout(const struct hex_section *s, char *buf, size_t n)
{
	if (s->type == HEX_TEXT)
		snprintf(buf, n, "text");
	else
		snprintf(buf, n, "%s%d", s->type == HEX_F64 ? "f64x" : "i32x", s->ncomp);
}

/* Keywords and names are printable words; only quote and backslash need escaping. */
static void json_str(const char *s)
{
	putchar('"');
	for (; *s; s++) {
		if (*s == '"' || *s == '\\')
			putchar('\\');
		putchar(*s);
	}
	putchar('"');
}

static void json_bins(const size_t *bins)
{
	printf("{");
	int first = 1;
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		if (bins[k]) {
			printf("%s\"%d%s\": %zu", first ? "" : ", ", k, k == HEX_VALENCE_MAX - 1 ? "+" : "", bins[k]);
			first = 0;
		}
	printf("}");
}

static void text_bins(const char *label, const size_t *bins)
{
	printf("%-9s", label);
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		if (bins[k])
			printf(" %d%s:%zu", k, k == HEX_VALENCE_MAX - 1 ? "+" : "", bins[k]);
	printf("\n");
}

int main(int argc, char **argv)
{
	tool_init("hexinfo");
	struct {
		int json;         /* --json: one JSON object instead of the text listing */
		int topology;     /* --topology: also build node-to-hex adjacency and count edge valences */
		const char *path; /* FILE operand, default stdin */
	} o = {0, 0, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'j': o.json = 1; break;
		case 't': o.topology = 1; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexinfo %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < argc)
		o.path = argv[st.ind++];
	if (st.ind < argc)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind]);
	struct hex_mesh *m = read_input(o.path);
	struct hex_err err = {0};
	struct hex_valence v;
	if (o.topology) {
		struct hex_adj a;
		if (hex_adj_build(&a, m, &err) || hex_valence_count(m, &a, NULL, &v, &err))
			die_err(&err);
		hex_adj_free(&a);
	}
	const char *variant = m->variant == HEX_BINARY_VARIANT ? "binary" : "text";
	char lay[16];
	if (o.json) {
		printf("{\"variant\": \"%s\", \"nodes\": %zu, \"hexes\": %zu, \"sections\": [", variant, m->nnodes,
		       m->nhexes);
		for (size_t i = 0; i < m->nsections; i++) {
			const struct hex_section *s = &m->sections[i];
			layout(s, lay, sizeof lay);
			printf("%s{\"keyword\": ", i ? ", " : "");
			json_str(s->keyword);
			printf(", \"name\": ");
			json_str(s->name);
			printf(", \"attach\": \"%s\", \"count\": %zu, \"layout\": \"%s\"}", attach_word[s->attach], s->count,
			       lay);
		}
		printf("]");
		if (o.topology) {
			printf(", \"edges\": %zu, \"interior_edges\": %zu, \"boundary_edges\": %zu, \"nonmanifold_edges\": %zu, "
			       "\"valence\": {\"interior\": ",
			       v.interior_edges + v.boundary_edges, v.interior_edges, v.boundary_edges, v.nonmanifold);
			json_bins(v.interior);
			printf(", \"boundary\": ");
			json_bins(v.boundary);
			printf("}");
		}
		printf("}\n");
	} else {
		printf("variant  %s\nnodes    %zu\nhexes    %zu\nsections %zu\n", variant, m->nnodes, m->nhexes,
		       m->nsections);
		for (size_t i = 0; i < m->nsections; i++) {
			const struct hex_section *s = &m->sections[i];
			layout(s, lay, sizeof lay);
			printf("  @%s %s %s %zu %s\n", s->keyword, s->name, attach_word[s->attach], s->count, lay);
		}
		if (o.topology) {
			printf("edges    %zu (interior %zu, boundary %zu, non-manifold %zu)\n",
			       v.interior_edges + v.boundary_edges, v.interior_edges, v.boundary_edges, v.nonmanifold);
			text_bins("interior", v.interior);
			text_bins("boundary", v.boundary);
		}
	}
	finish_stdout();
	hex_mesh_free(m);
	return EXIT_OK;
}
