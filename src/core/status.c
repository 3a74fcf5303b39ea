#include "core/status.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static const char *const status_strings[VW_STATUS_COUNT] = {
    [VW_OK] = "ok",
    [VW_ERR_IO] = "I/O error",
    [VW_ERR_FORMAT] = "format error",
    [VW_ERR_VALUE] = "bad value",
    [VW_ERR_UNSUPPORTED] = "unsupported",
    [VW_ERR_NOMEM] = "out of memory",
    [VW_ERR_ARG] = "bad argument",
    [VW_ERR_INTERRUPTED] = "interrupted",
};

const char *vw_status_string(vw_status s) {
    return (s >= 0 && s < VW_STATUS_COUNT) ? status_strings[s] : "unknown status";
}

vw_status vw_error_set(vw_error *err, vw_status code, const char *where, const char *fmt, ...) {
    if (!err) return code;
    err->code = code;
    /* A longer subject (a path past VW_PATH_MAX) is shown by its two ends, so the message fits. */
    enum { WHERE_HEAD = 240, WHERE_TAIL = 120 };
    int n = 0;
    size_t len = where ? strlen(where) : 0;
    if (len > WHERE_HEAD + WHERE_TAIL + 3)
        n = snprintf(err->msg, sizeof err->msg, "%.*s...%s: ", WHERE_HEAD, where, where + len - WHERE_TAIL);
    else if (where)
        n = snprintf(err->msg, sizeof err->msg, "%s: ", where);
    if (n < 0 || n >= (int)sizeof err->msg) n = 0;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err->msg + n, sizeof err->msg - (size_t)n, fmt, ap);
    va_end(ap);
    return code;
}

void vw_error_prefix(vw_error *err, const char *where) {
    if (!err || !where) return;
    char tmp[VW_ERROR_MSG_SIZE];
    if (snprintf(tmp, sizeof tmp, "%s: %s", where, err->msg) < 0) return; /* a longer one is cut at its end */
    memcpy(err->msg, tmp, sizeof tmp);
}
