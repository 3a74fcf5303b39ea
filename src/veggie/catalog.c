/* catalog.c: the canonical frame and measurements of a vegetable, lookup and freeing. */
#include "veggie/catalog.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "veggie/regularizer.h"

vw_status vw_vegetable_finish(vw_vegetable *v, int has_low, vw_error *err) {
    if (v->mesh.n_vertices == 0 || v->mesh.n_triangles == 0)
        return vw_error_set(err, VW_ERR_VALUE, v->name, "mesh has no triangles");
    float lo[3], hi[3];
    vw_mesh_bounds(lo, hi, &v->mesh);
    for (int k = 0; k < 3; k++) {
        v->extents[k] = hi[k] - lo[k];
        if (!(v->extents[k] > 0) || !isfinite(v->extents[k]))
            return vw_error_set(err, VW_ERR_VALUE, v->name, "mesh is flat or not finite along %c (extent %g)", "xyz"[k],
                                (double)v -> extents[k]);
    }
    const float R[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    const float t[3] = {-0.5f * (lo[0] + hi[0]), -0.5f * (lo[1] + hi[1]), -0.5f * (lo[2] + hi[2])};
    vw_mesh_transform(&v->mesh, R, t);
    if (has_low) {
        vw_mesh_transform(&v->mesh_low, R, t);
    } else {
        vw_mesh_free(&v->mesh_low);
        vw_status s = vw_mesh_copy(&v->mesh_low, &v->mesh, err);
        if (s) return s;
    }
    vw_mesh_mean_color(v->mean_color, &v->mesh);
    return VW_OK;
}

void vw_catalog_free(vw_catalog *c) {
    if (!c) return;
    for (int i = 0; i < c->n; i++) {
        vw_mesh_free(&c->items[i].mesh);
        vw_mesh_free(&c->items[i].mesh_low);
    }
    free(c->items);
    memset(c, 0, sizeof *c);
}

int vw_catalog_find(const vw_catalog *c, const char *name) {
    for (int i = 0; i < c->n; i++)
        if (strcmp(c->items[i].name, name) == 0) return i;
    return -1;
}

float vw_catalog_pair_distance(const vw_vegetable *a, const vw_vegetable *b) {
    float ra[3], rb[3];
    vw_veggie_ratios(ra, a->extents);
    vw_veggie_ratios(rb, b->extents);
    float dab = vw_veggie_distance(NULL, ra, b->extents), dba = vw_veggie_distance(NULL, rb, a->extents);
    return dab < dba ? dab : dba;
}

float vw_catalog_color_distance(const vw_vegetable *a, const vw_vegetable *b) {
    float d2 = 0;
    for (int k = 0; k < 3; k++)
        d2 += (a->mean_color[k] - b->mean_color[k]) * (a->mean_color[k] - b->mean_color[k]);
    return sqrtf(d2);
}

int vw_catalog_is_near_pair(const vw_vegetable *a, const vw_vegetable *b) {
    return vw_catalog_pair_distance(a, b) < VW_CATALOG_NEAR_DISTANCE &&
           vw_catalog_color_distance(a, b) < VW_CATALOG_NEAR_COLOR;
}

static int has_prefix(const char *s, const char *prefix) {
    return strncmp(s, prefix, strlen(prefix)) == 0;
}

int vw_catalog_spec_is_builtin(const char *spec) {
    return !spec || !spec[0] || strcmp(spec, "builtin") == 0 || strcmp(spec, "builtin:full") == 0;
}

vw_status vw_catalog_open(vw_catalog *c, const char *spec, vw_error *err) {
    if (!spec || !spec[0] || strcmp(spec, "builtin") == 0) return vw_catalog_builtin(c, err);
    if (strcmp(spec, "builtin:full") == 0) return vw_catalog_builtin_full(c, err);
    if (has_prefix(spec, "builtin:"))
        return vw_error_set(err, VW_ERR_VALUE, spec, "unknown built-in pantry (builtin or builtin:full)");
    if (has_prefix(spec, "kenney:")) {
        if (!spec[7]) return vw_error_set(err, VW_ERR_VALUE, spec, "kenney: needs the kit's folder (kenney:DIR)");
        return vw_catalog_load_kenney(c, spec + 7, err);
    }
    return vw_catalog_load_assets(c, spec, err);
}

void vw_vegetable_sorted_ratios(float sorted[3], float ratios[3], const vw_vegetable *v) {
    float s[3] = {v->extents[0], v->extents[1], v->extents[2]};
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2 - i; j++)
            if (s[j] > s[j + 1]) {
                float t = s[j];
                s[j] = s[j + 1];
                s[j + 1] = t;
            }
    memcpy(sorted, s, sizeof s);
    vw_veggie_ratios(ratios, s);
}
