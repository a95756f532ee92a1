/* Front-end helpers shared by the hexkit commands. */
#include <errno.h>
#include <limits.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common.h"

const char *progname = "hexkit";
static int dying; /* die() has reported; the exit-time stdout check stays quiet */

/* At exit, stdout must have reached its destination: a report or --help written to a full
 * disk or a closed pipe fails the tool (exit status 1, one line) instead of exiting 0. */
static void check_stdout_at_exit(void)
{
	if ((fflush(stdout) != 0 || ferror(stdout)) && !dying) {
		fprintf(stderr, "%s: <stdout>: write error: %s\n", progname, strerror(errno ? errno : EIO));
		_exit(EXIT_FAIL);
	}
}

void tool_init(const char *name)
{
	progname = name;
	atexit(check_stdout_at_exit);
}

static void vmsg(const char *fmt, va_list ap)
{
	fprintf(stderr, "%s: ", progname);
	vfprintf(stderr, fmt, ap);
	fputc('\n', stderr);
}

void die(int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vmsg(fmt, ap);
	va_end(ap);
	dying = 1;
	exit(code);
}

void warn_msg(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	vmsg(fmt, ap);
	va_end(ap);
}

void die_err(const struct hex_err *err)
{
	die(err->status == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s", err->msg[0] ? err->msg : "failed");
}

static const struct opt *find_short(const struct opt *opts, char c)
{
	for (const struct opt *p = opts; p->key; p++)
		if (p->short_name && p->short_name == c)
			return p;
	return NULL;
}

static const struct opt *find_long(const struct opt *opts, const char *name, size_t len)
{
	for (const struct opt *p = opts; p->key; p++)
		if (p->name && strlen(p->name) == len && strncmp(p->name, name, len) == 0)
			return p;
	return NULL;
}

static int is_option(const char *a) { return a[0] == '-' && a[1] != 0; }

/* How many argv words the option word a takes with its argument: 2 when the argument is the
 * next word (--name ARG, -xo ARG), else 1 (unknown options too: parsing them dies). */
static int option_words(const struct opt *opts, const char *a)
{
	if (a[1] == '-') {
		const char *eq = strchr(a + 2, '=');
		const struct opt *o = find_long(opts, a + 2, eq ? (size_t)(eq - a - 2) : strlen(a + 2));
		return o && o->has_arg && !eq ? 2 : 1;
	}
	for (const char *c = a + 1; *c; c++) {
		const struct opt *o = find_short(opts, *c);
		if (!o)
			return 1;
		if (o->has_arg)
			return c[1] ? 1 : 2;
	}
	return 1;
}

/* The rest of the bundle of short options being parsed (-abc), or NULL.  A tool parses one
 * command line, so this lives here rather than in every caller's struct optstate. */
static const char *bundle;

int opt_next(struct optstate *st, const struct opt *opts)
{
	if (st->ind == 0)
		st->ind = 1;
	st->arg = NULL;
	/* Inside a bundle of short options (-ab): the next letter. */
	if (bundle && *bundle) {
		const char *c = bundle;
		const struct opt *o = find_short(opts, *c);
		if (!o)
			die(EXIT_USAGE, "unknown option '-%c' (see %s --help)", *c, progname);
		bundle = c + 1;
		if (o->has_arg) {
			if (*bundle)
				st->arg = bundle;
			else if (st->ind < st->argc)
				st->arg = st->argv[st->ind++];
			else
				die(EXIT_USAGE, "option '-%c' needs an argument", *c);
			bundle = NULL;
		}
		return o->key;
	}
	bundle = NULL;
	if (st->ind >= st->argc)
		return 0;
	/* Options may follow operands: move the next option (and its argument) in front of the
	 * operands before it, keeping both in order, so operands end up after the options. */
	if (!is_option(st->argv[st->ind])) {
		int j = st->ind;
		while (j < st->argc && !is_option(st->argv[j]))
			j++;
		if (j >= st->argc || strcmp(st->argv[j], "--") == 0) {
			if (j < st->argc) { /* "--" among operands: drop it, the rest are operands */
				for (int k = j; k > st->ind; k--)
					st->argv[k] = st->argv[k - 1];
				st->ind++;
			}
			return 0;
		}
		int w = option_words(opts, st->argv[j]);
		if (j + w > st->argc) /* its argument missing: an operand must not stand in for it */
			die(EXIT_USAGE, "option '%s' needs an argument", st->argv[j]);
		for (int t = 0; t < w; t++) {
			char *moved = st->argv[j + t];
			for (int k = j + t; k > st->ind + t; k--)
				st->argv[k] = st->argv[k - 1];
			st->argv[st->ind + t] = moved;
		}
	}
	const char *a = st->argv[st->ind];
	if (strcmp(a, "--") == 0) {
		st->ind++;
		return 0;
	}
	st->ind++;
	if (a[1] != '-') {
		bundle = a + 1;
		return opt_next(st, opts);
	}
	const char *name = a + 2, *eq = strchr(name, '=');
	const struct opt *o = find_long(opts, name, eq ? (size_t)(eq - name) : strlen(name));
	if (!o)
		die(EXIT_USAGE, "unknown option '%s' (see %s --help)", a, progname);
	if (eq && !o->has_arg)
		die(EXIT_USAGE, "option '--%s' takes no argument", o->name);
	if (o->has_arg) {
		if (eq)
			st->arg = eq + 1;
		else if (st->ind < st->argc)
			st->arg = st->argv[st->ind++];
		else
			die(EXIT_USAGE, "option '%s' needs an argument", a);
	}
	return o->key;
}

double parse_double(const char *s, const char *what)
{
	char *end;
	errno = 0;
	double v = strtod(s, &end);
	if (!*s || *end || errno == ERANGE || v != v)
		die(EXIT_USAGE, "bad %s '%s' (want a number)", what, s);
	return v;
}

long parse_long(const char *s, const char *what, long lo, long hi)
{
	char *end;
	errno = 0;
	long v = strtol(s, &end, 10);
	if (!*s || *end || errno || v < lo || v > hi)
		die(EXIT_USAGE, "bad %s '%s' (want a whole number from %ld to %ld)", what, s, lo, hi);
	return v;
}

void parse_doubles(const char *s, double *out, int n, const char *what)
{
	const char *p = s;
	for (int i = 0; i < n; i++) {
		char *end;
		errno = 0;
		out[i] = strtod(p, &end);
		if (end == p || errno == ERANGE || out[i] != out[i] || (i < n - 1 ? *end != ',' : *end != 0))
			die(EXIT_USAGE, "bad %s '%s' (want %d comma-separated numbers)", what, s, n);
		p = end + 1;
	}
}

void parse_ids(const char *s, int32_t *out, int n, const char *what)
{
	const char *p = s;
	for (int i = 0; i < n; i++) {
		char *end;
		errno = 0;
		long v = strtol(p, &end, 10);
		if (end == p || errno || v < 1 || v > INT32_MAX || (i < n - 1 ? *end != ',' : *end != 0))
			die(EXIT_USAGE, "bad %s '%s' (want %d comma-separated 1-based ids)", what, s, n);
		out[i] = (int32_t)(v - 1);
		p = end + 1;
	}
}

struct hex_mesh *read_input(const char *path) { return read_input_code(path, EXIT_FAIL); }

FILE *open_input(const char *path, int fail_code)
{
	if (!path || strcmp(path, "-") == 0)
		return stdin;
	FILE *f = fopen(path, "rb");
	if (!f)
		die(fail_code, "%s: %s", path, strerror(errno));
	struct stat st;
	if (fstat(fileno(f), &st) == 0 && S_ISDIR(st.st_mode)) {
		fclose(f);
		die(fail_code, "%s: is a directory (want a mesh file)", path);
	}
	return f;
}

static struct hex_mesh *read_mesh(const char *path, int fail_code)
{
	struct hex_err err = {0};
	FILE *f = open_input(path, fail_code);
	const char *name = input_name(path);
	struct hex_mesh *m = hex_read(f, name, &err);
	if (f != stdin)
		fclose(f);
	if (!m)
		die(fail_code, "%s", err.msg);
	return m;
}

static void check_basic(struct hex_mesh *m, const char *name, int fail_code)
{
	struct hex_err err = {0};
	/* Every tool needs ids in range, 8 distinct nodes a hex and finite coordinates. */
	if (hex_mesh_check_basic(m, name, &err))
		die_free(m, fail_code, "%s", err.msg);
}

struct hex_mesh *read_input_code(const char *path, int fail_code)
{
	struct hex_mesh *m = read_mesh(path, fail_code);
	check_basic(m, input_name(path), fail_code);
	return m;
}

static int stamp_valid(const struct hex_mesh *m);
static void gate_input_policy(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach,
                              int rings, unsigned handled, const struct hex_adj *a, int stamp_tried);

struct hex_mesh *read_input_gated(const char *path, unsigned what, int fail_code)
{
	struct hex_mesh *m = read_mesh(path, fail_code);
	/* A matching validity stamp vouches for every check, hex_mesh_check_basic's among them:
	 * this is the very mesh a gate passed whole (see "validity stamp" below), so its ids are
	 * in range, its hexes have 8 distinct nodes and its coordinates are finite.  The digest
	 * is then the input gate's only pass (the basic check was a third of the copy stage). */
	if (stamp_valid(m))
		return m;
	check_basic(m, input_name(path), fail_code);
	gate_input_policy(m, input_name(path), what, fail_code, NULL, 0, 0, NULL, 1);
	return m;
}

struct hex_mesh *read_input_stamped(const char *path, int fail_code, int *vouched)
{
	struct hex_mesh *m = read_mesh(path, fail_code);
	if (!(*vouched = stamp_valid(m))) /* see read_input_gated */
		check_basic(m, input_name(path), fail_code);
	return m;
}

int output_variant(int forced, const struct hex_mesh *in)
{
	if (forced >= 0)
		return forced;
	return in ? in->variant : HEX_TEXT_VARIANT;
}

struct native_ctx {
	const struct hex_mesh *m;
	int variant;
};

static int write_native(FILE *f, void *ctx, struct hex_err *err)
{
	const struct native_ctx *c = ctx;
	return hex_write(f, c->m, c->variant, err);
}

void write_output(const struct hex_mesh *m, int variant, const char *path)
{
	struct native_ctx c = {m, variant};
	write_output_with(write_native, &c, variant == HEX_BINARY_VARIANT, path);
}

/* The file a path names after following symbolic links (a dangling link names the file it
 * would create); malloc'd.  -o LINK then replaces the link's target, not the link. */
static char *follow_links(const char *path)
{
	char *cur = strdup(path);
	if (!cur)
		die(EXIT_FAIL, "out of memory");
	for (int hops = 0; hops < 40; hops++) {
		struct stat st;
		if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode))
			return cur;
		/* A link whose target exists is opened through the link: /dev/stdout and the
		 * /proc/self/fd links name pipes as "pipe:[N]", which is no path. */
		if (stat(cur, &st) == 0 && !S_ISREG(st.st_mode))
			return cur;
		char link[PATH_MAX];
		ssize_t n = readlink(cur, link, sizeof link - 1);
		if (n < 0)
			return cur;
		link[n] = 0;
		/* A relative link is relative to the directory holding it. */
		const char *slash = strrchr(cur, '/');
		size_t dirlen = link[0] == '/' || !slash ? 0 : (size_t)(slash - cur) + 1;
		char *next = malloc(dirlen + (size_t)n + 1);
		if (!next) {
			free(cur);
			die(EXIT_FAIL, "out of memory");
		}
		memcpy(next, cur, dirlen);
		memcpy(next + dirlen, link, (size_t)n + 1);
		free(cur);
		cur = next;
	}
	free(cur);
	die(EXIT_FAIL, "%s: %s", path, strerror(ELOOP));
}

/* Whether a file is the one stdout or stderr is open on. */
static int is_std_stream(const struct stat *st)
{
	struct stat fd;
	for (int i = 1; i <= 2; i++)
		if (fstat(i, &fd) == 0 && fd.st_dev == st->st_dev && fd.st_ino == st->st_ino)
			return 1;
	return 0;
}

/* Writes straight into an existing file that is not a regular one (nothing to rename over). */
static void write_direct(int (*fn)(FILE *, void *, struct hex_err *), void *ctx, const char *path, char *target)
{
	struct hex_err err = {0};
	FILE *f = fopen(target, "wb");
	free(target);
	if (!f)
		die(EXIT_FAIL, "%s: %s", path, strerror(errno));
	int rc = fn(f, ctx, &err);
	if (fclose(f) != 0 && !rc)
		rc = hex_err_set(&err, HEX_EIO, "write error: %s", strerror(errno));
	if (rc && err.status != HEX_EIO)
		die(EXIT_FAIL, "%s", err.msg);
	if (rc)
		die(EXIT_FAIL, "%s: %s", path, err.msg);
}

void write_output_with(int (*fn)(FILE *, void *, struct hex_err *), void *ctx, int binary, const char *path)
{
	struct hex_err err = {0};
	if (!path || strcmp(path, "-") == 0) {
		if (binary && isatty(fileno(stdout)))
			die(EXIT_USAGE, "refusing to write a binary stream to a terminal (redirect it, or use -a)");
		if (fn(stdout, ctx, &err))
			die(EXIT_FAIL, "%s%s", err.status == HEX_EIO ? "<stdout>: " : "", err.msg);
		finish_stdout();
		return;
	}
	char *target = follow_links(path);
	struct stat st;
	int exists = stat(target, &st) == 0;
	if (exists && (!S_ISREG(st.st_mode) || is_std_stream(&st))) {
		/* A device, a fifo, a terminal, or what the shell opened as stdout or stderr
		 * (-o /dev/stdout): there is nothing to replace, write to it. */
		write_direct(fn, ctx, path, target);
		return;
	}
	/* Write beside the target, then rename: a failure never leaves a half-written file, and
	 * readers of the old file never see a partial one.  The new file keeps the old one's mode. */
	char *tmp = NULL;
	int fd = -1;
	for (int attempt = 0; fd < 0 && attempt < 100; attempt++) {
		free(tmp);
		size_t len = strlen(target) + 48;
		if (!(tmp = malloc(len))) {
			free(target);
			die(EXIT_FAIL, "out of memory");
		}
		snprintf(tmp, len, "%s.tmp%ld.%d", target, (long)getpid(), attempt);
		fd = open(tmp, O_WRONLY | O_CREAT | O_EXCL, 0666);
		if (fd < 0 && errno != EEXIST)
			break;
	}
	if (fd < 0) {
		int e = errno;
		free(tmp);
		free(target);
		die(EXIT_FAIL, "%s: %s", path, strerror(e));
	}
	if (exists && fchmod(fd, st.st_mode & 07777) != 0) {
		int e = errno;
		close(fd), remove(tmp), free(tmp), free(target);
		die(EXIT_FAIL, "%s: %s", path, strerror(e));
	}
	FILE *f = fdopen(fd, "wb");
	if (!f) {
		int e = errno;
		close(fd), remove(tmp), free(tmp), free(target);
		die(EXIT_FAIL, "%s: %s", path, strerror(e));
	}
	int rc = fn(f, ctx, &err);
	if (fclose(f) != 0 && !rc)
		rc = hex_err_set(&err, HEX_EIO, "write error: %s", strerror(errno));
	if (rc || rename(tmp, target) != 0) {
		int e = errno;
		remove(tmp);
		free(tmp);
		free(target);
		if (rc && err.status != HEX_EIO)
			die(EXIT_FAIL, "%s", err.msg);
		die(EXIT_FAIL, "%s: %s", path, rc ? err.msg : strerror(e));
	}
	free(tmp);
	free(target);
}

void finish_stdout(void)
{
	if (fflush(stdout) != 0 || ferror(stdout))
		die(EXIT_FAIL, "<stdout>: write error: %s", strerror(errno));
}

const char *input_name(const char *path)
{
	return path && strcmp(path, "-") != 0 ? path : "<stdin>";
}

void die_free(struct hex_mesh *m, int code, const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	char msg[2048];
	vsnprintf(msg, sizeof msg, fmt, ap);
	va_end(ap);
	hex_mesh_free(m);
	die(code, "%s", msg);
}

void json_valence_hist(const size_t *h)
{
	putchar('{');
	int first = 1;
	for (int k = 0; k < HEX_VALENCE_MAX; k++)
		if (h[k]) {
			printf("%s\"%d\": %zu", first ? "" : ", ", k, h[k]);
			first = 0;
		}
	putchar('}');
}

/* ---------------------------------------------------------------- validity stamp (issue 12)
 *
 * Why: a local stage (hexcollapse, hexextract, hexsmooth on a 20^3 region of a 1M-hex
 * stream) must cost about the copy of the stream, but checking the whole mesh costs several
 * copies.  The guarantee to keep is that no stage writes an invalid mesh, and checking
 * everything on every stage is not needed for it:
 *  - A gate that has seen the whole mesh pass (gate_input's or gate_output's full check, or a
 *    local check of a vouched input) writes a stamp into the stream: a "checked" section,
 *    one text record "1 DIGEST" (hex_mesh_digest of the positions and the connectivity, 16
 *    hex digits).  It says: this very mesh passed every check (HEX_CHECK_ALL).
 *  - gate_input trusts a stamp whose digest matches the mesh it read, and checks nothing
 *    else.  Any change since (another tool, --no-check, a hand edit, a conversion that moves
 *    a node by one bit) changes the digest, and the whole check runs as before: a stale
 *    stamp is harmless.  The digest costs one pass over the arrays (memory speed), a few
 *    milliseconds per million hexes.  It guards against mistakes, not forgery.
 *  - gate_output_local, given a vouched input and the nodes the stage touched (merged,
 *    moved, or of a removed hex), checks the hexes at those nodes only (hex_mesh_check_local);
 *    anything it finds (or a touched node exactly on another node) sends it to the whole
 *    check, which names the offenders as before.  The stage's result is then vouched and
 *    stamped again, so a pipeline of local stages pays one whole check at most, at its head.
 * The policy on what an input may contain (the study engineer's) is untouched: a stamp is
 * written only where the checks found nothing. */
static unsigned gate_vouched; /* HEX_CHECK_* bits the mesh now held is known to pass */

static int stamp_valid(const struct hex_mesh *m)
{
	const struct hex_section *s = hex_mesh_find(m, "checked", NULL);
	if (!s || s->attach != HEX_ATTACH_GLOBAL || s->type != HEX_TEXT || s->count != 1)
		return 0;
	char want[40];
	snprintf(want, sizeof want, "1 %016llx", (unsigned long long)hex_mesh_digest(m));
	if (strcmp(s->text[0], want) != 0)
		return 0;
	gate_vouched = HEX_CHECK_ALL;
	return 1;
}

/* A check of `what` found nothing on the mesh now held: with what the input was known to
 * pass, is every check vouched for?  Then stamp it (stamp: an output gate; the input gate
 * writes nothing, so a stage that passes its input through writes it unchanged). */
static void stamp_write(struct hex_mesh *m, const char *rec);
static void gate_passed(struct hex_mesh *m, unsigned what, int stamp)
{
	gate_vouched |= what;
	if (gate_vouched != HEX_CHECK_ALL || !stamp)
		return;
	char rec[40];
	snprintf(rec, sizeof rec, "1 %016llx", (unsigned long long)hex_mesh_digest(m));
	stamp_write(m, rec);
}

/* The stamp goes last, replacing any "checked" section: so a stage writes the same stream
 * whether its input came stamped (from hexgen, hexconvert --check or a stage) or not. */
static void stamp_write(struct hex_mesh *m, const char *rec)
{
	char *t = malloc(strlen(rec) + 1);
	if (!t)
		die_free(m, EXIT_FAIL, "out of memory");
	strcpy(t, rec);
	for (struct hex_section *old; (old = hex_mesh_find(m, "checked", NULL));)
		hex_mesh_remove_section(m, old);
	struct hex_section *s = hex_mesh_add_section(m, "checked", "-", HEX_ATTACH_GLOBAL, HEX_TEXT, 1, 1);
	if (!s) {
		free(t);
		die_free(m, EXIT_FAIL, "out of memory");
	}
	free(s->text[0]);
	s->text[0] = t;
}

void gate_output_local(struct hex_mesh *m, const char *name, unsigned what, const int32_t *touched, size_t n)
{
	if (touched && !n && gate_vouched == HEX_CHECK_ALL) {
		gate_passed(m, what, 1); /* nothing changed: the input passed, so does this (stamped) */
		return;
	}
	if (touched && gate_vouched == HEX_CHECK_ALL) {
		struct hex_err err = {0};
		int clean = 0;
		if (hex_mesh_check_local(m, touched, n, what, &clean, &err))
			die_free(m, EXIT_FAIL, "%s: %s", name, err.msg);
		if (clean) {
			gate_passed(m, what, 1);
			return;
		}
	}
	/* The whole check of what the tool may have changed; the rest stays vouched for. */
	gate_output(m, name, what);
}

/* A merged node sits at the midpoint (or on its entity), which can fold the hexes around it:
 * smooth the inverted and degenerate hexes and one ring around them (hex_smooth, which
 * untangles first) so the written result is valid; a mesh without such hexes is untouched.
 * Only the hexes at the touched nodes can have folded when the input was valid (touched not
 * NULL); else every hex is looked at.  Returns 1 when it smoothed (nodes beyond the touched
 * ones may have moved). */
static int untangle_result(struct hex_mesh *m, const char *name, const int32_t *touched, size_t nt)
{
	uint8_t *mask = calloc(m->nhexes + 1, 1), *at = NULL;
	if (!mask)
		die_free(m, EXIT_FAIL, "out of memory");
	if (touched) {
		if (!(at = calloc(m->nnodes + 1, 1)))
			die_free(m, EXIT_FAIL, "out of memory");
		for (size_t i = 0; i < nt; i++)
			at[touched[i]] = 1;
	}
	size_t bad = 0;
	double p[24];
	for (size_t h = 0; h < m->nhexes; h++) {
		struct hex_metrics x;
		if (at) {
			const int32_t *hn = m->hex + 8 * h;
			if (!(at[hn[0]] | at[hn[1]] | at[hn[2]] | at[hn[3]] | at[hn[4]] | at[hn[5]] | at[hn[6]] | at[hn[7]]))
				continue;
		}
		hex_corners(m, (int32_t)h, p);
		if (hex_metrics_eval(p, 0, &x))
			mask[h] = 1, bad++;
	}
	free(at);
	struct hex_err err = {0};
	struct hex_smooth_opts so;
	hex_smooth_defaults(&so);
	struct hex_smooth_stats ss = {0};
	ss.inverted_after = bad;
	/* Wider rings only while hexes stay folded: 1, 2, then 4 rings. */
	for (so.layers = 1; bad && ss.inverted_after && so.layers <= 4; so.layers *= 2)
		if (hex_smooth(m, mask, &so, &ss, &err)) {
			free(mask);
			die_free(m, EXIT_FAIL, "%s: %s", name, err.msg);
		}
	free(mask);
	return bad > 0;
}

void finish_layout_tool(struct hex_mesh *m, const struct hex_layout *step, unsigned which, const char *keyword,
                        const char *name, int argc, char **argv, int variant, const char *out, int check)
{
	struct hex_err e = {0}, *err = &e;
	struct hex_layout l = {0};
	int32_t *touched = NULL;
	size_t nt = 0;
	int rc = step ? HEX_OK : hex_layout_from_mesh(m, &l, err);
	if (rc == HEX_OK) {
		rc = hex_layout_apply_touched(m, step ? step : &l, which, step != NULL, &touched, &nt, err);
		hex_layout_free(&l);
	}
	struct hex_section *s;
	while (!step && !rc && (s = hex_mesh_find(m, keyword, NULL)))
		hex_mesh_remove_section(m, s);
	if (rc)
		die_free(m, rc == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s", name, err->msg);
	if (check) {
		/* Local only for a valid input (gate_input vouched for every check): when the hexes
		 * at the touched nodes pass, none is folded and there is nothing to untangle. */
		int local = gate_vouched == HEX_CHECK_ALL, clean = 0;
		if (local && hex_mesh_check_local(m, touched, nt, HEX_CHECK_ALL, &clean, err))
			die_free(m, EXIT_FAIL, "%s: %s", name, err->msg);
		if (clean) {
			if (nt)
				gate_passed(m, HEX_CHECK_ALL, 1);
		} else {
			if (untangle_result(m, name, local ? touched : NULL, nt))
				local = 0; /* the untangling moved nodes of its own: the whole check */
			gate_output_local(m, name, HEX_CHECK_ALL, local ? touched : NULL, nt);
		}
	}
	free(touched);
	if (hex_mesh_add_history(m, progname, argc, argv))
		die_free(m, EXIT_FAIL, "out of memory");
	write_output(m, output_variant(variant, m), out);
	hex_mesh_free(m);
}

/* ---------------------------------------------------------------- validity gates */

/* The input's offences, kept by the input gate for the output gate: a result may keep the
 * defects its input had where the operation did not go, never add one.  A stamped input
 * (stamp_valid) had none, and neither may its result. */
static struct hex_check_base input_base;
static int have_input_base;

/* The repairs of what a failed check found: untangling, merging ("" when neither helps). */
static void repair_hint(const struct hex_gate_check *c, char *fix, size_t cap)
{
	int self = strcmp(progname, "hexsmooth") == 0;
	fix[0] = '\0';
	if (c->count[HEX_CK_INVERTED] + c->count[HEX_CK_DEGENERATE])
		snprintf(fix, cap, "%s", self ? "untangle it with --untangle" : "untangle it first (hexsmooth --untangle)");
	if (c->count[HEX_CK_COINCIDENT]) {
		size_t len = strlen(fix);
		snprintf(fix + len, cap - len, "%smerge the coinciding nodes first (hexconvert --merge-nodes TOL)",
		         len ? ", " : "");
	}
}

static void gate_input_policy(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach,
                              int rings, unsigned handled, const struct hex_adj *a, int stamp_tried)
{
	hex_check_base_free(&input_base);
	have_input_base = 0;
	/* provenance: a gate passed this very mesh (see the stamp above); stamp_tried: the
	 * caller found that it does not match */
	if (!stamp_tried && stamp_valid(m))
		return;
	struct hex_err err = {0};
	struct hex_gate_check c, away;
	struct hex_check_policy pol = {reach, rings, NULL, handled};
	if (hex_mesh_check_split(m, a, what, &pol, &c, &away, &input_base, &err))
		die_free(m, code, "%s: %s", name, err.msg);
	have_input_base = 1;
	char msg[512], fix[256] = "";
	if (!hex_check_total(&c)) {
		if (hex_check_total(&away)) { /* the input's own, where the operation does not go */
			hex_check_describe(&away, msg, sizeof msg);
			warn_msg("%s: left to the operation and the output gate (%s): %s", name,
			         handled ? "away from the region or of a kind it resolves" : "away from the region", msg);
		} else {
			gate_passed(m, what, 0);
		}
		return;
	}
	hex_check_describe(&c, msg, sizeof msg);
	repair_hint(&c, fix, sizeof fix);
	size_t len = strlen(fix);
	snprintf(fix + len, sizeof fix - len, "%s--no-check to go on anyway", len ? "; or " : "");
	die_free(m, code, "%s: invalid input: %s; %s", name, msg, fix);
}

void gate_input(struct hex_mesh *m, const char *name, unsigned what, int code)
{
	gate_input_policy(m, name, what, code, NULL, 0, 0, NULL, 0);
}

void gate_input_near(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach, int rings,
                     unsigned handled)
{
	gate_input_policy(m, name, what, code, reach, rings, handled, NULL, 0);
}

void gate_input_near_adj(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach,
                         int rings, unsigned handled, const struct hex_adj *a)
{
	gate_input_policy(m, name, what, code, reach, rings, handled, a, 0);
}

void gate_output(struct hex_mesh *m, const char *name, unsigned what)
{
	struct hex_err err = {0};
	struct hex_gate_check c;
	struct hex_check_policy pol = {NULL, 0, have_input_base ? &input_base : NULL, 0};
	if (hex_mesh_check_split(m, NULL, what, &pol, &c, NULL, NULL, &err))
		die_free(m, EXIT_FAIL, "%s: %s", name, err.msg);
	int had = have_input_base && input_base.n;
	hex_check_base_free(&input_base);
	have_input_base = 0;
	if (!hex_check_total(&c)) {
		if (!had)
			gate_passed(m, what, 1);
		return;
	}
	char msg[512];
	hex_check_describe(&c, msg, sizeof msg);
	die_free(m, EXIT_FAIL, "%s: refused: the result would be invalid (%s%s); nothing written", name,
	         had ? "new: " : "", msg);
}

int stamp_if_valid(struct hex_mesh *m, const char *name)
{
	struct hex_err err = {0};
	struct hex_gate_check c;
	struct hex_check_policy pol = {NULL, 0, NULL, 0};
	if (hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, NULL, NULL, &err))
		die_free(m, EXIT_FAIL, "%s: %s", name, err.msg);
	if (hex_check_total(&c))
		return 0;
	gate_passed(m, HEX_CHECK_ALL, 1);
	return 1;
}

void gate_check_stamp(struct hex_mesh *m, const char *name)
{
	if (stamp_valid(m)) { /* this very mesh passed: the stamp holds, written last */
		gate_passed(m, HEX_CHECK_ALL, 1);
		return;
	}
	struct hex_err err = {0};
	struct hex_gate_check c;
	struct hex_check_policy pol = {NULL, 0, NULL, 0};
	if (hex_mesh_check_split(m, NULL, HEX_CHECK_ALL, &pol, &c, NULL, NULL, &err))
		die_free(m, EXIT_FAIL, "%s: %s", name, err.msg);
	if (!hex_check_total(&c)) {
		gate_passed(m, HEX_CHECK_ALL, 1);
		return;
	}
	char msg[512], fix[256];
	hex_check_describe(&c, msg, sizeof msg);
	repair_hint(&c, fix, sizeof fix);
	size_t len = strlen(fix);
	snprintf(fix + len, sizeof fix - len, "%sleave out --check to convert it unchecked", len ? "; or " : "");
	die_free(m, EXIT_FAIL, "%s: invalid input: %s; %s", name, msg, fix);
}

/* ---------------------------------------------------------------- classification when missing */

int classify_quiet(struct hex_mesh *m, const char *name)
{
	if (hex_mesh_find(m, HEX_SEC_GEOMETRY, NULL))
		return 0;
	struct hex_err err = {0};
	if (hex_classify_features(m, HEX_FEATURE_ANGLE_DEFAULT, &err))
		die_free(m, err.status == HEX_EARG ? EXIT_USAGE : EXIT_FAIL, "%s: %s", name, err.msg);
	return 1;
}

void classify_note(struct hex_mesh *m, const char *name)
{
	char angle[32], tool[] = "hexclassify", opt[] = "--angle";
	snprintf(angle, sizeof angle, "%g", HEX_FEATURE_ANGLE_DEFAULT);
	char *av[] = {tool, opt, angle, NULL};
	if (hex_mesh_add_history(m, "hexclassify", 3, av))
		die_free(m, EXIT_FAIL, "out of memory");
	warn_msg("%s: no geometry section: classified the boundary as hexclassify does by default (feature angle %s degrees)",
	      name, angle);
}

void classify_missing(struct hex_mesh *m, const char *name)
{
	if (classify_quiet(m, name))
		classify_note(m, name);
}
