/* Tests of src/report/world_eval: the Veggie World against photos and the splat. */
#include <math.h>
#include <stdlib.h>

#include "core/fileio.h"
#include "render/composite.h"
#include "render/orbit.h"
#include "render/render.h"
#include "report/world_eval.h"
#include "veggie/catalog.h"
#include "vw_test.h"
#include "world/world.h"

enum { SIZE = 64 };

typedef struct fixture {
    vw_catalog cat;
    vw_world world;
    vw_renderer *r;
    vw_camera cam;
    vw_gaussians g;
    vw_image photo;
} fixture;

static int fixture_init(fixture *f, float splat_x) {
    vw_error err;
    memset(f, 0, sizeof *f);
    if (vw_catalog_builtin(&f->cat, &err) != VW_OK) return 0;
    f->world.n = 1;
    f->world.inst = calloc(1, sizeof *f->world.inst);
    f->world.catalog = &f->cat;
    vw_instance *in = &f->world.inst[0];
    in->veggie = vw_catalog_find(&f->cat, "apple");
    in->rot[0] = in->rot[4] = in->rot[8] = 1;
    const float *S = f->cat.items[in->veggie].extents;
    float s = 1.0f / fmaxf(S[0], fmaxf(S[1], S[2]));
    in->scale[0] = in->scale[1] = in->scale[2] = s; /* about one unit across */
    vw_world_update_bounds(&f->world);
    if (vw_renderer_new(&f->r, &f->world, &err) != VW_OK) return 0;
    const float eye[3] = {0, 0, 3}, target[3] = {0, 0, 0}, up[3] = {0, 1, 0};
    vw_camera_look_at(&f->cam, eye, target, up, 40, SIZE, SIZE);
    /* one opaque round Gaussian of about the apple's size */
    if (vw_gaussians_init(&f->g, 1, 1, &err) != VW_OK) return 0;
    vw_means(&f->g)[0] = splat_x;
    for (int k = 0; k < 3; k++)
        vw_log_scales(&f->g)[k] = logf(0.3f);
    vw_quats(&f->g)[0] = 1;
    vw_opacity(&f->g)[0] = 6;
    /* the photo is the world's own render over a grey background */
    if (vw_image_alloc(&f->photo, SIZE, SIZE, 0, &err) != VW_OK) return 0;
    uint8_t rgb[SIZE * SIZE * 3];
    float cov[SIZE * SIZE];
    vw_render_options ro = {.spp = 4, .transparent = 1, .up = {0, 1, 0}};
    if (vw_render_view(rgb, cov, NULL, f->r, &f->cam, &ro, NULL, NULL, &err) != VW_OK) return 0;
    const float bg[3] = {0.5f, 0.5f, 0.5f};
    vw_render_over(f->photo.rgb, rgb, cov, SIZE * SIZE, bg);
    return 1;
}

static void fixture_free(fixture *f) {
    vw_renderer_free(f->r);
    vw_world_free(&f->world);
    vw_catalog_free(&f->cat);
    vw_gaussians_free(&f->g);
    vw_image_free(&f->photo);
}

static vw_world_eval_input input_of(fixture *f, const char *png_dir) {
    vw_world_eval_input in = {.renderer = f->r,
                              .splat = &f->g,
                              .cams = &f->cam,
                              .photos = &f->photo,
                              .n = 1,
                              .background = {0.5f, 0.5f, 0.5f},
                              .render = {.spp = 4, .up = {0, 1, 0}},
                              .png_dir = png_dir};
    static const char *const names[] = {"front"};
    in.names = names;
    return in;
}

static void test_world_matches_its_own_photo(void) {
    fixture f;
    VW_REQUIRE(fixture_init(&f, 0.0f));
    const char *dir = vw_test_tmpdir("test_world_eval/png");
    VW_REQUIRE(dir);
    vw_world_eval_input in = input_of(&f, dir);
    vw_world_eval e;
    vw_error err;
    VW_REQUIRE_OK(vw_world_eval_views(&e, &in, NULL, &err), &err);
    VW_CHECK_INT(e.n, 1);
    VW_CHECK(e.mean_psnr > 45); /* the same render: only the 8-bit rounding differs */
    VW_CHECK(e.mean_ssim > 0.99f);
    VW_CHECK(e.views[0].coverage > 0.05f && e.views[0].coverage < 0.6f);
    VW_CHECK(e.mean_iou > 0.3f && e.mean_iou <= 1.0f); /* a round Gaussian over a round apple */
    char png[4200];
    snprintf(png, sizeof png, "%s/front.png", dir);
    vw_image out;
    VW_REQUIRE_OK(vw_image_read(&out, png, &err), &err);
    VW_CHECK_INT(out.width, 3 * SIZE); /* photo | splat | Veggie World */
    vw_image_free(&out);
    char json[4200];
    snprintf(json, sizeof json, "%s/veggie_eval.json", dir);
    VW_CHECK_OK(vw_world_eval_write_json(json, &e, in.names, &err), &err);
    VW_CHECK(!vw_test_file_has(json, "\"flatten\"")); /* written only when the contrast was cut */
    e.flatten = 0.5f;
    VW_CHECK_OK(vw_world_eval_write_json(json, &e, in.names, &err), &err);
    VW_CHECK(vw_test_file_has(json, "\"flatten\":\t0.5"));
    vw_world_eval_free(&e);
    fixture_free(&f);
}

static void test_misplaced_splat_has_no_overlap(void) {
    fixture f;
    VW_REQUIRE(fixture_init(&f, 50.0f)); /* far out of view */
    vw_world_eval_input in = input_of(&f, NULL);
    vw_world_eval e;
    vw_error err;
    VW_REQUIRE_OK(vw_world_eval_views(&e, &in, NULL, &err), &err);
    VW_CHECK_NEAR(e.mean_iou, 0.0, 1e-6);
    VW_CHECK_NEAR(e.views[0].splat_alpha, 0.0, 1e-6);
    vw_world_eval_free(&e);
    /* a photo of the wrong size is refused, naming the view */
    f.photo.width = 10;
    VW_CHECK_FAILS(vw_world_eval_views(&e, &in, NULL, &err), &err, VW_ERR_VALUE, "front");
    f.photo.width = SIZE;
    fixture_free(&f);
}

/* Views whose photos share a file name (NeRF-synthetic's val/r_0 and test/r_0) get a panel each. */
static void test_panels_of_views_sharing_a_name(void) {
    fixture f;
    VW_REQUIRE(fixture_init(&f, 0.0f));
    const char *dir = vw_test_tmpdir("test_world_eval/names");
    VW_REQUIRE(dir);
    vw_world_eval_input in = input_of(&f, dir);
    const vw_camera cams[3] = {f.cam, f.cam, f.cam};
    const vw_image photos[3] = {f.photo, f.photo, f.photo};
    static const char *const names[] = {"./val/r_0.png", "./test/r_0.png", "./test/r_1.png"};
    in.cams = cams, in.photos = photos, in.names = names, in.n = 3;
    vw_world_eval e;
    vw_error err;
    VW_REQUIRE_OK(vw_world_eval_views(&e, &in, NULL, &err), &err);
    const char *files[] = {"val_r_0.png", "test_r_0.png", "r_1.png"};
    for (int i = 0; i < 3; i++) {
        char png[4200];
        snprintf(png, sizeof png, "%s/%s", dir, files[i]);
        if (!vw_path_is_file(png)) printf("  missing %s\n", png);
        VW_CHECK(vw_path_is_file(png));
    }
    vw_world_eval_free(&e);
    fixture_free(&f);
}

int main(void) {
    VW_RUN(test_world_matches_its_own_photo);
    VW_RUN(test_panels_of_views_sharing_a_name);
    VW_RUN(test_misplaced_splat_has_no_overlap);
    return vw_test_finish();
}
