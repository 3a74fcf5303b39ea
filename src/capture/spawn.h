/* spawn.h: running the external tools veggie process drives (colmap, ffmpeg, ffprobe).
 *
 * Programs start with posix_spawnp and an argv array, never through a shell, so a file name with
 * spaces, quotes or "$(...)" reaches the program as one argument and runs nothing. The child's
 * stdout and stderr come back on one pipe, line by line: each line is appended to a log (COLMAP's
 * log kept beside the output) and handed to a callback (progress parsing). stdin is /dev/null.
 */
#ifndef VW_CAPTURE_SPAWN_H
#define VW_CAPTURE_SPAWN_H

#include <stddef.h>
#include <stdio.h>

#include "core/status.h"

/* Called for each line of the child's output, without its newline ('\r' also ends a line). */
typedef void (*vw_spawn_line_fn)(void *user, const char *line);

typedef struct vw_spawn {
    char *const *argv;     /* argv[0] is looked up on PATH; NULL-terminated */
    FILE *log;             /* every output line goes here (may be NULL) */
    vw_spawn_line_fn line; /* may be NULL */
    void *user;
    char *capture; /* when not NULL, the output is also kept here (NUL-terminated, truncated) */
    size_t capture_size;
} vw_spawn;

/* Runs the program to its end. VW_OK when it exited with status 0; otherwise err names the
 * program and its exit status (or signal), followed by its last output line. */
vw_status vw_spawn_run(const vw_spawn *sp, vw_error *err);

/* Finds `name` on PATH; 1 and its full path in out when found and executable, else 0. */
int vw_program_find(char *out, size_t out_size, const char *name);

/* The Debian package that provides each tool we drive, for the "apt-get install" line. */
typedef struct vw_tool {
    const char *program; /* "colmap" */
    const char *package; /* "colmap" */
} vw_tool;

/* VW_OK when every tool in tools [n] is on PATH; else one message naming the missing ones and the
 * apt-get line that installs them. */
vw_status vw_tools_check(const vw_tool *tools, int n, vw_error *err);

#endif
