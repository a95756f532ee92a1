/* hexpillow - pillow a set of hexes: insert a layer of hexes around it. */
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common.h"

static void usage(FILE *f)
{
	fprintf(f, "usage: hexpillow (--box X0,Y0,Z0,X1,Y1,Z1 | --sphere CX,CY,CZ,R | --set NAME | --ids FILE |\n"
	           "                 --field NAME --min A --max B) [--along-boundary]\n"
	           "                 [--exact | --fill] [--size F] [--offset F] [--region-name NAME] [--pillow-name NAME]\n"
	           "                 [--untangle | --no-check] [-a | -b] [-o FILE] [FILE]\n");
}

enum { SEL_NONE, SEL_BOX, SEL_SPHERE, SEL_SET, SEL_IDS, SEL_FIELD };

static const struct opt opts[] = {
	{"box", 0, 1, 'x'},         {"sphere", 0, 1, 's'},      {"set", 0, 1, 'S'},
	{"ids", 0, 1, 'i'},         {"field", 0, 1, 'f'},       {"min", 0, 1, 'm'},
	{"max", 0, 1, 'M'},         {"along-boundary", 0, 0, 'A'}, {"fill", 0, 0, 'F'}, {"exact", 0, 0, 'E'},
	{"offset", 0, 1, 'O'},      {"region-name", 0, 1, 'r'}, {"pillow-name", 0, 1, 'p'},
	{"text", 'a', 0, 'a'},      {"binary", 'b', 0, 'b'},    {"output", 'o', 1, 'o'},
	{"help", 'h', 0, 'h'},      {"version", 0, 0, 'V'},     {"no-check", 0, 0, 'C'},
	{"untangle", 0, 0, 'U'},    {"size", 0, 1, 'z'},        {NULL, 0, 0, 0}};

static void centroid(const struct hex_mesh *m, size_t h, double c[3])
{
	c[0] = c[1] = c[2] = 0;
	for (int k = 0; k < 8; k++)
		for (int x = 0; x < 3; x++)
			c[x] += m->xyz[3 * (size_t)m->hex[8 * h + k] + x] / 8;
}

/* One 1-based hex id a line (blank lines and '#' comments allowed). */
static void read_ids(const char *path, const struct hex_mesh *m, uint8_t *mask)
{
	FILE *f = fopen(path, "r");
	if (!f)
		die(EXIT_FAIL, "%s: %s", path, strerror(errno));
	char line[256];
	for (long ln = 1; fgets(line, sizeof line, f); ln++) {
		char *p = line, *end;
		if (!strchr(line, '\n') && !feof(f))
			die(EXIT_FAIL, "%s:%ld: line too long (want one 1-based hex id a line)", path, ln);
		while (*p == ' ' || *p == '\t')
			p++;
		if (*p == '#' || *p == '\n' || *p == '\r' || *p == 0)
			continue;
		errno = 0;
		long v = strtol(p, &end, 10);
		while (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n')
			end++;
		if (end == p || *end || errno)
			die(EXIT_FAIL, "%s:%ld: bad hex id '%.*s' (want one 1-based id a line)", path, ln,
			    (int)strcspn(p, "\r\n"), p);
		if (v < 1 || (size_t)v > m->nhexes)
			die(EXIT_FAIL, "%s:%ld: hex id %ld out of range (the mesh has %zu hexes)", path, ln, v, m->nhexes);
		mask[v - 1] = 1;
	}
	if (ferror(f))
		die(EXIT_FAIL, "%s: read error", path);
	fclose(f);
}

/* The library's hint in this tool's options; nothing for an option already given (the region
 * is adjusted unless --exact, so filling is never worth suggesting). */
static const char *hint(const struct hex_err *err, const struct hex_pillow_opts *po)
{
	if (err->hint == HEX_HINT_ALONG_BOUNDARY && !po->along_boundary)
		return "; use --along-boundary";
	return "";
}

/* A ball's or box's staircase fixes the collapse direction of every pillow column beside
 * it: shape the selection along the mesh's layers first (hex_region_shape) and say so.  The
 * key is the centroid's distance from the centre in units of the radius (the box's
 * half-extents, the largest of the three), so the nearest hexes seed the shaped set. */
/* The node-to-hex adjacency of the input, built once for the shaping and the input gate
 * (file scope: still reachable when a gate dies). */
static struct hex_adj shared_adj;

static void shape_selection(const struct hex_mesh *m, const char *inname, const double *g0, int box, int grow_only,
                            double size, uint8_t *mask, struct hex_region_shaping *res)
{
	double *key = calloc(m->nhexes + 1, sizeof *key);
	uint8_t *given = size > 1 ? malloc(m->nhexes + 1) : NULL;
	if (!key || (size > 1 && !given))
		die(EXIT_FAIL, "out of memory");
	/* --size F above 1: the seeds (the hexes nearest the centre) come from the selection
	 * grown to 1.2 F times its volume, and the shaped set is F times the given selection's
	 * size; the shaping is reported against the selection as given. */
	double g[6];
	size_t n0 = 0, n1 = 0;
	memcpy(g, g0, (box ? 6 : 4) * sizeof *g);
	if (given) {
		double f = cbrt(1.2 * size);
		memcpy(given, mask, m->nhexes);
		for (int d = 0; box && d < 3; d++) {
			double mid = (g0[d] + g0[d + 3]) / 2, half = (g0[d + 3] - g0[d]) / 2;
			g[d] = mid - f * half, g[d + 3] = mid + f * half;
		}
		if (!box)
			g[3] = f * g0[3];
		for (size_t h = 0; h < m->nhexes; h++) {
			double c[3];
			int in = 1;
			centroid(m, h, c);
			double d2 = 0;
			for (int d = 0; d < 3; d++) {
				in &= !box || (c[d] >= g[d] && c[d] <= g[d + 3]);
				d2 += (c[d] - g[d]) * (c[d] - g[d]);
			}
			mask[h] = box ? (uint8_t)in : d2 <= g[3] * g[3];
			n0 += given[h] != 0, n1 += mask[h] != 0;
		}
		size = n1 ? size * (double)n0 / (double)n1 : 1;
	}
	for (size_t h = 0; h < m->nhexes; h++) {
		double c[3], k = 0;
		if (!mask[h]) { /* the key matters only inside the selection */
			key[h] = 2;
			continue;
		}
		centroid(m, h, c);
		for (int d = 0; d < 3; d++) {
			if (box) {
				double half = (g[d + 3] - g[d]) / 2, x = c[d] - (g[d] + g[d + 3]) / 2;
				double t = half > 0 ? (x < 0 ? -x : x) / half : (x == 0 ? 0 : 2);
				k = t > k ? t : k;
			} else
				k += (c[d] - g[d]) * (c[d] - g[d]) / (g[3] * g[3]);
		}
		key[h] = k <= 1 ? k : 1; /* exactly the selection has key <= 1 */
	}
	struct hex_err err = {0};
	if (hex_region_shape_adj(m, shared_adj.off ? &shared_adj : NULL, key, mask, grow_only, size, res, &err))
		die(EXIT_FAIL, "%s: %s", inname, err.msg);
	if (given) {
		res->given = n0, res->added = res->dropped = 0;
		for (size_t h = 0; h < m->nhexes; h++)
			res->added += mask[h] && !given[h], res->dropped += !mask[h] && given[h];
		if (!res->seeds) /* the grown selection kept as it is: still not the given one */
			res->seeds = 1;
	}
	free(key), free(given);
}

/* The shaping's note, once the input gates passed (a refusal is one line). */
static void shape_note(const char *inname, const struct hex_region_shaping *res)
{
	if (res->added || res->dropped)
		fprintf(stderr,
		        "hexpillow: %s: shaped the region along the mesh's layers (no concave edge): %zu -> %zu hexes "
		        "(+%zu, -%zu)\n",
		        inname, res->given, res->shaped, res->added, res->dropped);
}

/* Inverted or degenerate hexes where the pillow goes (the shrink set and a ring around it, the
 * input gate's reach) make the pillow undefined; the repair is the one the gate would ask for,
 * hexsmooth --untangle, and the pillow is smoothed afterwards anyway: do it there first and
 * say so, naming the hexes.  What stays folded the gate then refuses, naming it. */
static void untangle_reach(struct hex_mesh *m, const char *inname, const uint8_t *mask)
{
	struct hex_err err = {0};
	struct hex_untangle_report r;
	if (hex_untangle_near(m, mask, 1, 0, &r, &err))
		die(EXIT_FAIL, "%s: %s", inname, err.msg);
	if (!r.found)
		return;
	/* Boundary nodes move along the classified boundary.  The classification note only once
	 * the pillow goes on: a refusal (what stays folded, the input gate's) is one line. */
	int classified = classify_quiet(m, inname);
	if (hex_untangle_near(m, mask, 1, 1, &r, &err))
		die(EXIT_FAIL, "%s: %s", inname, err.msg);
	if (r.left)
		return;
	if (classified)
		classify_note(m, inname);
	char ids[128];
	int len = 0;
	for (size_t i = 0; i < r.found && i < HEX_CHECK_IDS; i++)
		len += snprintf(ids + len, sizeof ids - (size_t)len, " %ld", (long)r.first[i] + 1);
	fprintf(stderr,
	        "hexpillow: %s: untangled %zu inverted or degenerate %s in reach of the region first "
	        "(as hexsmooth --untangle does, %d ring%s):%s%s; minimum scaled Jacobian there now %.3f\n",
	        inname, r.found, r.found > 1 ? "hexes" : "hex", r.layers, r.layers > 1 ? "s" : "", ids,
	        r.found > HEX_CHECK_IDS ? " ..." : "", r.min_after);
}

int main(int argc, char **argv)
{
	tool_init("hexpillow");
	struct {
		int sel;               /* exactly one of --box --sphere --set --ids --field */
		double box[6];         /* --box X0,Y0,Z0,X1,Y1,Z1: hexes whose centroid lies inside */
		double sphere[4];      /* --sphere CX,CY,CZ,R: hexes whose centroid lies inside */
		const char *name;      /* --set NAME / --field NAME (a one-component hex field) */
		const char *ids;       /* --ids FILE */
		double lo, hi;         /* --min A --max B: field values in [A, B]; needed with --field */
		int have_lo, have_hi;
		int fill;              /* --fill: adjust the region only by adding hexes */
		int exact;             /* --exact: pillow the region as selected or refuse */
		double size;           /* --size F: shape a set of about F times the selection's hexes */
		struct hex_pillow_opts po; /* --along-boundary, --offset F (0.3), --region-name, --pillow-name */
		int nocheck;           /* --no-check: skip the validity gates on input and output */
		int untangle;          /* --untangle: untangle folded hexes in reach first (untangle_reach) */
		int variant;           /* -a / -b, default the input's variant */
		const char *out;       /* -o FILE, default stdout */
	} o;
	memset(&o, 0, sizeof o);
	hex_pillow_defaults(&o.po);
	o.variant = -1;
	o.size = 1;
	struct optstate st = {argc, argv, 0, NULL};
	int nsel = 0;
	for (int c; (c = opt_next(&st, opts));) {
		switch (c) {
		case 'x': parse_doubles(st.arg, o.box, 6, "box"); o.sel = SEL_BOX, nsel++; break;
		case 's': parse_doubles(st.arg, o.sphere, 4, "sphere"); o.sel = SEL_SPHERE, nsel++; break;
		case 'S': o.name = st.arg, o.sel = SEL_SET, nsel++; break;
		case 'i': o.ids = st.arg, o.sel = SEL_IDS, nsel++; break;
		case 'f': o.name = st.arg, o.sel = SEL_FIELD, nsel++; break;
		case 'm': o.lo = parse_double(st.arg, "min"), o.have_lo = 1; break;
		case 'M': o.hi = parse_double(st.arg, "max"), o.have_hi = 1; break;
		case 'A': o.po.along_boundary = 1; break;
		case 'F': o.fill = 1; break;
		case 'E': o.exact = 1; break;
		case 'z': o.size = parse_double(st.arg, "size"); break;
		case 'C': o.nocheck = 1; break;
		case 'U': o.untangle = 1; break;
		case 'O': o.po.offset = parse_double(st.arg, "offset"); break;
		case 'r': o.po.region_name = st.arg; break;
		case 'p': o.po.pillow_name = st.arg; break;
		case 'a': o.variant = HEX_TEXT_VARIANT; break;
		case 'b': o.variant = HEX_BINARY_VARIANT; break;
		case 'o': o.out = st.arg; break;
		case 'h': usage(stdout); return EXIT_OK;
		case 'V': printf("hexpillow %s\n", hex_version()); return EXIT_OK;
		}
	}
	if (o.fill && o.exact)
		die(EXIT_USAGE, "--exact and --fill exclude each other");
	if (!(o.size >= 0.5 && o.size <= 2))
		die(EXIT_USAGE, "bad size %g (want 0.5 <= F <= 2)", o.size);
	if (o.size != 1 && (o.exact || o.fill || (o.sel != SEL_BOX && o.sel != SEL_SPHERE)))
		die(EXIT_USAGE, "--size goes with a --box or --sphere selection that is shaped (not --exact or --fill)");
	if (o.untangle && o.nocheck)
		die(EXIT_USAGE, "--untangle and --no-check exclude each other");
	if (nsel != 1)
		die(EXIT_USAGE, nsel ? "give exactly one of --box, --sphere, --set, --ids, --field"
		                     : "no selection: give one of --box, --sphere, --set, --ids, --field");
	if ((o.have_lo || o.have_hi) && o.sel != SEL_FIELD)
		die(EXIT_USAGE, "--min and --max go with --field");
	if (o.sel == SEL_FIELD && !(o.have_lo && o.have_hi))
		die(EXIT_USAGE, "--field needs --min A and --max B");
	if (o.sel == SEL_FIELD && o.lo > o.hi)
		die(EXIT_USAGE, "bad range: --min %g is above --max %g", o.lo, o.hi);
	if (o.sel == SEL_BOX && (o.box[0] > o.box[3] || o.box[1] > o.box[4] || o.box[2] > o.box[5]))
		die(EXIT_USAGE, "bad box: want X0 <= X1, Y0 <= Y1, Z0 <= Z1");
	if (o.sel == SEL_SPHERE && !(o.sphere[3] > 0))
		die(EXIT_USAGE, "bad sphere: the radius must be positive");
	if (!(o.po.offset > 0 && o.po.offset < 1))
		die(EXIT_USAGE, "bad offset %g (want 0 < F < 1)", o.po.offset);
	if (!*o.po.region_name || !*o.po.pillow_name || strcmp(o.po.region_name, o.po.pillow_name) == 0)
		die(EXIT_USAGE, "the region and pillow set names must be non-empty and different");
	if (st.ind < argc - 1)
		die(EXIT_USAGE, "unexpected operand '%s'", argv[st.ind + 1]);
	const char *in = st.ind < argc ? argv[st.ind] : NULL;
	const char *inname = input_name(in);

	int vouched; /* a matching stamp: the input gate will check nothing */
	struct hex_mesh *m = read_input_stamped(in, EXIT_FAIL, &vouched);
	struct hex_err err = {0};
	uint8_t *mask = calloc(m->nhexes + 1, 1);
	if (!mask)
		die(EXIT_FAIL, "out of memory");
	if (o.sel == SEL_SET) {
		free(mask);
		if (!(mask = hex_mesh_set_mask(m, o.name, &err)))
			die(EXIT_FAIL, "%s: %s", inname, err.msg);
	} else if (o.sel == SEL_IDS) {
		read_ids(o.ids, m, mask);
	} else if (o.sel == SEL_FIELD) {
		const struct hex_section *s = NULL;
		for (size_t i = 0; i < m->nsections; i++)
			if (strcmp(m->sections[i].keyword, HEX_SEC_FIELD) == 0 && strcmp(m->sections[i].name, o.name) == 0 &&
			    m->sections[i].attach == HEX_ATTACH_HEX)
				s = &m->sections[i];
		if (!s)
			die(EXIT_FAIL, "%s: no hex field named '%s'", inname, o.name);
		if (s->type != HEX_F64 || s->ncomp != 1 || s->count != m->nhexes)
			die(EXIT_FAIL, "%s: field %s is not a one-component f64 hex field", inname, o.name);
		for (size_t h = 0; h < m->nhexes; h++)
			mask[h] = s->f64[h] >= o.lo && s->f64[h] <= o.hi;
	} else {
		for (size_t h = 0; h < m->nhexes; h++) {
			double c[3];
			centroid(m, h, c);
			if (o.sel == SEL_BOX)
				mask[h] = c[0] >= o.box[0] && c[0] <= o.box[3] && c[1] >= o.box[1] && c[1] <= o.box[4] &&
				          c[2] >= o.box[2] && c[2] <= o.box[5];
			else {
				double d[3] = {c[0] - o.sphere[0], c[1] - o.sphere[1], c[2] - o.sphere[2]};
				mask[h] = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= o.sphere[3] * o.sphere[3];
			}
		}
	}
	size_t nsel_hex = 0;
	for (size_t h = 0; h < m->nhexes; h++)
		nsel_hex += mask[h] != 0;
	if (nsel_hex == 0)
		die(EXIT_FAIL, "%s: the selection is empty (no hex matched)", inname);
	struct hex_region_shaping shaping = {0};
	int shape = (o.sel == SEL_BOX || o.sel == SEL_SPHERE) && !o.exact;
	uint8_t *given = NULL;
	if (shape) {
		if (!(given = malloc(m->nhexes + 1)))
			die(EXIT_FAIL, "out of memory");
		/* Kept for the input gate unless the untangling (which moves nodes and allocates
		 * its own) runs between them; a vouched input needs none there, and the shaping
		 * alone builds the lists around the selection only. */
		if (!o.nocheck && !o.untangle && !vouched && hex_adj_build(&shared_adj, m, &err))
			die(EXIT_FAIL, "%s: %s", inname, err.msg);
		memcpy(given, mask, m->nhexes);
		shape_selection(m, inname, o.sel == SEL_BOX ? o.box : o.sphere, o.sel == SEL_BOX, o.fill, o.size, mask,
		                &shaping);
	}
	if (o.untangle)
		untangle_reach(m, inname, mask);
	/* The input gate once the shrink set is known: defects beyond it and the adjustment's
	 * ring are the input's own and pass; doublets and non-manifold edges are the pillow's to
	 * separate (it adjusts the set around them); the output gate refuses any it keeps. */
	if (!o.nocheck)
		gate_input_near_adj(m, inname, HEX_CHECK_ALL, EXIT_FAIL, mask, 1,
		                    1u << HEX_CK_FACE_DOUBLET | 1u << HEX_CK_EDGE_DOUBLET | 1u << HEX_CK_NONMANIFOLD,
		                    shared_adj.off ? &shared_adj : NULL);
	hex_adj_free(&shared_adj); /* the retries below shape with their own */
	/* Twins move along the boundary's curves and surfaces: the classification says which. */
	classify_missing(m, inname);
	if (!o.exact) {
		struct hex_pillow_adjustment adj;
		int rc = hex_pillow_adjust(m, mask, &o.po, o.fill, &adj, &err);
		/* A shaped set the adjustment cannot pillow (it reaches a boundary vertex or fold no
		 * change within one ring removes): a smaller shaped set, then the first refusal. */
		struct hex_err first = err;
		for (double size = 0.8 * o.size; rc == HEX_EREFUSED && shape && !o.fill && shaping.seeds && size > 0.5 * o.size;
		     size *= 0.8) {
			memcpy(mask, given, m->nhexes);
			shape_selection(m, inname, o.sel == SEL_BOX ? o.box : o.sphere, o.sel == SEL_BOX, 0, size, mask, &shaping);
			rc = hex_pillow_adjust(m, mask, &o.po, o.fill, &adj, &err);
		}
		if (rc) {
			err = err.status == HEX_EREFUSED ? first : err;
			free(given), free(mask); /* nothing left that points at them: a leak to LeakSanitizer */
			die(err.status == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s%s", inname, err.msg, hint(&err, &o.po));
		}
		shape_note(inname, &shaping);
		char line[512];
		int len = 0;
		for (int r = 0; r < HEX_PILLOW_NREASONS; r++) {
			if (adj.added[r])
				len += snprintf(line + len, sizeof line - (size_t)len, "%s+%zu hexes (%s)", len ? ", " : "",
				                adj.added[r], hex_pillow_reason_names[r]);
			if (adj.dropped[r])
				len += snprintf(line + len, sizeof line - (size_t)len, "%s-%zu hexes (%s)", len ? ", " : "",
				                adj.dropped[r], hex_pillow_reason_names[r]);
		}
		if (len)
			fprintf(stderr, "hexpillow: %s: adjusted the region: %s\n", inname, line);
		if (adj.valence_left)
			fprintf(stderr,
			        "hexpillow: %s: the pillow changes the interior edges of valence outside 3..5 by %+ld, "
			        "at %zu places no change within one ring of the region removes: %s\n",
			        inname, adj.valence_net, adj.valence_left, adj.valence_msg);
	}
	free(given);
	size_t nn0 = m->nnodes, nh0 = m->nhexes;
	if (hex_pillow(m, mask, &o.po, &err))
		die(err.status == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s%s%s", inname, err.msg, hint(&err, &o.po),
		    o.exact && err.status == HEX_EREFUSED ? " (without --exact hexpillow adjusts the region)" : "");
	free(mask);
	if (!o.nocheck) {
		/* The pillow moves no node: it adds the twins (ids from nn0) and the layer's hexes
		 * (from nh0), each made of interface nodes and their twins, and gives the shrink
		 * set's hexes the twins in place of their interface nodes.  Every hex it changed or
		 * made has a node of the new layer, and every node whose hexes changed is one: those
		 * are the touched nodes (the local output check of a vouched input). */
		int32_t *touched = NULL;
		size_t nt = 0;
		uint8_t *seen = calloc(m->nnodes + 1, 1);
		if (seen && (touched = malloc((8 * (m->nhexes - nh0) + (m->nnodes - nn0) + 1) * sizeof *touched))) {
			for (size_t i = nn0; i < m->nnodes; i++)
				seen[i] = 1, touched[nt++] = (int32_t)i;
			for (size_t i = 8 * nh0; i < 8 * m->nhexes; i++)
				if (!seen[m->hex[i]])
					seen[m->hex[i]] = 1, touched[nt++] = m->hex[i];
		}
		free(seen);
		gate_output_local(m, inname, HEX_CHECK_ALL, touched, nt); /* NULL: the whole check */
		free(touched);
	}
	if (hex_mesh_add_history(m, "hexpillow", argc, argv))
		die(EXIT_FAIL, "out of memory");
	write_output(m, output_variant(o.variant, m), o.out);
	hex_mesh_free(m);
	return EXIT_OK;
}
