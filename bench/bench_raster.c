/* bench_raster.c: milliseconds per iteration of the rasterizer, forward and backward apart, at
 * fixed Gaussian counts and square resolutions, on 1 and 2 threads (and their ratio).
 *
 * Scene: N Gaussians uniform in a cube of side 2 seen from 4 units (all in view), world standard
 * deviations log-uniform in [0.004, 0.02] (a few pixels across at 400 px), opacities sigmoid of
 * U(-2, 2), SH degree 3 with random coefficients. The loss gradient fed to the backward is random.
 * Each figure is the median of several timed iterations after one warm-up: wall ms of the forward
 * and of the backward, and the CPU ms (all threads) of both together, the fairer figure on a
 * shared machine. The 1- and 2-thread iterations alternate, the 1-thread ones pinned to each CPU
 * in turn, and the 1T / 2T columns compare their fastest iterations (wall): a neighbour's burst
 * on this shared machine can only slow an iteration, and slows a 2-thread one more (it waits for
 * its slower thread).
 *   bench_raster            the full table: N = 100k, 300k, 1M x 200, 400, 800 px, plus the two
 *                           OpenSplat fox settings (134x239 with 25k, 269x479 with 28k)
 *   bench_raster --quick    a small version (N = 10k, 30k x 100, 200 px)
 *   bench_raster --splat PLY --scene DATA [--downscale F (1)] [--views K (all)] [--threads N (2)]
 *                [--repeat R (3)]
 *                           a trained splat seen from a dataset's own cameras (say the fox's
 *                           splat.ply after `veggie train --downscale 8 -n 1000`): its depth
 *                           complexity is the training's, not the random cube's. Prints forward and
 *                           backward ms per view (medians over the views of the per-view minimum
 *                           of R passes) and the tile work of the forward. */
#define _GNU_SOURCE /* sched_setaffinity */
#include <math.h>
#include <sched.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "core/gaussians.h"
#include "core/math3.h"
#include "core/pool.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "data/splat_ply.h"
#include "splat/raster.h"
#include "splat/raster_tape.h" /* the tape's intersection count */

/* A rasterizer of the given backend on pool (NULL: this thread); NULL when it cannot be made. */
static vw_raster *raster_on(vw_raster_backend backend, vw_pool *pool) {
    vw_raster_desc d = vw_raster_desc_defaults();
    d.backend = backend, d.pool = pool;
    vw_raster *r = NULL;
    vw_error err;
    if (vw_raster_new(&r, &d, &err) != VW_OK) fprintf(stderr, "bench_raster: %s\n", err.msg);
    return r;
}

static uint64_t rng_state = 12345;
static double uniform(void) {
    rng_state = rng_state * 6364136223846793005ULL + 1442695040888963407ULL;
    return (double)(rng_state >> 11) * (1.0 / 9007199254740992.0);
}

static double now_ms(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static double cpu_ms(void) { /* this process, all threads */
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void make_scene(vw_gaussians *g) {
    for (int i = 0; i < g->n; i++) {
        for (int k = 0; k < 3; k++)
            vw_means(g)[3 * i + k] = (float)(2 * uniform() - 1);
        for (int k = 0; k < 3; k++)
            vw_log_scales(g)[3 * i + k] = (float)(log(0.004) + uniform() * log(5.0));
        float *q = vw_quats(g) + 4 * i;
        for (int k = 0; k < 4; k++)
            q[k] = (float)(2 * uniform() - 1);
        q[0] += 1.0f;
        vw_opacity(g)[i] = (float)(4 * uniform() - 2);
        for (int k = 0; k < 3; k++)
            vw_sh_dc(g)[3 * i + k] = (float)(2 * uniform() - 1);
        for (int k = 0; k < 3 * VW_SH_REST_COEFFS; k++)
            vw_sh_rest(g)[(size_t)3 * VW_SH_REST_COEFFS * i + k] = (float)(0.2 * (2 * uniform() - 1));
    }
}

static void make_camera(vw_camera *cam, int width, int height) {
    memset(cam, 0, sizeof *cam);
    cam->width = width, cam->height = height;
    /* the cube (half-diagonal 1.73 at distance 4) fills the shorter side */
    cam->fx = cam->fy = 0.5 * (width < height ? width : height) / tan(0.45);
    cam->cx = 0.5 * width, cam->cy = 0.5 * height;
    cam->R[0] = cam->R[4] = cam->R[8] = 1;
    cam->t[2] = 4;
}

typedef struct timing {
    double fwd, bwd;         /* wall ms, medians */
    double fwd_min, bwd_min; /* wall ms, the fastest iteration */
    double cpu;              /* CPU ms of forward + backward, all threads, median */
    int visible;
} timing;

/* The median of v[0..n-1] (sorts v); *min gets the smallest. */
static double median_min(double *v, int n, double *min) {
    qsort(v, (size_t)n, sizeof(double), cmp_double);
    *min = v[0];
    return v[n / 2];
}

/* Pins the calling thread to CPU `cpu` (its 1-thread pool runs every task there), or lets it run
 * on any CPU of `all` when cpu < 0. */
static void pin(int cpu, const cpu_set_t *all) {
    cpu_set_t one;
    CPU_ZERO(&one);
    if (cpu >= 0) CPU_SET(cpu, &one);
    sched_setaffinity(0, sizeof(cpu_set_t), cpu >= 0 ? &one : all);
}

/* The i-th CPU of the set (i < CPU_COUNT), or -1. */
static int nth_cpu(const cpu_set_t *set, int i) {
    for (int c = 0; c < CPU_SETSIZE; c++)
        if (CPU_ISSET(c, set) && i-- == 0) return c;
    return -1;
}

/* Forward and backward on 1 and on 2 threads, the two alternating iteration by iteration on the
 * same tape (results do not depend on the thread count), so that a noisy neighbour on this shared
 * machine slows both alike; out[0] is 1 thread, out[1] 2. The 1-thread iterations are pinned to
 * each CPU in turn: the virtual CPUs here are not always equally fast (a 1-thread pass can take
 * 20-35% longer on one than on the other, enough to fake a 2.2x "scaling"), so the fastest
 * 1-thread iteration is the best single core's, the fair baseline. */
static int run_case(timing out[2], vw_gaussians *g, vw_gaussians *d, int width, int height, int iters) {
    vw_camera cam;
    make_camera(&cam, width, height);
    vw_pool *pools[2] = {vw_pool_new(1), vw_pool_new(2)};
    vw_raster *rs[2] = {raster_on(VW_RASTER_CPU, pools[0]), raster_on(VW_RASTER_CPU, pools[1])};
    vw_raster_tape *tape = rs[0] ? vw_raster_tape_new(rs[0]) : NULL; /* one tape for both handles */
    size_t px = (size_t)width * height;
    float *d_rgb = malloc(3 * px * sizeof(float)), *d_mean2d = malloc((size_t)g->n * 2 * sizeof(float));
    double *tm = malloc((size_t)6 * iters * sizeof(double)); /* [pool][fwd, bwd, cpu][iters] */
    int ok = pools[0] && pools[1] && rs[1] && tape && d_rgb && d_mean2d && tm;
    if (!ok) fprintf(stderr, "bench_raster: out of memory\n");
    for (size_t i = 0; ok && i < 3 * px; i++)
        d_rgb[i] = (float)(uniform() - 0.5) * 1e-3f;
    vw_raster_settings s = {3, {0, 0, 0}, 0, 0};
    vw_raster_out o;
    vw_error err;
    cpu_set_t all;
    int n_cpus = sched_getaffinity(0, sizeof all, &all) == 0 ? CPU_COUNT(&all) : 0;
    for (int it = -1; it < iters && ok; it++)
        for (int k = 0; k < 2 && ok; k++) {
            if (n_cpus > 1) pin(k == 0 ? nth_cpu(&all, (it + 1) % n_cpus) : -1, &all);
            double c0 = cpu_ms(), t0 = now_ms();
            if (vw_raster_forward(rs[k], &o, tape, g, &cam, &s, &err) != VW_OK) {
                fprintf(stderr, "bench_raster: %s\n", err.msg);
                ok = 0;
                break;
            }
            double t1 = now_ms(), c1 = cpu_ms();
            vw_gaussians_zero(d);
            memset(d_mean2d, 0, (size_t)g->n * 2 * sizeof(float));
            double c2 = cpu_ms(), t2 = now_ms();
            if (vw_raster_backward(rs[k], d, d_mean2d, d_rgb, NULL, tape, g, &err) != VW_OK) {
                fprintf(stderr, "bench_raster: %s\n", err.msg);
                ok = 0;
                break;
            }
            double t3 = now_ms(), c3 = cpu_ms();
            double *m = tm + (size_t)3 * iters * k;
            if (it >= 0) m[it] = t1 - t0, m[iters + it] = t3 - t2, m[2 * iters + it] = (c1 - c0) + (c3 - c2);
        }
    if (n_cpus > 1) pin(-1, &all);
    for (int k = 0; k < 2 && ok; k++) {
        double *m = tm + (size_t)3 * iters * k, unused;
        out[k].fwd = median_min(m, iters, &out[k].fwd_min);
        out[k].bwd = median_min(m + iters, iters, &out[k].bwd_min);
        out[k].cpu = median_min(m + 2 * iters, iters, &unused);
        out[k].visible = o.n_visible;
    }
    free(d_rgb), free(d_mean2d), free(tm);
    vw_raster_tape_free(tape);
    vw_raster_free(rs[0]), vw_raster_free(rs[1]);
    vw_pool_free(pools[0]), vw_pool_free(pools[1]);
    return ok;
}

static int bench(int n, int width, int height) {
    vw_gaussians g, d;
    vw_error err;
    if (vw_gaussians_init(&g, n, n, &err) != VW_OK || vw_gaussians_init(&d, n, n, &err) != VW_OK) {
        fprintf(stderr, "bench_raster: %s\n", err.msg);
        return 0;
    }
    make_scene(&g);
    /* enough iterations for a median, fewer for the big cases */
    double work = (double)n * 1e-6 + (double)width * height * 1e-6;
    int iters = work > 1.0 ? 5 : work > 0.3 ? 7 : 9;
    timing t[2];
    int ok = run_case(t, &g, &d, width, height, iters);
    if (ok)
        printf("| %8d | %4dx%-4d | %7.1f | %7.1f | %7.1f | %7.1f | %7.1f | %7.1f | %7.1f | %4.2fx | %4.2fx |\n", n,
               width, height, t[0].fwd, t[0].bwd, t[0].cpu, t[1].fwd, t[1].bwd, t[1].fwd + t[1].bwd, t[1].cpu,
               t[0].fwd_min / t[1].fwd_min, t[0].bwd_min / t[1].bwd_min);
    fflush(stdout);
    vw_gaussians_free(&g);
    vw_gaussians_free(&d);
    return ok;
}

/* The tiled forward against its plain twin, the double-precision reference (every pixel against
 * every Gaussian), one thread, the same scene. */
static int bench_reference(int n, int size) {
    vw_gaussians g;
    vw_error err;
    if (vw_gaussians_init(&g, n, n, &err) != VW_OK) return 0;
    make_scene(&g);
    vw_camera cam;
    make_camera(&cam, size, size);
    vw_raster *tiled = raster_on(VW_RASTER_CPU, NULL), *ref = raster_on(VW_RASTER_REFERENCE, NULL);
    vw_raster_tape *tape = tiled ? vw_raster_tape_new(tiled) : NULL, *ref_tape = ref ? vw_raster_tape_new(ref) : NULL;
    if (!tape || !ref_tape) return 0;
    vw_raster_settings s = {3, {0, 0, 0}, 0, 0};
    vw_raster_out o;
    double best_tiled = 1e30, best_ref = 1e30;
    for (int it = 0; it < 3; it++) {
        double t0 = now_ms();
        if (vw_raster_forward(tiled, &o, tape, &g, &cam, &s, &err) != VW_OK) return 0;
        double t1 = now_ms();
        if (vw_raster_forward(ref, &o, ref_tape, &g, &cam, &s, &err) != VW_OK) return 0;
        double t2 = now_ms();
        if (t1 - t0 < best_tiled) best_tiled = t1 - t0;
        if (t2 - t1 < best_ref) best_ref = t2 - t1;
    }
    printf("\nPlain twin, %d Gaussians at %dx%d, 1 thread (best of 3): tiled forward %.2f ms, double reference "
           "%.1f ms: %.0fx\n",
           n, size, size, best_tiled, best_ref, best_ref / best_tiled);
    vw_raster_tape_free(tape), vw_raster_tape_free(ref_tape);
    vw_raster_free(tiled), vw_raster_free(ref);
    vw_gaussians_free(&g);
    return 1;
}

/* One view: forward and backward, best of `repeat` passes each (wall ms), on the same tape. */
static int trained_view(double *fwd, double *bwd, long long *isect, const vw_gaussians *g, vw_gaussians *d,
                        const vw_camera *cam, int sh_degree, float *d_rgb, float *d_mean2d, vw_raster_tape *tape,
                        vw_raster *ras, int repeat) {
    vw_raster_settings s = {sh_degree, {0, 0, 0}, 0, 0};
    vw_raster_out o;
    vw_error err;
    *fwd = *bwd = 1e30;
    for (int r = 0; r < repeat; r++) {
        double t0 = now_ms();
        if (vw_raster_forward(ras, &o, tape, g, cam, &s, &err) != VW_OK) {
            fprintf(stderr, "bench_raster: %s\n", err.msg);
            return 0;
        }
        double t1 = now_ms();
        vw_gaussians_zero(d);
        memset(d_mean2d, 0, (size_t)g->n * 2 * sizeof(float));
        double t2 = now_ms();
        if (vw_raster_backward(ras, d, d_mean2d, d_rgb, NULL, tape, g, &err) != VW_OK) {
            fprintf(stderr, "bench_raster: %s\n", err.msg);
            return 0;
        }
        double t3 = now_ms();
        if (t1 - t0 < *fwd) *fwd = t1 - t0;
        if (t3 - t2 < *bwd) *bwd = t3 - t2;
    }
    *isect = tape->n_isect;
    return 1;
}

static int bench_trained(const char *ply, const char *data, int downscale, int max_views, int threads, int repeat) {
    vw_splat sp;
    vw_scene sc;
    vw_error err;
    if (vw_splat_read(&sp, ply, &err) != VW_OK || vw_scene_load(&sc, data, NULL, &err) != VW_OK) {
        fprintf(stderr, "bench_raster: %s\n", err.msg);
        return 0;
    }
    int n = sp.g.n, n_views = max_views > 0 && max_views < sc.n_views ? max_views : sc.n_views;
    vw_gaussians d;
    if (vw_gaussians_init(&d, n, n, &err) != VW_OK) return 0;
    vw_pool *pool = vw_pool_new(threads);
    vw_raster *ras = pool ? raster_on(VW_RASTER_CPU, pool) : NULL;
    vw_raster_tape *tape = ras ? vw_raster_tape_new(ras) : NULL;
    double *tf = malloc((size_t)n_views * sizeof *tf), *tb = malloc((size_t)n_views * sizeof *tb);
    float *d_mean2d = malloc((size_t)n * 2 * sizeof(float)), *d_rgb = NULL;
    if (!pool || !tape || !tf || !tb || !d_mean2d) return 0;
    long long isect_sum = 0;
    int w = 0, h = 0;
    double c0 = cpu_ms();
    for (int v = 0; v < n_views; v++) {
        vw_camera cam = sc.views[v].cam;
        if (downscale > 1) vw_camera_downscale(&cam, downscale);
        memset(&cam.dist, 0, sizeof cam.dist);
        if (cam.width * cam.height > w * h) {
            free(d_rgb);
            d_rgb = malloc((size_t)3 * cam.width * cam.height * sizeof(float));
            if (!d_rgb) return 0;
            for (size_t i = 0; i < (size_t)3 * cam.width * cam.height; i++)
                d_rgb[i] = (float)(uniform() - 0.5) * 1e-3f;
        }
        w = cam.width, h = cam.height;
        long long isect;
        if (!trained_view(&tf[v], &tb[v], &isect, &sp.g, &d, &cam, sp.sh_degree, d_rgb, d_mean2d, tape, ras, repeat))
            return 0;
        isect_sum += isect;
    }
    double cpu = cpu_ms() - c0;
    qsort(tf, (size_t)n_views, sizeof *tf, cmp_double);
    qsort(tb, (size_t)n_views, sizeof *tb, cmp_double);
    printf(
        "trained splat %s: %d Gaussians, SH degree %d, %d views of %s at %dx%d, %d threads, best of %d: forward %.2f "
        "ms, "
        "backward %.2f ms (medians over the views); %.0f tile intersections a view; %.2f CPU ms a forward + backward\n",
        ply, n, sp.sh_degree, n_views, data, w, h, vw_pool_threads(pool), repeat, tf[n_views / 2], tb[n_views / 2],
        (double)isect_sum / n_views, cpu / ((double)repeat * n_views));
    free(tf), free(tb), free(d_mean2d), free(d_rgb);
    vw_raster_tape_free(tape);
    vw_raster_free(ras);
    vw_pool_free(pool);
    vw_gaussians_free(&d);
    vw_splat_free(&sp);
    vw_scene_free(&sc);
    return 1;
}

int main(int argc, char **argv) {
    const char *ply = NULL, *data = NULL;
    int downscale = 1, views = 0, threads = 2, repeat = 3;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--splat"))
            ply = argv[i + 1];
        else if (!strcmp(argv[i], "--scene"))
            data = argv[i + 1];
        else if (!strcmp(argv[i], "--downscale"))
            downscale = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--views"))
            views = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--threads"))
            threads = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--repeat"))
            repeat = atoi(argv[i + 1]);
    }
    if (ply || data) {
        if (!ply || !data || downscale < 1 || repeat < 1) {
            fprintf(stderr, "usage: bench_raster --splat PLY --scene DATA [--downscale F] [--views K] [--threads N] "
                            "[--repeat R]\n");
            return 2;
        }
        return bench_trained(ply, data, downscale, views, threads, repeat) ? 0 : 1;
    }
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    if (argc > 1 && !quick) {
        fprintf(stderr, "usage: bench_raster [--quick]\n");
        return 2;
    }
    double load[3] = {0, 0, 0};
    FILE *f = fopen("/proc/loadavg", "r");
    if (f) {
        if (fscanf(f, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = load[1] = load[2] = 0;
        fclose(f);
    }
    printf("Rasterizer ms per iteration (median; the 1T/2T ratios of the fastest), SH degree 3, %d online CPUs, load "
           "average %.1f at start\n\n",
           vw_cpu_count(), load[0]);
    printf("| Gaussians | image | fwd 1T | bwd 1T | CPU 1T | fwd 2T | bwd 2T | total 2T | CPU 2T | fwd 1T/2T | bwd "
           "1T/2T |\n");
    printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    const int quick_n[] = {10000, 30000}, quick_r[] = {100, 200};
    const int full_n[] = {100000, 300000, 1000000}, full_r[] = {200, 400, 800};
    int nn = quick ? 2 : 3, nr = quick ? 2 : 3;
    for (int i = 0; i < nn; i++)
        for (int j = 0; j < nr; j++) {
            int n = quick ? quick_n[i] : full_n[i], r = quick ? quick_r[j] : full_r[j];
            if (!bench(n, r, r)) return 1;
        }
    if (!bench_reference(quick ? 500 : 2000, quick ? 64 : 128)) return 1;
    if (!quick) {
        printf("\n| Gaussians | image | fwd 1T | bwd 1T | CPU 1T | fwd 2T | bwd 2T | total 2T | CPU 2T | fwd 1T/2T | "
               "bwd 1T/2T |\n");
        printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        /* OpenSplat's fox settings (docs/benchmarks.md): portrait 134x239 with ~25k, 269x479 with ~28k Gaussians */
        if (!bench(25000, 134, 239) || !bench(28000, 269, 479)) return 1;
    }
    return 0;
}
