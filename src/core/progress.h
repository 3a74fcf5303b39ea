/* progress.h: progress display for long work, and the library's one message sink.
 *
 * On a terminal: one line redrawn in place, "label [#####.....] 120/1000 12.3 it/s ETA 1m10s extra".
 * Not on a terminal (logs, CI): a plain line every `plain_every_s` seconds and at the end.
 * The stream is given by the caller (NULL: silent), so library code never prints by itself.
 */
#ifndef VW_PROGRESS_H
#define VW_PROGRESS_H

#include <stdio.h>

typedef struct vw_progress {
    FILE *out;         /* NULL: silent */
    const char *label; /* e.g. "train" */
    long total;        /* units of work; 0 if unknown */
    const char *unit;  /* "it", "frames", "images" */
    int is_tty;
    double plain_every_s;
    double t_start, t_last_print;
    long done;
    long first; /* units done before the bar began (a resumed run's steps): left out of the rate */
} vw_progress;

/* Monotonic wall clock in seconds. */
double vw_time_now(void);

void vw_progress_begin(vw_progress *p, FILE *out, const char *label, long total, const char *unit);
/* done: units finished so far; extra: text shown after the rate (may be NULL). */
void vw_progress_update(vw_progress *p, long done, const char *extra);
/* Draws the final state (all of total done) and ends the line. */
void vw_progress_end(vw_progress *p, const char *extra);
/* Draws the state reached, done of total (work stopped before its end: "train 109/600 ...
 * interrupted"), and ends the line. */
void vw_progress_stop(vw_progress *p, long done, const char *extra);

/* Formats seconds as "1h02m", "3m05s" or "12.3s". */
void vw_format_duration(char *out, size_t size, double seconds);

/* Warnings and notes from library code go through this sink; the default is stderr with a
 * "warning: " prefix. The CLI may redirect it; tests may silence it with vw_log_set(NULL). */
typedef void (*vw_log_fn)(void *user, const char *msg);
void vw_log_set(vw_log_fn fn, void *user);
void vw_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
void vw_note(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

#endif
