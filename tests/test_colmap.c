/* Tests of src/data/colmap*.c: COLMAP sparse models that the test writes itself, in binary and
 * text, with every supported camera model, shared and per-image cameras, missing images, and every
 * kind of bad input (truncation at every byte, huge counts, NaN, unknown models and camera ids). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/colmap.h"
#include "data/scene.h"
#include "vw_test.h"

/* ---- a small COLMAP model and its writers ---- */

typedef struct t_camera {
    int id, model; /* COLMAP model id */
    long long w, h;
    double params[12];
} t_camera;

typedef struct t_image {
    int id;
    double q[4], t[3];
    int camera_id;
    const char *name;
    int n2d;
} t_image;

typedef struct t_point {
    long long id;
    double xyz[3];
    uint8_t rgb[3];
    int track;
} t_point;

typedef struct t_model {
    t_camera cams[16];
    int n_cams;
    t_image ims[32];
    int n_ims;
    t_point pts[8];
    int n_pts;
} t_model;

static const char *const model_names[] = {"SIMPLE_PINHOLE", "PINHOLE", "SIMPLE_RADIAL",
                                          "RADIAL",         "OPENCV",  "OPENCV_FISHEYE"};
static const int model_params[] = {3, 4, 4, 5, 8, 8};

typedef struct buf {
    uint8_t *p;
    size_t n, cap;
} buf;

static void put(buf *b, const void *data, size_t n) {
    if (b->n + n > b->cap) {
        b->cap = 2 * (b->n + n) + 256;
        b->p = realloc(b->p, b->cap);
    }
    memcpy(b->p + b->n, data, n);
    b->n += n;
}
/* The test machine is little endian, as COLMAP's files are. */
static void put_u64(buf *b, uint64_t v) {
    put(b, &v, 8);
}
static void put_u32(buf *b, uint32_t v) {
    put(b, &v, 4);
}
static void put_f64(buf *b, double v) {
    put(b, &v, 8);
}

static void join(char *out, const char *dir, const char *name) {
    VW_CHECK_INT(vw_path_join(out, 4096, dir, name, NULL), 0);
}

static void save(const char *dir, const char *name, const void *data, size_t n) {
    char path[4096];
    vw_error err;
    join(path, dir, name);
    VW_CHECK_OK(vw_write_file(path, data, n, &err), &err);
}

static void write_cameras_bin(const t_model *m, const char *dir) {
    buf b = {0};
    put_u64(&b, (uint64_t)m->n_cams);
    for (int i = 0; i < m->n_cams; i++) {
        const t_camera *c = &m->cams[i];
        put_u32(&b, (uint32_t)c->id);
        put_u32(&b, (uint32_t)c->model);
        put_u64(&b, (uint64_t)c->w);
        put_u64(&b, (uint64_t)c->h);
        int np = c->model < 6 ? model_params[c->model] : 0;
        for (int k = 0; k < np; k++)
            put_f64(&b, c->params[k]);
    }
    save(dir, "cameras.bin", b.p, b.n);
    free(b.p);
}

static void write_images_bin(const t_model *m, const char *dir) {
    buf b = {0};
    put_u64(&b, (uint64_t)m->n_ims);
    for (int i = 0; i < m->n_ims; i++) {
        const t_image *im = &m->ims[i];
        put_u32(&b, (uint32_t)im->id);
        for (int k = 0; k < 4; k++)
            put_f64(&b, im->q[k]);
        for (int k = 0; k < 3; k++)
            put_f64(&b, im->t[k]);
        put_u32(&b, (uint32_t)im->camera_id);
        put(&b, im->name, strlen(im->name) + 1);
        put_u64(&b, (uint64_t)im->n2d);
        for (int k = 0; k < im->n2d; k++) {
            put_f64(&b, 10.5 + k);
            put_f64(&b, 20.25);
            put_u64(&b, k % 2 ? (uint64_t)-1 : (uint64_t)k);
        }
    }
    save(dir, "images.bin", b.p, b.n);
    free(b.p);
}

static void write_points_bin(const t_model *m, const char *dir) {
    buf b = {0};
    put_u64(&b, (uint64_t)m->n_pts);
    for (int i = 0; i < m->n_pts; i++) {
        const t_point *p = &m->pts[i];
        put_u64(&b, (uint64_t)p->id);
        for (int k = 0; k < 3; k++)
            put_f64(&b, p->xyz[k]);
        put(&b, p->rgb, 3);
        put_f64(&b, 0.5);
        put_u64(&b, (uint64_t)p->track);
        for (int k = 0; k < p->track; k++) {
            put_u32(&b, 1);
            put_u32(&b, (uint32_t)k);
        }
    }
    save(dir, "points3D.bin", b.p, b.n);
    free(b.p);
}

static void write_text(const t_model *m, const char *dir) {
    char path[4096];
    join(path, dir, "cameras.txt");
    FILE *f = fopen(path, "w");
    fprintf(f, "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n");
    for (int i = 0; i < m->n_cams; i++) {
        const t_camera *c = &m->cams[i];
        fprintf(f, "%d %s %lld %lld", c->id, model_names[c->model], c->w, c->h);
        for (int k = 0; k < model_params[c->model]; k++)
            fprintf(f, " %.17g", c->params[k]);
        fprintf(f, "\n");
    }
    fclose(f);
    join(path, dir, "images.txt");
    f = fopen(path, "w");
    fprintf(f, "# Image list with two lines of data per image:\n\n");
    for (int i = 0; i < m->n_ims; i++) {
        const t_image *im = &m->ims[i];
        fprintf(f, "%d %.17g %.17g %.17g %.17g %.17g %.17g %.17g %d %s\r\n", im->id, im->q[0], im->q[1], im->q[2],
                im->q[3], im->t[0], im->t[1], im->t[2], im->camera_id, im->name);
        for (int k = 0; k < im->n2d; k++)
            fprintf(f, "%s%.2f 20.25 %d", k ? " " : "", 10.5 + k, k % 2 ? -1 : k);
        fprintf(f, "\n");
    }
    fclose(f);
    join(path, dir, "points3D.txt");
    f = fopen(path, "w");
    fprintf(f, "# 3D point list with one line of data per point:\n");
    for (int i = 0; i < m->n_pts; i++) {
        const t_point *p = &m->pts[i];
        fprintf(f, "%lld %.17g %.17g %.17g %d %d %d 0.5", p->id, p->xyz[0], p->xyz[1], p->xyz[2], p->rgb[0], p->rgb[1],
                p->rgb[2]);
        for (int k = 0; k < p->track; k++)
            fprintf(f, " 1 %d", k);
        fprintf(f, "\n");
    }
    fclose(f);
}

/* Bulk rewrites (a thousand small files) go to RAM when /dev/shm is there: rewriting a file in
 * place on this machine's ext4 took 2-4 ms, which made the every-byte loops take many seconds. */
static const char *scratch_dir(const char *name) {
    static char path[256];
    snprintf(path, sizeof path, "/dev/shm/vw_%s_%ld", name, (long)getpid());
    vw_error err;
    if (vw_path_is_dir("/dev/shm") && vw_mkdir_p(path, &err) == VW_OK) return path;
    return vw_test_tmpdir(name);
}

static void scratch_remove(const char *path) {
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", path);
    if (strncmp(path, "/dev/shm/vw_", 12) == 0 && system(cmd) != 0) printf("cannot remove %s\n", path);
}

/* A workspace: <root>/sparse/0 holds the model, <root>/images the photos except those whose index
 * is in `missing` (a -1 terminated list). Returns the model folder. */
static const char *write_workspace(const t_model *m, const char *name, int binary, const int *missing) {
    static char model_dir[4096];
    const char *root = name[0] == '/' ? name : vw_test_tmpdir(name);
    if (!root) return NULL;
    char images[4096];
    vw_error err;
    join(model_dir, root, "sparse/0");
    join(images, root, "images");
    if (vw_mkdir_p(model_dir, &err) != VW_OK || vw_mkdir_p(images, &err) != VW_OK) return NULL;
    for (int i = 0; i < m->n_ims; i++) {
        int skip = 0;
        for (const int *k = missing; k && *k >= 0; k++)
            skip |= *k == i;
        if (!skip) save(images, m->ims[i].name, "x", 1);
    }
    if (binary) {
        write_cameras_bin(m, model_dir);
        write_images_bin(m, model_dir);
        write_points_bin(m, model_dir);
    } else {
        write_text(m, model_dir);
    }
    return model_dir;
}

/* One camera per supported model (ids 10..14, listed out of order), one image per camera, plus
 * three images sharing camera 11; names out of order so the sort shows. */
static void make_model(t_model *m) {
    memset(m, 0, sizeof *m);
    static const double params[5][8] = {
        {500, 320, 240},
        {510, 520, 321, 241},
        {530, 322, 242, -0.05},
        {540, 323, 243, -0.1, 0.02},
        {550, 560, 324, 244, -0.2, 0.03, 0.001, -0.002},
    };
    for (int i = 0; i < 5; i++) {
        t_camera *c = &m->cams[i];
        c->id = 14 - i;
        c->model = 4 - i;
        c->w = 640 + i;
        c->h = 480 + i;
        memcpy(c->params, params[4 - i], sizeof params[0]);
    }
    m->n_cams = 5;
    static const char *const names[8] = {"img_h.png", "img_c.png", "img_a.png", "img_f.png",
                                         "img_b.png", "img_g.png", "img_e.png", "img_d.png"};
    for (int i = 0; i < 8; i++) {
        t_image *im = &m->ims[i];
        im->id = 100 + i;
        /* 90 degrees about z for image 0, identity-ish tilts for the others. */
        double a = i == 0 ? M_PI / 4 : 0.1 * i;
        im->q[0] = cos(a);
        im->q[3] = sin(a);
        im->t[0] = i;
        im->t[1] = -2.5 * i;
        im->t[2] = 4;
        im->camera_id = i < 5 ? 10 + i : 11;
        im->name = names[i];
        im->n2d = i % 3;
    }
    m->n_ims = 8;
    for (int i = 0; i < 4; i++) {
        t_point *p = &m->pts[i];
        p->id = 1000 + i;
        p->xyz[0] = 0.125 * i;
        p->xyz[1] = -1.5;
        p->xyz[2] = 1e3 * i;
        p->rgb[0] = (uint8_t)(60 * i);
        p->rgb[1] = 7;
        p->rgb[2] = 255;
        p->track = i;
    }
    m->n_pts = 4;
}

static const vw_view *find_view(const vw_scene *s, const char *name) {
    for (int i = 0; i < s->n_views; i++)
        if (strcmp(s->views[i].name, name) == 0) return &s->views[i];
    return NULL;
}

/* Checks a loaded scene against the model it was written from. */
static void check_scene(const vw_scene *s, const t_model *m, int n_missing) {
    VW_CHECK_INT(s->n_listed, m->n_ims);
    VW_CHECK_INT(s->n_missing, n_missing);
    VW_CHECK_INT(s->n_views, m->n_ims - n_missing);
    VW_CHECK_INT(s->has_explicit_split, 0);
    for (int i = 1; i < s->n_views; i++)
        VW_CHECK(strcmp(s->views[i - 1].name, s->views[i].name) < 0);
    for (int i = 0; i < m->n_ims; i++) {
        const t_image *im = &m->ims[i];
        const vw_view *v = find_view(s, im->name);
        if (!v) continue;
        const t_camera *c = NULL;
        for (int k = 0; k < m->n_cams; k++)
            if (m->cams[k].id == im->camera_id) c = &m->cams[k];
        VW_REQUIRE(c);
        VW_CHECK_INT(v->cam.width, c->w);
        VW_CHECK_INT(v->cam.height, c->h);
        const double *p = c->params;
        int two_focals = c->model == 1 || c->model == 4;
        VW_CHECK_NEAR(v->cam.fx, p[0], 1e-12);
        VW_CHECK_NEAR(v->cam.fy, two_focals ? p[1] : p[0], 1e-12);
        VW_CHECK_NEAR(v->cam.cx, p[two_focals ? 2 : 1], 1e-12);
        VW_CHECK_NEAR(v->cam.cy, p[two_focals ? 3 : 2], 1e-12);
        double k1 = c->model == 2 || c->model == 3 ? p[3] : c->model == 4 ? p[4] : 0;
        double k2 = c->model == 3 ? p[4] : c->model == 4 ? p[5] : 0;
        VW_CHECK_NEAR(v->cam.dist.k1, k1, 1e-15);
        VW_CHECK_NEAR(v->cam.dist.k2, k2, 1e-15);
        VW_CHECK_NEAR(v->cam.dist.p1, c->model == 4 ? p[6] : 0, 1e-15);
        VW_CHECK_NEAR(v->cam.dist.p2, c->model == 4 ? p[7] : 0, 1e-15);
        VW_CHECK_NEAR(v->cam.dist.k3, 0, 0);
        VW_CHECK_INT(v->cam.dist.active, c->model >= 2);
        for (int k = 0; k < 3; k++)
            VW_CHECK_NEAR(v->cam.t[k], im->t[k], 1e-12);
        /* R is a rotation about z by twice the quaternion's half angle. */
        double a = 2 * atan2(im->q[3], im->q[0]);
        const double R[9] = {cos(a), -sin(a), 0, sin(a), cos(a), 0, 0, 0, 1};
        for (int k = 0; k < 9; k++)
            VW_CHECK_NEAR(v->cam.R[k], R[k], 1e-12);
        char suffix[64];
        snprintf(suffix, sizeof suffix, "/images/%s", im->name);
        size_t lp = strlen(v->image_path), ls = strlen(suffix);
        VW_CHECK(lp >= ls && strcmp(v->image_path + lp - ls, suffix) == 0);
        VW_CHECK(vw_path_is_file(v->image_path));
        VW_CHECK(v->mask_path == NULL);
    }
    VW_REQUIRE(s->n_points == m->n_pts);
    for (int i = 0; i < m->n_pts; i++)
        for (int k = 0; k < 3; k++) {
            VW_CHECK(s->points[3 * i + k] == (float)m->pts[i].xyz[k]);
            VW_CHECK_INT(s->point_rgb[3 * i + k], m->pts[i].rgb[k]);
        }
}

static void test_every_camera_model(void) {
    t_model m;
    make_model(&m);
    for (int binary = 0; binary < 2; binary++) {
        const char *dir =
            write_workspace(&m, binary ? "test_colmap/models_bin" : "test_colmap/models_txt", binary, NULL);
        VW_REQUIRE(dir);
        vw_scene s;
        vw_error err;
        VW_REQUIRE_OK(vw_colmap_load(&s, dir, NULL, &err), &err);
        VW_CHECK_INT(s.format, binary ? VW_SCENE_COLMAP_BINARY : VW_SCENE_COLMAP_TEXT);
        VW_CHECK_STR(s.path, dir);
        check_scene(&s, &m, 0);
        /* Default holdout: the 0th of the sorted names is test, the other 7 train. */
        VW_CHECK_STR(s.views[0].name, "img_a.png");
        VW_CHECK_INT(s.views[0].split, VW_SPLIT_TEST);
        for (int i = 1; i < s.n_views; i++)
            VW_CHECK_INT(s.views[i].split, VW_SPLIT_TRAIN);
        vw_scene_free(&s);
    }
}

static void test_shared_camera_and_split(void) {
    t_model m;
    make_model(&m);
    /* 20 images all on camera 12 (SIMPLE_RADIAL). */
    static char names[20][16];
    for (int i = 0; i < 20; i++) {
        snprintf(names[i], sizeof names[i], "s%02d.jpg", 19 - i);
        m.ims[i] = m.ims[i % 8];
        m.ims[i].id = i + 1;
        m.ims[i].name = names[i];
        m.ims[i].camera_id = 12;
    }
    m.n_ims = 20;
    const char *dir = write_workspace(&m, "test_colmap/shared", 1, NULL);
    VW_REQUIRE(dir);
    vw_scene s;
    vw_error err;
    VW_REQUIRE_OK(vw_colmap_load(&s, dir, NULL, &err), &err);
    check_scene(&s, &m, 0);
    int n_test = 0;
    for (int i = 0; i < s.n_views; i++) {
        VW_CHECK_INT(s.views[i].split, i % 8 == 0 ? VW_SPLIT_TEST : VW_SPLIT_TRAIN);
        n_test += s.views[i].split == VW_SPLIT_TEST;
        VW_CHECK_NEAR(s.views[i].cam.fx, 530, 0);
    }
    VW_CHECK_INT(n_test, 3);
    VW_CHECK_STR(s.views[8].name, "s08.jpg");
    vw_scene_free(&s);
    vw_scene_options opt = {.holdout_every = 3};
    VW_REQUIRE_OK(vw_colmap_load(&s, dir, &opt, &err), &err);
    for (int i = 0; i < s.n_views; i++)
        VW_CHECK_INT(s.views[i].split, i % 3 == 0 ? VW_SPLIT_TEST : VW_SPLIT_TRAIN);
    vw_scene_free(&s);
    opt.holdout_every = -1;
    VW_REQUIRE_OK(vw_colmap_load(&s, dir, &opt, &err), &err);
    for (int i = 0; i < s.n_views; i++)
        VW_CHECK_INT(s.views[i].split, VW_SPLIT_TRAIN);
    vw_scene_free(&s);
}

static int warnings;
static char last_warning[2048];
static void count_warning(void *user, const char *msg) {
    (void)user;
    warnings++;
    snprintf(last_warning, sizeof last_warning, "%s", msg);
}

static void test_missing_images(void) {
    t_model m;
    make_model(&m);
    static const int missing[] = {1, 6, -1};
    for (int binary = 0; binary < 2; binary++) {
        const char *dir = write_workspace(&m, "test_colmap/missing", binary, missing);
        VW_REQUIRE(dir);
        vw_scene s;
        vw_error err;
        warnings = 0;
        vw_log_set(count_warning, NULL);
        vw_status st = vw_colmap_load(&s, dir, NULL, &err);
        vw_log_set(NULL, NULL);
        VW_REQUIRE_OK(st, &err);
        check_scene(&s, &m, 2);
        VW_CHECK(find_view(&s, "img_c.png") == NULL);
        VW_CHECK(find_view(&s, "img_e.png") == NULL);
        VW_CHECK_INT(warnings, 1);
        VW_CHECK(strstr(last_warning, "2 of 8 images are missing") != NULL);
        vw_scene_free(&s);
    }
}

/* The model in <ws>/sparse (no /0), and the workspace folder itself given as the path. */
static void test_layouts(void) {
    t_model m;
    make_model(&m);
    const char *root = vw_test_tmpdir("test_colmap/layout");
    VW_REQUIRE(root);
    char sparse[4096], images[4096];
    vw_error err;
    join(sparse, root, "sparse");
    join(images, root, "images");
    VW_REQUIRE_OK(vw_mkdir_p(sparse, &err), &err);
    VW_REQUIRE_OK(vw_mkdir_p(images, &err), &err);
    for (int i = 0; i < m.n_ims; i++)
        save(images, m.ims[i].name, "x", 1);
    write_cameras_bin(&m, sparse);
    write_images_bin(&m, sparse);
    write_points_bin(&m, sparse);
    vw_scene s;
    VW_REQUIRE_OK(vw_colmap_load(&s, sparse, NULL, &err), &err);
    check_scene(&s, &m, 0);
    vw_scene_free(&s);
    VW_REQUIRE_OK(vw_colmap_load(&s, root, NULL, &err), &err);
    check_scene(&s, &m, 0);
    VW_CHECK_STR(s.path, root);
    vw_scene_free(&s);
    /* No points3D: a scene without points, and a warning. */
    char pts[4096];
    join(pts, sparse, "points3D.bin");
    remove(pts);
    vw_log_set(NULL, NULL);
    VW_REQUIRE_OK(vw_colmap_load(&s, sparse, NULL, &err), &err);
    VW_CHECK_INT(s.n_points, 0);
    VW_CHECK(s.points == NULL);
    vw_scene_free(&s);
    /* No model at all. */
    VW_CHECK_FAILS(vw_colmap_load(&s, images, NULL, &err), &err, VW_ERR_IO, "no COLMAP model");
    VW_CHECK_INT(s.n_views, 0);
    VW_CHECK(s.views == NULL);
    VW_CHECK_FAILS(vw_colmap_load(&s, "/nonexistent/colmap", NULL, &err), &err, VW_ERR_IO, "is not a folder");
}

/* Loads a model whose `file` has been replaced by data; expects failure with code and needle. */
static void expect_failure(const char *dir, const char *file, const void *data, size_t n, vw_status code,
                           const char *needle, int line) {
    char path[4096];
    join(path, dir, file);
    FILE *fp = fopen(path, "wb"); /* no fsync: the loops below write a thousand of these */
    VW_REQUIRE(fp);
    if (n) fwrite(data, 1, n, fp);
    fclose(fp);
    vw_scene s;
    vw_error err;
    vw_status st = vw_colmap_load(&s, dir, NULL, &err);
    if (st == code && strstr(err.msg, needle) && strstr(err.msg, file) && s.n_views == 0 && !s.views) {
        vw_test_passed_checks++;
    } else {
        vw_test_fail(__FILE__, line, "%s (%zu bytes): expected %s with \"%s\", got %s: \"%s\"", file, n,
                     vw_status_string(code), needle, vw_status_string(st), err.msg);
        if (st == VW_OK) vw_scene_free(&s);
    }
}

static void *slurp(const char *dir, const char *file, size_t *n) {
    char path[4096], *data = NULL;
    vw_error err;
    join(path, dir, file);
    VW_CHECK_OK(vw_read_file(&data, n, path, 0, &err), &err);
    return data;
}

static void test_truncated_binary(void) {
    t_model m;
    make_model(&m);
    char scratch[256];
    snprintf(scratch, sizeof scratch, "%s", scratch_dir("test_colmap_truncated"));
    const char *dir = write_workspace(&m, scratch, 1, NULL);
    VW_REQUIRE(dir);
    static const char *const files[] = {"cameras.bin", "images.bin", "points3D.bin"};
    for (int f = 0; f < 3; f++) {
        size_t n;
        uint8_t *orig = slurp(dir, files[f], &n);
        VW_REQUIRE(orig);
        int failed_before = vw_test_failed_checks;
        /* Every proper prefix fails, naming the file; never a crash (ASan watches). */
        for (size_t cut = 0; cut < n; cut++)
            expect_failure(dir, files[f], orig, cut, VW_ERR_FORMAT, "", __LINE__);
        /* A cut inside the last record says "truncated" with the byte offset. */
        expect_failure(dir, files[f], orig, n - 3, VW_ERR_FORMAT, "truncated", __LINE__);
        /* One byte too many: the counts do not add up. */
        uint8_t *longer = malloc(n + 1);
        memcpy(longer, orig, n);
        longer[n] = 0;
        expect_failure(dir, files[f], longer, n + 1, VW_ERR_FORMAT, "counts do not add up", __LINE__);
        free(longer);
        save(dir, files[f], orig, n);
        free(orig);
        if (vw_test_failed_checks > failed_before) break;
    }
    vw_scene s;
    vw_error err;
    VW_REQUIRE_OK(vw_colmap_load(&s, dir, NULL, &err), &err);
    vw_scene_free(&s);
    scratch_remove(scratch);
}

static void test_huge_counts(void) {
    t_model m;
    make_model(&m);
    char scratch[256];
    snprintf(scratch, sizeof scratch, "%s", scratch_dir("test_colmap_huge"));
    const char *dir = write_workspace(&m, scratch, 1, NULL);
    VW_REQUIRE(dir);
    size_t n;
    /* Leading counts of 2^60 and 2^31. */
    static const uint64_t counts[] = {(uint64_t)1 << 60, (uint64_t)1 << 31, 1000};
    static const char *const files[] = {"cameras.bin", "images.bin", "points3D.bin"};
    for (int f = 0; f < 3; f++) {
        uint8_t *orig = slurp(dir, files[f], &n);
        VW_REQUIRE(orig);
        for (int c = 0; c < 3; c++) {
            uint8_t *bad = malloc(n);
            memcpy(bad, orig, n);
            memcpy(bad, &counts[c], 8);
            expect_failure(dir, files[f], bad, n, VW_ERR_FORMAT, "declares", __LINE__);
            free(bad);
        }
        save(dir, files[f], orig, n);
        free(orig);
    }
    /* num_points2D of the first image (offset 8 + 4 + 56 + 4 + strlen + 1) beyond the file end. */
    uint8_t *im = slurp(dir, "images.bin", &n);
    VW_REQUIRE(im);
    size_t off = 8 + 4 + 56 + 4 + strlen(m.ims[0].name) + 1;
    uint64_t big = (uint64_t)1 << 62;
    memcpy(im + off, &big, 8);
    expect_failure(dir, "images.bin", im, n, VW_ERR_FORMAT, "declares 4611686018427387904 2D points", __LINE__);
    big = 1000;
    memcpy(im + off, &big, 8);
    expect_failure(dir, "images.bin", im, n, VW_ERR_FORMAT, "2D points", __LINE__);
    free(im);
    /* A track length beyond the file end (first point: 8 + 8 + 24 + 3 + 8). */
    write_images_bin(&m, dir);
    uint8_t *pt = slurp(dir, "points3D.bin", &n);
    VW_REQUIRE(pt);
    memcpy(pt + 8 + 8 + 24 + 3 + 8, &big, 8);
    expect_failure(dir, "points3D.bin", pt, n, VW_ERR_FORMAT, "track elements", __LINE__);
    free(pt);
    scratch_remove(scratch);
}

/* Loads dir and expects failure with code and a message containing needle and file. */
static void expect_load_fails(const char *dir, vw_status code, const char *file, const char *needle, int line) {
    vw_scene s;
    vw_error err;
    vw_status st = vw_colmap_load(&s, dir, NULL, &err);
    if (st == code && strstr(err.msg, needle) && strstr(err.msg, file) && s.n_views == 0 && !s.views) {
        vw_test_passed_checks++;
    } else {
        vw_test_fail(__FILE__, line, "expected %s with \"%s\" and \"%s\", got %s: \"%s\"", vw_status_string(code), file,
                     needle, vw_status_string(st), err.msg);
        if (st == VW_OK) vw_scene_free(&s);
    }
}

static void test_bad_values_binary(void) {
    t_model m;
    const char *dir;
    make_model(&m);
    m.cams[1].params[2] = NAN;
    VW_REQUIRE((dir = write_workspace(&m, "test_colmap/bad_bin", 1, NULL)));
    expect_load_fails(dir, VW_ERR_VALUE, "cameras.bin", "camera 13: parameter 2 of RADIAL is not finite", __LINE__);
    make_model(&m);
    m.cams[0].params[0] = -5;
    write_cameras_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "cameras.bin", "focal length -5", __LINE__);
    make_model(&m);
    m.cams[0].w = 0;
    write_cameras_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "cameras.bin", "image size 0x480", __LINE__);
    make_model(&m);
    m.cams[2].model = 99;
    write_cameras_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_UNSUPPORTED, "cameras.bin", "unknown camera model id 99", __LINE__);
    make_model(&m);
    m.cams[2].model = 5; /* OPENCV_FISHEYE: known to COLMAP, not to us */
    write_cameras_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_UNSUPPORTED, "cameras.bin", "OPENCV_FISHEYE is not supported", __LINE__);
    make_model(&m);
    m.cams[3].id = m.cams[2].id;
    write_cameras_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_FORMAT, "cameras.bin", "camera id 12 is listed twice", __LINE__);
    make_model(&m);
    write_cameras_bin(&m, dir);
    m.ims[4].q[2] = INFINITY;
    write_images_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "images.bin", "image 104 (img_b.png): quaternion component 2 is not finite",
                      __LINE__);
    make_model(&m);
    m.ims[4].q[0] = 0;
    m.ims[4].q[3] = 0;
    write_images_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "images.bin", "quaternion is zero", __LINE__);
    make_model(&m);
    m.ims[3].camera_id = 77;
    write_images_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_FORMAT, "images.bin", "image 103 (img_f.png) refers to camera 77", __LINE__);
    make_model(&m);
    write_images_bin(&m, dir);
    m.pts[2].xyz[1] = NAN;
    write_points_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "points3D.bin", "point 1002: coordinate 1", __LINE__);
    m.pts[2].xyz[1] = 1e300;
    write_points_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_VALUE, "points3D.bin", "finite float", __LINE__);
    /* An empty image name. */
    make_model(&m);
    write_points_bin(&m, dir);
    m.ims[2].name = "";
    write_images_bin(&m, dir);
    expect_load_fails(dir, VW_ERR_FORMAT, "images.bin", "empty image name", __LINE__);
}

/* Replaces line `line_no` (1-based) of a text file with `text`. */
static void replace_line(const char *dir, const char *file, int line_no, const char *text) {
    size_t n;
    char *data = slurp(dir, file, &n);
    VW_REQUIRE(data);
    buf b = {0};
    int line = 1;
    for (char *p = data; *p;) {
        char *nl = strchr(p, '\n');
        size_t len = nl ? (size_t)(nl - p + 1) : strlen(p);
        if (line == line_no) {
            put(&b, text, strlen(text));
            put(&b, "\n", 1);
        } else {
            put(&b, p, len);
        }
        p += len;
        line++;
    }
    save(dir, file, b.p, b.n);
    free(b.p);
    free(data);
}

static void test_bad_text(void) {
    t_model m;
    make_model(&m);
    const char *dir = write_workspace(&m, "test_colmap/bad_txt", 0, NULL);
    VW_REQUIRE(dir);
    struct {
        const char *file;
        int line;
        const char *text;
        vw_status code;
        const char *needle;
    } cases[] = {
        {"cameras.txt", 3, "14 OPENCV 640 480 550 560 324 244 -0.2 0.03 0.001", VW_ERR_FORMAT,
         "line 3: OPENCV takes 8 parameters, got 7"},
        {"cameras.txt", 4, "13 RADIAL 641 481 540 323 abc -0.1 0.02", VW_ERR_FORMAT,
         "line 4: parameter 'abc' is not a number"},
        {"cameras.txt", 4, "13 RADIAL 641 481 540 323 nan -0.1 0.02", VW_ERR_VALUE, "line 4: parameter is not finite"},
        {"cameras.txt", 5, "12 FISHEYE_X 642 482 1 2 3", VW_ERR_UNSUPPORTED,
         "line 5: unknown camera model 'FISHEYE_X'"},
        {"cameras.txt", 5, "12 FOV 642 482 1 2 3 4 5", VW_ERR_UNSUPPORTED,
         "line 5: camera 12: camera model FOV is not supported"},
        {"cameras.txt", 6, "11 PINHOLE", VW_ERR_FORMAT, "line 6: expected CAMERA_ID MODEL WIDTH HEIGHT"},
        {"cameras.txt", 6, "11 PINHOLE 1.5 2 3 4 5 6", VW_ERR_FORMAT, "line 6: width '1.5' is not an integer"},
        {"images.txt", 3, "100 1 0 0 0 0 0 0 10", VW_ERR_FORMAT, "line 3: expected IMAGE_ID QW"},
        {"images.txt", 3, "100 1 0 0 inf 0 0 0 10 img_h.png", VW_ERR_VALUE,
         "line 3: quaternion component is not finite"},
        {"images.txt", 4, "1 2", VW_ERR_FORMAT, "line 4: 2D points of image 100"},
        {"images.txt", 5, "101 1 0 0 0 0 0 0 99 img_c.png", VW_ERR_FORMAT, "image 101 (img_c.png) refers to camera 99"},
        {"points3D.txt", 2, "1000 0 -1.5 0 0 7 255", VW_ERR_FORMAT, "line 2: expected POINT3D_ID"},
        {"points3D.txt", 3, "1001 0.125 -1.5 1000 60 7 256 0.5 1 0", VW_ERR_VALUE,
         "line 3: colour 256 is outside 0..255"},
        {"points3D.txt", 3, "1001 0.125 -1.5 1000 60 7 255 0.5 1", VW_ERR_FORMAT, "line 3: expected POINT3D_ID"},
        {"points3D.txt", 4, "1002 0.25 -NaN 2000 120 7 255 0.5", VW_ERR_VALUE, "line 4: coordinate is not finite"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_text(&m, dir);
        replace_line(dir, cases[i].file, cases[i].line, cases[i].text);
        vw_scene s;
        vw_error err;
        vw_status st = vw_colmap_load(&s, dir, NULL, &err);
        if (st == cases[i].code && strstr(err.msg, cases[i].needle) && strstr(err.msg, cases[i].file))
            vw_test_passed_checks++;
        else
            vw_test_fail(__FILE__, __LINE__, "case %zu: expected %s with \"%s\", got %s: \"%s\"", i,
                         vw_status_string(cases[i].code), cases[i].needle, vw_status_string(st), err.msg);
        if (st == VW_OK) vw_scene_free(&s);
    }
    /* A binary file under a .txt name. */
    write_text(&m, dir);
    write_cameras_bin(&m, dir);
    char from[4096], to[4096];
    join(from, dir, "cameras.bin");
    join(to, dir, "cameras.txt");
    VW_REQUIRE(rename(from, to) == 0);
    vw_scene s;
    vw_error err;
    VW_CHECK_FAILS(vw_colmap_load(&s, dir, NULL, &err), &err, VW_ERR_FORMAT, "NUL bytes");
    /* No cameras at all: the first image's camera is unknown (found by the mutation test). */
    write_text(&m, dir);
    save(dir, "cameras.txt", "", 0);
    VW_CHECK_FAILS(vw_colmap_load(&s, dir, NULL, &err), &err, VW_ERR_FORMAT, "refers to camera 10");
    /* Empty files are an empty model, not an error: zero images, zero points. */
    write_text(&m, dir);
    save(dir, "images.txt", "", 0);
    save(dir, "points3D.txt", "# none\n", 7);
    VW_REQUIRE_OK(vw_colmap_load(&s, dir, NULL, &err), &err);
    VW_CHECK_INT(s.n_views, 0);
    VW_CHECK_INT(s.n_listed, 0);
    VW_CHECK_INT(s.n_points, 0);
    vw_scene_free(&s);
}

/* Random byte changes and cuts of each file, binary and text: never a crash (ASan watches), and
 * every refusal names the file. */
static uint32_t fuzz_state = 2463534242u;
static uint32_t fuzz_next(void) {
    fuzz_state ^= fuzz_state << 13;
    fuzz_state ^= fuzz_state >> 17;
    fuzz_state ^= fuzz_state << 5;
    return fuzz_state;
}

static void test_mutations(void) {
    t_model m;
    make_model(&m);
    char scratch[256];
    snprintf(scratch, sizeof scratch, "%s", scratch_dir("test_colmap_mutations"));
    static const char *const files[2][3] = {{"cameras.txt", "images.txt", "points3D.txt"},
                                            {"cameras.bin", "images.bin", "points3D.bin"}};
    for (int binary = 0; binary < 2; binary++) {
        const char *dir = write_workspace(&m, scratch, binary, NULL);
        VW_REQUIRE(dir);
        for (int f = 0; f < 3; f++) {
            size_t n;
            char *orig = slurp(dir, files[binary][f], &n), *copy = malloc(n);
            VW_REQUIRE(orig && copy);
            int loaded = 0, refused = 0, unnamed = 0;
            for (int r = 0; r < 400; r++) {
                memcpy(copy, orig, n);
                for (int e = 1 + (int)(fuzz_next() % 3); e > 0; e--) {
                    static const char picks[] = {0, '\n', ' ', '#', '9', '-', (char)0xff, (char)0x7f};
                    copy[fuzz_next() % n] = fuzz_next() % 2 ? (char)fuzz_next() : picks[fuzz_next() % sizeof picks];
                }
                size_t len = fuzz_next() % 4 == 0 ? fuzz_next() % n : n;
                char path[4096];
                join(path, dir, files[binary][f]);
                FILE *fp = fopen(path, "wb");
                VW_REQUIRE(fp);
                fwrite(copy, 1, len, fp);
                fclose(fp);
                vw_scene s;
                vw_error err;
                if (vw_colmap_load(&s, dir, NULL, &err) == VW_OK) {
                    loaded++;
                    vw_scene_free(&s);
                } else {
                    refused++;
                    unnamed += strstr(err.msg, "sparse/0") == NULL;
                }
            }
            printf("  %s: %d mutants loaded, %d refused\n", files[binary][f], loaded, refused);
            VW_CHECK_INT(unnamed, 0);
            VW_CHECK(refused > 0);
            save(dir, files[binary][f], orig, n);
            free(orig);
            free(copy);
        }
    }
    scratch_remove(scratch);
}

int main(void) {
    VW_RUN(test_every_camera_model);
    VW_RUN(test_shared_camera_and_split);
    VW_RUN(test_missing_images);
    VW_RUN(test_layouts);
    VW_RUN(test_truncated_binary);
    VW_RUN(test_huge_counts);
    VW_RUN(test_bad_values_binary);
    VW_RUN(test_bad_text);
    VW_RUN(test_mutations);
    return vw_test_finish();
}
