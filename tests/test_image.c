/* Tests of src/data/image*.c: PNG (8/16 bit, 1-4 channels) and JPEG reading, PNG writing, the area
 * filter, undistortion (distort a synthetic pattern, undistort, recover it), and vw_images_load
 * (composite, mask, size check, undistort, downscale, cameras updated, parallel == serial). */
#include <stb_image_write.h>
#include <unistd.h>

#include "core/pool.h"
#include "data/image.h"
#include "scene_fixtures.h"
#include "vw_test.h"

static char g_dir[4096];
static const char *fresh_dir(const char *name) {
    const char *d = vw_test_tmpdir(name);
    if (!d) return NULL;
    snprintf(g_dir, sizeof g_dir, "%s", d);
    return g_dir;
}

static const char *in_dir(const char *dir, const char *name) {
    static char p[4096];
    vw_path_join(p, sizeof p, dir, name, NULL);
    return p;
}

/* ---- a 16-bit PNG writer (stb_image_write has only 8 bit): zlib stored blocks, no filter ---- */

static uint32_t crc32_update(uint32_t crc, const uint8_t *p, size_t n) {
    crc = ~crc;
    for (size_t i = 0; i < n; i++) {
        crc ^= p[i];
        for (int k = 0; k < 8; k++)
            crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

static void put32(uint8_t *p, uint32_t v) {
    p[0] = (uint8_t)(v >> 24), p[1] = (uint8_t)(v >> 16), p[2] = (uint8_t)(v >> 8), p[3] = (uint8_t)v;
}

static void write_chunk(FILE *fp, const char *type, const uint8_t *data, size_t n) {
    uint8_t b[4];
    put32(b, (uint32_t)n);
    fwrite(b, 1, 4, fp);
    fwrite(type, 1, 4, fp);
    if (n) fwrite(data, 1, n, fp);
    uint32_t crc = crc32_update(0, (const uint8_t *)type, 4);
    crc = crc32_update(crc, data, n);
    put32(b, crc);
    fwrite(b, 1, 4, fp);
}

/* color_type: 0 gray, 2 RGB, 4 gray+alpha, 6 RGBA; samples [h][w][channels] */
static int write_png16(const char *path, const uint16_t *samples, int w, int h, int color_type) {
    int ch = color_type == 0 ? 1 : color_type == 2 ? 3 : color_type == 4 ? 2 : 4;
    size_t row = 1 + (size_t)w * ch * 2, raw_n = row * h;
    uint8_t *raw = malloc(raw_n);
    for (int y = 0; y < h; y++) {
        raw[y * row] = 0;
        for (int i = 0; i < w * ch; i++) {
            uint16_t v = samples[(size_t)y * w * ch + i];
            raw[y * row + 1 + 2 * i] = (uint8_t)(v >> 8);
            raw[y * row + 2 + 2 * i] = (uint8_t)v;
        }
    }
    size_t n_blocks = (raw_n + 65534) / 65535;
    size_t z_n = 2 + raw_n + 5 * n_blocks + 4;
    uint8_t *z = malloc(z_n), *q = z;
    *q++ = 0x78, *q++ = 0x01;
    uint32_t a = 1, b = 0;
    for (size_t off = 0; off < raw_n; off += 65535) {
        size_t len = raw_n - off < 65535 ? raw_n - off : 65535;
        *q++ = off + len == raw_n ? 1 : 0;
        *q++ = (uint8_t)len, *q++ = (uint8_t)(len >> 8), *q++ = (uint8_t)~len, *q++ = (uint8_t)(~len >> 8);
        memcpy(q, raw + off, len);
        q += len;
        for (size_t i = 0; i < len; i++)
            a = (a + raw[off + i]) % 65521, b = (b + a) % 65521;
    }
    put32(q, (b << 16) | a);
    q += 4;
    FILE *fp = fopen(path, "wb");
    if (!fp) return -1;
    static const uint8_t sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
    fwrite(sig, 1, 8, fp);
    uint8_t ihdr[13];
    put32(ihdr, (uint32_t)w);
    put32(ihdr + 4, (uint32_t)h);
    ihdr[8] = 16, ihdr[9] = (uint8_t)color_type, ihdr[10] = ihdr[11] = ihdr[12] = 0;
    write_chunk(fp, "IHDR", ihdr, 13);
    write_chunk(fp, "IDAT", z, (size_t)(q - z));
    write_chunk(fp, "IEND", NULL, 0);
    fclose(fp);
    free(raw);
    free(z);
    return 0;
}

static uint16_t sample16(int x, int y, int c) {
    return (uint16_t)((x * 4099 + y * 257 + c * 9001 + 1) % 65536);
}

static void test_png16_all_color_types(void) {
    const char *dir = fresh_dir("test_image/png16");
    VW_REQUIRE(dir);
    static const int types[4] = {0, 2, 4, 6}, chans[4] = {1, 3, 2, 4};
    for (int t = 0; t < 4; t++) {
        int w = 7, h = 5, ch = chans[t];
        uint16_t *s = malloc(sizeof *s * w * h * ch);
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++)
                for (int c = 0; c < ch; c++)
                    s[(y * w + x) * ch + c] = sample16(x, y, c);
        char name[32];
        snprintf(name, sizeof name, "t%d.png", types[t]);
        VW_REQUIRE(write_png16(in_dir(dir, name), s, w, h, types[t]) == 0);
        vw_image img;
        vw_error err;
        VW_REQUIRE_OK(vw_image_read(&img, in_dir(dir, name), &err), &err);
        VW_CHECK_INT(img.width, w);
        VW_CHECK_INT(img.height, h);
        VW_CHECK_INT(img.alpha != NULL, ch == 2 || ch == 4);
        int color = ch >= 3, bad = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                const float *p = img.rgb + (y * w + x) * 3;
                for (int c = 0; c < 3; c++)
                    bad += fabsf(p[c] - s[(y * w + x) * ch + (color ? c : 0)] / 65535.0f) > 1e-7f;
                if (img.alpha) bad += fabsf(img.alpha[y * w + x] - s[(y * w + x) * ch + ch - 1] / 65535.0f) > 1e-7f;
            }
        VW_CHECK_INT(bad, 0);
        vw_image_free(&img);
        free(s);
    }
}

static void test_png8_channels_roundtrip(void) {
    const char *dir = fresh_dir("test_image/png8");
    VW_REQUIRE(dir);
    for (int ch = 1; ch <= 4; ch++) {
        int w = 9, h = 6;
        char name[32];
        snprintf(name, sizeof name, "c%d.png", ch);
        if (ch == 2) { /* our writer does 1, 3, 4: write gray+alpha with stb directly */
            uint8_t px[9 * 6 * 2];
            for (int y = 0; y < h; y++)
                for (int x = 0; x < w; x++)
                    for (int c = 0; c < 2; c++)
                        px[(y * w + x) * 2 + c] = (uint8_t)fx_png_value(x, y, c, 3);
            VW_REQUIRE(stbi_write_png(in_dir(dir, name), w, h, 2, px, w * 2));
        } else {
            VW_REQUIRE(fx_write_png(dir, name, w, h, ch, 3) == 0);
        }
        vw_image img;
        vw_error err;
        VW_REQUIRE_OK(vw_image_read(&img, in_dir(dir, name), &err), &err);
        VW_CHECK_INT(img.alpha != NULL, ch == 2 || ch == 4);
        int bad = 0;
        for (int y = 0; y < h; y++)
            for (int x = 0; x < w; x++) {
                for (int c = 0; c < 3; c++)
                    bad += img.rgb[(y * w + x) * 3 + c] != fx_png_value(x, y, ch >= 3 ? c : 0, 3) / 255.0f;
                if (img.alpha) bad += img.alpha[y * w + x] != fx_png_value(x, y, ch - 1, 3) / 255.0f;
            }
        VW_CHECK_INT(bad, 0);
        int rw, rh;
        VW_CHECK_OK(vw_image_read_size(&rw, &rh, in_dir(dir, name), &err), &err);
        VW_CHECK_INT(rw, w);
        VW_CHECK_INT(rh, h);
        vw_image_free(&img);
    }
}

static void test_float_png_roundtrip(void) {
    const char *dir = fresh_dir("test_image/float");
    VW_REQUIRE(dir);
    vw_image img, back;
    vw_error err;
    VW_REQUIRE_OK(vw_image_alloc(&img, 13, 11, 1, &err), &err);
    for (int i = 0; i < 13 * 11; i++) {
        for (int c = 0; c < 3; c++)
            img.rgb[i * 3 + c] = (float)((i * 3 + c) % 97) / 96.0f;
        img.alpha[i] = (float)(i % 50) / 49.0f;
    }
    img.rgb[0] = -0.5f; /* clamped */
    img.rgb[1] = 7.0f;
    VW_REQUIRE_OK(vw_image_write_png(in_dir(dir, "f.png"), &img, &err), &err);
    VW_REQUIRE_OK(vw_image_read(&back, in_dir(dir, "f.png"), &err), &err);
    VW_REQUIRE(back.alpha && back.width == 13 && back.height == 11);
    VW_CHECK_NEAR(back.rgb[0], 0, 0);
    VW_CHECK_NEAR(back.rgb[1], 1, 0);
    double worst = 0;
    for (int i = 1; i < 13 * 11; i++) {
        for (int c = 0; c < 3; c++)
            worst = fmax(worst, fabs(back.rgb[i * 3 + c] - img.rgb[i * 3 + c]));
        worst = fmax(worst, fabs(back.alpha[i] - img.alpha[i]));
    }
    VW_CHECK(worst <= 0.5 / 255 + 1e-6);
    vw_image_free(&img);
    vw_image_free(&back);
}

static void test_jpeg_read(void) {
    const char *dir = fresh_dir("test_image/jpeg");
    VW_REQUIRE(dir);
    int w = 32, h = 24;
    uint8_t rgb[32 * 24 * 3], gray[32 * 24];
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            for (int c = 0; c < 3; c++)
                rgb[(y * w + x) * 3 + c] = (uint8_t)(60 + 4 * x + 2 * y + 30 * c);
            gray[y * w + x] = (uint8_t)(40 + 3 * x + 3 * y);
        }
    VW_REQUIRE(stbi_write_jpg(in_dir(dir, "c.jpg"), w, h, 3, rgb, 95));
    VW_REQUIRE(stbi_write_jpg(in_dir(dir, "g.jpeg"), w, h, 1, gray, 95));
    vw_image img;
    vw_error err;
    VW_REQUIRE_OK(vw_image_read(&img, in_dir(dir, "c.jpg"), &err), &err);
    VW_CHECK_INT(img.width, w);
    VW_CHECK_INT(img.height, h);
    VW_CHECK(img.alpha == NULL);
    double sum = 0;
    for (int i = 0; i < w * h * 3; i++)
        sum += fabs(img.rgb[i] - rgb[i] / 255.0);
    VW_CHECK(sum / (w * h * 3) < 0.02);
    vw_image_free(&img);
    VW_REQUIRE_OK(vw_image_read(&img, in_dir(dir, "g.jpeg"), &err), &err);
    sum = 0;
    for (int i = 0; i < w * h; i++)
        for (int c = 0; c < 3; c++)
            sum += fabs(img.rgb[i * 3 + c] - gray[i] / 255.0);
    VW_CHECK(sum / (w * h * 3) < 0.02);
    vw_image_free(&img);
}

static void test_downscale_area(void) {
    vw_image in, out;
    vw_error err;
    VW_REQUIRE_OK(vw_image_alloc(&in, 5, 3, 1, &err), &err);
    for (int i = 0; i < 15; i++) {
        for (int c = 0; c < 3; c++)
            in.rgb[i * 3 + c] = (float)(i * 10 + c);
        in.alpha[i] = (float)i;
    }
    VW_REQUIRE_OK(vw_image_downscale(&out, &in, 2, &err), &err);
    VW_CHECK_INT(out.width, 2);
    VW_CHECK_INT(out.height, 1);
    /* block of pixels 0,1,5,6 and 2,3,7,8 */
    VW_CHECK_NEAR(out.rgb[0], (0 + 10 + 50 + 60) / 4.0, 1e-5);
    VW_CHECK_NEAR(out.rgb[2], (2 + 12 + 52 + 62) / 4.0, 1e-5);
    VW_CHECK_NEAR(out.rgb[3], (20 + 30 + 70 + 80) / 4.0, 1e-5);
    VW_CHECK_NEAR(out.alpha[1], (2 + 3 + 7 + 8) / 4.0, 1e-5);
    vw_image_free(&out);
    VW_REQUIRE_OK(vw_image_downscale(&out, &in, 1, &err), &err);
    VW_CHECK_INT(out.width, 5);
    VW_CHECK_NEAR(out.rgb[44], in.rgb[44], 0);
    vw_image_free(&out);
    VW_CHECK_FAILS(vw_image_downscale(&out, &in, 4, &err), &err, VW_ERR_VALUE, "smaller than the downscale factor");
    VW_CHECK_FAILS(vw_image_downscale(&out, &in, 0, &err), &err, VW_ERR_ARG, "downscale factor 0");
    vw_image_free(&in);
}

/* A smooth pattern in continuous image coordinates. */
static double pattern(double u, double v) {
    return 0.5 + 0.4 * sin(u * 0.21) * cos(v * 0.17 + 0.3);
}

/* Pinhole normalised coordinates of a distorted one (fixed-point iteration, as OpenCV's undistortPoints). */
static void undistort_point(double *x, double *y, const vw_distortion *d, double xd, double yd) {
    *x = xd, *y = yd;
    for (int it = 0; it < 100; it++) {
        double fx, fy;
        vw_distortion_apply(&fx, &fy, d, *x, *y);
        *x += xd - fx;
        *y += yd - fy;
    }
}

static void test_undistort_recovers_pattern(void) {
    vw_camera cam = {.width = 120, .height = 90, .fx = 100, .fy = 104, .cx = 60.3, .cy = 44.8};
    cam.dist = (vw_distortion){1, 0.08, -0.03, 0.01, 0.002, -0.001};
    vw_image dimg, und;
    vw_error err;
    VW_REQUIRE_OK(vw_image_alloc(&dimg, cam.width, cam.height, 1, &err), &err);
    /* The photo a distorting lens takes of the pattern. */
    double max_shift = 0;
    for (int j = 0; j < cam.height; j++)
        for (int i = 0; i < cam.width; i++) {
            double xd = (i + 0.5 - cam.cx) / cam.fx, yd = (j + 0.5 - cam.cy) / cam.fy, x, y;
            undistort_point(&x, &y, &cam.dist, xd, yd);
            double u = cam.fx * x + cam.cx, v = cam.fy * y + cam.cy;
            max_shift = fmax(max_shift, hypot(u - (i + 0.5), v - (j + 0.5)));
            float val = (float)pattern(u, v);
            size_t o = (size_t)j * cam.width + i;
            dimg.rgb[o * 3] = val, dimg.rgb[o * 3 + 1] = 1 - val, dimg.rgb[o * 3 + 2] = 0.25f;
            dimg.alpha[o] = 1;
        }
    VW_CHECK(max_shift > 2.0); /* the lens moves pixels by whole pixels: the test can fail */
    VW_REQUIRE_OK(vw_image_undistort(&und, &dimg, &cam, &err), &err);
    double worst = 0, worst_raw = 0;
    int checked = 0, outside = 0;
    for (int j = 0; j < cam.height; j++)
        for (int i = 0; i < cam.width; i++) {
            size_t o = (size_t)j * cam.width + i;
            double x = (i + 0.5 - cam.cx) / cam.fx, y = (j + 0.5 - cam.cy) / cam.fy, xd, yd;
            vw_distortion_apply(&xd, &yd, &cam.dist, x, y);
            double u = cam.fx * xd + cam.cx, v = cam.fy * yd + cam.cy;
            if (u < 0 || u > cam.width || v < 0 || v > cam.height) {
                outside += und.alpha[o] == 0.0f;
                continue;
            }
            if (u < 2 || u > cam.width - 2 || v < 2 || v > cam.height - 2) continue;
            double want = pattern(i + 0.5, j + 0.5);
            worst = fmax(worst, fabs(und.rgb[o * 3] - want));
            worst = fmax(worst, fabs(und.rgb[o * 3 + 1] - (1 - want)));
            worst_raw = fmax(worst_raw, fabs(dimg.rgb[o * 3] - want));
            checked++;
        }
    VW_CHECK(checked > cam.width * cam.height / 2);
    VW_CHECK(worst < 0.004);    /* bilinear error of this pattern: < 0.4 * 0.21^2 / 8 per axis */
    VW_CHECK(worst_raw > 0.05); /* the distorted photo itself is far off */
    printf("  undistort: %d pixels checked, worst error %.5f (distorted photo: %.3f), max lens shift %.2f px\n",
           checked, worst, worst_raw, max_shift);
    (void)outside;
    /* Undistort-and-downscale in one pass equals the two steps, bit for bit. */
    for (int f = 2; f <= 3; f++) {
        vw_image two, fused;
        VW_REQUIRE_OK(vw_image_downscale(&two, &und, f, &err), &err);
        VW_REQUIRE_OK(vw_image_undistort_downscale(&fused, &dimg, &cam, f, &err), &err);
        VW_REQUIRE(fused.width == two.width && fused.height == two.height && fused.alpha);
        size_t n = (size_t)two.width * two.height;
        VW_CHECK(memcmp(fused.rgb, two.rgb, n * 3 * sizeof(float)) == 0);
        VW_CHECK(memcmp(fused.alpha, two.alpha, n * sizeof(float)) == 0);
        vw_image_free(&two);
        vw_image_free(&fused);
    }
    /* Without distortion it is a copy. */
    vw_image copy;
    cam.dist.active = 0;
    VW_REQUIRE_OK(vw_image_undistort(&copy, &dimg, &cam, &err), &err);
    VW_CHECK(memcmp(copy.rgb, dimg.rgb, sizeof(float) * 3 * cam.width * cam.height) == 0);
    vw_image_free(&copy);
    cam.width = 100;
    VW_CHECK_FAILS(vw_image_undistort(&copy, &dimg, &cam, &err), &err, VW_ERR_VALUE, "120x90 but its camera is 100x90");
    vw_image_free(&dimg);
    vw_image_free(&und);
}

static void test_bad_images(void) {
    const char *dir = fresh_dir("test_image/bad");
    VW_REQUIRE(dir);
    VW_REQUIRE(fx_write_png(dir, "good.png", 64, 64, 3, 1) == 0);
    char *data;
    size_t n;
    vw_error err;
    VW_REQUIRE_OK(vw_read_file(&data, &n, in_dir(dir, "good.png"), 0, &err), &err);
    char p[4096];
    snprintf(p, sizeof p, "%s", in_dir(dir, "truncated.png"));
    VW_REQUIRE_OK(vw_write_file(p, data, n / 2, &err), &err);
    free(data);
    vw_image img;
    VW_CHECK_FAILS(vw_image_read(&img, p, &err), &err, VW_ERR_FORMAT, "truncated.png: cannot decode");
    VW_CHECK(img.rgb == NULL);
    fx_write_text(dir, "garbage.png", "this is not an image at all, just text");
    VW_CHECK_FAILS(vw_image_read(&img, in_dir(dir, "garbage.png"), &err), &err, VW_ERR_FORMAT,
                   "garbage.png: not a readable");
    fx_write_text(dir, "empty.jpg", "");
    VW_CHECK_FAILS(vw_image_read(&img, in_dir(dir, "empty.jpg"), &err), &err, VW_ERR_FORMAT, "empty.jpg: is empty");
    VW_CHECK_FAILS(vw_image_read(&img, in_dir(dir, "absent.png"), &err), &err, VW_ERR_IO, "absent.png: cannot open");
    VW_CHECK_FAILS(vw_image_read(&img, dir, &err), &err, VW_ERR_IO, "is a directory");
    int w, h;
    VW_CHECK_FAILS(vw_image_read_size(&w, &h, dir, &err), &err, VW_ERR_IO, "is a directory");
    VW_CHECK_FAILS(vw_image_read_size(&w, &h, in_dir(dir, "garbage.png"), &err), &err, VW_ERR_FORMAT, "not a readable");
    /* Writers: a directory in the way or a missing folder fail and leave nothing behind. */
    uint8_t px[12] = {0};
    VW_CHECK_FAILS(vw_png_write_u8(dir, px, 2, 2, 3, &err), &err, VW_ERR_IO, "is a directory");
    VW_CHECK_FAILS(vw_png_write_u8(in_dir(dir, "no/such/dir.png"), px, 2, 2, 3, &err), &err, VW_ERR_IO, "cannot write");
    VW_CHECK_FAILS(vw_png_write_u8(in_dir(dir, "x.png"), px, 2, 2, 2, &err), &err, VW_ERR_ARG, "2 channels");
    VW_CHECK(!vw_path_is_file(in_dir(dir, "x.png")));
}

/* ---- vw_images_load ---- */

static void make_view(vw_view *v, const char *dir, const char *name, int w, int h) {
    memset(v, 0, sizeof *v);
    char p[4096];
    vw_path_join(p, sizeof p, dir, name, NULL);
    v->name = strdup(name);
    v->image_path = strdup(p);
    v->cam = (vw_camera){.width = w, .height = h, .fx = 50, .fy = 50, .cx = w / 2.0, .cy = h / 2.0};
    v->cam.R[0] = v->cam.R[4] = v->cam.R[8] = 1;
}

static void test_images_load(void) {
    const char *dir = fresh_dir("test_image/load");
    VW_REQUIRE(dir);
    enum { N = 6, W = 20, H = 14 };
    vw_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.views = calloc(N, sizeof *sc.views);
    sc.n_views = N;
    for (int k = 0; k < N; k++) {
        char name[32];
        snprintf(name, sizeof name, "v%d.png", k);
        fx_write_png(dir, name, W, H, k == 0 ? 4 : 3, k);
        make_view(&sc.views[k], dir, name, W, H);
    }
    /* view 1 has a mask, view 2 a lens */
    fx_write_png(dir, "m1.png", W, H, 1, 99);
    sc.views[1].mask_path = strdup(in_dir(dir, "m1.png"));
    sc.views[2].cam.dist = (vw_distortion){1, 1.5, 0, 0, 0, 0}; /* moves the corners by ~1 px */
    vw_scene copy = sc;
    copy.views = calloc(N, sizeof *copy.views);
    for (int k = 0; k < N; k++)
        copy.views[k] = sc.views[k]; /* cameras only: strings shared */
    FILE *log = tmpfile();
    vw_image_load_options opt = {.downscale = 2, .background = {1.0f, 0.5f, 0.0f}, .progress = log};
    size_t bytes = vw_images_bytes(&sc, &opt);
    VW_CHECK_INT(bytes,
                 (size_t)(W / 2) * (H / 2) * sizeof(float) * (N * 3 + 2)); /* alpha: view 0 (RGBA), view 1 (mask) */
    vw_image par[N], ser[N];
    vw_error err;
    vw_pool *pool = vw_pool_new(3);
    VW_REQUIRE(pool);
    VW_REQUIRE_OK(vw_images_load(par, &sc, &opt, pool, &err), &err);
    opt.progress = NULL;
    VW_REQUIRE_OK(vw_images_load(ser, &copy, &opt, NULL, &err), &err);
    vw_pool_free(pool);
    rewind(log);
    char line[256] = "";
    VW_CHECK(fgets(line, sizeof line, log) != NULL);
    VW_CHECK(strstr(line, "6 images of 10x7") != NULL && strstr(line, "MB") != NULL);
    fclose(log);
    for (int k = 0; k < N; k++) {
        VW_CHECK_INT(par[k].width, W / 2);
        VW_CHECK_INT(par[k].height, H / 2);
        VW_CHECK_INT(sc.views[k].cam.width, W / 2);
        VW_CHECK_INT(sc.views[k].cam.height, H / 2);
        VW_CHECK_NEAR(sc.views[k].cam.fx, 25, 0);
        VW_CHECK_NEAR(sc.views[k].cam.cx, W / 4.0, 0);
        VW_CHECK_INT(sc.views[k].cam.dist.active, 0);
        VW_CHECK_INT(par[k].alpha != NULL, k <= 1);
        VW_CHECK(memcmp(par[k].rgb, ser[k].rgb, sizeof(float) * 3 * (W / 2) * (H / 2)) == 0);
    }
    /* View 0: RGBA over the background, alpha kept; pixel (0,0) of the half image averages 2x2. */
    double want_a = 0, want_r = 0, want_g = 0;
    for (int y = 0; y < 2; y++)
        for (int x = 0; x < 2; x++) {
            double a = fx_png_value(x, y, 3, 0) / 255.0;
            want_a += a / 4;
            want_r += (fx_png_value(x, y, 0, 0) / 255.0 * a + 1.0 * (1 - a)) / 4;
            want_g += (fx_png_value(x, y, 1, 0) / 255.0 * a + 0.5 * (1 - a)) / 4;
        }
    VW_CHECK_NEAR(par[0].alpha[0], want_a, 1e-6);
    VW_CHECK_NEAR(par[0].rgb[0], want_r, 1e-6);
    VW_CHECK_NEAR(par[0].rgb[1], want_g, 1e-6);
    /* View 1: the mask's gray is the alpha; the colour stays as in the photo (no alpha to composite). */
    double want_m = 0, want_c = 0;
    for (int y = 2; y < 4; y++)
        for (int x = 4; x < 6; x++) {
            want_m += fx_png_value(x, y, 0, 99) / 255.0 / 4;
            want_c += fx_png_value(x, y, 0, 1) / 255.0 / 4;
        }
    VW_CHECK_NEAR(par[1].alpha[1 * (W / 2) + 2], want_m, 1e-6);
    VW_CHECK_NEAR(par[1].rgb[(1 * (W / 2) + 2) * 3], want_c, 1e-6);
    /* View 2 was undistorted: it differs from a plain downscale of its photo. */
    vw_image raw, small;
    VW_REQUIRE_OK(vw_image_read(&raw, sc.views[2].image_path, &err), &err);
    VW_REQUIRE_OK(vw_image_downscale(&small, &raw, 2, &err), &err);
    double diff = 0;
    for (int i = 0; i < (W / 2) * (H / 2) * 3; i++)
        diff += fabs(small.rgb[i] - par[2].rgb[i]);
    VW_CHECK(diff > 0.1);
    vw_image_free(&raw);
    vw_image_free(&small);
    /* View 3 had no lens: exactly the plain downscale. */
    VW_REQUIRE_OK(vw_image_read(&raw, sc.views[3].image_path, &err), &err);
    VW_REQUIRE_OK(vw_image_downscale(&small, &raw, 2, &err), &err);
    diff = 0;
    for (int i = 0; i < (W / 2) * (H / 2) * 3; i++)
        diff += fabs(small.rgb[i] - par[3].rgb[i]);
    VW_CHECK_NEAR(diff, 0, 0);
    vw_image_free(&raw);
    vw_image_free(&small);
    for (int k = 0; k < N; k++)
        vw_image_free(&par[k]), vw_image_free(&ser[k]);
    free(copy.views);
    vw_scene_free(&sc);
}

static void test_images_load_size_mismatch(void) {
    const char *dir = fresh_dir("test_image/mismatch");
    VW_REQUIRE(dir);
    vw_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.views = calloc(3, sizeof *sc.views);
    sc.n_views = 3;
    for (int k = 0; k < 3; k++) {
        char name[32];
        snprintf(name, sizeof name, "v%d.png", k);
        fx_write_png(dir, name, k == 1 ? 10 : 12, 8, 3, k);
        make_view(&sc.views[k], dir, name, 12, 8);
    }
    vw_image imgs[3];
    vw_error err;
    VW_CHECK_FAILS(vw_images_load(imgs, &sc, NULL, NULL, &err), &err, VW_ERR_VALUE,
                   "v1.png: image is 10x8 but its camera (v1.png) says 12x8");
    VW_CHECK_INT(sc.views[0].cam.width, 12); /* cameras untouched on failure */
    for (int k = 0; k < 3; k++)
        VW_CHECK(imgs[k].rgb == NULL);
    /* A mask of the wrong size, and a missing mask. */
    fx_write_png(dir, "v1.png", 12, 8, 3, 1);
    fx_write_png(dir, "m.png", 6, 8, 1, 1);
    sc.views[2].mask_path = strdup(in_dir(dir, "m.png"));
    VW_CHECK_FAILS(vw_images_load(imgs, &sc, NULL, NULL, &err), &err, VW_ERR_VALUE,
                   "m.png: mask is 6x8 but its image is 12x8");
    vw_image_load_options opt = {.downscale = -2};
    VW_CHECK_FAILS(vw_images_load(imgs, &sc, &opt, NULL, &err), &err, VW_ERR_ARG, "downscale factor -2");
    vw_scene_free(&sc);
}

int main(void) {
    VW_RUN(test_png16_all_color_types);
    VW_RUN(test_png8_channels_roundtrip);
    VW_RUN(test_float_png_roundtrip);
    VW_RUN(test_jpeg_read);
    VW_RUN(test_downscale_area);
    VW_RUN(test_undistort_recovers_pattern);
    VW_RUN(test_bad_images);
    VW_RUN(test_images_load);
    VW_RUN(test_images_load_size_mismatch);
    return vw_test_finish();
}
