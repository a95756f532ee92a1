/* hexinfo - what a hexmesh stream holds: counts and the section list, checked. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexinfo [--json] [--topology] [--singularities] [FILE]\n");
}

static const struct opt opts[] = {{"json", 0, 0, 'j'}, {"topology", 0, 0, 't'}, {"singularities", 0, 0, 's'}, {"help", 'h', 0, 'h'},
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

static const char *const end_word[] = {"node", "boundary", "free", "loop"};

/* Curves grouped by kind (interior/boundary, faces, hexes), each group with its length
 * histogram: the order of curve_order. */
static const struct hex_singularity *sort_s;
static int cmp_curve(const void *pa, const void *pb)
{
	const struct hex_sing_curve *a = &sort_s->curves[*(const int32_t *)pa], *b = &sort_s->curves[*(const int32_t *)pb];
	if (a->boundary != b->boundary)
		return a->boundary - b->boundary;
	if (a->faces != b->faces)
		return a->faces < b->faces ? -1 : 1;
	if (a->hexes != b->hexes)
		return a->hexes < b->hexes ? -1 : 1;
	if (a->nedges != b->nedges)
		return a->nedges < b->nedges ? -1 : 1;
	return *(const int32_t *)pa < *(const int32_t *)pb ? -1 : 1;
}

static void print_singularities(const struct hex_singularity *s, int json)
{
	int32_t *ord = malloc((s->ncurves + 1) * sizeof *ord);
	if (!ord)
		die(EXIT_FAIL, "out of memory");
	for (size_t i = 0; i < s->ncurves; i++)
		ord[i] = (int32_t)i;
	sort_s = s;
	qsort(ord, s->ncurves, sizeof *ord, cmp_curve);
	if (json) {
		printf(", \"singularities\": {\"singular_edges\": %zu, \"interior_singular_edges\": %zu, "
		       "\"boundary_singular_edges\": %zu, \"curves\": %zu, \"interior_curves\": %zu, "
		       "\"boundary_curves\": %zu, \"closed_curves\": %zu, \"singular_nodes\": %zu, "
		       "\"components\": %zu, \"sheets\": %zu, \"chords\": %zu, \"separatrix_faces\": %zu, "
		       "\"nonmanifold_edges\": %zu, \"twisted_faces\": %zu, \"curve_list\": [",
		       s->nedges, s->interior_edges, s->boundary_edges, s->ncurves, s->interior_curves, s->boundary_curves,
		       s->closed_curves, s->nnodes, s->ncomponents, s->nsheets, s->nchords, s->separatrix_faces,
		       s->nonmanifold_edges, s->twisted);
		for (size_t i = 0; i < s->ncurves; i++) {
			const struct hex_sing_curve *c = &s->curves[i];
			printf("%s{\"boundary\": %s, \"valence\": %d, \"hexes\": %d, \"length\": %d, \"ends\": [\"%s\", \"%s\"], "
			       "\"nodes\": [%ld, %ld]}",
			       i ? ", " : "", c->boundary ? "true" : "false", (int)c->faces, (int)c->hexes, (int)c->nedges,
			       end_word[c->end[0]], end_word[c->end[1]], (long)c->node[0] + 1, (long)c->node[1] + 1);
		}
		printf("]}");
	} else {
		printf("singular edges %zu (interior %zu, boundary %zu, non-manifold left out %zu)\n", s->nedges,
		       s->interior_edges, s->boundary_edges, s->nonmanifold_edges);
		printf("singular curves %zu (interior %zu, boundary %zu, closed %zu)\n", s->ncurves, s->interior_curves,
		       s->boundary_curves, s->closed_curves);
		printf("singular nodes %zu\n", s->nnodes);
		printf("base complex   components %zu, sheets %zu, chords %zu (separatrix faces %zu)\n", s->ncomponents,
		       s->nsheets, s->nchords, s->separatrix_faces);
		for (size_t i = 0; i < s->ncurves;) {
			const struct hex_sing_curve *c = &s->curves[ord[i]];
			size_t j = i;
			while (j < s->ncurves && s->curves[ord[j]].boundary == c->boundary && s->curves[ord[j]].faces == c->faces &&
			       s->curves[ord[j]].hexes == c->hexes)
				j++;
			printf("  %s valence %d (%d hexes): %zu curves, length", c->boundary ? "boundary" : "interior",
			       (int)c->faces, (int)c->hexes, j - i);
			for (size_t k = i; k < j;) {
				size_t l = k;
				while (l < j && s->curves[ord[l]].nedges == s->curves[ord[k]].nedges)
					l++;
				printf(" %d:%zu", (int)s->curves[ord[k]].nedges, l - k);
				k = l;
			}
			printf("\n");
			i = j;
		}
	}
	free(ord);
}

int main(int argc, char **argv)
{
	tool_init("hexinfo");
	struct {
		int json;         /* --json: one JSON object instead of the text listing */
		int topology;     /* --topology: also build node-to-hex adjacency and count edge valences */
		int singular;     /* --singularities: singular curves, nodes and the base complex */
		const char *path; /* FILE operand, default stdin */
	} o = {0, 0, 0, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'j': o.json = 1; break;
		case 't': o.topology = 1; break;
		case 's': o.singular = 1; break;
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
	if (o.topology && hex_valence_count(m, NULL, NULL, &v, &err))
		die_err(&err);
	struct hex_singularity sg;
	if (o.singular && hex_singularity_build(m, NULL, &sg, &err))
		die_err(&err);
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
		if (o.singular)
			print_singularities(&sg, 1);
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
		if (o.singular)
			print_singularities(&sg, 0);
	}
	if (o.singular)
		hex_singularity_free(&sg);
	finish_stdout();
	hex_mesh_free(m);
	return EXIT_OK;
}
