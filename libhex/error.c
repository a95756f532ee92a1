/* Status, messages and version. */
#include <stdarg.h>
#include <stdio.h>

#include "hex.h"

const char *hex_version(void) { return HEX_VERSION; }

int hex_err_set(struct hex_err *err, int status, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err->msg, sizeof err->msg, fmt, ap);
		va_end(ap);
		err->status = status;
		err->hint = HEX_HINT_NONE;
	}
	return status;
}

int hex_err_hint(struct hex_err *err, int status, int hint, const char *fmt, ...)
{
	if (err) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(err->msg, sizeof err->msg, fmt, ap);
		va_end(ap);
		err->status = status;
		err->hint = hint;
	}
	return status;
}
