/* bench_fox: the fox at OpenSplat's two settings (docs/benchmarks.md): downscale 8 (135x240 here;
 * OpenSplat reports 134x239, ~25k Gaussians) and downscale 4 (270x480; 269x479, ~28k), starting
 * from fox/points3D.ply, 1000 steps, 2 threads. Prints ms/step (wall and process CPU), the
 * Gaussian count, held-out PSNR and SSIM (every 8th image), peak memory and memory per Gaussian
 * beyond the images.
 *
 * The same Gaussian count as OpenSplat: --max-gaussians is its count at each setting, and
 * refinement goes on to step 900 (OpenSplat refines every 100 steps through such a run), so once the
 * cap binds a refinement prunes and spends what it freed on the largest gradients. The held-out
 * PSNR of a 1000-step run moves by tenths of a dB with any last-bit change (docs/benchmarks.md), so each
 * setting runs with --seeds K seeds (0..K-1: the training views' order) and the summary gives the
 * mean and the range. Each run is its own process, so that peak memory is its own.
 *
 *   bench_fox [DATA_DIR (default ../shared/data)] [--downscale F] [--iterations N] [--threads N]
 *             [--densify-until N (default 900; 0: veggie train's, half the run)]
 *             [--sh-degree-every N (default: veggie train's, a thirtieth of a short run)]
 *             [--max-gaussians N (default OpenSplat's count; 0: veggie train's)] [--seeds K (3)] [--veggie]
 */
#include <sys/wait.h>

#include "bench_train_common.h"
#include "data/ply_points.h"
#include "train/init.h"
#include "veggie/catalog.h"

#define FOX_DENSIFY_UNTIL 900
#define FOX_MAX_SEEDS 16

typedef struct fox_options {
    int iterations, threads, veggie, densify_until, sh_every, max_gaussians, seeds;
} fox_options;

/* What a run hands back to the parent for the summary. */
typedef struct fox_result {
    double ms_wall, ms_cpu, psnr, ssim;
    int n_final;
} fox_result;

static int run_setting(const char *root, int downscale, int max_gaussians, uint64_t seed, const fox_options *fo,
                       fox_result *res) {
    int iterations = fo->iterations, veggie = fo->veggie;
    char path[4096], ply[4096];
    snprintf(path, sizeof path, "%s/fox", root);
    snprintf(ply, sizeof ply, "%s/fox/points3D.ply", root);
    vw_pool *pool = vw_pool_new(fo->threads);
    const float bg[3] = {0, 0, 0};
    bench_data b;
    if (bench_load(&b, path, downscale, bg, pool)) return 1;
    vw_error err;
    vw_points pts;
    if (vw_points_read(&pts, ply, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    vw_gaussians init;
    if (vw_init_from_points(&init, pts.xyz, pts.rgb, pts.n, pts.n, &err) != VW_OK) return 1;
    vw_catalog cat;
    memset(&cat, 0, sizeof cat);
    if (veggie && vw_catalog_builtin(&cat, &err) != VW_OK) return 1;
    double rss0 = bench_rss_mb();
    if (!bench_reset_peak()) fprintf(stderr, "warning: cannot reset the peak RSS: it includes the loading's\n");
    vw_train_options o;
    vw_train_defaults(&o);
    o.iterations = iterations, o.seed = seed, o.checkpoint_every = -1;
    o.use_veggie = veggie, o.catalog = veggie ? &cat : NULL;
    o.densify.stop_step = fo->densify_until;                        /* 0: veggie train's, half the run */
    if (max_gaussians > 0) o.densify.max_gaussians = max_gaussians; /* 0: veggie train's */
    o.sh_degree_every = fo->sh_every;                               /* 0: veggie train's (a thirtieth of a short run) */
    vw_trainer t;
    if (vw_trainer_init(&t, &o, &b.data, &init, pool, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("fox downscale %d, seed %llu: refine every %d steps after %d up to %d (at most %d Gaussians), means' rate "
           "decaying over %d steps, SH degree +1 every %d steps\n",
           downscale, (unsigned long long)seed, t.opt.densify.refine_every, t.opt.densify.start_step,
           t.opt.densify.stop_step, t.opt.densify.max_gaussians, t.opt.lr_means_steps, t.opt.sh_degree_every);
    double c0 = bench_cpu_seconds(), w0 = vw_time_now();
    long g_sum = 0;
    int g_max = 0;
    for (int s = 0; s < iterations; s++) {
        if (vw_trainer_step(&t, &err) != VW_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        g_sum += t.params.n;
        if (t.params.n > g_max) g_max = t.params.n;
    }
    double wall = vw_time_now() - w0, cpu = bench_cpu_seconds() - c0;
    vw_eval_result ev;
    if (vw_trainer_eval(&ev, &t, NULL, &err) != VW_OK) return 1;
    double peak = bench_peak_rss_mb();
    printf("fox %dx%d (downscale %d), %d threads, %d steps%s: %.1f ms/step wall, %.1f ms/step CPU (%.2f cores busy); "
           "Gaussians %d -> %d (mean %.0f, max %d); held-out PSNR %.2f dB, SSIM %.4f (%d views); peak RSS %.0f MB, "
           "%.0f bytes per Gaussian beyond the images\n",
           b.cams[0].width, b.cams[0].height, downscale, vw_pool_threads(pool), iterations, veggie ? ", veggie on" : "",
           wall * 1000 / iterations, cpu * 1000 / iterations, cpu / wall, init.n, t.params.n,
           (double)g_sum / iterations, g_max, ev.mean_psnr, ev.mean_ssim, ev.n, peak,
           (peak - rss0) * 1048576.0 / g_max);
    bench_print_phases(&t);
    fflush(stdout);
    *res = (fox_result){wall * 1000 / iterations, cpu * 1000 / iterations, ev.mean_psnr, ev.mean_ssim, t.params.n};
    vw_eval_result_free(&ev);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_points_free(&pts);
    if (veggie) vw_catalog_free(&cat);
    bench_free(&b);
    vw_pool_free(pool);
    return 0;
}

/* One run in a child process (its own peak memory), its result through a pipe. */
static int run_child(const char *root, int ds, int cap, uint64_t seed, const fox_options *fo, fox_result *r) {
    int fd[2];
    if (pipe(fd)) return 1;
    fflush(stdout);
    pid_t pid = fork();
    if (pid == 0) {
        close(fd[0]);
        fox_result res;
        int rc = run_setting(root, ds, cap, seed, fo, &res);
        if (!rc && write(fd[1], &res, sizeof res) != (ssize_t)sizeof res) rc = 1;
        _exit(rc);
    }
    close(fd[1]);
    ssize_t got = pid > 0 ? read(fd[0], r, sizeof *r) : -1;
    close(fd[0]);
    int status = 0;
    if (pid > 0) waitpid(pid, &status, 0);
    return pid <= 0 || got != (ssize_t)sizeof *r || !WIFEXITED(status) || WEXITSTATUS(status) != 0;
}

static void print_summary(const fox_result *r, int n, int ds) {
    double wall = 0, cpu = 0, psnr = 0, ssim = 0, lo = 1e30, hi = -1e30, wmin = 1e30;
    int g_lo = r[0].n_final, g_hi = r[0].n_final;
    for (int i = 0; i < n; i++) {
        wall += r[i].ms_wall / n, cpu += r[i].ms_cpu / n, psnr += r[i].psnr / n, ssim += r[i].ssim / n;
        if (r[i].psnr < lo) lo = r[i].psnr;
        if (r[i].psnr > hi) hi = r[i].psnr;
        if (r[i].ms_wall < wmin) wmin = r[i].ms_wall;
        if (r[i].n_final < g_lo) g_lo = r[i].n_final;
        if (r[i].n_final > g_hi) g_hi = r[i].n_final;
    }
    printf(
        "SUMMARY fox downscale %d over %d seeds: %.1f ms/step wall (fastest %.1f), %.1f ms/step CPU; final Gaussians "
        "%d to %d; held-out PSNR %.2f dB (%.2f to %.2f), SSIM %.4f\n\n",
        ds, n, wall, wmin, cpu, g_lo, g_hi, psnr, lo, hi, ssim);
    fflush(stdout);
}

int main(int argc, char **argv) {
    const char *root = "../shared/data";
    int downscale = 0;
    fox_options fo = {
        .iterations = 1000, .threads = 2, .densify_until = FOX_DENSIFY_UNTIL, .max_gaussians = -1, .seeds = 3};
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--downscale") && i + 1 < argc)
            downscale = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--iterations") && i + 1 < argc)
            fo.iterations = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            fo.threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--densify-until") && i + 1 < argc)
            fo.densify_until = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--sh-degree-every") && i + 1 < argc)
            fo.sh_every = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--max-gaussians") && i + 1 < argc)
            fo.max_gaussians = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--seeds") && i + 1 < argc)
            fo.seeds = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--veggie"))
            fo.veggie = 1;
        else if (argv[i][0] != '-')
            root = argv[i];
        else {
            fprintf(stderr,
                    "usage: bench_fox [DATA_DIR] [--downscale F] [--iterations N] [--threads N] [--densify-until N] "
                    "[--sh-degree-every N] [--max-gaussians N] [--seeds K (1..%d)] [--veggie]\n",
                    FOX_MAX_SEEDS);
            return 2;
        }
    }
    if (fo.seeds < 1 || fo.seeds > FOX_MAX_SEEDS) {
        fprintf(stderr, "bench_fox: --seeds must be 1..%d\n", FOX_MAX_SEEDS);
        return 2;
    }
    vw_log_set(NULL, NULL);
    /* OpenSplat's settings (docs/benchmarks.md): downscale 8 with ~25k Gaussians, downscale 4 with ~28k */
    const int settings[2] = {8, 4}, opensplat_count[2] = {25000, 28000};
    for (int k = 0; k < 2; k++) {
        int ds = downscale ? downscale : settings[k];
        int cap = fo.max_gaussians >= 0 ? fo.max_gaussians : opensplat_count[ds >= 8 ? 0 : 1];
        fox_result r[FOX_MAX_SEEDS];
        for (int seed = 0; seed < fo.seeds; seed++)
            if (run_child(root, ds, cap, (uint64_t)seed, &fo, &r[seed])) return 1;
        print_summary(r, fo.seeds, ds);
        if (downscale) break;
    }
    return 0;
}
