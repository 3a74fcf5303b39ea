/* visibility.c: the largest blend weight of each Gaussian over a set of views (visibility.h). */
#include "splat/visibility.h"

#include <string.h>

vw_status vw_splat_max_weight(float *w, vw_raster *r, vw_raster_tape *tape, const vw_gaussians *g,
                              const vw_camera *cams, int n_cams, int max_side, vw_error *err) {
    memset(w, 0, (size_t)g->n * sizeof *w);
    vw_raster_settings s = {.no_backward = 1, .max_weight = 1};
    for (int v = 0; v < n_cams; v++) {
        vw_camera cam = cams[v];
        int side = cam.width > cam.height ? cam.width : cam.height;
        if (max_side > 0 && side > max_side) vw_camera_downscale(&cam, (side + max_side - 1) / max_side);
        vw_raster_out out;
        vw_status st = vw_raster_forward(r, &out, tape, g, &cam, &s, err);
        if (st != VW_OK) return st;
        for (int i = 0; i < g->n; i++)
            w[i] = out.max_weight[i] > w[i] ? out.max_weight[i] : w[i];
    }
    return VW_OK;
}

int vw_splat_hidden(unsigned char *hidden, const float *w, int n) {
    int k = 0;
    for (int i = 0; i < n; i++)
        k += hidden[i] = w[i] < VW_HIDDEN_WEIGHT;
    return k;
}
