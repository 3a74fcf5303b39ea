/* ply_points.c: point-cloud PLYs (x y z, optional red green blue), e.g. COLMAP's or nerfstudio's
 * points3D.ply and transforms.json's `ply_file_path`. Colours of an integer type are taken as
 * 0..255, of a float type as 0..1 (clamped, scaled to 0..255); other properties are ignored. */
#include "data/ply_points.h"

#include <stdlib.h>
#include <string.h>

#include "data/ply_format.h"

void vw_points_free(vw_points *p) {
    free(p->xyz);
    free(p->rgb);
    memset(p, 0, sizeof *p);
}

/* Colour property k: red / green / blue, or the diffuse_ names some tools write. Returns -1 if none. */
static int colour_property(const vw__ply_file *f, const vw__ply_element *e, int k) {
    static const char *const names[2][3] = {{"red", "green", "blue"}, {"diffuse_red", "diffuse_green", "diffuse_blue"}};
    int j = -1;
    for (int set = 0; set < 2; set++)
        if (vw__ply_find_property(&j, f, e, names[set][k], NULL) == VW_OK) break;
    return j;
}

static vw_status read_points(vw_points *p, const vw__ply_file *f, vw_error *err) {
    int v;
    vw_status s = vw__ply_find_element(&v, f, "vertex", err);
    if (s != VW_OK) return s;
    const vw__ply_element *e = &f->elements[v];
    static const char *const axes[3] = {"x", "y", "z"};
    int pos[3], col[3], n_col = 0;
    for (int k = 0; k < 3; k++) {
        if ((s = vw__ply_find_property(&pos[k], f, e, axes[k], err)) != VW_OK) return s;
        col[k] = colour_property(f, e, k);
        n_col += col[k] >= 0;
    }
    if (n_col != 0 && n_col != 3)
        return vw_error_set(err, VW_ERR_FORMAT, f->path, "has %d of the 3 colour properties red green blue", n_col);
    if (e->count > (uint64_t)(1 << 30))
        return vw_error_set(err, VW_ERR_UNSUPPORTED, f->path, "%llu points: more than the %d we handle",
                            (unsigned long long)e->count, 1 << 30);
    size_t n = (size_t)e->count;
    p->n = (int)n;
    p->xyz = malloc((n ? n : 1) * 3 * sizeof *p->xyz);
    if (n_col) p->rgb = malloc((n ? n : 1) * 3);
    vw__ply_sink *sinks = calloc((size_t)e->n_props + 1, sizeof *sinks);
    if (!p->xyz || (n_col && !p->rgb) || !sinks)
        s = vw_error_set(err, VW_ERR_NOMEM, f->path, "cannot allocate %zu points", n);
    for (int k = 0; k < 3 && s == VW_OK; k++) {
        sinks[pos[k]] = (vw__ply_sink){VW__PLY_SINK_F32, p->xyz + k, 3, 0, 0};
        if (!n_col) continue;
        int is_float = e->props[col[k]].type >= VW__PLY_FLOAT32;
        sinks[col[k]] = (vw__ply_sink){is_float ? VW__PLY_SINK_U8_UNIT : VW__PLY_SINK_U8, p->rgb + k, 3, 0, 255};
    }
    /* List properties (a vertex with a normal list, say) are refused by the decoder; others skipped. */
    if (s == VW_OK) s = vw__ply_read_element(f, v, sinks, err);
    free(sinks);
    return s;
}

vw_status vw_points_read(vw_points *p, const char *path, vw_error *err) {
    memset(p, 0, sizeof *p);
    vw__ply_file f;
    vw_status s = vw__ply_open(&f, path, err);
    if (s != VW_OK) return s;
    s = read_points(p, &f, err);
    vw__ply_close(&f);
    if (s != VW_OK) vw_points_free(p);
    return s;
}
