/* bench_fox: the fox at OpenSplat's two settings (issue 3, FACTS.md): downscale 8 (135x240 here;
 * OpenSplat reports 134x239) and downscale 4 (270x480; 269x479), starting from fox/points3D.ply,
 * 1000 steps, 2 threads. Prints ms/step (wall and process CPU), the Gaussian count, held-out PSNR
 * and SSIM (every 8th image), peak memory and memory per Gaussian beyond the images.
 * Each setting runs in its own process so that peak memory is its own.
 *
 *   bench_fox [DATA_DIR (default ../shared/data)] [--downscale F] [--iterations N] [--threads N]
 *             [--densify-until N (default: veggie train's, half the run)]
 *             [--sh-degree-every N (default: veggie train's, a thirtieth of a short run)] [--veggie]
 */
#include <sys/wait.h>

#include "bench_train_common.h"
#include "data/splat_ply.h"
#include "train/init.h"
#include "veggie/catalog.h"

static int run_setting(const char *root, int downscale, int iterations, int threads, int veggie, int densify_until,
                       int sh_every) {
    char path[4096], ply[4096];
    snprintf(path, sizeof path, "%s/fox", root);
    snprintf(ply, sizeof ply, "%s/fox/points3D.ply", root);
    vw_pool *pool = vw_pool_new(threads);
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
    vw_train_options o = {.iterations = iterations, .checkpoint_every = -1, .use_veggie = veggie, .catalog = veggie ? &cat : NULL};
    /* veggie train's own schedule: a 1000-step run refines from step 200 to 500 (a fifth and half of
     * the run), which reaches about OpenSplat's Gaussian count (~25k); --densify-until N overrides */
    if (densify_until) o.densify.stop_step = densify_until;
    o.sh_degree_every = sh_every; /* 0: veggie train's (a thirtieth of a short run) */
    vw_trainer t;
    if (vw_trainer_init(&t, &o, &b.data, &init, pool, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("fox downscale %d: refine every %d steps after %d up to %d, means' rate decaying over %d steps, SH degree +1 every "
           "%d steps\n", downscale, t.opt.densify.refine_every, t.opt.densify.start_step, t.opt.densify.stop_step,
           t.opt.lr_means_steps, t.opt.sh_degree_every);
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
           wall * 1000 / iterations, cpu * 1000 / iterations, cpu / wall, init.n, t.params.n, (double)g_sum / iterations,
           g_max, ev.mean_psnr, ev.mean_ssim, ev.n, peak, (peak - rss0) * 1048576.0 / g_max);
    bench_print_phases(&t);
    fflush(stdout);
    vw_eval_result_free(&ev);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_points_free(&pts);
    if (veggie) vw_catalog_free(&cat);
    bench_free(&b);
    vw_pool_free(pool);
    return 0;
}

int main(int argc, char **argv) {
    const char *root = "../shared/data";
    int downscale = 0, iterations = 1000, threads = 2, veggie = 0, densify_until = 0, sh_every = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--downscale") && i + 1 < argc) downscale = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--iterations") && i + 1 < argc) iterations = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc) threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--densify-until") && i + 1 < argc) densify_until = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--sh-degree-every") && i + 1 < argc) sh_every = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--veggie")) veggie = 1;
        else if (argv[i][0] != '-') root = argv[i];
        else {
            fprintf(stderr, "usage: bench_fox [DATA_DIR] [--downscale F] [--iterations N] [--threads N] [--densify-until N] [--sh-degree-every N] [--veggie]\n");
            return 2;
        }
    }
    vw_log_set(NULL, NULL);
    const int settings[2] = {8, 4};
    for (int k = 0; k < 2; k++) {
        int ds = downscale ? downscale : settings[k];
        pid_t pid = fork();
        if (pid == 0) _exit(run_setting(root, ds, iterations, threads, veggie, densify_until, sh_every));
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) return 1;
        if (downscale) break;
    }
    return 0;
}
