/* hexpredict - predict the edge valences a coarsening layout produces, before carrying it out. */
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexpredict [--interior LO,HI] [--boundary-band LO,HI] [--no-check] [--json] [-v] [-a | -b] [-o FILE] [FILE]\n");
}

static const struct opt opts[] = {
	{"interior", 0, 1, 'i'}, {"boundary-band", 0, 1, 'B'}, {"json", 0, 0, 'j'}, {"no-check", 0, 0, 'C'},
	{"verbose", 'v', 0, 'v'}, {"text", 'a', 0, 'a'},       {"binary", 'b', 0, 'b'},
	{"output", 'o', 1, 'o'},  {"help", 'h', 0, 'h'},       {"version", 0, 0, 'V'},
	{NULL, 0, 0, 0}};

static void table(const char *title, const size_t *before, const size_t *thesis, const size_t *exact)
{
	fprintf(stderr, "%s\n  valence  initial  thesis  exact\n", title);
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		if (before[k] || thesis[k] || exact[k])
			fprintf(stderr, "  %7d%s %8zu %7zu %6zu\n", k, k == HEX_VALENCE_MAX - 1 ? "+" : " ", before[k],
			        thesis[k], exact[k]);
}

static void report(const struct hex_prediction *p)
{
	/* The thesis histogram: the exact one with the thesis value where they disagree. */
	size_t ti[HEX_VALENCE_MAX], tb[HEX_VALENCE_MAX];
	memcpy(ti, p->after.interior, sizeof ti);
	memcpy(tb, p->after.boundary, sizeof tb);
	for (size_t i = 0; i < p->nedges; i++) {
		const struct hex_pred_edge *e = &p->edges[i];
		if (e->thesis_faces < 0 || e->thesis_faces == e->faces)
			continue;
		size_t *h = e->boundary ? tb : ti;
		int f = e->faces < HEX_VALENCE_MAX ? e->faces : HEX_VALENCE_MAX - 1;
		int t = e->thesis_faces < HEX_VALENCE_MAX ? e->thesis_faces : HEX_VALENCE_MAX - 1;
		h[f]--, h[t]++;
	}
	table("Volume edge valence (faces)", p->before.interior, ti, p->after.interior);
	table("Surface/Curve edge valence (faces)", p->before.boundary, tb, p->after.boundary);
	fprintf(stderr, "edges predicted: %zu, thesis vs exact disagreements: %zu, thesis undefined: %zu\n",
	        p->nedges, p->disagreements, p->thesis_undefined);
	fprintf(stderr, "doublets: %zu, pinches: %zu, merge groups > 2: %zu, other invalid: %zu\n", p->doublets,
	        p->pinches, p->groups, p->invalid);
	fprintf(stderr, "edges outside the accepted range: %zu\nlayout %s\n", p->rejected,
	        p->accepted ? "accepted" : "rejected");
}

int main(int argc, char **argv)
{
	tool_init("hexpredict");
	struct {
		struct hex_predict_opts p; /* --interior LO,HI (3,5); --boundary-band LO,HI degrees per hex (72,120) */
		int nocheck;               /* --no-check: skip the input validity gate */
		int json;                  /* --json: one JSON object instead of the stream */
		int verbose;               /* -v: the valence tables on stderr */
		int variant;               /* -a text / -b binary, default the input's variant */
		const char *out;           /* -o FILE, default stdout */
		const char *in;            /* FILE operand, default stdin */
	} o = {{0}, 0, 0, 0, -1, NULL, NULL};
	hex_predict_defaults(&o.p);
	struct optstate st = {argc, argv, 0, NULL};
	for (int c; (c = opt_next(&st, opts));) {
		double v[2];
		switch (c) {
		case 'i':
			parse_doubles(st.arg, v, 2, "interior range");
			if (!(v[0] >= 0 && v[0] <= v[1] && v[1] < 1000) || v[0] != (int)v[0] || v[1] != (int)v[1])
				die(EXIT_USAGE, "bad interior range '%s' (want integers LO,HI with 0 <= LO <= HI)", st.arg);
			o.p.interior_lo = (int)v[0], o.p.interior_hi = (int)v[1];
			break;
		case 'B':
			parse_doubles(st.arg, v, 2, "boundary band");
			if (!(v[0] >= 0 && v[0] <= v[1] && v[1] <= 360))
				die(EXIT_USAGE, "bad boundary band '%s' (want degrees LO,HI with 0 <= LO <= HI <= 360)", st.arg);
			o.p.band_lo = v[0], o.p.band_hi = v[1];
			o.p.lenient_boundary = 0; /* a band given is the band */
			break;
		case 'j': o.json = 1; break;
		case 'C': o.nocheck = 1; break;
		case 'v': o.verbose = 1; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexpredict %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (st.ind < argc)
		o.in = argv[st.ind++];
	if (st.ind < argc)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind]);
	if (o.json && o.variant >= 0)
		die(EXIT_USAGE, "--json writes no stream: -a and -b do not apply");
	struct hex_mesh *m = read_input_code(o.in, EXIT_USAGE); /* exit 1 means rejected */
	const char *name = input_name(o.in);
	if (!o.nocheck)
		gate_input(m, name, HEX_CHECK_ALL, EXIT_USAGE);
	struct hex_err err = {0};
	struct hex_layout l;
	if (hex_layout_from_mesh(m, &l, &err))
		die_free(m, EXIT_USAGE, "%s: %s", name, err.msg);
	if (l.ncollapse + l.nextract == 0)
		die_free(m, EXIT_USAGE, "%s: no layout in the stream (no '%s' or '%s' section)", name,
		         HEX_SEC_COLLAPSE, HEX_SEC_EXTRACT);
	struct hex_prediction p;
	int prc = hex_predict(m, &l, &o.p, &p, &err);
	hex_layout_free(&l);
	if (prc)
		die_free(m, EXIT_USAGE, "%s: %s", name, err.msg);
	if (o.verbose)
		report(&p);
	if (o.json) {
		printf("{\"accepted\": %s, \"valence\": {\"interior\": ", p.accepted ? "true" : "false");
		json_valence_hist(p.after.interior);
		fputs(", \"boundary\": ", stdout);
		json_valence_hist(p.after.boundary);
		printf("}, \"edges\": %zu, \"rejected\": %zu, \"disagreements\": %zu, \"thesis_undefined\": %zu, "
		       "\"doublets\": %zu, \"pinches\": %zu, \"groups\": %zu, \"invalid\": %zu}\n",
		       p.nedges, p.rejected, p.disagreements, p.thesis_undefined, p.doublets, p.pinches, p.groups,
		       p.invalid);
		finish_stdout();
		if (!p.accepted)
			warn_msg("%s: layout rejected: %s", name, p.msg);
	} else {
		if (!p.accepted) {
			char why[700];
			snprintf(why, sizeof why, "layout rejected (%zu edges out of range, %zu invalid): %s", p.rejected,
			         p.doublets + p.pinches + p.groups + p.invalid, p.msg);
			hex_prediction_free(&p);
			die_free(m, EXIT_FAIL, "%s: %s", name, why);
		}
		if (hex_prediction_to_mesh(m, &p, &err) || hex_mesh_add_history(m, "hexpredict", argc, argv))
			die(EXIT_USAGE, "out of memory");
		write_output(m, output_variant(o.variant, m), o.out);
	}
	int accepted = p.accepted;
	hex_prediction_free(&p);
	hex_mesh_free(m);
	return accepted ? EXIT_OK : EXIT_FAIL;
}
