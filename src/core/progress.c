#include "core/progress.h"

#include <stdarg.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

enum { BAR_WIDTH = 24 };
static const double PLAIN_EVERY_S = 10.0; /* a plain line every 10 s keeps CI logs short */
static const double TTY_EVERY_S = 0.1;    /* redraw at most 10 times a second */

double vw_time_now(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void vw_format_duration(char *out, size_t size, double s) {
    if (s < 0 || s != s) s = 0;
    if (s >= 3600)
        snprintf(out, size, "%dh%02dm", (int)(s / 3600), (int)(s / 60) % 60);
    else if (s >= 60)
        snprintf(out, size, "%dm%02ds", (int)(s / 60), (int)s % 60);
    else
        snprintf(out, size, "%.1fs", s);
}

void vw_progress_begin(vw_progress *p, FILE *out, const char *label, long total, const char *unit) {
    memset(p, 0, sizeof *p);
    p->out = out;
    p->label = label;
    p->total = total;
    p->unit = unit ? unit : "it";
    p->is_tty = out && isatty(fileno(out));
    p->plain_every_s = PLAIN_EVERY_S;
    p->t_start = p->t_last_print = vw_time_now();
}

static void draw(vw_progress *p, const char *extra, int final) {
    double now = vw_time_now(), el = now - p->t_start;
    double rate = el > 0 ? (double)(p->done - p->first) / el : 0;
    char eta[32] = "?", elapsed[32];
    if (rate > 0 && p->total > 0) vw_format_duration(eta, sizeof eta, (double)(p->total - p->done) / rate);
    vw_format_duration(elapsed, sizeof elapsed, el);
    char bar[BAR_WIDTH + 1];
    int filled = p->total > 0 ? (int)((double)BAR_WIDTH * (double)p->done / (double)p->total) : 0;
    for (int i = 0; i < BAR_WIDTH; i++)
        bar[i] = i < filled ? '#' : '.';
    bar[BAR_WIDTH] = 0;
    if (p->is_tty)
        fprintf(p->out, "\r\033[K%s [%s] %ld/%ld %.2f %s/s %s %s %s", p->label, bar, p->done, p->total, rate, p->unit,
                final ? "took" : "ETA", final ? elapsed : eta, extra ? extra : "");
    else
        fprintf(p->out, "%s %ld/%ld %.2f %s/s %s %s %s\n", p->label, p->done, p->total, rate, p->unit,
                final ? "took" : "ETA", final ? elapsed : eta, extra ? extra : "");
    if (final && p->is_tty) fputc('\n', p->out);
    fflush(p->out);
    p->t_last_print = now;
}

void vw_progress_update(vw_progress *p, long done, const char *extra) {
    p->done = done;
    if (!p->out) return;
    double since = vw_time_now() - p->t_last_print;
    if (since >= (p->is_tty ? TTY_EVERY_S : p->plain_every_s)) draw(p, extra, 0);
}

void vw_progress_end(vw_progress *p, const char *extra) {
    if (p->total > 0 && p->done < p->total) p->done = p->total;
    if (p->out) draw(p, extra, 1);
}

void vw_progress_stop(vw_progress *p, long done, const char *extra) {
    p->done = done;
    if (p->out) draw(p, extra, 1);
}

static void default_log(void *user, const char *msg) {
    (void)user;
    fprintf(stderr, "%s\n", msg);
}

static vw_log_fn log_fn = default_log;
static void *log_user;

void vw_log_set(vw_log_fn fn, void *user) {
    log_fn = fn;
    log_user = user;
}

static void vlog(const char *prefix, const char *fmt, va_list ap) {
    if (!log_fn) return;
    char msg[2048];
    int n = snprintf(msg, sizeof msg, "%s", prefix);
    vsnprintf(msg + n, sizeof msg - (size_t)n, fmt, ap);
    log_fn(log_user, msg);
}

void vw_warn(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog("warning: ", fmt, ap);
    va_end(ap);
}

void vw_note(const char *fmt, ...) {
    va_list ap;
    va_start(ap, fmt);
    vlog("", fmt, ap);
    va_end(ap);
}
