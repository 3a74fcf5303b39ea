/* Tests of src/demo: the sheep and its dataset read back through the ordinary scene loader. */
#include <math.h>
#include <stdlib.h>

#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "demo/dataset.h"
#include "demo/sheep.h"
#include "vw_test.h"

static void test_sheep_is_outward_and_sized(void) {
    vw_mesh m;
    vw_error err;
    VW_REQUIRE_OK(vw_demo_sheep_mesh(&m, 8, &err), &err);
    VW_CHECK(m.n_triangles > 1000);
    VW_CHECK(vw_mesh_signed_volume(&m) > 0.3); /* outward faces: positive volume (body alone ~0.55) */
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, &m);
    VW_CHECK_NEAR(lo[1], 0.0, 0.02); /* stands on y = 0 */
    VW_CHECK(hi[2] - lo[2] > 1.4 && hi[2] - lo[2] < 2.0);
    vw_mesh_free(&m);
}

static void test_dataset_loads_as_nerf_synthetic(void) {
    const char *dir = vw_test_tmpdir("test_demo_dataset/sheep");
    VW_REQUIRE(dir);
    char path[4096];
    snprintf(path, sizeof path, "%s", dir);
    vw_error err;
    vw_demo_dataset_options o = {.n_train = 6, .n_test = 2, .size = 48, .spp = 4, .detail = 8};
    vw_pool *pool = vw_pool_new(2);
    VW_REQUIRE_OK(vw_demo_make_dataset(path, &o, pool, &err), &err);
    vw_scene scene;
    VW_REQUIRE_OK(vw_scene_load(&scene, path, NULL, &err), &err);
    VW_CHECK_INT(scene.n_views, 8);
    VW_CHECK_INT(scene.n_missing, 0);
    int n_test = 0;
    for (int i = 0; i < scene.n_views; i++)
        n_test += scene.views[i].split == VW_SPLIT_TEST;
    VW_CHECK_INT(n_test, 2);
    /* the surface points come with it, on the sheep (within its box around the origin) */
    VW_CHECK_INT(scene.n_points, 8000);
    int inside = 0;
    for (int i = 0; i < scene.n_points; i++)
        inside += fabsf(scene.points[3 * i]) < 0.7f && fabsf(scene.points[3 * i + 1]) < 0.8f &&
                  fabsf(scene.points[3 * i + 2]) < 1.05f;
    VW_CHECK_INT(inside, scene.n_points);
    VW_CHECK(scene.point_rgb != NULL);
    /* every camera looks at the sheep: the origin projects near the image centre, in front */
    for (int i = 0; i < scene.n_views; i++) {
        const vw_camera *c = &scene.views[i].cam;
        double z = c->t[2];
        VW_CHECK(z > 2.5 && z < 4.5);
        VW_CHECK_NEAR(c->fx * c->t[0] / z + c->cx, 24, 1.0);
        VW_CHECK_NEAR(c->fy * c->t[1] / z + c->cy, 24, 1.0);
    }
    /* the photos show a sheep on a transparent background: centre opaque, corners clear */
    vw_image img;
    VW_REQUIRE_OK(vw_image_read(&img, scene.views[0].image_path, &err), &err);
    VW_REQUIRE(img.alpha != NULL);
    VW_CHECK(img.alpha[24 * 48 + 24] > 0.9f);
    VW_CHECK(img.alpha[0] < 0.01f);
    double coverage = 0;
    for (int p = 0; p < 48 * 48; p++)
        coverage += img.alpha[p];
    VW_CHECK(coverage / (48 * 48) > 0.1 && coverage / (48 * 48) < 0.7);
    vw_image_free(&img);
    vw_scene_free(&scene);
    vw_pool_free(pool);
}

int main(void) {
    VW_RUN(test_sheep_is_outward_and_sized);
    VW_RUN(test_dataset_loads_as_nerf_synthetic);
    return vw_test_finish();
}
