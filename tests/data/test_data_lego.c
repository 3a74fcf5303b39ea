/* Tier 2: the NeRF-synthetic lego at 400x400 (../shared/data/nerf_synthetic_lego_400): all three
 * splits, 100/100/200 views, focal 555.6 px from the real width, RGBA composited with alpha kept,
 * and `veggie info` on it. */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "vw_test.h"

static char g_lego[4096];

static void test_lego_scene(void) {
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, g_lego, NULL, &err), &err);
    VW_CHECK_INT(sc.format, VW_SCENE_NERF_SYNTHETIC);
    VW_CHECK_INT(sc.n_listed, 400);
    VW_CHECK_INT(sc.n_views, 400);
    VW_CHECK_INT(sc.n_missing, 0);
    VW_CHECK_INT(sc.has_explicit_split, 1);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TRAIN), 100);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_VAL), 100);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 200);
    int bad_size = 0, bad_focal = 0;
    for (int i = 0; i < sc.n_views; i++) {
        const vw_camera *c = &sc.views[i].cam;
        bad_size += c->width != 400 || c->height != 400 || c->cx != 200 || c->cy != 200;
        bad_focal += fabs(c->fx - 555.6) > 0.1 || c->fy != c->fx || c->dist.active;
    }
    VW_CHECK_INT(bad_size, 0);
    VW_CHECK_INT(bad_focal, 0);
    VW_CHECK_NEAR(sc.views[0].cam.fx, 555.555, 0.01);
    /* The cameras sit on a sphere of radius ~4 around the object (Blender renders). */
    double c[3];
    vw_camera_center(c, &sc.views[0].cam);
    VW_CHECK_NEAR(sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]), 4.03, 0.05);
    double extent = vw_scene_extent(&sc);
    VW_CHECK_NEAR(extent, 5.20215, 1e-4); /* 1.1 x max distance from the mean of the 100 training centres, computed with
                                             Python from transforms_train.json */
    printf("  lego: fx %.4f, extent %.4f\n", sc.views[0].cam.fx, extent);

    /* The training split's photos at full size, two threads. */
    vw_scene train = sc;
    train.views = malloc(sizeof *train.views * 100);
    train.n_views = 0;
    for (int i = 0; i < sc.n_views; i++)
        if (sc.views[i].split == VW_SPLIT_TRAIN) train.views[train.n_views++] = sc.views[i];
    VW_REQUIRE(train.n_views == 100);
    vw_image *imgs = calloc(100, sizeof *imgs);
    vw_pool *pool = vw_pool_new(2);
    vw_image_load_options opt = {.downscale = 1, .background = {1, 1, 1}, .progress = stdout};
    double t0 = vw_time_now();
    VW_REQUIRE_OK(vw_images_load(imgs, &train, &opt, pool, &err), &err);
    double dt = vw_time_now() - t0;
    printf("  lego: 100 train images of 400x400 loaded in %.2f s with 2 threads\n", dt);
    int bad = 0;
    double mean_alpha = 0;
    for (int i = 0; i < 100; i++) {
        bad += imgs[i].width != 400 || imgs[i].height != 400 || !imgs[i].alpha;
        if (!imgs[i].alpha) continue;
        for (int p = 0; p < 400 * 400; p++)
            mean_alpha += imgs[i].alpha[p];
    }
    mean_alpha /= 100.0 * 400 * 400;
    VW_CHECK_INT(bad, 0);
    VW_CHECK(mean_alpha > 0.05 && mean_alpha < 0.6); /* the object covers part of each frame */
    /* A transparent corner is the background (white). */
    VW_CHECK_NEAR(imgs[0].alpha[0], 0, 0);
    VW_CHECK_NEAR(imgs[0].rgb[0], 1, 1e-6);
    for (int i = 0; i < 100; i++)
        vw_image_free(&imgs[i]);
    free(imgs);
    vw_pool_free(pool);
    free(train.views);
    vw_scene_free(&sc);
}

static void test_lego_info(void) {
    const char *veggie = getenv("VW_VEGGIE");
    VW_REQUIRE(veggie && *veggie);
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "'%s' info '%s' > tmp/lego_info.txt 2>&1", veggie, g_lego);
    int rc = system(cmd);
    VW_CHECK_INT(rc, 0);
    char *text;
    size_t n;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&text, &n, "tmp/lego_info.txt", 0, &err), &err);
    printf("%s", text);
    VW_CHECK(strstr(text, "NeRF-synthetic") != NULL);
    VW_CHECK(strstr(text, "400 found") != NULL);
    VW_CHECK(strstr(text, "400x400") != NULL);
    VW_CHECK(strstr(text, "fx 555.5555 fy 555.5555 cx 200.0000 cy 200.0000") != NULL);
    free(text);
}

int main(void) {
    const char *lego = vw_test_data("nerf_synthetic_lego_400");
    if (!lego) {
        printf("skipped: VW_DATA/nerf_synthetic_lego_400 not found\n");
        return 0;
    }
    snprintf(g_lego, sizeof g_lego, "%s", lego);
    vw_error err;
    vw_mkdir_p("tmp", &err);
    VW_RUN(test_lego_scene);
    VW_RUN(test_lego_info);
    return vw_test_finish();
}
