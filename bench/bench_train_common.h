/* bench_train_common.h: what the training benchmarks share: loading a dataset into a
 * vw_train_data, clocks (wall and process CPU) and memory (current and peak resident set). */
#ifndef VW_BENCH_TRAIN_COMMON_H
#define VW_BENCH_TRAIN_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include "core/malloc_policy.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "train/eval.h"
#include "train/train.h"

typedef struct bench_data {
    vw_scene scene;
    vw_image *images;
    vw_camera *cams;
    vw_split *split;
    const char **names;
    vw_train_data data;
} bench_data;

static int bench_load(bench_data *b, const char *path, int downscale, const float bg[3], vw_pool *pool) {
    vw_malloc_policy(); /* as veggie's main: the memory figures are the program's */
    memset(b, 0, sizeof *b);
    vw_error err;
    if (vw_scene_load(&b->scene, path, NULL, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    int n = b->scene.n_views;
    b->images = calloc((size_t)n, sizeof *b->images);
    b->cams = calloc((size_t)n, sizeof *b->cams);
    b->split = calloc((size_t)n, sizeof *b->split);
    b->names = calloc((size_t)n, sizeof *b->names);
    vw_image_load_options lo = {.downscale = downscale};
    memcpy(lo.background, bg, sizeof lo.background);
    if (vw_images_load(b->images, &b->scene, &lo, pool, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    for (int i = 0; i < n; i++) {
        b->cams[i] = b->scene.views[i].cam;
        b->split[i] = b->scene.views[i].split;
        b->names[i] = b->scene.views[i].name;
    }
    b->data = (vw_train_data){n, b->cams, b->images, b->split, b->names, (float)vw_scene_extent(&b->scene)};
    return 0;
}

static void bench_free(bench_data *b) {
    for (int i = 0; i < b->scene.n_views; i++)
        vw_image_free(&b->images[i]);
    free(b->images);
    free(b->cams);
    free(b->split);
    free(b->names);
    vw_scene_free(&b->scene);
}

static double bench_cpu_seconds(void) {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static double bench_rss_mb(void) {
    long pages = 0, rss = 0;
    FILE *fp = fopen("/proc/self/statm", "r");
    if (fp) {
        if (fscanf(fp, "%ld %ld", &pages, &rss) != 2) rss = 0;
        fclose(fp);
    }
    return (double)rss * (double)sysconf(_SC_PAGESIZE) / 1048576.0;
}

/* The peak resident set since the last bench_reset_peak (or the start), from VmHWM. */
static double bench_peak_rss_mb(void) {
    double kb = 0;
    char line[256];
    FILE *fp = fopen("/proc/self/status", "r");
    while (fp && fgets(line, sizeof line, fp))
        if (sscanf(line, "VmHWM: %lf kB", &kb) == 1) break;
    if (fp) fclose(fp);
    if (kb > 0) return kb / 1024.0;
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

/* Starts the peak over at the current resident set (Linux: "5" to clear_refs resets VmHWM), so
 * that training's peak is not the image loading's: decoding full-size photos before the
 * downscale can take more than a small training run holds. Returns 0 when it could not. */
static int bench_reset_peak(void) {
    FILE *fp = fopen("/proc/self/clear_refs", "w");
    if (!fp) return 0;
    int ok = fputs("5", fp) >= 0;
    return fclose(fp) == 0 && ok;
}

static void bench_print_phases(const vw_trainer *t) {
    double total = 0;
    for (int k = 0; k < VW_PHASE_COUNT; k++)
        total += t->phase_seconds[k];
    printf("  per step:");
    for (int k = 0; k < VW_PHASE_COUNT; k++)
        printf(" %s %.2f ms", vw_train_phase_name[k], t->phase_seconds[k] * 1000.0 / (double)(t->step ? t->step : 1));
    printf(" (sum %.2f ms)\n", total * 1000.0 / (double)(t->step ? t->step : 1));
}

#endif
