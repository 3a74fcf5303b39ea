/* Tests of src/data/transforms_json.c and scene.c on generated datasets: the three dialects, split
 * files, per-frame intrinsics, masks, missing images, distortion, pose conversion, holdout, extent. */
#include <stb_image_write.h>

#include "core/progress.h"
#include "data/scene.h"
#include "data/scene_load.h"
#include "scene_fixtures.h"
#include "vw_test.h"

typedef struct log_capture {
    int count;
    char last[2048];
} log_capture;

static void capture(void *user, const char *msg) {
    log_capture *c = user;
    c->count++;
    snprintf(c->last, sizeof c->last, "%s", msg);
}

static char g_dir[4096];
static const char *fresh_dir(const char *name) {
    const char *d = vw_test_tmpdir(name);
    if (!d) return NULL;
    snprintf(g_dir, sizeof g_dir, "%s", d);
    return g_dir;
}

static int mkdir_in(const char *dir, const char *sub) {
    char p[4096];
    vw_path_join(p, sizeof p, dir, sub, NULL);
    vw_error err;
    return vw_mkdir_p(p, &err) == VW_OK ? 0 : -1;
}

static int write_jpg(const char *dir, const char *name, int w, int h) {
    char p[4096];
    vw_path_join(p, sizeof p, dir, name, NULL);
    unsigned char *px = malloc((size_t)w * h * 3);
    for (int i = 0; i < w * h * 3; i++)
        px[i] = (unsigned char)(i * 31 % 251);
    int ok = stbi_write_jpg(p, w, h, 3, px, 90);
    free(px);
    return ok ? 0 : -1;
}

static const vw_view *find_view(const vw_scene *s, const char *name) {
    for (int i = 0; i < s->n_views; i++)
        if (strcmp(s->views[i].name, name) == 0) return &s->views[i];
    return NULL;
}

/* NeRF-synthetic: camera_angle_x only, paths without extension, three split files. */
static void write_synthetic(const char *dir, int w, int h) {
    static const char *const splits[3] = {"train", "val", "test"};
    static const int counts[3] = {3, 2, 2};
    for (int s = 0; s < 3; s++) {
        mkdir_in(dir, splits[s]);
        cJSON *root = cJSON_CreateObject();
        cJSON_AddNumberToObject(root, "camera_angle_x", 0.6911112070083618);
        cJSON *frames = cJSON_AddArrayToObject(root, "frames");
        for (int k = 0; k < counts[s]; k++) {
            char fp[64], img[64];
            snprintf(fp, sizeof fp, "./%s/r_%d", splits[s], k);
            snprintf(img, sizeof img, "%s/r_%d.png", splits[s], k);
            fx_write_png(dir, img, w, h, 4, k);
            cJSON *fr = fx_frame(fp, k + 10 * s);
            cJSON_AddNumberToObject(fr, "rotation", 0.0125);
            cJSON_AddItemToArray(frames, fr);
        }
        char name[64];
        snprintf(name, sizeof name, "transforms_%s.json", splits[s]);
        fx_write_json(dir, name, root);
    }
}

static void test_nerf_synthetic_splits(void) {
    const char *dir = fresh_dir("test_transforms/synthetic");
    VW_REQUIRE(dir);
    write_synthetic(dir, 40, 30);
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, NULL, &err), &err);
    VW_CHECK_INT(sc.format, VW_SCENE_NERF_SYNTHETIC);
    VW_CHECK_INT(sc.n_views, 7);
    VW_CHECK_INT(sc.n_listed, 7);
    VW_CHECK_INT(sc.n_missing, 0);
    VW_CHECK_INT(sc.has_explicit_split, 1);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TRAIN), 3);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_VAL), 2);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 2);
    const vw_view *v = find_view(&sc, "./val/r_1");
    VW_REQUIRE(v);
    VW_CHECK_INT(v->split, VW_SPLIT_VAL);
    VW_CHECK(strstr(v->image_path, "val/r_1.png") != NULL);
    VW_CHECK_INT(v->cam.width, 40);
    VW_CHECK_INT(v->cam.height, 30);
    double focal = 0.5 * 40 / tan(0.5 * 0.6911112070083618);
    VW_CHECK_NEAR(v->cam.fx, focal, 1e-9);
    VW_CHECK_NEAR(v->cam.fy, focal, 1e-9);
    VW_CHECK_NEAR(v->cam.cx, 20.0, 1e-12);
    VW_CHECK_NEAR(v->cam.cy, 15.0, 1e-12);
    VW_CHECK_INT(v->cam.dist.active, 0);
    VW_CHECK(v->mask_path == NULL);
    vw_scene_free(&sc);
    /* One split file on its own. */
    char p[4096];
    vw_path_join(p, sizeof p, dir, "transforms_val.json", NULL);
    VW_REQUIRE_OK(vw_scene_load(&sc, p, NULL, &err), &err);
    VW_CHECK_INT(sc.n_views, 2);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_VAL), 2);
    VW_CHECK_INT(sc.has_explicit_split, 1);
    vw_scene_free(&sc);
}

/* The angle gives the focal with the width of the real image, whatever w the file states. */
static void test_angle_uses_real_width(void) {
    const char *dir = fresh_dir("test_transforms/angle");
    VW_REQUIRE(dir);
    fx_write_png(dir, "a.png", 50, 50, 3, 0);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "camera_angle_x", 1.0);
    cJSON_AddNumberToObject(root, "w", 100);
    cJSON_AddNumberToObject(root, "h", 100);
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "frames"), fx_frame("a", 0));
    fx_write_json(dir, "transforms.json", root);
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, NULL, &err), &err);
    VW_CHECK_INT(sc.views[0].cam.width, 50);
    VW_CHECK_NEAR(sc.views[0].cam.fx, 25.0 / tan(0.5), 1e-9);
    vw_scene_free(&sc);
}

/* instant-ngp, like the fox: global intrinsics with distortion, JPEGs, some images missing. */
static void test_instant_ngp_missing_and_distortion(void) {
    const char *dir = fresh_dir("test_transforms/ngp");
    VW_REQUIRE(dir);
    mkdir_in(dir, "images");
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "fl_x", 30.5);
    cJSON_AddNumberToObject(root, "fl_y", 31.5);
    cJSON_AddNumberToObject(root, "cx", 12.25);
    cJSON_AddNumberToObject(root, "cy", 20.75);
    cJSON_AddNumberToObject(root, "w", 24.0);
    cJSON_AddNumberToObject(root, "h", 40.0);
    cJSON_AddNumberToObject(root, "k1", 0.05);
    cJSON_AddNumberToObject(root, "k2", -0.08);
    cJSON_AddNumberToObject(root, "p1", -0.001);
    cJSON_AddNumberToObject(root, "p2", 0.0002);
    cJSON_AddNumberToObject(root, "aabb_scale", 4);
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    for (int k = 0; k < 10; k++) {
        char name[64];
        snprintf(name, sizeof name, "images/%04d.jpg", k + 1);
        if (k != 2 && k != 5 && k != 9) write_jpg(dir, name, 24, 40);
        cJSON_AddItemToArray(frames, fx_frame(name, k));
    }
    fx_write_json(dir, "transforms.json", root);
    log_capture cap = {0, ""};
    vw_log_set(capture, &cap);
    vw_scene sc;
    vw_error err;
    vw_status s = vw_scene_load(&sc, dir, NULL, &err);
    vw_log_set(NULL, NULL);
    VW_REQUIRE_OK(s, &err);
    VW_CHECK_INT(sc.format, VW_SCENE_INSTANT_NGP);
    VW_CHECK_INT(sc.n_listed, 10);
    VW_CHECK_INT(sc.n_views, 7);
    VW_CHECK_INT(sc.n_missing, 3);
    VW_CHECK_INT(cap.count, 1);
    VW_CHECK(strstr(cap.last, "3 of 10") != NULL);
    VW_CHECK(strstr(cap.last, "0003.jpg") != NULL);
    const vw_camera *c = &sc.views[0].cam;
    VW_CHECK_NEAR(c->fx, 30.5, 0);
    VW_CHECK_NEAR(c->fy, 31.5, 0);
    VW_CHECK_NEAR(c->cx, 12.25, 0);
    VW_CHECK_NEAR(c->cy, 20.75, 0);
    VW_CHECK_INT(c->width, 24);
    VW_CHECK_INT(c->height, 40);
    VW_CHECK_INT(c->dist.active, 1);
    VW_CHECK_NEAR(c->dist.k1, 0.05, 0);
    VW_CHECK_NEAR(c->dist.k2, -0.08, 0);
    VW_CHECK_NEAR(c->dist.k3, 0, 0);
    VW_CHECK_NEAR(c->dist.p1, -0.001, 0);
    VW_CHECK_NEAR(c->dist.p2, 0.0002, 0);
    VW_CHECK_INT(sc.has_explicit_split, 0);
    /* Default holdout: 7 views in name order, the 0th is the test view. */
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 1);
    VW_CHECK_INT(find_view(&sc, "images/0001.jpg")->split, VW_SPLIT_TEST);
    vw_scene_free(&sc);
}

/* nerfstudio: camera_model, per-frame intrinsics, masks, explicit split lists. */
static void test_nerfstudio_per_frame(void) {
    const char *dir = fresh_dir("test_transforms/nerfstudio");
    VW_REQUIRE(dir);
    mkdir_in(dir, "images");
    mkdir_in(dir, "masks");
    cJSON *root = cJSON_CreateObject();
    cJSON_AddStringToObject(root, "camera_model", "OPENCV");
    cJSON_AddStringToObject(root, "ply_file_path", "sparse_pc.ply");
    fx_write_text(dir, "sparse_pc.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
                  "0.5 -1 2 255 0 10\n1 2 3 0 128 0\n-4 0.25 0 1 2 3\n");
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    for (int k = 0; k < 4; k++) {
        char img[64], mask[64];
        snprintf(img, sizeof img, "images/f%d.png", k);
        snprintf(mask, sizeof mask, "masks/f%d.png", k);
        fx_write_png(dir, img, 16 + k, 12, 3, k);
        fx_write_png(dir, mask, 16 + k, 12, 1, k);
        cJSON *fr = fx_frame(img, k);
        cJSON_AddNumberToObject(fr, "fl_x", 20 + k);
        cJSON_AddNumberToObject(fr, "fl_y", 21 + k);
        cJSON_AddNumberToObject(fr, "cx", 8);
        cJSON_AddNumberToObject(fr, "cy", 6);
        cJSON_AddNumberToObject(fr, "w", 16 + k);
        cJSON_AddNumberToObject(fr, "h", 12);
        cJSON_AddNumberToObject(fr, "k1", k == 1 ? 0.1 : 0.0);
        if (k < 3) cJSON_AddStringToObject(fr, "mask_path", mask);
        cJSON_AddItemToArray(frames, fr);
    }
    const char *train[] = {"images/f0.png", "./images/f2.png"}, *test[] = {"images/f1.png"}, *val[] = {"images/f3.png"};
    cJSON_AddItemToObject(root, "train_filenames", cJSON_CreateStringArray(train, 2));
    cJSON_AddItemToObject(root, "val_filenames", cJSON_CreateStringArray(val, 1));
    cJSON_AddItemToObject(root, "test_filenames", cJSON_CreateStringArray(test, 1));
    fx_write_json(dir, "transforms.json", root);
    vw_scene sc;
    vw_error err;
    char p[4096];
    vw_path_join(p, sizeof p, dir, "transforms.json", NULL);
    VW_REQUIRE_OK(vw_scene_load(&sc, p, NULL, &err), &err);
    VW_CHECK_INT(sc.format, VW_SCENE_NERFSTUDIO);
    VW_REQUIRE(sc.n_views == 4);
    VW_CHECK_INT(sc.has_explicit_split, 1);
    for (int k = 0; k < 4; k++) {
        const vw_view *v = &sc.views[k];
        VW_CHECK_NEAR(v->cam.fx, 20 + k, 0);
        VW_CHECK_NEAR(v->cam.fy, 21 + k, 0);
        VW_CHECK_INT(v->cam.width, 16 + k);
        VW_CHECK_INT(v->cam.dist.active, k == 1);
        VW_CHECK_INT(v->mask_path != NULL, k < 3);
    }
    VW_CHECK(strstr(sc.views[0].mask_path, "masks/f0.png") != NULL);
    VW_REQUIRE(sc.n_points == 3 && sc.points && sc.point_rgb);
    VW_CHECK_NEAR(sc.points[0], 0.5, 0);
    VW_CHECK_NEAR(sc.points[8], 0, 0);
    VW_CHECK_NEAR(sc.points[6], -4, 0);
    VW_CHECK_INT(sc.point_rgb[4], 128);
    VW_CHECK_INT(sc.point_rgb[8], 3);
    VW_CHECK_INT(sc.views[0].split, VW_SPLIT_TRAIN);
    VW_CHECK_INT(sc.views[1].split, VW_SPLIT_TEST);
    VW_CHECK_INT(sc.views[2].split, VW_SPLIT_TRAIN);
    VW_CHECK_INT(sc.views[3].split, VW_SPLIT_VAL);
    vw_scene_free(&sc);
}

/* OpenGL camera-to-world in, OpenCV world-to-camera out. */
static void test_pose_conversion(void) {
    const char *dir = fresh_dir("test_transforms/pose");
    VW_REQUIRE(dir);
    fx_write_png(dir, "a.png", 20, 10, 3, 0);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "fl_x", 10);
    cJSON_AddNumberToObject(root, "w", 20);
    cJSON_AddNumberToObject(root, "h", 10);
    cJSON *fr = cJSON_CreateObject();
    cJSON_AddStringToObject(fr, "file_path", "a.png");
    double pos[3] = {3, -2, 1.5}, target[3] = {0.5, 0.25, 0};
    cJSON_AddItemToObject(fr, "transform_matrix", fx_look_at(pos, target));
    cJSON_AddItemToArray(cJSON_AddArrayToObject(root, "frames"), fr);
    fx_write_json(dir, "transforms.json", root);
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, NULL, &err), &err);
    const vw_camera *c = &sc.views[0].cam;
    VW_CHECK_NEAR(c->fy, 10, 0); /* fl_y defaults to fl_x */
    VW_CHECK_NEAR(c->cx, 10, 0);
    VW_CHECK_NEAR(c->cy, 5, 0);
    double ctr[3];
    vw_camera_center(ctr, c);
    for (int i = 0; i < 3; i++)
        VW_CHECK_NEAR(ctr[i], pos[i], 1e-12);
    double uv[2];
    double depth = fx_project(uv, c, target);
    double dist = sqrt(2.5 * 2.5 + 2.25 * 2.25 + 1.5 * 1.5);
    VW_CHECK_NEAR(depth, dist, 1e-12); /* looking down +z */
    VW_CHECK_NEAR(uv[0], c->cx, 1e-9);
    VW_CHECK_NEAR(uv[1], c->cy, 1e-9);
    double above[3] = {target[0], target[1], target[2] + 0.5};
    fx_project(uv, c, above);
    VW_CHECK(uv[1] < c->cy); /* world up is image up: OpenCV y points down */
    /* R is a rotation. */
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 3; b++) {
            double dot = 0;
            for (int k = 0; k < 3; k++)
                dot += c->R[a * 3 + k] * c->R[b * 3 + k];
            VW_CHECK_NEAR(dot, a == b, 1e-12);
        }
    vw_scene_free(&sc);
}

static void test_extensions_tried(void) {
    const char *dir = fresh_dir("test_transforms/ext");
    VW_REQUIRE(dir);
    fx_write_png(dir, "a.png", 8, 8, 3, 0);
    write_jpg(dir, "b.jpg", 8, 8);
    write_jpg(dir, "c.jpeg", 8, 8);
    write_jpg(dir, "d.JPG", 8, 8);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "camera_angle_x", 0.8);
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    const char *names[4] = {"a", "./b", "c", "d"};
    for (int k = 0; k < 4; k++)
        cJSON_AddItemToArray(frames, fx_frame(names[k], k));
    fx_write_json(dir, "transforms.json", root);
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, NULL, &err), &err);
    VW_REQUIRE(sc.n_views == 4);
    VW_CHECK(strstr(sc.views[0].image_path, "a.png") != NULL);
    VW_CHECK(strstr(sc.views[1].image_path, "b.jpg") != NULL);
    VW_CHECK(strstr(sc.views[2].image_path, "c.jpeg") != NULL);
    VW_CHECK(strstr(sc.views[3].image_path, "d.JPG") != NULL);
    VW_CHECK_STR(sc.views[1].name, "./b");
    vw_scene_free(&sc);
}

/* 3DGS's llffhold: views sorted by name, every Nth goes to test. */
static void test_holdout(void) {
    const char *dir = fresh_dir("test_transforms/holdout");
    VW_REQUIRE(dir);
    cJSON *root = cJSON_CreateObject();
    cJSON_AddNumberToObject(root, "fl_x", 10);
    cJSON_AddNumberToObject(root, "w", 8);
    cJSON_AddNumberToObject(root, "h", 8);
    cJSON *frames = cJSON_AddArrayToObject(root, "frames");
    for (int k = 16; k >= 0; k--) { /* listed in reverse name order */
        char name[32];
        snprintf(name, sizeof name, "i%02d.png", k);
        fx_write_png(dir, name, 8, 8, 3, k);
        cJSON_AddItemToArray(frames, fx_frame(name, k));
    }
    fx_write_json(dir, "transforms.json", root);
    vw_scene sc;
    vw_error err;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, NULL, &err), &err);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 3);
    VW_CHECK_INT(find_view(&sc, "i00.png")->split, VW_SPLIT_TEST);
    VW_CHECK_INT(find_view(&sc, "i08.png")->split, VW_SPLIT_TEST);
    VW_CHECK_INT(find_view(&sc, "i16.png")->split, VW_SPLIT_TEST);
    VW_CHECK_INT(find_view(&sc, "i01.png")->split, VW_SPLIT_TRAIN);
    vw_scene_free(&sc);
    vw_scene_options opt = {.holdout_every = 5};
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, &opt, &err), &err);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 4); /* 0, 5, 10, 15 */
    VW_CHECK_INT(find_view(&sc, "i15.png")->split, VW_SPLIT_TEST);
    vw_scene_free(&sc);
    opt.holdout_every = -1;
    VW_REQUIRE_OK(vw_scene_load(&sc, dir, &opt, &err), &err);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TEST), 0);
    VW_CHECK_INT(vw_scene_count_split(&sc, VW_SPLIT_TRAIN), 17);
    vw_scene_free(&sc);
}

/* 1.1 x the largest distance of a training camera from the centres' mean. */
static void test_extent_and_downscale(void) {
    vw_view views[4];
    memset(views, 0, sizeof views);
    double centres[4][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 3, 0}, {50, 50, 50}};
    for (int i = 0; i < 4; i++) {
        vw_camera *c = &views[i].cam;
        c->R[0] = c->R[4] = c->R[8] = 1;
        for (int k = 0; k < 3; k++)
            c->t[k] = -centres[i][k];
        views[i].split = i == 3 ? VW_SPLIT_TEST : VW_SPLIT_TRAIN;
    }
    vw_scene sc;
    memset(&sc, 0, sizeof sc);
    sc.views = views;
    sc.n_views = 4;
    /* mean of the training centres (0, 1, 0): distances 1.414, 1.414, 2 */
    VW_CHECK_NEAR(vw_scene_extent(&sc), 1.1 * 2.0, 1e-12);
    sc.n_views = 0;
    VW_CHECK_NEAR(vw_scene_extent(&sc), 0, 0);
    vw_camera c = {.width = 801, .height = 600, .fx = 1000, .fy = 900, .cx = 400.5, .cy = 300};
    vw_camera_downscale(&c, 4);
    VW_CHECK_INT(c.width, 200);
    VW_CHECK_INT(c.height, 150);
    VW_CHECK_NEAR(c.fx, 250, 0);
    VW_CHECK_NEAR(c.fy, 225, 0);
    VW_CHECK_NEAR(c.cx, 100.125, 0);
    VW_CHECK_NEAR(c.cy, 75, 0);
}

static void test_distortion_model(void) {
    vw_distortion d = {1, 0.1, -0.05, 0.01, 0.002, -0.003};
    double xd, yd, x = 0.3, y = -0.2, r2 = x * x + y * y;
    vw_distortion_apply(&xd, &yd, &d, x, y);
    double radial = 1 + 0.1 * r2 - 0.05 * r2 * r2 + 0.01 * r2 * r2 * r2;
    VW_CHECK_NEAR(xd, x * radial + 2 * 0.002 * x * y + -0.003 * (r2 + 2 * x * x), 1e-15);
    VW_CHECK_NEAR(yd, y * radial + 0.002 * (r2 + 2 * y * y) + 2 * -0.003 * x * y, 1e-15);
}

static void test_dispatch(void) {
    const char *dir = fresh_dir("test_transforms/dispatch");
    VW_REQUIRE(dir);
    vw_scene sc;
    vw_error err;
    VW_CHECK_FAILS(vw_scene_load(&sc, dir, NULL, &err), &err, VW_ERR_FORMAT, "no dataset found");
    VW_CHECK_INT(sc.n_views, 0);
    fx_write_text(dir, "notes.txt", "hello");
    char p[4096];
    vw_path_join(p, sizeof p, dir, "notes.txt", NULL);
    VW_CHECK_FAILS(vw_scene_load(&sc, p, NULL, &err), &err, VW_ERR_UNSUPPORTED, "notes.txt");
    vw_path_join(p, sizeof p, dir, "absent", NULL);
    VW_CHECK_FAILS(vw_scene_load(&sc, p, NULL, &err), &err, VW_ERR_IO, "no such file or folder");
}

/* A COLMAP workspace (text model in sparse/0, photos in images/) goes to vw_colmap_load; so does
 * the model folder itself and a file of the model. */
static void test_dispatch_colmap(void) {
    const char *dir = fresh_dir("test_transforms/colmap");
    VW_REQUIRE(dir);
    mkdir_in(dir, "sparse/0");
    mkdir_in(dir, "images");
    fx_write_png(dir, "images/a.png", 16, 12, 3, 0);
    fx_write_png(dir, "images/b.png", 16, 12, 3, 1);
    fx_write_text(dir, "sparse/0/cameras.txt", "# cameras\n1 PINHOLE 16 12 20 21 8 6\n");
    fx_write_text(dir, "sparse/0/images.txt", "# images\n1 1 0 0 0 0 0 4 1 a.png\n\n2 1 0 0 0 1 0 4 1 b.png\n\n");
    fx_write_text(dir, "sparse/0/points3D.txt", "# points\n1 0.5 0.25 0 255 0 0 0.1 1 0\n");
    char p[4096];
    const char *paths[3] = {dir, "sparse/0", "sparse/0/cameras.txt"};
    for (int k = 0; k < 3; k++) {
        if (k)
            vw_path_join(p, sizeof p, dir, paths[k], NULL);
        else
            snprintf(p, sizeof p, "%s", dir);
        vw_scene sc;
        vw_error err;
        vw_log_set(NULL, NULL);
        VW_REQUIRE_OK(vw_scene_load(&sc, p, NULL, &err), &err);
        VW_CHECK_INT(sc.format, VW_SCENE_COLMAP_TEXT);
        VW_CHECK_INT(sc.n_views, 2);
        VW_CHECK_INT(sc.n_points, 1);
        VW_CHECK_NEAR(sc.views[0].cam.fy, 21, 0);
        vw_scene_free(&sc);
    }
}

int main(void) {
    VW_RUN(test_nerf_synthetic_splits);
    VW_RUN(test_angle_uses_real_width);
    VW_RUN(test_instant_ngp_missing_and_distortion);
    VW_RUN(test_nerfstudio_per_frame);
    VW_RUN(test_pose_conversion);
    VW_RUN(test_extensions_tried);
    VW_RUN(test_holdout);
    VW_RUN(test_extent_and_downscale);
    VW_RUN(test_distortion_model);
    VW_RUN(test_dispatch);
    VW_RUN(test_dispatch_colmap);
    return vw_test_finish();
}
