/* Tier 2: instant-ngp's fox (../shared/data/fox): 67 frames listed, 50 photos present, OpenCV
 * distortion applied at load, portrait 1080x1920; the poses checked against COLMAP's points
 * triangulated with them (points3D.ply); `veggie info` on it. */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/pool.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/ply_points.h"
#include "data/scene_load.h"
#include "vw_test.h"

static char g_fox[4096];

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void test_fox_scene(void) {
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, g_fox, NULL, &err), &err);
    VW_CHECK_INT(sc.format, VW_SCENE_INSTANT_NGP);
    VW_CHECK_INT(sc.n_listed, 67);
    VW_CHECK_INT(sc.n_views, 50);
    VW_CHECK_INT(sc.n_missing, 17);
    VW_CHECK_INT(sc.has_explicit_split, 0);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 7); /* 0th, 8th, ... of 50 */
    int bad = 0;
    for (int i = 0; i < sc.n_views; i++) {
        const vw_camera *c = &sc.views[i].cam;
        bad += c->width != 1080 || c->height != 1920 || c->fx != 1375.52 || c->fy != 1374.49 || c->cx != 554.558 ||
               c->cy != 965.268 || !c->dist.active || c->dist.k1 != 0.0578421 || c->dist.k2 != -0.0805099 ||
               c->dist.p1 != -0.000980296 || c->dist.p2 != 0.00015575 || c->dist.k3 != 0;
    }
    VW_CHECK_INT(bad, 0);
    /* COLMAP triangulated points3D.ply with these very poses: through our cameras (distortion
     * included) nearly all of them must land in front of each camera and inside its photo. */
    const char *pts_path = vw_test_data("fox/points3D.ply");
    VW_REQUIRE(pts_path);
    vw_points pts;
    VW_REQUIRE_OK(vw_points_read(&pts, pts_path, &err), &err);
    VW_CHECK_INT(pts.n, 15829);
    double worst = 1;
    for (int v = 0; v < sc.n_views; v++) {
        const vw_camera *c = &sc.views[v].cam;
        int inside = 0;
        for (int i = 0; i < pts.n; i++) {
            double X[3] = {pts.xyz[i * 3], pts.xyz[i * 3 + 1], pts.xyz[i * 3 + 2]}, x[3];
            for (int r = 0; r < 3; r++)
                x[r] = c->R[r * 3] * X[0] + c->R[r * 3 + 1] * X[1] + c->R[r * 3 + 2] * X[2] + c->t[r];
            if (x[2] <= 0) continue;
            double xd, yd;
            vw_distortion_apply(&xd, &yd, &c->dist, x[0] / x[2], x[1] / x[2]);
            double u = c->fx * xd + c->cx, w = c->fy * yd + c->cy;
            inside += u >= 0 && u < c->width && w >= 0 && w < c->height;
        }
        double frac = (double)inside / pts.n;
        if (frac < worst) worst = frac;
    }
    printf("  fox: the worst view sees %.1f %% of the 15829 points inside its frame\n", 100 * worst);
    VW_CHECK(worst > 0.3);

    /* Load at downscale 4 (270x480): undistorted, cameras scaled, distortion cleared. */
    vw_image *imgs = calloc((size_t)sc.n_views, sizeof *imgs);
    vw_pool *pool = vw_pool_new(2);
    vw_image_load_options opt = {.downscale = 4, .progress = stdout};
    const vw_camera before = sc.views[0].cam;
    double t0 = vw_time_now();
    VW_REQUIRE_OK(vw_images_load(imgs, &sc, &opt, pool, &err), &err);
    printf("  fox: 50 photos of 1080x1920 read, undistorted and downscaled to 270x480 in %.2f s with 2 threads\n",
           vw_time_now() - t0);
    const vw_camera *c = &sc.views[0].cam;
    VW_CHECK_INT(c->width, 270);
    VW_CHECK_INT(c->height, 480);
    VW_CHECK_NEAR(c->fx, 1375.52 / 4, 1e-12);
    VW_CHECK_NEAR(c->cy, 965.268 / 4, 1e-12);
    VW_CHECK_INT(c->dist.active, 0);
    VW_CHECK_INT(imgs[0].width, 270);
    VW_CHECK(imgs[0].alpha == NULL);
    /* The undistortion did something: the plain downscale of the photo differs, most near the edges. */
    vw_image raw, small;
    VW_REQUIRE_OK(vw_image_read(&raw, sc.views[0].image_path, &err), &err);
    VW_REQUIRE_OK(vw_image_downscale(&small, &raw, 4, &err), &err);
    double edge = 0, centre = 0;
    int n_edge = 0, n_centre = 0;
    for (int y = 0; y < 480; y++)
        for (int x = 0; x < 270; x++) {
            size_t o = ((size_t)y * 270 + x) * 3;
            double d = fabs(small.rgb[o] - imgs[0].rgb[o]);
            double r = hypot((x + 0.5) - c->cx, (y + 0.5) - c->cy);
            if (r > 200)
                edge += d, n_edge++;
            else if (r < 40)
                centre += d, n_centre++;
        }
    edge /= n_edge, centre /= n_centre;
    printf("  fox: mean |undistorted - plain| red: %.4f at radius > 200 px, %.4f within 40 px of the centre\n", edge,
           centre);
    VW_CHECK(edge > 0.01);
    VW_CHECK(edge > 2 * centre);
    (void)before;
    /* Photometric check of poses, intrinsics and undistortion together: each point's colour (COLMAP's,
     * from the photos) matches the undistorted photos where the pinhole projects it, far better than
     * the colour of another point does (medians: occluded points make the mean noisy). Measured: 0.08
     * against 0.22; with the image's y or x axis flipped the match falls to 0.27 and 0.23. */
    size_t cap = (size_t)pts.n * sc.n_views;
    double *d_match = malloc(cap * sizeof *d_match), *d_other = malloc(cap * sizeof *d_other);
    VW_REQUIRE(d_match && d_other);
    size_t n_px = 0;
    for (int v = 0; v < sc.n_views; v++) {
        const vw_camera *cv = &sc.views[v].cam;
        for (int i = 0; i < pts.n; i++) {
            double X[3] = {pts.xyz[i * 3], pts.xyz[i * 3 + 1], pts.xyz[i * 3 + 2]}, x[3];
            for (int r = 0; r < 3; r++)
                x[r] = cv->R[r * 3] * X[0] + cv->R[r * 3 + 1] * X[1] + cv->R[r * 3 + 2] * X[2] + cv->t[r];
            if (x[2] <= 0) continue;
            int u = (int)floor(cv->fx * x[0] / x[2] + cv->cx), w = (int)floor(cv->fy * x[1] / x[2] + cv->cy);
            if (u < 0 || u >= cv->width || w < 0 || w >= cv->height) continue;
            const float *px = imgs[v].rgb + ((size_t)w * cv->width + u) * 3;
            int j = (i + 7919) % pts.n;
            double e = 0, e2 = 0;
            for (int k = 0; k < 3; k++) {
                e += fabs(px[k] - pts.rgb[i * 3 + k] / 255.0);
                e2 += fabs(px[k] - pts.rgb[j * 3 + k] / 255.0);
            }
            d_match[n_px] = e / 3, d_other[n_px++] = e2 / 3;
        }
    }
    VW_REQUIRE(n_px > 100000);
    qsort(d_match, n_px, sizeof *d_match, cmp_double);
    qsort(d_other, n_px, sizeof *d_other, cmp_double);
    printf("  fox: point colour vs photo at its projection: median |diff| %.4f (another point's colour: %.4f) over %zu "
           "projections\n",
           d_match[n_px / 2], d_other[n_px / 2], n_px);
    VW_CHECK(d_match[n_px / 2] < 0.5 * d_other[n_px / 2]);
    free(d_match);
    free(d_other);
    vw_points_free(&pts);
    vw_image_free(&raw);
    vw_image_free(&small);
    for (int i = 0; i < sc.n_views; i++)
        vw_image_free(&imgs[i]);
    free(imgs);
    vw_pool_free(pool);
    vw_scene_free(&sc);
}

static void test_fox_info(void) {
    const char *veggie = getenv("VW_VEGGIE");
    VW_REQUIRE(veggie && *veggie);
    char cmd[8400];
    snprintf(cmd, sizeof cmd, "'%s' info '%s' > tmp/fox_info.txt 2>&1", veggie, g_fox);
    VW_CHECK_INT(system(cmd), 0);
    char *text;
    size_t n;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&text, &n, "tmp/fox_info.txt", 0, &err), &err);
    printf("%s", text);
    VW_CHECK(strstr(text, "instant-ngp") != NULL);
    VW_CHECK(strstr(text, "50 found, 67 listed, 17 missing") != NULL);
    VW_CHECK(strstr(text, "1080x1920 (all views)") != NULL);
    VW_CHECK(strstr(text, "k1 0.0578421") != NULL);
    VW_CHECK(strstr(text, "points3D.ply lies beside it") != NULL);
    free(text);
}

int main(void) {
    const char *fox = vw_test_data("fox/transforms.json");
    if (!fox) {
        printf("skipped: VW_DATA/fox not found\n");
        return 0;
    }
    vw_path_dirname(g_fox, sizeof g_fox, fox, NULL);
    vw_error err;
    vw_mkdir_p("tmp", &err);
    VW_RUN(test_fox_scene);
    VW_RUN(test_fox_info);
    return vw_test_finish();
}
