/* Front-end helpers shared by the hexkit commands: messages, options, numbers, I/O. */
#ifndef HEXKIT_COMMON_H
#define HEXKIT_COMMON_H

#include "hex.h"

/* Exit codes, the same for every tool. */
enum { EXIT_OK = 0, EXIT_FAIL = 1, EXIT_USAGE = 2 };

extern const char *progname;

void tool_init(const char *name);
/* "prog: message" on stderr, then exit with code. */
_Noreturn void die(int code, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 2, 3)))
#endif
	;
/* "prog: message" on stderr (not libc's warnx, which it would shadow). */
void warn_msg(const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 1, 2)))
#endif
	;
/* die(EXIT_FAIL) with a library error message (exit 2 for argument errors). */
_Noreturn void die_err(const struct hex_err *err);

/* A small long/short option parser: POSIX short options, bundled (-ao FILE, -oFILE), long
 * options (--name ARG, --name=ARG), and options after operands (the operands are moved
 * behind the options, in order).  Options end at "--". */
struct opt {
	const char *name; /* long name without "--", or NULL */
	char short_name;  /* 0 when none */
	int has_arg;
	int key;
};
struct optstate {
	int argc;
	char **argv;
	int ind;         /* next argv index */
	const char *arg; /* argument of the last option */
};
/* Returns the key of the next option, 0 at the end (st->ind is then the first operand), or
 * dies with a usage message on an unknown option or a missing argument. */
int opt_next(struct optstate *st, const struct opt *opts);

/* Numbers: the whole string must parse; die with "bad NAME 'text'" otherwise. */
double parse_double(const char *s, const char *what);
long parse_long(const char *s, const char *what, long lo, long hi);
/* Exactly n comma-separated numbers. */
void parse_doubles(const char *s, double *out, int n, const char *what);
void parse_ids(const char *s, int32_t *out, int n, const char *what); /* 1-based in, 0-based out */

/* Open an input (NULL or "-" = stdin); dies with one line (exit fail_code) when it cannot be
 * opened or is a directory. */
FILE *open_input(const char *path, int fail_code);
/* Read the input mesh from path (NULL or "-" = stdin) and run hex_mesh_check_basic; dies with
 * a located message and exit 1 (read_input_code: the given code). */
struct hex_mesh *read_input(const char *path);
struct hex_mesh *read_input_code(const char *path, int fail_code);
/* read_input for a tool that gates its input later (near where it acts): a matching
 * validity stamp vouches for the basic check as well (*vouched = 1), as in read_input_gated. */
struct hex_mesh *read_input_stamped(const char *path, int fail_code, int *vouched);
/* read_input then gate_input(what, fail_code) for the tools that gate their input first: a
 * matching validity stamp (common.c) vouches for the basic check too, which is then skipped. */
struct hex_mesh *read_input_gated(const char *path, unsigned what, int fail_code);
/* Output variant: -a / -b choose, else the input's variant. */
int output_variant(int forced, const struct hex_mesh *in);
/* Write the mesh to path (NULL = stdout); refuses binary to a terminal.  A regular file (or a
 * new one) is replaced atomically keeping its mode, through symbolic links to their target;
 * anything else (a device, a fifo) is written directly.  Nothing is left behind on failure. */
void write_output(const struct hex_mesh *m, int variant, const char *path);
/* The same for any writer fn(f, ctx, err) (a foreign format): atomic -o FILE, stdout checked;
 * binary refuses a terminal.  A refusal (non-I/O error) is reported without the path. */
void write_output_with(int (*fn)(FILE *, void *, struct hex_err *), void *ctx, int binary, const char *path);
/* Open a report destination: stdout; checked at exit. */
void finish_stdout(void);

/* The name of an input in messages: the path, or "<stdin>" for NULL and "-". */
const char *input_name(const char *path);
/* die() after freeing the mesh (so the sanitizers see no leak). */
_Noreturn void die_free(struct hex_mesh *m, int code, const char *fmt, ...)
#if defined(__GNUC__)
	__attribute__((format(printf, 3, 4)))
#endif
	;
/* A valence histogram as a JSON object {"k": count, ...} of the non-empty bins (hexquality
 * --json and hexpredict --json share the shape). */
void json_valence_hist(const size_t *h);
/* The tail of hexcollapse and hexextract: step (one record: the single operation of
 * --quad / --edge) or, NULL, the stream's layout steps of kind which (HEX_LAYOUT_*) carried out and the layout
 * sections named keyword dropped; then (check) the output gate, the history record and the output.  Dies with one
 * located line on a refusal. */
void finish_layout_tool(struct hex_mesh *m, const struct hex_layout *step, unsigned which, const char *keyword,
                        const char *name, int argc, char **argv, int variant, const char *out, int check);

#endif

/* Validity gates (hexquality --check's checks, hex_mesh_check).  gate_input dies with one line
 * "FILE: invalid input: WHAT; REPAIR" (code, normally EXIT_FAIL) naming the first offenders, the
 * repair (hexsmooth --untangle, hexconvert --merge-nodes TOL) and --no-check.  gate_output
 * dies (exit 1) when the result the tool is about to write fails a check its input passed:
 * nothing is written.  what: HEX_CHECK_* (HEX_CHECK_ALL for a topology change). */
void gate_input(struct hex_mesh *m, const char *name, unsigned what, int code);
void gate_output(struct hex_mesh *m, const char *name, unsigned what);
/* gate_output for a stage that changed the mesh only at the touched nodes (ids in the mesh
 * it writes: merged, moved, or of a removed hex; NULL: anywhere): when the input was vouched
 * for (a full check passed, or its validity stamp matched), only the hexes at those nodes
 * are checked (hex_mesh_check_local); anything found goes to the whole check.  Both gates
 * stamp a mesh that passed every check (the "checked" section, see common.c). */
void gate_output_local(struct hex_mesh *m, const char *name, unsigned what, const int32_t *touched, size_t n);
/* The whole check of a mesh a tool made or converted: when it passes, the mesh is stamped,
 * so the stages after it check only where they act.  stamp_if_valid (hexgen) leaves an
 * invalid mesh unstamped and returns 0; gate_check_stamp (hexconvert --check) refuses it as
 * gate_input does. */
int stamp_if_valid(struct hex_mesh *m, const char *name);
void gate_check_stamp(struct hex_mesh *m, const char *name);
/* gate_input for an operation confined to the hexes reach (nhexes bytes) and rings rings
 * around them, which resolves the kinds handled (1 << HEX_CK_*) itself (hex_mesh_check_split's
 * policy): defects beyond reach, and handled ones, pass with one stderr note "FILE: left to the
 * operation and the output gate (...): WHAT"; the following gate_output refuses only what its
 * input did not have (the same kind at the same place), "new: WHAT". */
void gate_input_near(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach, int rings,
                     unsigned handled);
/* The same with a, the node-to-hex adjacency of m the tool has already built (NULL: the
 * check builds its own when it needs one). */
void gate_input_near_adj(struct hex_mesh *m, const char *name, unsigned what, int code, const uint8_t *reach,
                         int rings, unsigned handled, const struct hex_adj *a);

/* A tool that needs the geometric classification and finds none computes it as hexclassify
 * does by default (hex_classify_features, HEX_FEATURE_ANGLE_DEFAULT), says so in one stderr
 * line and records "hexclassify VERSION --angle DEG" in the history. */
void classify_missing(struct hex_mesh *m, const char *name);
/* classify_missing in two halves, for a tool that says so only once it goes on: the
 * classification (1: it classified, 0: the stream had one) and the line and the history. */
int classify_quiet(struct hex_mesh *m, const char *name);
void classify_note(struct hex_mesh *m, const char *name);
