/* fileio.h: whole-file reads, atomic writes and path helpers.
 *
 * Every writer in the program goes through vw_atomic_*: data goes to "<path>.tmp.<pid>", is
 * flushed and fsync'd, then renamed over <path>, so a crash or an error never leaves half a file.
 */
#ifndef VW_FILEIO_H
#define VW_FILEIO_H

#include <stddef.h>
#include <stdio.h>

#include "core/status.h"

/* Reads a whole file into a NUL-terminated buffer (caller frees). *size excludes the NUL.
 * Refuses directories and files over max_bytes (0: no limit). */
vw_status vw_read_file(char **data, size_t *size, const char *path, size_t max_bytes, vw_error *err);

/* The size of every path buffer in the program (Linux's PATH_MAX): declare paths as
 * char p[VW_PATH_MAX] and build them with vw_path_join / vw_path_dirname, which refuse to truncate. */
enum { VW_PATH_MAX = 4096 };

/* An atomic writer: open, write through ->fp, then commit (rename into place) or abort (remove). */
typedef struct vw_atomic_file {
    FILE *fp;
    char path[VW_PATH_MAX];
    char tmp_path[VW_PATH_MAX + 32]; /* path + ".tmp.<pid>" */
} vw_atomic_file;

vw_status vw_atomic_open(vw_atomic_file *f, const char *path, vw_error *err);
/* Flushes, fsyncs, closes and renames. On failure the temporary is removed and path untouched. */
vw_status vw_atomic_commit(vw_atomic_file *f, vw_error *err);
void vw_atomic_abort(vw_atomic_file *f);

/* Writes a buffer to path atomically. */
vw_status vw_write_file(const char *path, const void *data, size_t size, vw_error *err);

/* Path building, the one checked way. Both write a NUL-terminated path into out (out_size bytes,
 * normally VW_PATH_MAX) or, when it would not fit, leave out empty and fail with VW_ERR_ARG and a
 * message naming the path ("<dir>: path to <name> is 5000 bytes, more than the 4095 allowed").
 * A caller that only probes for a file may pass err NULL and treat failure as "not there": a path
 * that long cannot name a file on Linux anyway.
 *
 * vw_path_join: "<dir>/<name>"; name alone when dir is NULL or "" or name is absolute; no
 *   second slash when dir ends in one.
 *   out: not dir or name (no aliasing). */
vw_status vw_path_join(char *out, size_t out_size, const char *dir, const char *name, vw_error *err);
/* vw_path_dirname: the folder part of path ("." when there is none, "/" for "/file").
 *   out: may not alias path. */
vw_status vw_path_dirname(char *out, size_t out_size, const char *path, vw_error *err);
int vw_path_is_file(const char *path);
int vw_path_is_dir(const char *path);
/* Creates a folder and its parents; succeeds when it already exists. */
vw_status vw_mkdir_p(const char *path, vw_error *err);
/* Whether vw_mkdir_p(path) could succeed, without creating anything: the nearest existing
 * ancestor must be a writable folder. Lets a command refuse a bad output path before its work. */
vw_status vw_path_check_creatable(const char *path, vw_error *err);
/* Case-insensitive test of a file name's extension, ext without the dot ("png"). */
int vw_path_has_ext(const char *path, const char *ext);

#endif
