/* test_render.c: the ray tracer on known layouts: coverage of one box from a known camera,
 * shadows, determinism across thread counts, adaptive sampling against full sampling, rotations,
 * level of detail, orbit paths, and the PNG / GIF / MP4 writers. */
#include <gif_lib.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/pool.h"
#include "render/orbit.h"
#include "render/render.h"
#include "render/auto_k.h"
#include "report/frames_out.h"
#include "test_meshes.h"
#include "vw_test.h"
#include "world/world.h"

unsigned char *stbi_load(const char *filename, int *x, int *y, int *comp, int req_comp);
void stbi_image_free(void *p);

static void set_instance(vw_instance *in, int veggie, float x, float y, float z, float s) {
    memset(in, 0, sizeof *in);
    in->pos[0] = x, in->pos[1] = y, in->pos[2] = z;
    in->rot[0] = in->rot[4] = in->rot[8] = 1;
    in->scale[0] = in->scale[1] = in->scale[2] = s;
    in->veggie = veggie;
}

static void make_world(vw_world *w, const vw_catalog *c, vw_instance *inst, int n) {
    memset(w, 0, sizeof *w);
    w->catalog = c;
    w->inst = inst;
    w->n = n;
    vw_world_update_bounds(w);
}

static const float up_y[3] = {0, 1, 0}, up_z[3] = {0, 0, 1};

static void test_box_coverage(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_instance inst;
    set_instance(&inst, 0, 0, 0, 0, 1); /* the 2 x 1 x 0.5 box at the origin */
    vw_world w;
    make_world(&w, &c, &inst, 1);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_camera cam;
    float eye[3] = {0, 0, 10}, target[3] = {0, 0, 0};
    vw_camera_look_at(&cam, eye, target, up_y, 30, 128, 96);
    uint8_t *rgb = malloc(128 * 96 * 3);
    float *cov = malloc(128 * 96 * sizeof *cov);
    vw_render_options o;
    memset(&o, 0, sizeof o);
    o.adaptive = -1;
    VW_REQUIRE_OK(vw_render_view(rgb, cov, NULL, r, &cam, &o, NULL, NULL, &err), &err);
    /* Seen from straight above only the top face (z = 0.25, 9.75 away) shows: 2 x 1 units. */
    double f = cam.fx, expect = 2.0 * 1.0 * f * f / (9.75 * 9.75), sum = 0;
    int x_lo = 1000, x_hi = -1, y_lo = 1000, y_hi = -1;
    for (int y = 0; y < 96; y++)
        for (int x = 0; x < 128; x++) {
            sum += cov[y * 128 + x];
            if (cov[y * 128 + x] > 0.5f) {
                if (x < x_lo) x_lo = x;
                if (x > x_hi) x_hi = x;
                if (y < y_lo) y_lo = y;
                if (y > y_hi) y_hi = y;
            }
        }
    printf("box coverage %.1f px, expected %.1f\n", sum, expect);
    VW_CHECK_NEAR(sum, expect, 0.02 * expect);
    /* Centred on the principal point, long side along the image x (world x is the camera's right). */
    VW_CHECK_NEAR(0.5 * (x_lo + x_hi + 1), 64, 1.0);
    VW_CHECK_NEAR(0.5 * (y_lo + y_hi + 1), 48, 1.0);
    VW_CHECK_NEAR(x_hi - x_lo + 1, 2 * f / 9.75, 1.5);
    /* The top face is +z: blue (230) with some sun and sky; a pixel in the middle is clearly blue. */
    const uint8_t *mid = rgb + 3 * (48 * 128 + 64);
    VW_CHECK(mid[2] > mid[0] + 40 && mid[2] > mid[1] + 40);
    /* A rotated instance: 90 degrees about z puts the long side along world y (image y). */
    float rz[9] = {0, -1, 0, 1, 0, 0, 0, 0, 1};
    memcpy(inst.rot, rz, sizeof rz);
    vw_renderer_free(r);
    make_world(&w, &c, &inst, 1);
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    VW_REQUIRE_OK(vw_render_view(rgb, cov, NULL, r, &cam, &o, NULL, NULL, &err), &err);
    x_lo = 1000, x_hi = -1, y_lo = 1000, y_hi = -1;
    for (int y = 0; y < 96; y++)
        for (int x = 0; x < 128; x++)
            if (cov[y * 128 + x] > 0.5f) {
                if (x < x_lo) x_lo = x;
                if (x > x_hi) x_hi = x;
                if (y < y_lo) y_lo = y;
                if (y > y_hi) y_hi = y;
            }
    VW_CHECK_NEAR(y_hi - y_lo + 1, 2 * f / 9.75, 1.5);
    VW_CHECK_NEAR(x_hi - x_lo + 1, 1 * f / 9.75, 1.5);
    mid = rgb + 3 * (48 * 128 + 64);
    VW_CHECK(mid[2] > mid[0] + 40); /* still the +z face on top: the normal went through the rotation */
    vw_renderer_free(r);
    free(rgb), free(cov);
    tm_catalog_free(&c);
}

static double mean_luma(const uint8_t *rgb, int w, int cx, int cy, int rad) {
    double s = 0;
    int n = 0;
    for (int y = cy - rad; y <= cy + rad; y++)
        for (int x = cx - rad; x <= cx + rad; x++, n++) {
            const uint8_t *p = rgb + 3 * (y * w + x);
            s += 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
        }
    return s / n;
}

static void project(int px[2], const vw_camera *cam, const float p[3]) {
    double q[3];
    for (int r = 0; r < 3; r++)
        q[r] = cam->R[3 * r] * p[0] + cam->R[3 * r + 1] * p[1] + cam->R[3 * r + 2] * p[2] + cam->t[r];
    px[0] = (int)floor(cam->fx * q[0] / q[2] + cam->cx);
    px[1] = (int)floor(cam->fy * q[1] / q[2] + cam->cy);
}

static void test_shadow_darker_than_lit(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    /* Ground: the box scaled 5 (10 x 5 x 2.5) sunk so its top is at z = 0; a ball of radius 0.6 at
     * z = 2. The sun at 60 degrees from +x: the ball's shadow falls at x = -2/tan(60) = -1.15. */
    vw_instance inst[2];
    set_instance(&inst[0], 0, 0, 0, -1.25f, 5);
    set_instance(&inst[1], 1, 0, 0, 2, 0.6f);
    vw_world w;
    make_world(&w, &c, inst, 2);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_camera cam;
    float eye[3] = {0, 0, 30}, target[3] = {0, 0, 0};
    vw_camera_look_at(&cam, eye, target, up_y, 25, 160, 120);
    uint8_t *rgb = malloc(160 * 120 * 3), *flat = malloc(160 * 120 * 3);
    vw_render_options o;
    memset(&o, 0, sizeof o);
    o.sun_azimuth_deg = 0.001f, o.sun_elevation_deg = 60;
    o.ao_radius = 1.0f;
    VW_REQUIRE_OK(vw_render_view(rgb, NULL, NULL, r, &cam, &o, NULL, NULL, &err), &err);
    o.no_shadows = 1;
    VW_REQUIRE_OK(vw_render_view(flat, NULL, NULL, r, &cam, &o, NULL, NULL, &err), &err);
    float shadow[3] = {-2.0f / tanf(60 * (float)M_PI / 180), 0, 0}, lit[3] = {3, 1.5f, 0};
    int ps[2], pl[2];
    project(ps, &cam, shadow);
    project(pl, &cam, lit);
    double ls = mean_luma(rgb, 160, ps[0], ps[1], 1), ll = mean_luma(rgb, 160, pl[0], pl[1], 1);
    double ls_flat = mean_luma(flat, 160, ps[0], ps[1], 1);
    printf("shadow %.1f, lit %.1f, same spot without shadows %.1f\n", ls, ll, ls_flat);
    VW_CHECK(ls < 0.7 * ll);
    VW_CHECK_NEAR(ls_flat, ll, 0.08 * ll);
    vw_renderer_free(r);
    free(rgb), free(flat);
    tm_catalog_free(&c);
}

static int random_world(vw_world *w, vw_instance **inst, const vw_catalog *c, int n, unsigned seed) {
    *inst = malloc((size_t)n * sizeof **inst);
    if (!*inst) return -1;
    for (int i = 0; i < n; i++) {
        float q[4], sig[3];
        for (int a = 0; a < 4; a++)
            seed = seed * 1664525u + 1013904223u, q[a] = (seed >> 8) / 16777216.0f - 0.5f;
        for (int a = 0; a < 3; a++)
            seed = seed * 1664525u + 1013904223u, sig[a] = 0.02f + 0.03f * (seed >> 8) / 16777216.0f;
        vw_instance *in = &(*inst)[i];
        memset(in, 0, sizeof *in);
        for (int a = 0; a < 3; a++)
            seed = seed * 1664525u + 1013904223u, in->pos[a] = (seed >> 8) / 16777216.0f - 0.5f;
        in->veggie = i % 2;
        vw_instance_place(in->rot, in->scale, NULL, q, sig, c->items[in->veggie].extents, i % 6, 1.7f,
                          VW_SCALE_UNIFORM);
    }
    make_world(w, c, *inst, n);
    return 0;
}

static void test_determinism_and_adaptive(void) {
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_world w;
    vw_instance *inst;
    VW_REQUIRE(random_world(&w, &inst, &c, 300, 7) == 0);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_camera cam;
    float eye[3] = {1.6f, -1.2f, 0.9f}, target[3] = {0, 0, 0};
    vw_camera_look_at(&cam, eye, target, up_z, 40, 96, 80);
    size_t sz = 96 * 80 * 3;
    uint8_t *a = malloc(sz), *b = malloc(sz), *full = malloc(sz);
    vw_render_options o;
    memset(&o, 0, sizeof o);
    vw_render_stats sa, sf;
    VW_REQUIRE_OK(vw_render_view(a, NULL, &sa, r, &cam, &o, NULL, NULL, &err), &err);
    vw_pool *pool = vw_pool_new(3);
    VW_REQUIRE(pool != NULL);
    VW_REQUIRE_OK(vw_render_view(b, NULL, NULL, r, &cam, &o, pool, NULL, &err), &err);
    VW_CHECK(memcmp(a, b, sz) == 0);
    /* Adaptive sampling and decoupled shading against every sample of every pixel with its own
     * shadow and AO rays: close, with fewer rays. */
    o.adaptive = -1, o.shadow_rays = -1, o.ao_rays = -1;
    VW_REQUIRE_OK(vw_render_view(full, NULL, &sf, r, &cam, &o, pool, NULL, &err), &err);
    double diff = 0, bias = 0, noise = 0;
    for (size_t i = 0; i < sz; i++)
        diff += abs((int)a[i] - (int)full[i]), bias += (int)a[i] - (int)full[i];
    diff /= sz, bias /= sz;
    /* The noise floor: the full render against itself with another seed. */
    uint8_t *full2 = malloc(sz);
    o.seed = 99;
    VW_REQUIRE_OK(vw_render_view(full2, NULL, NULL, r, &cam, &o, pool, NULL, &err), &err);
    o.seed = 0;
    for (size_t i = 0; i < sz; i++)
        noise += abs((int)full2[i] - (int)full[i]);
    noise /= sz;
    free(full2);
    long long ra = sa.rays_primary + sa.rays_shadow + sa.rays_ao, rf = sf.rays_primary + sf.rays_shadow + sf.rays_ao;
    printf("adaptive + decoupled: %lld rays vs %lld (%.2fx fewer), mean |diff| %.2f of 255 (noise floor %.2f), "
           "bias %.2f, %lld pixels refined of %d\n",
           ra, rf, (double)rf / ra, diff, noise, bias, sa.pixels_refined, 96 * 80);
    VW_CHECK_INT(sf.rays_primary, 96 * 80 * 16);
    VW_CHECK(ra < rf / 2);
    VW_CHECK(diff < 1.5 * noise + 0.5);
    VW_CHECK(fabs(bias) < 1.0);
    /* Decoupled shading alone (all 16 primaries everywhere). */
    o.adaptive = -1, o.shadow_rays = 0, o.ao_rays = 0;
    VW_REQUIRE_OK(vw_render_view(b, NULL, &sa, r, &cam, &o, pool, NULL, &err), &err);
    double diff_d = 0, bias_d = 0;
    for (size_t i = 0; i < sz; i++)
        diff_d += abs((int)b[i] - (int)full[i]), bias_d += (int)b[i] - (int)full[i];
    diff_d /= sz, bias_d /= sz;
    printf("decoupled shading: %lld secondary rays vs %lld, mean |diff| %.2f, bias %.2f\n", sa.rays_shadow + sa.rays_ao,
           sf.rays_shadow + sf.rays_ao, diff_d, bias_d);
    VW_CHECK_INT(sa.rays_primary, sf.rays_primary);
    VW_CHECK(sa.rays_shadow + sa.rays_ao < (sf.rays_shadow + sf.rays_ao) * 3 / 4);
    VW_CHECK(diff_d < 1.5 * noise + 0.5);
    VW_CHECK(fabs(bias_d) < 1.0);
    o.shadow_rays = o.ao_rays = 0;
    /* The adaptive stop looks at the primary hits only, never at the shadow and AO rays' random
     * outcomes (stopping on those biases: 4 blocked AO rays in a 20%-open crevice stop the pixel
     * dark 41% of the time): the same pixels are refined with shadows and AO off. */
    vw_render_stats s_lit, s_flat;
    o.adaptive = 0;
    VW_REQUIRE_OK(vw_render_view(b, NULL, &s_lit, r, &cam, &o, pool, NULL, &err), &err);
    o.no_shadows = 1, o.ao_samples = -1;
    VW_REQUIRE_OK(vw_render_view(b, NULL, &s_flat, r, &cam, &o, pool, NULL, &err), &err);
    o.no_shadows = 0, o.ao_samples = 0;
    printf("refined pixels: %lld with shadows and AO, %lld without\n", s_lit.pixels_refined, s_flat.pixels_refined);
    VW_CHECK_INT(s_lit.pixels_refined, s_flat.pixels_refined);
    VW_CHECK(s_lit.pixels_refined > 0 && s_lit.pixels_refined < 96 * 80);
    /* Another seed changes the noise, not the picture. */
    o.adaptive = 0, o.seed = 99;
    VW_REQUIRE_OK(vw_render_view(b, NULL, NULL, r, &cam, &o, pool, NULL, &err), &err);
    VW_CHECK(memcmp(a, b, sz) != 0);
    vw_pool_free(pool);
    vw_renderer_free(r);
    free(a), free(b), free(full), free(inst);
    tm_catalog_free(&c);
}

static void test_level_of_detail(void) {
    /* Small balls far away: the low-detail icosphere (80 triangles) covers nearly what the full one
     * (1280) covers. */
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    vw_instance inst[9];
    for (int i = 0; i < 9; i++)
        set_instance(&inst[i], 1, (float)(i % 3) - 1, (float)(i / 3) - 1, 0, 0.3f);
    vw_world w;
    make_world(&w, &c, inst, 9);
    vw_renderer *r;
    vw_error err;
    VW_REQUIRE_OK(vw_renderer_new(&r, &w, &err), &err);
    vw_camera cam;
    float eye[3] = {0, 0, 12}, target[3] = {0, 0, 0};
    vw_camera_look_at(&cam, eye, target, up_y, 30, 96, 96);
    uint8_t *rgb = malloc(96 * 96 * 3);
    float *cov = malloc(96 * 96 * sizeof *cov);
    double sums[2];
    for (int k = 0; k < 2; k++) {
        vw_render_options o;
        memset(&o, 0, sizeof o);
        o.adaptive = -1;
        o.lod_pixels = k == 0 ? -1 : 1000; /* full everywhere, then low everywhere */
        VW_REQUIRE_OK(vw_render_view(rgb, cov, NULL, r, &cam, &o, NULL, NULL, &err), &err);
        sums[k] = 0;
        for (int i = 0; i < 96 * 96; i++)
            sums[k] += cov[i];
    }
    double f = cam.fx, disc = 9 * M_PI * (0.3 * f / 12) * (0.3 * f / 12); /* apparent radius f r / z */
    printf("LOD coverage: full %.1f, low %.1f, disc %.1f px\n", sums[0], sums[1], disc);
    VW_CHECK_NEAR(sums[0], disc, 0.02 * disc);
    VW_CHECK(sums[1] < sums[0] && sums[1] > 0.85 * sums[0]);
    vw_renderer_free(r);
    free(rgb), free(cov);
    tm_catalog_free(&c);
}

static void test_orbit(void) {
    float lo[3] = {-1, -2, 0}, hi[3] = {1, 2, 1};
    vw_orbit_options o;
    memset(&o, 0, sizeof o);
    o.frames = 8, o.width = 160, o.height = 90, o.elevation_deg = 30;
    vw_camera cams[8];
    vw_error err;
    VW_REQUIRE_OK(vw_orbit_cameras(cams, &o, lo, hi, &err), &err);
    float centre[3] = {0, 0, 0.5f};
    for (int f = 0; f < 8; f++) {
        int px[2];
        project(px, &cams[f], centre);
        VW_CHECK_NEAR(px[0], 80, 1);
        VW_CHECK_NEAR(px[1], 45, 1);
        /* Every corner of the box is in view. */
        for (int k = 0; k < 8; k++) {
            float p[3] = {k & 1 ? hi[0] : lo[0], k & 2 ? hi[1] : lo[1], k & 4 ? hi[2] : lo[2]};
            project(px, &cams[f], p);
            VW_CHECK(px[0] >= 0 && px[0] < 160 && px[1] >= 0 && px[1] < 90);
        }
        /* Up stays up: the camera's -y axis has a positive z. */
        VW_CHECK(-cams[f].R[5] > 0);
    }
    float up[3];
    VW_REQUIRE(vw_cameras_up(up, cams, 8, NULL) == VW_OK);
    VW_CHECK_NEAR(up[2], 1.0, 1e-4);
    VW_CHECK_FAILS(vw_cameras_up(up, cams, 0, &err), &err, VW_ERR_VALUE, "0 cameras: their up axes cancel out");
    VW_CHECK_NEAR(up[2], 1.0, 1e-4); /* untouched */
    /* An empty world needs a centre and a radius. */
    float elo[3] = {1, 1, 1}, ehi[3] = {-1, -1, -1};
    VW_CHECK_FAILS(vw_orbit_cameras(cams, &o, elo, ehi, &err), &err, VW_ERR_VALUE, "empty");
}

static void test_writers(void) {
    const char *dir = vw_test_tmpdir("test_render/writers");
    char png[512], gif[512], mp4[512];
    snprintf(png, sizeof png, "%s/frame.png", dir);
    snprintf(gif, sizeof gif, "%s/turn.gif", dir);
    snprintf(mp4, sizeof mp4, "%s/turn.mp4", dir);
    int w = 33, h = 20;
    uint8_t *rgb = malloc((size_t)w * h * 3);
    for (int i = 0; i < w * h; i++)
        rgb[3 * i] = (uint8_t)(i * 7), rgb[3 * i + 1] = (uint8_t)(i / w * 12), rgb[3 * i + 2] = 200;
    vw_error err;
    VW_REQUIRE_OK(vw_render_write_png(png, rgb, w, h, &err), &err);
    int rw, rh, rc;
    unsigned char *back = stbi_load(png, &rw, &rh, &rc, 3);
    VW_REQUIRE(back != NULL);
    VW_CHECK_INT(rw, w);
    VW_CHECK_INT(rh, h);
    VW_CHECK(memcmp(back, rgb, (size_t)w * h * 3) == 0);
    stbi_image_free(back);
    vw_gif_writer *g;
    VW_REQUIRE_OK(vw_gif_open(&g, gif, w, h, 10, &err), &err);
    for (int f = 0; f < 3; f++) {
        rgb[0] = (uint8_t)(f * 80);
        VW_REQUIRE_OK(vw_gif_add(g, rgb, &err), &err);
    }
    VW_REQUIRE_OK(vw_gif_close(g, &err), &err);
    int ge = 0;
    GifFileType *rd = DGifOpenFileName(gif, &ge);
    VW_REQUIRE(rd != NULL);
    VW_REQUIRE(DGifSlurp(rd) == GIF_OK);
    VW_CHECK_INT(rd->ImageCount, 3);
    VW_CHECK_INT(rd->SWidth, w);
    VW_CHECK_INT(rd->SHeight, h);
    /* The pixel (5, 5) comes back within the quantiser's error. */
    SavedImage *im = &rd->SavedImages[1];
    ColorMapObject *map = im->ImageDesc.ColorMap ? im->ImageDesc.ColorMap : rd->SColorMap;
    GifColorType col = map->Colors[im->RasterBits[5 * w + 5]];
    VW_CHECK_NEAR(col.Red, rgb[3 * (5 * w + 5)], 24);
    VW_CHECK_NEAR(col.Blue, 200, 24);
    DGifCloseFile(rd, &ge);
    static char long_mp4[5001];
    memset(long_mp4, 'm', 5000);
    vw_mp4_writer *none;
    VW_CHECK_FAILS(vw_mp4_open(&none, long_mp4, w, h, 10, &err), &err, VW_ERR_ARG,
                   "path is 5000 bytes, more than the 4095 allowed");
    if (vw_ffmpeg_available()) {
        vw_mp4_writer *m;
        VW_REQUIRE_OK(vw_mp4_open(&m, mp4, w, h, 10, &err), &err);
        for (int f = 0; f < 5; f++)
            VW_REQUIRE_OK(vw_mp4_add(m, rgb, &err), &err);
        VW_REQUIRE_OK(vw_mp4_close(m, &err), &err);
        struct stat st;
        VW_CHECK(stat(mp4, &st) == 0 && st.st_size > 100);
    } else {
        printf("skip: ffmpeg not installed, MP4 writer untested\n");
    }
    /* A folder that does not exist: a clean error, no file. */
    char bad[600];
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.png", dir);
    VW_CHECK(vw_render_write_png(bad, rgb, w, h, &err) != VW_OK);
    free(rgb);
}

static void test_auto_k(void) {
    /* Opaque isotropic Gaussians, each a ball: the disc that best matches (least |coverage - alpha|)
     * a Gaussian's alpha 0.99 exp(-r^2 / 2 s^2) ends where alpha = 1/2: r = 1.169 s. */
    vw_catalog c;
    VW_REQUIRE(tm_catalog(&c) == 0);
    int n = 12;
    vw_gaussians g;
    vw_error err;
    VW_REQUIRE_OK(vw_gaussians_init(&g, n, n, &err), &err);
    int16_t veg[12];
    for (int i = 0; i < n; i++) {
        float a = 6.2831853f * i / n;
        vw_means(&g)[3 * i] = cosf(a), vw_means(&g)[3 * i + 1] = sinf(a), vw_means(&g)[3 * i + 2] = 0;
        for (int k = 0; k < 3; k++)
            vw_log_scales(&g)[3 * i + k] = logf(0.08f);
        vw_quats(&g)[4 * i] = 1;
        vw_opacity(&g)[i] = 8.0f;
        veg[i] = 1;
    }
    vw_camera cams[3];
    for (int v = 0; v < 3; v++) {
        float eye[3] = {0.5f * v, -0.3f, 4.0f - 0.5f * v}, target[3] = {0, 0, 0};
        vw_camera_look_at(&cams[v], eye, target, up_y, 45, 160, 120);
    }
    float k;
    double mis;
    vw_assignment a = {g.n, g.n, veg, NULL};
    vw_world_source src = {&g, &a, NULL, 0, &c};
    vw_auto_k_options ko = {VW_SCALE_UNIFORM, 160, 0.5f, 3.0f};
    VW_REQUIRE_OK(vw_auto_k(&k, &mis, &src, cams, 3, &ko, NULL, &err), &err);
    printf("automatic k %.3f (expected about 1.17), mean |coverage - alpha| %.4f\n", k, mis);
    VW_CHECK(k > 1.05f && k < 1.35f);
    ko.max_px = 0;
    ko.k_hi = 3;
    VW_CHECK_FAILS(vw_auto_k(&k, NULL, &src, cams, 0, &ko, NULL, &err), &err, VW_ERR_ARG, "cameras");
    vw_gaussians_free(&g);
    tm_catalog_free(&c);
}

int main(void) {
    vw_log_set(NULL, NULL);
    VW_RUN(test_box_coverage);
    VW_RUN(test_shadow_darker_than_lit);
    VW_RUN(test_determinism_and_adaptive);
    VW_RUN(test_level_of_detail);
    VW_RUN(test_orbit);
    VW_RUN(test_writers);
    VW_RUN(test_auto_k);
    return vw_test_finish();
}
