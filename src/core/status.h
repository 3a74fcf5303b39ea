/* status.h: the one result type of the library.
 *
 * Library code never prints and never exits: a function that can fail on bad input or at run time
 * returns a vw_status and, when given one, fills a vw_error with a message that names the file and
 * the problem ("scene/transforms.json: frame 3: transform_matrix has 15 values, expected 16").
 * Only the CLI prints the message and chooses the exit code. Programmer errors are assert()s.
 */
#ifndef VW_STATUS_H
#define VW_STATUS_H

typedef enum vw_status {
    VW_OK = 0,
    VW_ERR_IO,          /* a file could not be opened, read or written */
    VW_ERR_FORMAT,      /* a file is malformed: truncated, bad JSON, counts that do not add up */
    VW_ERR_VALUE,       /* a value is out of range: NaN, infinite, negative size, size mismatch */
    VW_ERR_UNSUPPORTED, /* valid but not handled: an unknown camera model, a PLY layout we refuse */
    VW_ERR_NOMEM,       /* an allocation failed or would pass --max-memory */
    VW_ERR_ARG,         /* a bad option or argument */
    VW_ERR_INTERRUPTED, /* stopped by a signal, state saved */
    VW_STATUS_COUNT
} vw_status;

#define VW_ERROR_MSG_SIZE 1024

typedef struct vw_error {
    vw_status code;
    char msg[VW_ERROR_MSG_SIZE];
} vw_error;

/* A short name for the status ("format error"). */
const char *vw_status_string(vw_status s);

/* Sets err (which may be NULL) to "<where>: <formatted message>" and returns code.
 * where: a file path or other subject; NULL for none. One of over 363 bytes is shown by its first
 * 240 and last 120, joined by "...". */
vw_status vw_error_set(vw_error *err, vw_status code, const char *where, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));

/* Prefixes an existing message with "<where>: " (used when a lower layer did not know the file). */
void vw_error_prefix(vw_error *err, const char *where);

#endif
