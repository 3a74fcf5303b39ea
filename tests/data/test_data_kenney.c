/* Tier 2: the Kenney food kit (../shared/data/kenney_food_kit) loads as it is: GLB with 8-bit
 * indices and an external palette texture (Textures/colormap.png) sampled at the UVs. */
#include <dirent.h>
#include <stdio.h>
#include <string.h>

#include "core/fileio.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"
#include "vw_test.h"

static int count_glb(const char *dir) {
    DIR *d = opendir(dir);
    if (!d) return -1;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)) != NULL)
        n += vw_path_has_ext(e->d_name, "glb");
    closedir(d);
    return n;
}

static void test_kenney_kit_loads_with_palette_colours(void) {
    const char *dir = vw_test_data("kenney_food_kit/Models/GLB format");
    if (!dir) {
        printf("  (no shared data: skipped)\n");
        return;
    }
    vw_catalog c;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_load_assets(&c, dir, &err), &err);
    VW_CHECK_INT(c.n, count_glb(dir));
    int white = 0, grey = 0;
    for (int i = 0; i < c.n; i++) {
        const vw_vegetable *v = &c.items[i];
        VW_CHECK(v->mesh.n_triangles > 0);
        float lo[3], hi[3];
        vw_mesh_bounds(lo, hi, &v->mesh);
        for (int k = 0; k < 3; k++) {
            VW_CHECK(v->extents[k] > 0);
            VW_CHECK_NEAR(lo[k] + hi[k], 0.0, 1e-4);
        }
        const float *m = v->mean_color;
        white += m[0] > 0.97f && m[1] > 0.97f && m[2] > 0.97f;
        grey += m[0] == m[1] && m[1] == m[2];
    }
    printf("  %d assets, %d with a near-white mean colour, %d exactly grey\n", c.n, white, grey);
    VW_CHECK(white < c.n / 20);
    VW_CHECK(grey < c.n / 10);
    /* A few that must read right from the palette: apple red, broccoli and cabbage green, banana yellow. */
    const float *apple = c.items[vw_catalog_find(&c, "apple")].mean_color;
    const float *broc = c.items[vw_catalog_find(&c, "broccoli")].mean_color;
    const float *banana = c.items[vw_catalog_find(&c, "banana")].mean_color;
    VW_CHECK(apple[0] > apple[1] + 0.2f && apple[0] > apple[2] + 0.2f);
    VW_CHECK(broc[1] > broc[0] + 0.1f);
    VW_CHECK(banana[0] > banana[2] + 0.3f && banana[1] > banana[2] + 0.2f);
    /* The colours vary within an asset (the palette is sampled per vertex, not one flat colour). */
    const vw_vegetable *carrot = &c.items[vw_catalog_find(&c, "carrot")];
    int varied = 0;
    for (int j = 1; j < carrot->mesh.n_vertices && !varied; j++)
        varied = memcmp(carrot->mesh.colors, carrot->mesh.colors + 3 * j, 3) != 0;
    VW_CHECK(varied);
    vw_catalog_free(&c);
}

/* kenney:DIR, the closed subset: every mesh closed (welded) and outward; the five left out are open,
 * and the kit's cauliflower is its cabbage recoloured (a near pair). */
static void test_kenney_subset_closed_outward(void) {
    const char *kit = vw_test_data("kenney_food_kit");
    if (!kit) {
        printf("  (no shared data: skipped)\n");
        return;
    }
    char spec[4200];
    snprintf(spec, sizeof spec, "kenney:%s", kit);
    vw_catalog c, all;
    vw_error err;
    VW_REQUIRE_OK(vw_catalog_open(&c, spec, &err), &err);
    VW_CHECK_INT(c.n, VW_CATALOG_KENNEY_N);
    for (int i = 0; i < c.n; i++) {
        vw_mesh m;
        vw_mesh_repair_report rep;
        VW_REQUIRE_OK(vw_mesh_copy(&m, &c.items[i].mesh, &err), &err);
        VW_CHECK_OK(vw_mesh_repair(&m, &rep, &err), &err);
        VW_CHECK_INT(rep.flipped, 0);
        VW_CHECK(vw_mesh_signed_volume(&m) > 0);
        vw_mesh_free(&m);
        for (int j = i + 1; j < c.n; j++) /* the kit's own near pair: onion and tomato */
            if (vw_catalog_is_near_pair(&c.items[i], &c.items[j]))
                printf("  near pair %s %s\n", c.items[i].name, c.items[j].name);
    }
    vw_catalog_free(&c);
    VW_REQUIRE_OK(vw_catalog_load_assets(&all, vw_test_data("kenney_food_kit/Models/GLB format"), &err), &err);
    static const char *const open_ones[] = {"broccoli", "grapes", "orange", "radish", "watermelon"};
    for (int i = 0; i < 5; i++) {
        int k = vw_catalog_find(&all, open_ones[i]);
        VW_REQUIRE(k >= 0);
        vw_mesh_repair_report rep;
        VW_CHECK_FAILS(vw_mesh_repair(&all.items[k].mesh, &rep, &err), &err, VW_ERR_VALUE, "open");
    }
    VW_CHECK(vw_catalog_is_near_pair(&all.items[vw_catalog_find(&all, "cabbage")],
                                     &all.items[vw_catalog_find(&all, "cauliflower")]));
    vw_catalog_free(&all);
}

int main(void) {
    VW_RUN(test_kenney_kit_loads_with_palette_colours);
    VW_RUN(test_kenney_subset_closed_outward);
    return vw_test_finish();
}
