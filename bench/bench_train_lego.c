/* bench_train_lego: quality against time on the lego (NeRF-synthetic, 400x400 as stored): train on
 * its train split, evaluate on its test views (all 200 by default), and print the PSNR / SSIM curve
 * against wall time and step. Starts from random points (the dataset has none), as 3DGS does.
 *
 *   bench_train_lego [DATA_DIR (default ../shared/data)] [--minutes M (10)] [--iterations N (30000:
 *       the schedule's length)] [--eval-every N (500)] [--eval-views N (200)] [--downscale F (1)]
 *       [--threads N (2)] [--init-random N (100000)] [--background R G B (1 1 1)] [--veggie]
 *       [--prune-opacity A] [--reset-opacity A] [--densify-grad G] [--max-gaussians N]
 *       (the last four: veggie train's defaults unless given; 3DGS's own are 0.005, 0.01, 0.0002)
 * Stops at --iterations or after --minutes of training, whichever comes first.
 */
#include "bench_train_common.h"
#include "train/init.h"
#include "veggie/catalog.h"

int main(int argc, char **argv) {
    const char *root = "../shared/data";
    double minutes = 10;
    int iterations = 30000, eval_every = 500, eval_views = 200, downscale = 1, threads = 2, n_random = 100000,
        veggie = 0;
    float bg[3] = {1, 1, 1};
    vw_train_options o;
    vw_train_defaults(&o);
    vw_densify_options dens = o.densify; /* the run's length schedules its start and stop */
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--minutes") && i + 1 < argc)
            minutes = atof(argv[++i]);
        else if (!strcmp(argv[i], "--iterations") && i + 1 < argc)
            iterations = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--eval-every") && i + 1 < argc)
            eval_every = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--eval-views") && i + 1 < argc)
            eval_views = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--downscale") && i + 1 < argc)
            downscale = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--init-random") && i + 1 < argc)
            n_random = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--background") && i + 3 < argc) {
            for (int k = 0; k < 3; k++)
                bg[k] = (float)atof(argv[++i]);
        } else if (!strcmp(argv[i], "--veggie"))
            veggie = 1;
        else if (!strcmp(argv[i], "--prune-opacity") && i + 1 < argc)
            dens.prune_opacity = (float)atof(argv[++i]);
        else if (!strcmp(argv[i], "--reset-opacity") && i + 1 < argc)
            dens.reset_opacity = (float)atof(argv[++i]);
        else if (!strcmp(argv[i], "--densify-grad") && i + 1 < argc)
            dens.grad_threshold = (float)atof(argv[++i]);
        else if (!strcmp(argv[i], "--max-gaussians") && i + 1 < argc)
            dens.max_gaussians = atoi(argv[++i]);
        else if (argv[i][0] != '-')
            root = argv[i];
        else {
            fprintf(stderr,
                    "usage: bench_train_lego [DATA_DIR] [--minutes M] [--iterations N] [--eval-every N] "
                    "[--eval-views N] [--downscale F] [--threads N] [--init-random N] [--background R G B] [--veggie] "
                    "[--prune-opacity A] [--reset-opacity A] [--densify-grad G] [--max-gaussians N]\n");
            return 2;
        }
    }
    vw_log_set(NULL, NULL);
    char path[4096];
    snprintf(path, sizeof path, "%s/nerf_synthetic_lego_400", root);
    vw_pool *pool = vw_pool_new(threads);
    bench_data b;
    if (bench_load(&b, path, downscale, bg, pool)) return 1;
    vw_error err;
    /* 3DGS's random init for synthetic scenes: a cube of half-side 1.3 around the origin */
    vw_rng rng;
    vw_rng_seed(&rng, 0, 1);
    const float lo[3] = {-1.3f, -1.3f, -1.3f}, hi[3] = {1.3f, 1.3f, 1.3f};
    vw_gaussians init;
    if (vw_init_random(&init, n_random, lo, hi, n_random, &rng, &err) != VW_OK) return 1;
    vw_catalog cat;
    memset(&cat, 0, sizeof cat);
    if (veggie && vw_catalog_builtin(&cat, &err) != VW_OK) return 1;
    o.iterations = iterations, o.checkpoint_every = -1;
    o.use_veggie = veggie, o.catalog = veggie ? &cat : NULL;
    o.densify = dens;
    memcpy(o.background, bg, sizeof o.background);
    double rss0 = bench_rss_mb();
    if (!bench_reset_peak()) fprintf(stderr, "warning: cannot reset the peak RSS: it includes the loading's\n");
    vw_trainer t;
    if (vw_trainer_init(&t, &o, &b.data, &init, pool, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    if (eval_views < t.n_eval) t.n_eval = eval_views; /* the first N test views */
    printf("lego %dx%d, %d train / %d test views evaluated, %d threads, %d random points, schedule %d steps, budget "
           "%.1f min\n",
           b.cams[0].width, b.cams[0].height, t.n_train, t.n_eval, vw_pool_threads(pool), n_random, iterations,
           minutes);
    printf("densify: threshold %g, prune below opacity %g, reset to %g every %d steps before %d, cap %d\n",
           t.opt.densify.grad_threshold, t.opt.densify.prune_opacity, t.opt.densify.reset_opacity,
           t.opt.densify.reset_every, t.opt.densify.stop_step, t.opt.densify.max_gaussians);
    printf("%8s %10s %10s %10s %9s %8s %10s\n", "step", "train_s", "cpu_s", "gaussians", "psnr_dB", "ssim", "ms/step");
    double c0 = bench_cpu_seconds();
    long last_step = 0;
    double last_s = 0;
    int g_max = 0;
    for (;;) {
        int done = t.step >= iterations || t.seconds >= minutes * 60;
        if (t.step > 0 && (t.step % eval_every == 0 || done)) {
            vw_eval_result ev;
            if (vw_trainer_eval(&ev, &t, NULL, &err) != VW_OK) {
                fprintf(stderr, "%s\n", err.msg);
                return 1;
            }
            printf("%8ld %10.1f %10.1f %10d %9.2f %8.4f %10.1f\n", t.step, t.seconds, bench_cpu_seconds() - c0,
                   t.params.n, ev.mean_psnr, ev.mean_ssim, (t.seconds - last_s) * 1000 / (double)(t.step - last_step));
            fflush(stdout);
            last_step = t.step;
            last_s = t.seconds;
            vw_eval_result_free(&ev);
        }
        if (done) break;
        if (vw_trainer_step(&t, &err) != VW_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
        if (t.params.n > g_max) g_max = t.params.n;
    }
    double peak = bench_peak_rss_mb();
    printf("peak RSS %.0f MB, %.0f bytes per Gaussian beyond the images (max %d Gaussians)\n", peak,
           (peak - rss0) * 1048576.0 / (g_max ? g_max : 1), g_max);
    bench_print_phases(&t);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    if (veggie) vw_catalog_free(&cat);
    bench_free(&b);
    vw_pool_free(pool);
    return 0;
}
