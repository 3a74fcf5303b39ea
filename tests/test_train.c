/* Tests of src/train/train.c and checkpoint.c on a tiny scene made here: the whole loss's gradient
 * (loss backward through the rasterizer's backward) against central differences for every
 * parameter group; a run interrupted by a checkpoint and resumed equals the uninterrupted run bit
 * for bit; damaged checkpoints are refused with a clear message; the schedule a run's length resolves to. */
#include <stdio.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "train_fixtures.h"
#include "vw_test.h"

/* Loss of g rendered through cam against photo, in double from the float render (the oracle SSIM
 * and L1), so that differences of it resolve small changes; the analytic gradient when d_g is given
 * (the trainer's float loss backward, then the rasterizer's backward). */
static double whole_loss(vw_gaussians *d_g, const vw_gaussians *g, const vw_camera *cam, const vw_image *photo,
                         int sh_degree) {
    static vw_raster *raster;
    static vw_raster_tape *tape;
    static vw_loss_tape lt;
    vw_error err;
    if (!tape) {
        vw_raster_desc rd = vw_raster_desc_defaults();
        if (vw_raster_new(&raster, &rd, &err) != VW_OK || !(tape = vw_raster_tape_new(raster))) return NAN;
        vw_loss_tape_init(&lt);
    }
    vw_raster_settings rs = {.sh_degree = sh_degree, .background = {0.1f, 0.2f, 0.3f}};
    vw_raster_out out;
    if (vw_raster_forward(raster, &out, tape, g, cam, &rs, &err) != VW_OK) return NAN;
    int w = cam->width, h = cam->height;
    double l1 = 0;
    for (int i = 0; i < w * h * 3; i++)
        l1 += fabs((double)out.rgb[i] - photo->rgb[i]);
    l1 /= (double)w * h * 3;
    double loss =
        (1 - VW_LOSS_SSIM_LAMBDA) * l1 + VW_LOSS_SSIM_LAMBDA * (1 - vw_ssim_reference(out.rgb, photo->rgb, w, h));
    if (d_g) {
        vw_loss_value lv;
        if (vw_loss_forward(&lv, &lt, out.rgb, photo->rgb, w, h, VW_LOSS_SSIM_LAMBDA, NULL, &err) != VW_OK) return NAN;
        float *d_rgb = malloc(sizeof(float) * 3 * w * h);
        vw_loss_backward(d_rgb, &lt, NULL);
        vw_gaussians_zero(d_g);
        if (vw_raster_backward(raster, d_g, NULL, d_rgb, NULL, tape, g, &err) != VW_OK) vw_gaussians_zero(d_g);
        free(d_rgb);
    }
    return loss;
}

#define SCALE 0.25f /* about 2 px: most of each Gaussian away from the 1/255 cut-off */
#define EPS 3e-4f
static void test_whole_loss_gradient(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 40, 2, 24, 5) == 0);
    vw_gaussians g, d_g;
    VW_REQUIRE(fixture_init(&g, &f, 12, 0.08f, 3) == 0);
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&d_g, g.n, g.n, &err), &err);
    vw_rng rng;
    vw_rng_seed(&rng, 11, 1);
    for (int i = 0; i < g.n; i++) {
        for (int a = 0; a < 3; a++)
            vw_log_scales(&g)[3 * i + a] = logf(SCALE) + 0.3f * vw_rng_normal(&rng);
        for (int a = 0; a < 4; a++)
            vw_quats(&g)[4 * i + a] = vw_rng_normal(&rng);
        vw_opacity(&g)[i] = vw_logitf(0.3f + 0.3f * vw_rng_uniform(&rng));
        for (int a = 0; a < 3; a++)
            vw_sh_dc(&g)[3 * i + a] = 0.8f * vw_rng_normal(&rng);
        for (int a = 0; a < 9; a++)
            vw_sh_rest(&g)[45 * i + a] = 0.2f * vw_rng_normal(&rng);
    }
    const vw_camera *cam = &f.cams[0];
    double l0 = whole_loss(&d_g, &g, cam, &f.images[1], 1);
    VW_REQUIRE(isfinite(l0));
    int checked = 0, bad = 0, one_sided = 0;
    for (int k = 0; k < VW_G_COUNT; k++) {
        int w = k == VW_G_SH_REST ? 9 : vw_group_width[k]; /* degree 1 uses 3 of the 15 coefficients */
        double max_rel = 0;
        for (int i = 0; i < g.n; i++)
            for (int j = 0; j < w; j++) {
                float *p = g.group[k] + (size_t)i * vw_group_width[k] + j, p0 = *p;
                /* A piecewise-smooth loss (alpha skipped under 1/255, tiles, the L1 kink): a jump
                 * lies on one side of p0, so the central or one of the one-sided differences holds. */
                float eps = EPS;
                *p = p0 + eps;
                float up = *p;
                double lp = whole_loss(NULL, &g, cam, &f.images[1], 1);
                *p = p0 - eps;
                float dn = *p;
                double lm = whole_loss(NULL, &g, cam, &f.images[1], 1);
                *p = p0;
                double fd = (lp - lm) / ((double)up - dn);
                double fd_r = (lp - l0) / ((double)up - p0), fd_l = (l0 - lm) / ((double)p0 - dn);
                double an = d_g.group[k][(size_t)i * vw_group_width[k] + j];
                double tol = 0.02 * fmax(fabs(fd), fabs(an)) + 1e-5;
                checked++;
                int ok = fabs(fd - an) <= tol;
                if (!ok && (fabs(fd_r - an) <= tol || fabs(fd_l - an) <= tol)) {
                    ok = 1;
                    one_sided++;
                }
                if (!ok) {
                    bad++;
                    if (bad <= 10)
                        printf("  %s[%d][%d]: analytic %.6g, fd %.6g (right %.6g, left %.6g)\n", vw_group_name[k], i, j,
                               an, fd, fd_r, fd_l);
                }
                double best = fabs(fd - an) < fabs(fd_r - an) ? fd : fd_r;
                best = fabs(best - an) < fabs(fd_l - an) ? best : fd_l;
                double rel = fabs(best - an) / (fmax(fabs(best), fabs(an)) + 1e-6);
                if (rel > max_rel && fabs(best) > 1e-4) max_rel = rel;
            }
        printf("  %-10s max relative difference %.2e (best of central/one-sided, |fd| > 1e-4)\n", vw_group_name[k],
               max_rel);
    }
    printf("  %d of %d entries outside tolerance, %d held one-sided only\n", bad, checked, one_sided);
    VW_CHECK_INT(bad, 0);
    vw_gaussians_free(&g);
    vw_gaussians_free(&d_g);
    fixture_free(&f);
}

static void resume_options(vw_train_options *o) {
    vw_train_defaults(o);
    o->use_veggie = 0;
    o->iterations = 700;
    o->seed = 17;
    o->sh_degree_every = 200;
    o->densify.start_step = 100;
    o->densify.stop_step = 600;
    o->densify.reset_every = 300;
    o->densify.grad_threshold = 1e-4f;
    o->checkpoint_every = -1;
    o->metrics_every = 50;
}

static void test_resume_is_exact(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 60, 10, 32, 8) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 80, 0.05f, 4) == 0);
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    vw_train_options o;
    resume_options(&o);
    vw_trainer a, b, c;
    VW_REQUIRE_OK(vw_trainer_init(&a, &o, &f.data, &init, pool, &err), &err);
    VW_REQUIRE_OK(vw_trainer_run(&a, &err), &err);
    VW_CHECK_INT(a.step, 700);

    const char *dir = vw_test_tmpdir("test_train/resume");
    VW_REQUIRE(dir);
    o.run_dir = dir;
    o.stop_after = 350;
    VW_REQUIRE_OK(vw_trainer_init(&b, &o, &f.data, &init, pool, &err), &err);
    VW_REQUIRE_OK(vw_trainer_run(&b, &err), &err);
    VW_CHECK_INT(b.step, 350);
    vw_trainer_free(&b);

    char path[4096];
    vw_path_join(path, sizeof path, dir, "checkpoint.bin", NULL);
    o.stop_after = 0;
    vw_gaussians empty;
    VW_REQUIRE_OK(vw_gaussians_init(&empty, 0, 1, &err), &err);
    VW_REQUIRE_OK(vw_trainer_init(&c, &o, &f.data, &empty, NULL, &err), &err);
    VW_REQUIRE_OK(vw_checkpoint_read(&c, path, &err), &err);
    VW_CHECK_INT(c.step, 350);
    VW_REQUIRE_OK(vw_trainer_run(&c, &err), &err);
    VW_CHECK_INT(c.step, 700);
    VW_REQUIRE(a.params.n == c.params.n);
    VW_CHECK(a.params.n != init.n); /* densification ran: the test covers it */
    int same = 1;
    for (int k = 0; k < VW_G_COUNT; k++) {
        size_t bytes = (size_t)a.params.n * vw_group_width[k] * sizeof(float);
        same &= memcmp(a.params.group[k], c.params.group[k], bytes) == 0;
        same &= memcmp(a.adam.m.group[k], c.adam.m.group[k], bytes) == 0;
        same &= memcmp(a.adam.v.group[k], c.adam.v.group[k], bytes) == 0;
    }
    VW_CHECK(same);
    VW_CHECK(a.rng.state == c.rng.state);
    VW_CHECK_INT(a.n_metrics, c.n_metrics);
    for (int r = 0; r < a.n_metrics && r < c.n_metrics; r++)
        VW_CHECK(a.metrics[r].loss == c.metrics[r].loss);
    printf("  %d -> %d Gaussians, last loss %.4f, PSNR %.2f dB\n", init.n, a.params.n, a.last.loss, a.last.psnr);
    vw_trainer_free(&a);
    vw_trainer_free(&c);
    vw_gaussians_free(&init);
    vw_gaussians_free(&empty);
    vw_pool_free(pool);
    fixture_free(&f);
}

static void test_damaged_checkpoints(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 20, 3, 16, 2) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 20, 0.05f, 4) == 0);
    vw_error err;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = 5, o.checkpoint_every = -1;
    const char *dir = vw_test_tmpdir("test_train/damaged");
    VW_REQUIRE(dir);
    o.run_dir = dir;
    vw_trainer t;
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, NULL, &err), &err);
    VW_REQUIRE_OK(vw_trainer_run(&t, &err), &err);
    char path[4096], bad[4096];
    vw_path_join(path, sizeof path, dir, "checkpoint.bin", NULL);
    vw_path_join(bad, sizeof bad, dir, "bad.bin", NULL);
    char *data;
    size_t size;
    VW_REQUIRE_OK(vw_read_file(&data, &size, path, 0, &err), &err);
    data[size / 2] ^= 0x10;
    VW_REQUIRE_OK(vw_write_file(bad, data, size, &err), &err);
    VW_CHECK_FAILS(vw_checkpoint_read(&t, bad, &err), &err, VW_ERR_FORMAT, "checksum");
    data[size / 2] ^= 0x10;
    VW_REQUIRE_OK(vw_write_file(bad, data, size - 9, &err), &err);
    VW_CHECK_FAILS(vw_checkpoint_read(&t, bad, &err), &err, VW_ERR_FORMAT, "truncated");
    VW_REQUIRE_OK(vw_write_file(bad, "hello world, not a checkpoint", 29, &err), &err);
    VW_CHECK_FAILS(vw_checkpoint_read(&t, bad, &err), &err, VW_ERR_FORMAT, "not a veggie checkpoint");
    VW_CHECK_FAILS(vw_checkpoint_read(&t, "/nonexistent/ckpt.bin", &err), &err, VW_ERR_IO, "/nonexistent/ckpt.bin");
    VW_REQUIRE_OK(vw_checkpoint_read(&t, path, &err), &err);
    VW_CHECK_INT(t.step, 5);
    vw_path_join(path, sizeof path, dir, "metrics.csv", NULL);
    VW_CHECK(vw_path_is_file(path));
    free(data);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    fixture_free(&f);
}

/* The schedule scales with a short run and is 3DGS's for 30000 steps; explicit values stay. */
static void test_schedule_defaults(void) {
    const struct {
        int iterations, from, until, lr_steps, sh_every;
    } cases[] = {{1000, 200, 500, 30000, 33},
                 {3000, 500, 1500, 30000, 100},
                 {30000, 500, 15000, 30000, 1000},
                 {60000, 500, 15000, 60000, 1000}};
    for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        vw_train_options o;
        vw_train_defaults(&o);
        o.iterations = cases[k].iterations;
        vw_train_options_resolve(&o);
        VW_CHECK_INT(o.densify.start_step, cases[k].from);
        VW_CHECK_INT(o.densify.stop_step, cases[k].until);
        VW_CHECK_INT(o.lr_means_steps, cases[k].lr_steps);
        VW_CHECK_INT(o.sh_degree_every, cases[k].sh_every);
    }
    vw_train_options o;
    vw_train_defaults(&o);
    o.iterations = 1000, o.lr_means_steps = 700, o.densify.start_step = 50, o.densify.stop_step = 900;
    vw_train_options_resolve(&o);
    VW_CHECK_INT(o.densify.start_step, 50);
    VW_CHECK_INT(o.densify.stop_step, 900);
    VW_CHECK_INT(o.lr_means_steps, 700);
}

int main(void) {
    vw_log_set(NULL, NULL);
    VW_RUN(test_schedule_defaults);
    VW_RUN(test_whole_loss_gradient);
    VW_RUN(test_resume_is_exact);
    VW_RUN(test_damaged_checkpoints);
    return vw_test_finish();
}
