/* Tests of src/veggie catalog: the built-in vegetables are closed, outward-facing, measured, distinct;
 * assets load through assimp with their colours; bad assets fail naming the file. */
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "veggie/catalog.h"
#include "report/contact_sheet.h"
#include "veggie/regularizer.h"
#include "vw_test.h"

static const char *const PAPER_SIXTEEN[16] = {
    "apple",  "bell_pepper", "broccoli",  "cabbage", "carrot", "garlic",  "gourd",         "mango",
    "orange", "peach",       "cut_peach", "pear",    "potato", "pumpkin", "russet_potato", "sweet_pepper"};

static void check_mesh(const vw_mesh *m, const char *name, int min_tris, int max_tris) {
    vw_error err;
    vw_status s = vw_mesh_check_closed(m, &err);
    if (s)
        vw_test_fail(__FILE__, __LINE__, "%s: not closed: %s", name, err.msg);
    else
        vw_test_passed_checks++;
    double vol = vw_mesh_signed_volume(m);
    if (!(vol > 0))
        vw_test_fail(__FILE__, __LINE__, "%s: signed volume %g <= 0", name, vol);
    else
        vw_test_passed_checks++;
    if (m->n_triangles < min_tris || m->n_triangles > max_tris)
        vw_test_fail(__FILE__, __LINE__, "%s: %d triangles, expected %d..%d", name, m->n_triangles, min_tris, max_tris);
    else
        vw_test_passed_checks++;
    /* Normals are unit and point outward on average: sum of n . (p - centroid) > 0. */
    double dot = 0;
    for (int i = 0; i < m->n_vertices; i++) {
        const float *n = m->normals + 3 * i;
        VW_CHECK_NEAR(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.0, 1e-3);
        dot += n[0] * m->positions[3 * i] + n[1] * m->positions[3 * i + 1] + n[2] * m->positions[3 * i + 2];
    }
    VW_CHECK(dot > 0);
}

static void test_builtin_sixteen_closed(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    VW_REQUIRE(c.n >= 16);
    for (int i = 0; i < 16; i++) {
        int k = vw_catalog_find(&c, PAPER_SIXTEEN[i]);
        if (k < 0) {
            vw_test_fail(__FILE__, __LINE__, "missing vegetable %s", PAPER_SIXTEEN[i]);
            continue;
        }
        const vw_vegetable *v = &c.items[k];
        check_mesh(&v->mesh, v->name, 300, 8000);
        check_mesh(&v->mesh_low, v->name, 60, 2000);
        VW_CHECK(v->mesh_low.n_triangles < v->mesh.n_triangles / 2);
        /* Extents are the bounds, and the box is centred on the origin. */
        float lo[3], hi[3];
        vw_mesh_bounds(lo, hi, &v->mesh);
        for (int a = 0; a < 3; a++) {
            VW_CHECK_NEAR(hi[a] - lo[a], v->extents[a], 1e-5);
            VW_CHECK_NEAR(lo[a] + hi[a], 0.0, 1e-5);
        }
        /* Colours vary over the surface (not one flat colour). */
        int varied = 0;
        for (int j = 1; j < v->mesh.n_vertices && !varied; j++)
            varied = memcmp(v->mesh.colors, v->mesh.colors + 3 * j, 3) != 0;
        VW_CHECK(varied);
    }
    VW_CHECK_INT(vw_catalog_find(&c, "durian"), -1);
    vw_catalog_free(&c);
}

static void test_builtin_colours_read_as_vegetables(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    const float *apple = c.items[vw_catalog_find(&c, "apple")].mean_color;
    const float *broc = c.items[vw_catalog_find(&c, "broccoli")].mean_color;
    const float *orange = c.items[vw_catalog_find(&c, "orange")].mean_color;
    const float *pumpkin = c.items[vw_catalog_find(&c, "pumpkin")].mean_color;
    const float *garlic = c.items[vw_catalog_find(&c, "garlic")].mean_color;
    VW_CHECK(apple[0] > 2 * apple[1] && apple[0] > 2 * apple[2]); /* red */
    VW_CHECK(broc[1] > broc[0] && broc[1] > broc[2]);             /* green */
    VW_CHECK(orange[0] > orange[1] && orange[1] > 2 * orange[2]); /* orange */
    VW_CHECK(pumpkin[0] > pumpkin[1] && pumpkin[1] > 2 * pumpkin[2]);
    VW_CHECK(garlic[0] > 0.8f && garlic[1] > 0.8f && garlic[2] > 0.7f); /* near white */
    /* The carrot's body is orange and its top is green (the leaves). */
    const vw_vegetable *carrot = &c.items[vw_catalog_find(&c, "carrot")];
    int orange_low = 0, green_high = 0;
    for (int i = 0; i < carrot->mesh.n_vertices; i++) {
        const uint8_t *col = carrot->mesh.colors + 3 * i;
        float z = carrot->mesh.positions[3 * i + 2];
        if (z < 0 && col[0] > col[1] && col[1] > col[2]) orange_low++;
        if (z > 0.5f * carrot->extents[2] * 0.6f && col[1] > col[0] && col[1] > col[2]) green_high++;
    }
    VW_CHECK(orange_low > 100);
    VW_CHECK(green_high > 100);
    vw_catalog_free(&c);
}

static void test_builtin_ratios_distinct_and_thin_ones_thinnest(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    for (int i = 0; i < c.n; i++)
        for (int j = i + 1; j < c.n; j++) {
            float d = vw_catalog_pair_distance(&c.items[i], &c.items[j]);
            if (d < VW_CATALOG_NEAR_DISTANCE)
                vw_test_fail(__FILE__, __LINE__, "%s and %s too close in ratios: %g", c.items[i].name, c.items[j].name,
                             d);
            else
                vw_test_passed_checks++;
        }
    /* The smallest / largest extent ratio: carrot and sweet pepper are the two thinnest. */
    float thin[2] = {2, 2};
    int who[2] = {-1, -1};
    for (int i = 0; i < c.n; i++) {
        float s[3], r[3];
        vw_vegetable_sorted_ratios(s, r, &c.items[i]);
        if (r[1] < thin[0]) {
            thin[1] = thin[0];
            who[1] = who[0];
            thin[0] = r[1];
            who[0] = i;
        } else if (r[1] < thin[1]) {
            thin[1] = r[1];
            who[1] = i;
        }
    }
    VW_REQUIRE(who[0] >= 0 && who[1] >= 0);
    int carrot = vw_catalog_find(&c, "carrot"), pepper = vw_catalog_find(&c, "sweet_pepper");
    VW_CHECK((who[0] == carrot && who[1] == pepper) || (who[0] == pepper && who[1] == carrot));
    /* Some are flat (pumpkin), some round (orange), some long (gourd). */
    float s[3], r[3];
    vw_vegetable_sorted_ratios(s, r, &c.items[vw_catalog_find(&c, "pumpkin")]);
    VW_CHECK(r[0] < 0.75f && r[2] > 0.95f);
    vw_vegetable_sorted_ratios(s, r, &c.items[vw_catalog_find(&c, "orange")]);
    VW_CHECK(r[1] > 0.9f);
    vw_catalog_free(&c);
}

static void test_closed_check_catches_holes_and_flips(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    vw_mesh m;
    VW_REQUIRE_OK(vw_mesh_copy(&m, &c.items[0].mesh, &err), &err);
    VW_CHECK_OK(vw_mesh_check_closed(&m, &err), &err);
    uint32_t t = m.indices[4];
    m.indices[4] = m.indices[5];
    m.indices[5] = t; /* triangle 1 flipped */
    VW_CHECK_FAILS(vw_mesh_check_closed(&m, &err), &err, VW_ERR_VALUE, "edge");
    m.indices[5] = m.indices[4];
    m.indices[4] = t;
    m.n_triangles--; /* the last triangle removed: a hole */
    VW_CHECK_FAILS(vw_mesh_check_closed(&m, &err), &err, VW_ERR_VALUE, "no opposite");
    m.n_triangles++;
    VW_CHECK_OK(vw_mesh_check_closed(&m, &err), &err);
    vw_mesh_flip(&m);
    VW_CHECK(vw_mesh_signed_volume(&m) < 0);
    vw_mesh_free(&m);
    vw_catalog_free(&c);
}

static void write_text(const char *dir, const char *name, const char *text) {
    char path[4096];
    vw_path_join(path, sizeof path, dir, name, NULL);
    vw_error err;
    VW_CHECK_OK(vw_write_file(path, text, strlen(text), &err), &err);
}

static const char CUBE_OBJ[] =
    "mtllib box.mtl\nusemtl red\n"
    "v -1 -2 -0.5\nv 3 -2 -0.5\nv 3 2 -0.5\nv -1 2 -0.5\nv -1 -2 0.5\nv 3 -2 0.5\nv 3 2 0.5\nv -1 2 0.5\n"
    "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
static const char RED_MTL[] = "newmtl red\nKd 0.9 0.1 0.05\n";

static void test_assets_obj_with_material(void) {
    const char *dir = vw_test_tmpdir("test_catalog/assets");
    VW_REQUIRE(dir);
    write_text(dir, "box.obj", CUBE_OBJ);
    write_text(dir, "box.mtl", RED_MTL);
    write_text(dir, "notes.txt", "not an asset");
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_load_assets(&c, dir, &err), &err);
    VW_REQUIRE(c.n == 1);
    const vw_vegetable *v = &c.items[0];
    VW_CHECK_STR(v->name, "box");
    VW_CHECK_INT(v->mesh.n_triangles, 12);
    VW_CHECK_NEAR(v->extents[0], 4.0, 1e-5);
    VW_CHECK_NEAR(v->extents[1], 4.0, 1e-5);
    VW_CHECK_NEAR(v->extents[2], 1.0, 1e-5);
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, &v->mesh);
    VW_CHECK_NEAR(lo[0] + hi[0], 0.0, 1e-5); /* recentred: the box spanned x in [-1, 3] */
    VW_CHECK_NEAR(v->mean_color[0], 0.9, 0.01);
    VW_CHECK_NEAR(v->mean_color[1], 0.1, 0.01);
    VW_CHECK_NEAR(v->mean_color[2], 0.05, 0.01);
    VW_CHECK(v->mesh_low.n_triangles == 12);
    VW_CHECK_OK(vw_mesh_check_closed(&v->mesh, &err), &err);
    vw_catalog_free(&c);
}

static void test_assets_bad_input_names_file(void) {
    const char *dir = vw_test_tmpdir("test_catalog/bad_assets");
    VW_REQUIRE(dir);
    vw_catalog c;
    vw_error err;
    VW_CHECK_FAILS(vw_catalog_load_assets(&c, dir, &err), &err, VW_ERR_VALUE, "no OBJ");
    char missing[4096];
    vw_path_join(missing, sizeof missing, dir, "nope", NULL);
    VW_CHECK_FAILS(vw_catalog_load_assets(&c, missing, &err), &err, VW_ERR_IO, "nope");
    write_text(dir, "broken.glb", "glTF this is not a real binary glTF file at all");
    VW_CHECK_FAILS(vw_catalog_load_assets(&c, dir, &err), &err, VW_ERR_FORMAT, "broken.glb");
    /* A material naming a texture that is not there: the error names the texture and the asset. */
    const char *dir2 = vw_test_tmpdir("test_catalog/missing_texture");
    VW_REQUIRE(dir2);
    write_text(dir2, "tex.obj",
               "mtllib tex.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\n"
               "f 1/1 3/3 2/2\nf 1/1 2/2 4/3\nf 1/1 4/3 3/3\nf 2/2 3/3 4/1\n");
    write_text(dir2, "tex.mtl", "newmtl m\nKd 1 1 1\nmap_Kd palette_missing.png\n");
    VW_CHECK_FAILS(vw_catalog_load_assets(&c, dir2, &err), &err, VW_ERR_IO, "palette_missing.png");
    VW_CHECK(strstr(err.msg, "tex.obj") != NULL);
}

static void test_contact_sheet_shows_each_vegetable(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin(&c, &err), &err);
    const vw_contact_options o = {48, 2, {0, 0, 0}, 1};
    uint8_t *rgb;
    int w, h;
    VW_REQUIRE_OK(vw_catalog_sheet_render(&rgb, &w, &h, &c, &o, NULL, &err), &err);
    VW_CHECK_INT(w, 4 * 48);
    VW_CHECK(h > 4 * 48);
    int row_h = h / 4;
    /* Each cell's centre differs from its corner (the sky): a vegetable is in every cell. */
    for (int i = 0; i < c.n; i++) {
        int x0 = (i % 4) * 48, y0 = (i / 4) * row_h, differ = 0;
        const uint8_t *corner = rgb + 3 * ((size_t)(y0 + 1) * w + x0 + 1);
        for (int y = y0 + 16; y < y0 + 32; y++)
            for (int x = x0 + 16; x < x0 + 32; x++) {
                const uint8_t *p = rgb + 3 * ((size_t)y * w + x);
                differ += abs(p[0] - corner[0]) + abs(p[1] - corner[1]) + abs(p[2] - corner[2]) > 60;
            }
        if (differ < 10)
            vw_test_fail(__FILE__, __LINE__, "%s: only %d pixels differ from the sky", c.items[i].name, differ);
        else
            vw_test_passed_checks++;
    }
    /* The apple's cell centre is red. */
    const uint8_t *p = rgb + 3 * ((size_t)(24) * w + 24);
    VW_CHECK(p[0] > 2 * p[1] && p[0] > 2 * p[2]);
    free(rgb);
    vw_catalog_free(&c);
    vw_catalog empty = {0, NULL};
    VW_CHECK_FAILS(vw_catalog_sheet_render(&rgb, &w, &h, &empty, &o, NULL, &err), &err, VW_ERR_VALUE, "empty");
}

int main(void) {
    VW_RUN(test_builtin_sixteen_closed);
    VW_RUN(test_builtin_colours_read_as_vegetables);
    VW_RUN(test_builtin_ratios_distinct_and_thin_ones_thinnest);
    VW_RUN(test_closed_check_catches_holes_and_flips);
    VW_RUN(test_assets_obj_with_material);
    VW_RUN(test_assets_bad_input_names_file);
    VW_RUN(test_contact_sheet_shows_each_vegetable);
    return vw_test_finish();
}
