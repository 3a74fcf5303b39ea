/* Tests of the richer pantry (src/veggie): the full built-in pantry's 27 vegetables are closed,
 * outward facing, coloured where the sixteen have holes and no near pairs; the --assets specs; mesh
 * repair (welding for the check, flipping, rejecting open meshes); the Kenney loader on generated
 * GLB files (the kit itself is tested in tests/data/test_data_kenney.c). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "veggie/catalog.h"
#include "vw_test.h"

static const char *const NEW_ELEVEN[11] = {"aubergine", "black_olive", "onion", "cauliflower", "mushroom", "plum",
                                           "grapes",    "red_cabbage", "lemon", "banana",      "corn"};

static void check_closed_outward(const vw_mesh *m, const char *name) {
    vw_error err;
    vw_status s = vw_mesh_check_closed(m, &err);
    if (s)
        vw_test_fail(__FILE__, __LINE__, "%s: not closed: %s", name, err.msg);
    else
        vw_test_passed_checks++;
    if (!(vw_mesh_signed_volume(m) > 0))
        vw_test_fail(__FILE__, __LINE__, "%s: signed volume %g <= 0", name, vw_mesh_signed_volume(m));
    else
        vw_test_passed_checks++;
    double dot = 0; /* normals point outward on average */
    for (int i = 0; i < m->n_vertices; i++)
        for (int k = 0; k < 3; k++)
            dot += (double)m->normals[3 * i + k] * m->positions[3 * i + k];
    VW_CHECK(dot > 0);
}

static void test_full_pantry_closed_outward_measured(void) {
    vw_catalog c, sixteen;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin_full(&c, &err), &err);
    VW_REQUIRE_OK(vw_catalog_builtin(&sixteen, &err), &err);
    VW_CHECK_INT(c.n, 27);
    /* The sixteen come first, in the same order: a default run's veggie indices name the same ones. */
    for (int i = 0; i < sixteen.n; i++)
        VW_CHECK_STR(c.items[i].name, sixteen.items[i].name);
    for (int i = 0; i < 11; i++) {
        int k = vw_catalog_find(&c, NEW_ELEVEN[i]);
        if (k < 0) {
            vw_test_fail(__FILE__, __LINE__, "missing vegetable %s", NEW_ELEVEN[i]);
            continue;
        }
        VW_CHECK(k >= 16);
        const vw_vegetable *v = &c.items[k];
        check_closed_outward(&v->mesh, v->name);
        check_closed_outward(&v->mesh_low, v->name);
        VW_CHECK(v->mesh.n_triangles >= 300 && v->mesh.n_triangles <= 8000);
        VW_CHECK(v->mesh_low.n_triangles < v->mesh.n_triangles / 2);
        float lo[3], hi[3];
        vw_mesh_bounds(lo, hi, &v->mesh);
        for (int a = 0; a < 3; a++) {
            VW_CHECK_NEAR(hi[a] - lo[a], v->extents[a], 1e-5);
            VW_CHECK_NEAR(lo[a] + hi[a], 0.0, 1e-5);
        }
        int varied = 0;
        for (int j = 1; j < v->mesh.n_vertices && !varied; j++)
            varied = memcmp(v->mesh.colors, v->mesh.colors + 3 * j, 3) != 0;
        VW_CHECK(varied);
    }
    vw_catalog_free(&sixteen);
    vw_catalog_free(&c);
}

static const float NONE[3] = {-1, -1, -1};

static const float *mean_of(const vw_catalog *c, const char *name) {
    int k = vw_catalog_find(c, name);
    return k >= 0 ? c->items[k].mean_color : NONE;
}

/* The new ones fill the colour range's holes: dark, white, blue-purple, yellow. */
static void test_full_pantry_fills_colour_holes(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_builtin_full(&c, &err), &err);
    static const char *const dark[] = {"aubergine", "black_olive"}, *const white[] = {"onion", "cauliflower",
                                                                                      "mushroom"};
    static const char *const blue[] = {"plum", "grapes", "red_cabbage"}, *const yellow[] = {"lemon", "banana", "corn"};
    for (int i = 0; i < 2; i++) {
        const float *m = mean_of(&c, dark[i]);
        VW_CHECK(m[0] >= 0 && m[0] < 0.25f && m[1] < 0.2f && m[2] < 0.25f);
    }
    for (int i = 0; i < 3; i++) {
        const float *m = mean_of(&c, white[i]);
        VW_CHECK(m[0] > 0.65f && m[1] > 0.65f && m[2] > 0.6f);
        const float *b = mean_of(&c, blue[i]);
        VW_CHECK(b[2] > b[1] + 0.1f && b[0] > b[1]); /* purple: blue and red over green */
        const float *y = mean_of(&c, yellow[i]);
        VW_CHECK(y[0] > y[2] + 0.4f && y[1] > y[2] + 0.4f);
    }
    /* None of the 27 is a near pair (close in ratios and in colour); the sixteen stay apart in ratios. */
    for (int i = 0; i < c.n; i++)
        for (int j = i + 1; j < c.n; j++) {
            if (vw_catalog_is_near_pair(&c.items[i], &c.items[j]))
                vw_test_fail(__FILE__, __LINE__, "%s and %s are a near pair: ratios %g, colour %g", c.items[i].name,
                             c.items[j].name, vw_catalog_pair_distance(&c.items[i], &c.items[j]),
                             vw_catalog_color_distance(&c.items[i], &c.items[j]));
            else
                vw_test_passed_checks++;
        }
    /* The near-pair measure itself: a vegetable is a near pair of itself, not of a recoloured copy. */
    vw_vegetable a = c.items[0], b = c.items[0];
    VW_CHECK(vw_catalog_is_near_pair(&a, &b));
    b.mean_color[2] += 2 * VW_CATALOG_NEAR_COLOR;
    VW_CHECK(!vw_catalog_is_near_pair(&a, &b));
    b.mean_color[2] = a.mean_color[2];
    b.extents[2] *= 1.5f;
    VW_CHECK(!vw_catalog_is_near_pair(&a, &b));
    vw_catalog_free(&c);
}

static void test_open_specs(void) {
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_open(&c, NULL, &err), &err);
    VW_CHECK_INT(c.n, 16);
    vw_catalog_free(&c);
    VW_REQUIRE_OK(vw_catalog_open(&c, "builtin", &err), &err);
    VW_CHECK_INT(c.n, 16);
    vw_catalog_free(&c);
    VW_REQUIRE_OK(vw_catalog_open(&c, "builtin:full", &err), &err);
    VW_CHECK_INT(c.n, 27);
    vw_catalog_free(&c);
    VW_CHECK_FAILS(vw_catalog_open(&c, "builtin:huge", &err), &err, VW_ERR_VALUE, "builtin:huge");
    VW_CHECK_FAILS(vw_catalog_open(&c, "kenney:", &err), &err, VW_ERR_VALUE, "kenney:DIR");
    const char *dir = vw_test_tmpdir("test_pantry/not_kenney");
    VW_REQUIRE(dir);
    char spec[4200];
    snprintf(spec, sizeof spec, "kenney:%s", dir);
    VW_CHECK_FAILS(vw_catalog_open(&c, spec, &err), &err, VW_ERR_IO, "not the Kenney food kit");
    VW_CHECK(vw_catalog_spec_is_builtin(NULL) && vw_catalog_spec_is_builtin("builtin:full"));
    VW_CHECK(!vw_catalog_spec_is_builtin(spec) && !vw_catalog_spec_is_builtin("assets/"));
}

/* An axis-aligned box with 4 vertices per face (split at every edge, as textured kits are), the
 * faces counter-clockwise from outside. */
static void split_box(vw_mesh *m, const float size[3]) {
    vw_error err;
    VW_REQUIRE_OK(vw_mesh_alloc(m, 24, 12, &err), &err);
    int v = 0, t = 0;
    for (int a = 0; a < 3; a++)
        for (int s = -1; s <= 1; s += 2) {
            int b = (a + 1) % 3, c = (a + 2) % 3;
            static const float uv[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
            for (int q = 0; q < 4; q++) {
                float *p = m->positions + 3 * (v + q);
                p[a] = 0.5f * s * size[a];
                p[b] = 0.5f * uv[q][0] * s * size[b]; /* s flips the winding with the side */
                p[c] = 0.5f * uv[q][1] * size[c];
                m->colors[3 * (v + q)] = (uint8_t)(40 * a + 20);
                m->colors[3 * (v + q) + 1] = 200;
                m->colors[3 * (v + q) + 2] = 60;
            }
            uint32_t *ix = m->indices + 3 * t;
            const uint32_t quad[6] = {0, 1, 2, 0, 2, 3};
            for (int k = 0; k < 6; k++)
                ix[k] = (uint32_t)v + quad[k];
            v += 4;
            t += 2;
        }
    vw_mesh_compute_normals(m);
}

static void test_repair_welds_flips_rejects(void) {
    vw_mesh m;
    vw_error err;
    vw_mesh_repair_report rep;
    const float size[3] = {1, 2, 3};
    split_box(&m, size);
    VW_CHECK(vw_mesh_check_closed(&m, &err) != VW_OK); /* split: open as indexed */
    VW_REQUIRE(vw_mesh_signed_volume(&m) > 0);
    VW_CHECK_OK(vw_mesh_repair(&m, &rep, &err), &err);
    VW_CHECK_INT(rep.welded, 16); /* 24 vertices at 8 corners */
    VW_CHECK_INT(rep.dropped, 0);
    VW_CHECK_INT(rep.flipped, 0);
    VW_CHECK_INT(m.n_vertices, 24); /* the split vertices stay */
    vw_mesh_flip(&m);               /* inside out: repaired by flipping back */
    VW_CHECK_OK(vw_mesh_repair(&m, &rep, &err), &err);
    VW_CHECK_INT(rep.flipped, 1);
    VW_CHECK_NEAR(vw_mesh_signed_volume(&m), 6.0, 1e-4);
    vw_mesh_free(&m);
    /* A triangle collapsed onto an edge is dropped; the rest is still closed. */
    split_box(&m, size);
    vw_mesh grown;
    VW_REQUIRE_OK(vw_mesh_alloc(&grown, 24, 13, &err), &err);
    memcpy(grown.positions, m.positions, 24 * 3 * sizeof(float));
    memcpy(grown.colors, m.colors, 24 * 3);
    memcpy(grown.indices, m.indices, 12 * 3 * sizeof(uint32_t));
    grown.indices[36] = 0; /* corners 0 and 0: a sliver */
    grown.indices[37] = 1;
    grown.indices[38] = 0;
    VW_CHECK_OK(vw_mesh_repair(&grown, &rep, &err), &err);
    VW_CHECK_INT(rep.dropped, 1);
    VW_CHECK_INT(grown.n_triangles, 12);
    vw_mesh_free(&grown);
    /* An index out of range is refused, not read. */
    m.indices[7] = 99;
    VW_CHECK_FAILS(vw_mesh_repair(&m, &rep, &err), &err, VW_ERR_VALUE, "out of range");
    vw_mesh_free(&m);
    split_box(&m, size);
    /* A hole: rejected, the open edge named. */
    m.n_triangles -= 2;
    VW_CHECK_FAILS(vw_mesh_repair(&m, &rep, &err), &err, VW_ERR_VALUE, "open");
    vw_mesh_free(&m);
}

/* A minimal glTF 2.0 binary: one mesh, float positions, uint16 indices, a base colour factor. */
static void write_glb(const char *path, const vw_mesh *m, const float rgb[3]) {
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, m);
    size_t pos_bytes = (size_t)m->n_vertices * 12, idx_bytes = (size_t)m->n_triangles * 6;
    size_t bin_len = (pos_bytes + idx_bytes + 3) & ~(size_t)3;
    char json[2048];
    int n = snprintf(
        json, sizeof json,
        "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
        "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"material\":0}]}],"
        "\"materials\":[{\"pbrMetallicRoughness\":{\"baseColorFactor\":[%g,%g,%g,1]}}],"
        "\"buffers\":[{\"byteLength\":%zu}],\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,"
        "\"byteLength\":%zu},{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu}],"
        "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%d,\"type\":\"VEC3\","
        "\"min\":[%g,%g,%g],\"max\":[%g,%g,%g]},{\"bufferView\":1,\"componentType\":5123,\"count\":%d,"
        "\"type\":\"SCALAR\"}]}",
        (double)rgb[0], (double)rgb[1], (double)rgb[2], bin_len, pos_bytes, pos_bytes, idx_bytes, m->n_vertices,
        (double)lo[0], (double)lo[1], (double)lo[2], (double)hi[0], (double)hi[1], (double)hi[2], 3 * m->n_triangles);
    while (n % 4)
        json[n++] = ' ';
    size_t total = 12 + 8 + (size_t)n + 8 + bin_len;
    uint8_t *buf = calloc(1, total);
    VW_REQUIRE(buf);
    uint32_t head[5] = {0x46546C67u, 2, (uint32_t)total, (uint32_t)n, 0x4E4F534Au};
    memcpy(buf, head, sizeof head);
    memcpy(buf + 20, json, (size_t)n);
    uint32_t bin_head[2] = {(uint32_t)bin_len, 0x004E4942u};
    uint8_t *bin = buf + 20 + n;
    memcpy(bin, bin_head, 8);
    memcpy(bin + 8, m->positions, pos_bytes);
    uint16_t *ix = (uint16_t *)(bin + 8 + pos_bytes);
    for (int i = 0; i < 3 * m->n_triangles; i++)
        ix[i] = (uint16_t)m->indices[i];
    vw_error err;
    VW_CHECK_OK(vw_write_file(path, buf, total, &err), &err);
    free(buf);
}

/* A fake kit: every file of the Kenney list as a generated box, of sizes that differ per file;
 * `inverted` is written inside out, `open` (if any) with a face missing. */
static const char *fake_kit(const char *name, int inverted, int open) {
    const char *dir = vw_test_tmpdir(name);
    if (!dir) return NULL;
    char sub[4096];
    vw_path_join(sub, sizeof sub, dir, "Models", NULL);
    vw_mkdir_p(sub, NULL);
    vw_path_join(sub, sizeof sub, dir, "Models/GLB format", NULL);
    vw_mkdir_p(sub, NULL);
    for (int i = 0; i < VW_CATALOG_KENNEY_N; i++) {
        vw_mesh m;
        const float size[3] = {1.0f + 0.1f * i, 1.0f, 2.0f - 0.03f * i}, rgb[3] = {0.9f, 0.1f * (i % 5), 0.2f};
        split_box(&m, size);
        if (i == inverted) vw_mesh_flip(&m);
        if (i == open) m.n_triangles -= 2;
        char path[4200];
        vw_path_join(path, sizeof path, sub, vw_catalog_kenney_files[i], NULL);
        write_glb(path, &m, rgb);
        vw_mesh_free(&m);
    }
    return dir;
}

static void test_kenney_loader_on_generated_glb(void) {
    const char *dir = fake_kit("test_pantry/kit", 3, -1);
    VW_REQUIRE(dir);
    char spec[4200];
    snprintf(spec, sizeof spec, "kenney:%s", dir);
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_open(&c, spec, &err), &err);
    VW_CHECK_INT(c.n, VW_CATALOG_KENNEY_N);
    VW_CHECK_STR(c.items[0].name, "apple");
    for (int i = 0; i < c.n; i++) {
        const vw_vegetable *v = &c.items[i];
        vw_mesh_repair_report rep;
        vw_mesh m;
        VW_REQUIRE_OK(vw_mesh_copy(&m, &v->mesh, &err), &err);
        VW_CHECK_OK(vw_mesh_repair(&m, &rep, &err), &err); /* closed as loaded ... */
        VW_CHECK_INT(rep.flipped, 0);                      /* ... and outward, the inverted one too */
        vw_mesh_free(&m);
        VW_CHECK(vw_mesh_signed_volume(&v->mesh) > 0);
        VW_CHECK_NEAR(v->extents[0], 1.0 + 0.1 * i, 1e-4);
        VW_CHECK_NEAR(v->mean_color[0], 0.9, 0.01);
    }
    vw_catalog_free(&c);
    const char *bad = fake_kit("test_pantry/kit_open", -1, 5);
    VW_REQUIRE(bad);
    snprintf(spec, sizeof spec, "kenney:%s/Models/GLB format", bad); /* the GLB folder itself works too */
    VW_CHECK_FAILS(vw_catalog_open(&c, spec, &err), &err, VW_ERR_VALUE, vw_catalog_kenney_files[5]);
    VW_CHECK(strstr(err.msg, "not a closed surface") != NULL);
}

int main(void) {
    VW_RUN(test_full_pantry_closed_outward_measured);
    VW_RUN(test_full_pantry_fills_colour_holes);
    VW_RUN(test_open_specs);
    VW_RUN(test_repair_welds_flips_rejects);
    VW_RUN(test_kenney_loader_on_generated_glb);
    return vw_test_finish();
}
