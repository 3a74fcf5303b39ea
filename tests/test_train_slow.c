/* A scene the test makes itself (300 random coloured Gaussians, 32 cameras on a ring, 64x64 px,
 * every 8th view held out) trains from a jittered point cloud past 30 dB PSNR on the held-out
 * views in well under a minute. */
#include <stdio.h>

#include "core/progress.h"
#include "train/eval.h"
#include "train_fixtures.h"
#include "vw_test.h"

static void test_trains_past_30_db(void) {
    fixture f;
    VW_REQUIRE(fixture_make(&f, 300, 32, 64, 21) == 0);
    vw_gaussians init;
    VW_REQUIRE(fixture_init(&init, &f, 300, 0.03f, 5) == 0);
    vw_pool *pool = vw_pool_new(2);
    vw_error err;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = 2000, o.seed = 1, o.checkpoint_every = -1;
    vw_trainer t;
    double t0 = vw_time_now();
    VW_REQUIRE_OK(vw_trainer_init(&t, &o, &f.data, &init, pool, &err), &err);
    vw_eval_result before;
    VW_REQUIRE_OK(vw_trainer_eval(&before, &t, NULL, &err), &err);
    VW_REQUIRE_OK(vw_trainer_run(&t, &err), &err);
    vw_eval_result after;
    VW_REQUIRE_OK(vw_trainer_eval(&after, &t, NULL, &err), &err);
    double secs = vw_time_now() - t0;
    printf(
        "  held-out PSNR %.2f -> %.2f dB, SSIM %.4f -> %.4f, %d -> %d Gaussians, %d steps in %.1f s (%.2f ms/step)\n",
        before.mean_psnr, after.mean_psnr, before.mean_ssim, after.mean_ssim, init.n, t.params.n, (int)t.step, secs,
        t.seconds * 1000 / t.step);
    VW_CHECK_INT(after.n, 4);
    VW_CHECK(after.mean_psnr > 30.0f);
    VW_CHECK(secs < 60.0);
    vw_eval_result_free(&before);
    vw_eval_result_free(&after);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_pool_free(pool);
    fixture_free(&f);
}

int main(void) {
    vw_log_set(NULL, NULL);
    VW_RUN(test_trains_past_30_db);
    return vw_test_finish();
}
