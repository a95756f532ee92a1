/* hexquality - quality metrics, edge valence tables and validity check of a hex mesh. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexquality [--json | --per-hex | --histogram | --check] [--since INPUT] [--set NAME] [--verdict] [FILE]\n");
}

static const struct opt opts[] = {
	{"json", 0, 0, 'j'},      {"per-hex", 0, 0, 'p'}, {"histogram", 0, 0, 'H'}, {"check", 0, 0, 'c'},
	{"set", 0, 1, 's'},       {"verdict", 0, 0, 'v'}, {"help", 'h', 0, 'h'},    {"version", 0, 0, 'V'},
	{"since", 0, 1, 'S'},     {NULL, 0, 0, 0}};

enum { OUT_REPORT, OUT_JSON, OUT_PER_HEX, OUT_HISTOGRAM, OUT_CHECK };

/* Sections written by other tools that this one reads. */
#define SEC_PREDICTION "prediction"        /* edge i32x5: a, b, faces, hexes, boundary */
#define SEC_PREDICTED_VALENCE "predicted_valence" /* global i32x3: class, valence, count */
#define REGION_SET "region"

/* Everything the outputs show, computed before anything is written. */
struct results {
	const char *name;
	size_t nodes;
	struct hex_quality_report q;
	struct hex_valence val;
	/* predictions */
	int have_pred, have_pred_hist;
	size_t pred_edges, mismatches;
	char mismatch_list[256]; /* first mismatching edges, 1-based "a-b" */
	size_t pred_int[HEX_VALENCE_MAX], pred_bnd[HEX_VALENCE_MAX];
	/* coarsening */
	int have_coarsening, have_region;
	double region_coarsening, net_coarsening, region_mean_sj;
	/* --set: the singular curves with an edge in the set (hex_singularity_curves_in) */
	int have_sing;
	struct hex_singularity sing;
	int32_t *sing_in;      /* per curve: its edges with a hex in the set */
	size_t sing_curves;    /* curves with sing_in > 0 */
	int32_t *sing_order;   /* those curves, by kind (interior first, valence, hexes) then length */
};

/* ---------------------------------------------------------------- gathering */

/* Keep only what is read here: a 1M-hex mesh must fit in 100 MiB with its adjacency. */
static void drop_unused_sections(struct hex_mesh *m)
{
	for (size_t i = m->nsections; i-- > 0;) {
		const char *k = m->sections[i].keyword;
		if (strcmp(k, HEX_SEC_SET) != 0 && strcmp(k, SEC_PREDICTION) != 0 &&
		    strcmp(k, SEC_PREDICTED_VALENCE) != 0 && strcmp(k, HEX_SEC_COARSENING) != 0)
			hex_mesh_remove_section(m, &m->sections[i]);
	}
}

static void append_id_pair(char *buf, size_t cap, int32_t a, int32_t b)
{
	size_t len = strlen(buf);
	if (len + 32 < cap)
		snprintf(buf + len, cap - len, "%s%ld-%ld", len ? " " : "", (long)a + 1, (long)b + 1);
	else if (!strstr(buf, "..."))
		snprintf(buf + len, cap - len, " ...");
}

static void gather_predictions(const struct hex_mesh *m, const struct hex_adj *a, struct results *r,
                               int code)
{
	const struct hex_section *s = hex_mesh_find(m, SEC_PREDICTION, NULL);
	if (s) {
		if (s->attach != HEX_ATTACH_EDGE || s->type != HEX_I32 || s->ncomp != 5)
			die(code, "%s: section '%s' must be 'edge' with layout i32x5", r->name, SEC_PREDICTION);
		r->have_pred = 1;
		r->pred_edges = s->count;
		for (size_t i = 0; i < s->count; i++) {
			const int32_t *v = s->i32 + 5 * i;
			if (v[0] < 0 || (size_t)v[0] >= m->nnodes || v[1] < 0 || (size_t)v[1] >= m->nnodes)
				die(code, "%s: section '%s' record %zu: node id out of range", r->name, SEC_PREDICTION, i + 1);
		}
		/* Without the whole adjacency, the lists within a ring of the predicted edges' nodes
		 * only (a region's few thousand nodes, two passes over the connectivity). */
		struct hex_adj own = {0};
		struct hex_err err = {0};
		if (!a) {
			int32_t *ends = malloc((2 * s->count + 1) * sizeof *ends);
			if (!ends)
				die(code, "%s: out of memory", r->name);
			for (size_t i = 0; i < s->count; i++)
				ends[2 * i] = s->i32[5 * i], ends[2 * i + 1] = s->i32[5 * i + 1];
			int rc = hex_adj_build_at(&own, m, ends, 2 * s->count, 1, &err);
			free(ends);
			if (rc)
				die(code, "%s: %s", r->name, err.msg);
			a = &own;
		}
		for (size_t i = 0; i < s->count; i++) {
			const int32_t *v = s->i32 + 5 * i;
			int nhex = 0, bnd = 0;
			int faces = hex_edge_valence(a, v[0], v[1], &nhex, &bnd);
			if (faces != v[2] || nhex != v[3] || (bnd != 0) != (v[4] != 0)) {
				r->mismatches++;
				append_id_pair(r->mismatch_list, sizeof r->mismatch_list, v[0], v[1]);
			}
		}
		hex_adj_free(&own);
	}
	s = hex_mesh_find(m, SEC_PREDICTED_VALENCE, NULL);
	if (s) {
		if (s->attach != HEX_ATTACH_GLOBAL || s->type != HEX_I32 || s->ncomp != 3)
			die(code, "%s: section '%s' must be 'global' with layout i32x3", r->name, SEC_PREDICTED_VALENCE);
		r->have_pred_hist = 1;
		for (size_t i = 0; i < s->count; i++) {
			const int32_t *v = s->i32 + 3 * i;
			if ((v[0] != 0 && v[0] != 1) || v[1] < 0 || v[2] < 0)
				die(code, "%s: section '%s' record %zu: want class 0 or 1, valence >= 0, count >= 0",
				    r->name, SEC_PREDICTED_VALENCE, i + 1);
			int k = v[1] < HEX_VALENCE_MAX ? v[1] : HEX_VALENCE_MAX - 1;
			(v[0] ? r->pred_bnd : r->pred_int)[k] += (size_t)v[2];
		}
	}
}

static void gather_coarsening(const struct hex_mesh *m, unsigned flags, struct results *r)
{
	const struct hex_section *s = hex_mesh_find(m, HEX_SEC_COARSENING, NULL);
	if (!s)
		return;
	if (s->attach != HEX_ATTACH_GLOBAL || s->type != HEX_I32 || s->ncomp != 2 || s->count != 1)
		die(EXIT_FAIL, "%s: section '%s' must be 'global' with one i32x2 record", r->name, HEX_SEC_COARSENING);
	double region_before = s->i32[0], mesh_before = s->i32[1];
	if (!(region_before > 0))
		die(EXIT_FAIL, "%s: section '%s': region size %d must be positive", r->name, HEX_SEC_COARSENING,
		    s->i32[0]);
	r->have_coarsening = 1;
	r->net_coarsening = (mesh_before - (double)m->nhexes) / region_before;
	struct hex_err err = {0};
	if (!hex_mesh_find(m, HEX_SEC_SET, REGION_SET))
		return;
	uint8_t *mask = hex_mesh_set_mask(m, REGION_SET, &err);
	if (!mask)
		die_err(&err);
	struct hex_quality_report q;
	if (hex_quality_summary(m, flags, mask, &q, &err))
		die_err(&err);
	free(mask);
	r->have_region = 1;
	r->region_coarsening = 1 - (double)q.hexes / region_before;
	r->region_mean_sj = q.stat[HEX_M_SCALED_JACOBIAN].mean;
}

static size_t count_nodes(const struct hex_mesh *m, const uint8_t *mask)
{
	if (!mask)
		return m->nnodes;
	uint8_t *used = calloc(m->nnodes + 1, 1);
	if (!used)
		die(EXIT_FAIL, "out of memory");
	size_t n = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		if (mask[h])
			for (int k = 0; k < 8; k++) {
				int32_t v = m->hex[8 * h + k];
				n += !used[v];
				used[v] = 1;
			}
	free(used);
	return n;
}

/* The set's singular curves, ordered by kind and length for the reports. */
static const struct results *sort_r;
static int cmp_sing(const void *pa, const void *pb)
{
	int32_t ia = *(const int32_t *)pa, ib = *(const int32_t *)pb;
	const struct hex_sing_curve *a = &sort_r->sing.curves[ia], *b = &sort_r->sing.curves[ib];
	int64_t ka[5] = {a->boundary, a->faces, a->hexes, a->nedges, ia}, kb[5] = {b->boundary, b->faces, b->hexes, b->nedges, ib};
	for (int i = 0; i < 5; i++)
		if (ka[i] != kb[i])
			return ka[i] < kb[i] ? -1 : 1;
	return 0;
}

static void gather_singular(const struct hex_mesh *m, const struct hex_adj *a, const uint8_t *mask, struct results *r)
{
	struct hex_err err = {0};
	if (hex_singularity_build(m, a, &r->sing, &err))
		die(EXIT_FAIL, "%s: %s", r->name, err.msg);
	r->have_sing = 1;
	r->sing_in = malloc((r->sing.ncurves + 1) * sizeof *r->sing_in);
	r->sing_order = malloc((r->sing.ncurves + 1) * sizeof *r->sing_order);
	if (!r->sing_in || !r->sing_order)
		die(EXIT_FAIL, "out of memory");
	r->sing_curves = hex_singularity_curves_in(&r->sing, a, mask, r->sing_in);
	size_t k = 0;
	for (size_t c = 0; c < r->sing.ncurves; c++)
		if (r->sing_in[c])
			r->sing_order[k++] = (int32_t)c;
	sort_r = r;
	qsort(r->sing_order, k, sizeof *r->sing_order, cmp_sing);
}

static void free_singular(struct results *r)
{
	if (!r->have_sing)
		return;
	hex_singularity_free(&r->sing);
	free(r->sing_in), free(r->sing_order);
}

/* ---------------------------------------------------------------- outputs */

static void json_number(double v, size_t count)
{
	if (count == 0 || !isfinite(v))
		fputs("null", stdout);
	else
		printf("%.17g", v);
}

static void write_json(const struct results *r, const char *set)
{
	printf("{\"nodes\": %zu, \"hexes\": %zu", r->nodes, r->q.hexes);
	if (set) {
		fputs(", \"set\": \"", stdout);
		for (const char *c = set; *c; c++)
			printf((*c == '"' || *c == '\\') ? "\\%c" : "%c", *c);
		putchar('"');
	}
	for (int i = 0; i < HEX_NMETRICS; i++) {
		const struct hex_quality_stat *s = &r->q.stat[i];
		printf(", \"%s\": {\"min\": ", hex_metric_names[i]);
		json_number(s->min, s->count);
		fputs(", \"mean\": ", stdout);
		json_number(s->mean, s->count);
		fputs(", \"max\": ", stdout);
		json_number(s->max, s->count);
		if (i == HEX_M_CONDITION)
			printf(", \"infinite\": %zu", r->q.hexes - s->count);
		putchar('}');
	}
	fputs(", \"valence\": {\"interior\": ", stdout);
	json_valence_hist(r->val.interior);
	fputs(", \"boundary\": ", stdout);
	json_valence_hist(r->val.boundary);
	printf("}, \"inverted\": %zu, \"degenerate\": %zu, \"nonmanifold_edges\": %zu", r->q.inverted,
	       r->q.degenerate, r->val.nonmanifold);
	if (r->have_pred_hist) {
		fputs(", \"predicted\": {\"interior\": ", stdout);
		json_valence_hist(r->pred_int);
		fputs(", \"boundary\": ", stdout);
		json_valence_hist(r->pred_bnd);
		putchar('}');
	}
	if (r->have_pred)
		printf(", \"predicted_edges\": %zu, \"prediction_mismatches\": %zu", r->pred_edges, r->mismatches);
	if (r->have_coarsening) {
		if (r->have_region)
			printf(", \"region_coarsening\": %.17g", r->region_coarsening);
		printf(", \"net_coarsening\": %.17g", r->net_coarsening);
		if (r->have_region)
			printf(", \"region_mean_scaled_jacobian\": %.17g", r->region_mean_sj);
	}
	if (r->have_sing) {
		size_t interior = 0, edges = 0;
		for (size_t i = 0; i < r->sing_curves; i++) {
			interior += !r->sing.curves[r->sing_order[i]].boundary;
			edges += (size_t)r->sing_in[r->sing_order[i]];
		}
		printf(", \"singular_curves\": {\"count\": %zu, \"interior\": %zu, \"boundary\": %zu, \"edges_in_set\": %zu, "
		       "\"curves\": [",
		       r->sing_curves, interior, r->sing_curves - interior, edges);
		for (size_t i = 0; i < r->sing_curves; i++) {
			const struct hex_sing_curve *c = &r->sing.curves[r->sing_order[i]];
			printf("%s{\"boundary\": %s, \"valence\": %d, \"hexes\": %d, \"length\": %d, \"in_set\": %d}", i ? ", " : "",
			       c->boundary ? "true" : "false", (int)c->faces, (int)c->hexes, (int)c->nedges,
			       (int)r->sing_in[r->sing_order[i]]);
		}
		printf("]}");
	}
	fputs("}\n", stdout);
}

/* Rows from the thesis range (lo..hi) widened to every non-empty bin. */
static void valence_table(const char *title, const size_t *actual, const size_t *pred, int show_pred,
                          int lo, int hi)
{
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		if (actual[k] || (show_pred && pred[k])) {
			lo = k < lo ? k : lo;
			hi = k > hi ? k : hi;
		}
	printf("\n%-28s %12s %12s\n", title, "Predicted", "Actual");
	for (int k = lo; k <= hi; k++) {
		char label[16];
		snprintf(label, sizeof label, k == HEX_VALENCE_MAX - 1 ? "%d+" : "%d", k);
		if (show_pred)
			printf("%-28s %12zu %12zu\n", label, pred[k], actual[k]);
		else
			printf("%-28s %12s %12zu\n", label, "-", actual[k]);
	}
}

static void write_report(const struct results *r, const char *set, unsigned flags)
{
	const struct hex_quality_report *q = &r->q;
	printf("%-32s %s%s%s\n", "mesh", r->name, set ? ", set " : "", set ? set : "");
	printf("%-32s %s\n", "metrics", (flags & HEX_QUALITY_VERDICT) ? "verdict (VTK 9.1)" : "default");
	printf("%-32s %zu\n%-32s %zu\n", "nodes", r->nodes, "hexes", q->hexes);
	printf("%-32s %zu\n%-32s %zu\n", "inverted", q->inverted, "degenerate", q->degenerate);
	if (r->val.nonmanifold)
		printf("%-32s %zu\n", "non-manifold edges", r->val.nonmanifold);
	const struct hex_quality_stat *sj = &q->stat[HEX_M_SCALED_JACOBIAN];
	if (sj->count)
		printf("%-32s %.4f\n%-32s %.4f\n", "Min. scaled Jacobian", sj->min, "Ave. scaled Jacobian", sj->mean);
	else
		printf("%-32s -\n%-32s -\n", "Min. scaled Jacobian", "Ave. scaled Jacobian");
	if (r->have_coarsening) {
		if (r->have_region)
			printf("%-32s %.2f%%\n", "Actual coarsening (region)", 100 * r->region_coarsening);
		printf("%-32s %.2f%%\n", "Net coarsening", 100 * r->net_coarsening);
		if (r->have_region)
			printf("%-32s %.4f\n", "Ave. scaled Jacobian in region", r->region_mean_sj);
	}
	if (r->have_pred)
		printf("%-32s %zu of %zu edges\n", "Prediction mismatches", r->mismatches, r->pred_edges);
	if (r->have_sing) {
		size_t interior = 0;
		for (size_t i = 0; i < r->sing_curves; i++)
			interior += !r->sing.curves[r->sing_order[i]].boundary;
		printf("%-32s %zu (interior %zu, boundary %zu)\n", "Singular curves in set", r->sing_curves, interior,
		       r->sing_curves - interior);
		/* One line per kind: the curves' lengths (edges, in the set / whole curve) and counts. */
		for (size_t i = 0; i < r->sing_curves;) {
			const struct hex_sing_curve *c = &r->sing.curves[r->sing_order[i]];
			size_t j = i;
			while (j < r->sing_curves && r->sing.curves[r->sing_order[j]].boundary == c->boundary &&
			       r->sing.curves[r->sing_order[j]].faces == c->faces && r->sing.curves[r->sing_order[j]].hexes == c->hexes)
				j++;
			size_t in = 0;
			for (size_t k = i; k < j; k++)
				in += (size_t)r->sing_in[r->sing_order[k]];
			printf("  %s valence %d (%d hexes): %zu curves, %zu edges in set, length", c->boundary ? "boundary" : "interior",
			       (int)c->faces, (int)c->hexes, j - i, in);
			for (size_t k = i; k < j;) {
				size_t l = k;
				while (l < j && r->sing.curves[r->sing_order[l]].nedges == r->sing.curves[r->sing_order[k]].nedges)
					l++;
				printf(" %d:%zu", (int)r->sing.curves[r->sing_order[k]].nedges, l - k);
				k = l;
			}
			putchar('\n');
			i = j;
		}
	}
	printf("\n%-16s %14s %14s %14s\n", "metric", "min", "mean", "max");
	for (int i = 0; i < HEX_NMETRICS; i++) {
		const struct hex_quality_stat *s = &q->stat[i];
		if (s->count)
			printf("%-16s %14.6g %14.6g %14.6g", hex_metric_names[i], s->min, s->mean, s->max);
		else
			printf("%-16s %14s %14s %14s", hex_metric_names[i], "-", "-", "-");
		if (i == HEX_M_CONDITION && s->count < q->hexes)
			printf("  (%zu infinite, left out)", q->hexes - s->count);
		putchar('\n');
	}
	int show = r->have_pred_hist && !set;
	valence_table("Volume edge valence", r->val.interior, r->pred_int, show, 3, 7);
	valence_table("Surface/Curve edge valence", r->val.boundary, r->pred_bnd, show, 2, 4);
}

static void write_histogram(const struct results *r)
{
	const struct hex_quality_report *q = &r->q;
	size_t top = 1;
	for (int b = 0; b < HEX_SJ_BINS; b++)
		top = q->sj_hist[b] > top ? q->sj_hist[b] : top;
	printf("scaled Jacobian of %zu hexes (%s), bins of 0.1\n", q->hexes, r->name);
	for (int b = 0; b < HEX_SJ_BINS; b++) {
		double lo = -1 + 0.1 * b;
		printf("[%4.1f, %4.1f%c %10zu ", lo, lo + 0.1, b == HEX_SJ_BINS - 1 ? ']' : ')', q->sj_hist[b]);
		size_t w = (q->sj_hist[b] * 50 + top - 1) / top;
		for (size_t i = 0; i < w; i++)
			putchar('#');
		putchar('\n');
	}
	printf("%-12s %10zu\n", "degenerate", q->degenerate);
	if (q->sj_outside)
		printf("%-12s %10zu\n", "outside", q->sj_outside);
}

static void write_per_hex(const struct hex_mesh *m, const uint8_t *mask, unsigned flags)
{
	fputs("id", stdout);
	for (int i = 0; i < HEX_NMETRICS; i++)
		printf("\t%s", hex_metric_names[i]);
	putchar('\n');
	double p[24];
	for (size_t h = 0; h < m->nhexes; h++) {
		if (mask && !mask[h])
			continue;
		struct hex_metrics x;
		hex_corners(m, (int32_t)h, p);
		hex_metrics_compute(p, flags, &x);
		printf("%zu", h + 1);
		for (int i = 0; i < HEX_NMETRICS; i++)
			printf("\t%.17g", hex_metric_value(&x, i));
		putchar('\n');
	}
}

/* ---------------------------------------------------------------- check mode */

static void append(char *msg, size_t cap, const char *fmt, size_t n, const char *what, const char *ids)
{
	size_t len = strlen(msg);
	if (len + 8 < cap) {
		snprintf(msg + len, cap - len, "%s", len ? "; " : "");
		len = strlen(msg);
		snprintf(msg + len, cap - len, fmt, n, what, ids);
	}
}

/* Exit 0 valid, 1 invalid (one stderr line naming the elements), 2 error.  The checks are
 * hex_mesh_check's, the same as every tool's validity gates, plus the predictions. */
/* --since INPUT: the offences of the mesh a result was made from (its kinds and places), which
 * the result may keep (hex_mesh_check_split's base): exit 2 when INPUT cannot be read. */
static void since_base(const char *path, struct hex_check_base *b)
{
	struct hex_err err = {0};
	FILE *f = open_input(path, EXIT_USAGE);
	struct hex_mesh *m = hex_read(f, path, &err);
	if (f != stdin)
		fclose(f);
	if (!m)
		die(EXIT_USAGE, "%s", err.msg);
	struct hex_gate_check c;
	if (hex_mesh_check_basic(m, path, &err) || hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, NULL, &c, NULL, b, &err))
		die(EXIT_USAGE, "%s", err.msg);
	hex_mesh_free(m);
}

static int run_check(struct hex_mesh *m, const struct hex_adj *a, const struct results *r, const char *since)
{
	struct hex_err err = {0};
	struct hex_gate_check c;
	struct hex_check_base base = {0};
	if (since)
		since_base(since, &base);
	struct hex_check_policy pol = {NULL, 0, &base, 0};
	if (hex_mesh_check_split(m, a, HEX_CHECK_ALL, &pol, &c, NULL, NULL, &err))
		die(EXIT_USAGE, "%s: %s", r->name, err.msg);
	hex_check_base_free(&base);
	char msg[1024] = "";
	hex_check_describe(&c, msg, sizeof msg);
	if (r->mismatches)
		append(msg, sizeof msg, "%zu %s: %s", r->mismatches, "prediction mismatches at edges",
		       r->mismatch_list);
	if (!msg[0])
		return EXIT_OK;
	fprintf(stderr, "%s: %s: invalid: %s%s\n", progname, r->name, since ? "new since the input: " : "", msg);
	return EXIT_FAIL;
}

/* ---------------------------------------------------------------- main */

int main(int argc, char **argv)
{
	tool_init("hexquality");
	struct {
		int out;         /* --json, --per-hex, --histogram, --check; default the report */
		const char *set; /* --set NAME: only the hexes of hex set NAME; default all */
		unsigned flags;  /* --verdict: HEX_QUALITY_VERDICT; default the scale-invariant metrics */
		const char *in;  /* FILE operand; default stdin */
		const char *since; /* --since INPUT: with --check, only offences INPUT does not have */
	} o = {OUT_REPORT, NULL, 0, NULL, NULL};
	struct optstate st = {argc, argv, 0, NULL};
	int nout = 0;
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'j': o.out = OUT_JSON, nout++; break;
		case 'p': o.out = OUT_PER_HEX, nout++; break;
		case 'H': o.out = OUT_HISTOGRAM, nout++; break;
		case 'c': o.out = OUT_CHECK, nout++; break;
		case 's': o.set = st.arg; break;
		case 'S': o.since = st.arg; break;
		case 'v': o.flags |= HEX_QUALITY_VERDICT; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexquality %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (nout > 1)
		die(EXIT_USAGE, "choose one of --json, --per-hex, --histogram and --check");
	if (o.out == OUT_CHECK && (o.set || o.flags))
		die(EXIT_USAGE, "--check checks the whole mesh: it takes neither --set nor --verdict");
	if (o.since && o.out != OUT_CHECK)
		die(EXIT_USAGE, "--since goes with --check");
	if (st.ind < argc)
		o.in = argv[st.ind++];
	if (st.ind < argc)
		die(EXIT_USAGE, "unexpected operand '%s' (one input at most)", argv[st.ind]);

	/* In check mode every error exits 2, so read without read_input's exit 1. */
	int code = o.out == OUT_CHECK ? EXIT_USAGE : EXIT_FAIL;
	struct results r;
	memset(&r, 0, sizeof r);
	r.name = input_name(o.in);
	struct hex_err err = {0};
	FILE *f = open_input(o.in, code);
	struct hex_mesh *m = hex_read(f, r.name, &err);
	if (f != stdin)
		fclose(f);
	if (!m)
		die(code, "%s", err.msg);
	drop_unused_sections(m);
	if (hex_mesh_check_basic(m, r.name, &err)) {
		if (o.out == OUT_CHECK)
			die(EXIT_FAIL, "%s: invalid: %s", r.name, err.msg + strlen(r.name) + 2);
		die_err(&err);
	}
	uint8_t *mask = NULL;
	if (o.set && !(mask = hex_mesh_set_mask(m, o.set, &err)))
		die(EXIT_FAIL, "%s: %s", r.name, err.msg);
	if (o.out == OUT_PER_HEX) {
		write_per_hex(m, mask, o.flags);
		finish_stdout();
		free(mask);
		hex_mesh_free(m);
		return EXIT_OK;
	}
	/* The node-to-hex adjacency only for what needs it (the valence count alone makes its own
	 * lighter lists). */
	struct hex_adj a = {0};
	int need_adj = o.out == OUT_CHECK || (mask && (o.out == OUT_JSON || o.out == OUT_REPORT));
	if (need_adj && hex_adj_build(&a, m, &err))
		die(code, "%s: %s", r.name, err.msg);
	gather_predictions(m, need_adj ? &a : NULL, &r, code);
	if (o.out == OUT_CHECK) {
		int rc = run_check(m, &a, &r, o.since);
		hex_adj_free(&a);
		hex_mesh_free(m);
		return rc;
	}
	if (hex_quality_and_valences(m, o.flags, mask, need_adj ? &a : NULL, &r.q, &r.val, &err))
		die(EXIT_FAIL, "%s: %s", r.name, err.msg);
	if (mask && (o.out == OUT_JSON || o.out == OUT_REPORT))
		gather_singular(m, &a, mask, &r);
	if (need_adj)
		hex_adj_free(&a);
	gather_coarsening(m, o.flags, &r);
	r.nodes = count_nodes(m, mask);
	if (o.out == OUT_JSON)
		write_json(&r, o.set);
	else if (o.out == OUT_HISTOGRAM)
		write_histogram(&r);
	else
		write_report(&r, o.set, o.flags);
	finish_stdout();
	free_singular(&r);
	free(mask);
	hex_mesh_free(m);
	return EXIT_OK;
}
