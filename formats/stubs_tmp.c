#include "fmt_impl.h"
#define R(n) struct hex_mesh *hexfmt_read_##n(struct hexfmt_lex *l, struct hexfmt_extra *x) { (void)x; hexfmt_fail(l, "todo"); return NULL; }
#define W(n) int hexfmt_write_##n(FILE *f, const struct hex_mesh *m, const struct hex_io_opts *o, struct hex_err *err) { (void)f; (void)m; (void)o; return hex_err_set(err, HEX_EARG, "todo"); }
R(abaqus) R(ucd)
W(abaqus) W(ucd)
