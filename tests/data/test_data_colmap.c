/* Tier 2: the real COLMAP workspace in ../shared/data/colmap_test_scene (COLMAP 2017, binary):
 * sparse/0 (23 PINHOLE cameras, 1000 px wide, 1443 points) and distorted_sparse/0 (SIMPLE_RADIAL). */
#include <stdlib.h>
#include <string.h>

#include "data/colmap.h"
#include "data/scene.h"
#include "vw_test.h"

/* Fraction of the points in front of the camera and of those projecting inside the image: a wrong
 * pose convention (camera-to-world, or transposed R) puts most points behind or outside. */
static void visible_fractions(double *in_front, double *inside, const vw_scene *s, const vw_camera *c) {
    int front = 0, in = 0;
    for (int i = 0; i < s->n_points; i++) {
        const float *p = s->points + 3 * i;
        double x[3];
        for (int r = 0; r < 3; r++)
            x[r] = c->R[3 * r] * p[0] + c->R[3 * r + 1] * p[1] + c->R[3 * r + 2] * p[2] + c->t[r];
        if (x[2] <= 0) continue;
        front++;
        double u = c->fx * x[0] / x[2] + c->cx, v = c->fy * x[1] / x[2] + c->cy;
        in += u >= 0 && u < c->width && v >= 0 && v < c->height;
    }
    *in_front = (double)front / s->n_points;
    *inside = (double)in / s->n_points;
}

static void test_undistorted_model(void) {
    const char *path = vw_test_data("colmap_test_scene/sparse/0");
    if (!path) {
        printf("skipped: no colmap_test_scene\n");
        return;
    }
    vw_scene s;
    vw_error err;
    VW_REQUIRE_OK(vw_colmap_load(&s, path, NULL, &err), &err);
    VW_CHECK_INT(s.format, VW_SCENE_COLMAP_BINARY);
    VW_CHECK_INT(s.n_listed, 23);
    VW_CHECK_INT(s.n_views, 23);
    VW_CHECK_INT(s.n_missing, 0);
    VW_CHECK_INT(s.n_points, 1443);
    VW_CHECK_STR(s.views[0].name, "DSC_5283.jpg");
    VW_CHECK_STR(s.views[22].name, "DSC_5305.jpg");
    /* Values read by an independent parser (Python struct) of the same file. */
    VW_CHECK(s.views[0].cam.fx == 2048.0526947241324);
    VW_CHECK(s.views[0].cam.fy == 2046.5576468097338);
    VW_CHECK_INT(s.views[0].cam.height, 658);
    VW_CHECK(s.views[22].cam.t[0] == 0.6665096229857302);
    VW_CHECK(s.views[22].cam.t[2] == 2.092667506258422);
    int n_test = 0;
    double worst_front = 1, worst_inside = 1;
    for (int i = 0; i < s.n_views; i++) {
        const vw_camera *c = &s.views[i].cam;
        VW_CHECK_INT(c->width, 1000);
        VW_CHECK(c->height >= 656 && c->height <= 662);
        VW_CHECK(c->fx > 2000 && c->fx < 2120 && c->fy > 2000 && c->fy < 2120);
        VW_CHECK_NEAR(c->cx, c->width / 2.0, 1.0);
        VW_CHECK_NEAR(c->cy, c->height / 2.0, 1.0);
        VW_CHECK_INT(c->dist.active, 0);
        /* R is a rotation: R R^T = I. */
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) {
                double d = 0;
                for (int k = 0; k < 3; k++)
                    d += c->R[3 * a + k] * c->R[3 * b + k];
                VW_CHECK_NEAR(d, a == b, 1e-12);
            }
        n_test += s.views[i].split == VW_SPLIT_TEST;
        double front, inside;
        visible_fractions(&front, &inside, &s, c);
        if (front < worst_front) worst_front = front;
        if (inside < worst_inside) worst_inside = inside;
    }
    printf("worst view: %.3f of the points in front, %.3f inside the image\n", worst_front, worst_inside);
    VW_CHECK(worst_front > 0.9);
    VW_CHECK(worst_inside > 0.5);
    VW_CHECK_INT(n_test, 3); /* 0th, 8th, 16th of 23 */
    vw_scene_free(&s);
}

static void test_distorted_model(void) {
    const char *path = vw_test_data("colmap_test_scene/distorted_sparse/0");
    if (!path) {
        printf("skipped: no colmap_test_scene\n");
        return;
    }
    vw_scene s;
    vw_error err;
    VW_REQUIRE_OK(vw_colmap_load(&s, path, NULL, &err), &err);
    VW_CHECK_INT(s.n_listed, 23);
    VW_CHECK_INT(s.n_points, 1443);
    /* Its photos are the undistorted ones (same names) in ../../images: found, not missing. */
    VW_CHECK_INT(s.n_views, 23);
    for (int i = 0; i < s.n_views; i++) {
        const vw_camera *c = &s.views[i].cam;
        VW_CHECK_INT(c->width, 3031);
        VW_CHECK_INT(c->height, 2006);
        VW_CHECK_INT(c->dist.active, 1);
        VW_CHECK(c->dist.k1 != 0);
        VW_CHECK(c->dist.k2 == 0 && c->dist.p1 == 0 && c->dist.p2 == 0 && c->dist.k3 == 0);
        VW_CHECK(c->fx == c->fy);
        if (i == 0) printf("SIMPLE_RADIAL: f %.2f, c (%.2f, %.2f), k %.5f\n", c->fx, c->cx, c->cy, c->dist.k1);
    }
    vw_scene_free(&s);
}

int main(void) {
    VW_RUN(test_undistorted_model);
    VW_RUN(test_distorted_model);
    return vw_test_finish();
}
