/* bench_scale_k.c: the measurement behind VW_K_DEFAULT (world.h). For each built-in vegetable, a
 * Gaussian of the vegetable's own shape (sigma proportional to its extents, so D = 0 and the
 * permutation is the identity): the k at which the vegetable's mean silhouette area over 256
 * random directions equals the opaque Gaussian's alpha mass (vw_k_area_match). Prints each and the
 * mean and median over the catalog, for uniform and per-axis scaling. */
#include <stdio.h>
#include <stdlib.h>

#include "veggie/catalog.h"
#include "world/world.h"
#include "world/scale_auto.h"

static int cmp(const void *a, const void *b) {
    float x = *(const float *)a, y = *(const float *)b;
    return (x > y) - (x < y);
}

int main(void) {
    vw_catalog c;
    vw_error err;
    if (vw_catalog_builtin(&c, &err) != VW_OK) {
        fprintf(stderr, "bench_scale_k: %s\n", err.msg);
        return 1;
    }
    float ku[256], ka[256];
    printf("| vegetable | k (uniform) | k (axis) |\n|---|---:|---:|\n");
    for (int v = 0; v < c.n; v++) {
        const float *e = c.items[v].extents;
        float sigma[3] = {e[0] / 4, e[1] / 4, e[2] / 4};
        ku[v] = vw_k_area_match(&c.items[v].mesh, e, sigma, 0, VW_SCALE_UNIFORM, 256, 256, 17u + v);
        ka[v] = vw_k_area_match(&c.items[v].mesh, e, sigma, 0, VW_SCALE_AXIS, 256, 256, 17u + v);
        printf("| %s | %.3f | %.3f |\n", c.items[v].name, ku[v], ka[v]);
    }
    double su = 0, sa = 0;
    for (int v = 0; v < c.n; v++)
        su += ku[v], sa += ka[v];
    qsort(ku, (size_t)c.n, sizeof *ku, cmp);
    qsort(ka, (size_t)c.n, sizeof *ka, cmp);
    printf("mean k: uniform %.3f, axis %.3f; median: uniform %.3f, axis %.3f\n", su / c.n, sa / c.n, ku[c.n / 2],
           ka[c.n / 2]);
    vw_catalog_free(&c);
    return 0;
}
