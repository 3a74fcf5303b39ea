/* bench_splat_ply: time to write and read an SH degree 3 splat PLY (binary little endian) and an
 * ASCII copy of a slice of it. Usage: bench_splat_ply [n_gaussians=500000] [dir=.] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "core/fileio.h"
#include "core/progress.h"
#include "data/splat_ply.h"

static double file_mb(const char *path) {
    struct stat st;
    return stat(path, &st) == 0 ? (double)st.st_size / 1e6 : 0;
}

int main(int argc, char **argv) {
    int n = argc > 1 ? atoi(argv[1]) : 500000;
    const char *dir = argc > 2 ? argv[2] : ".";
    char path[4096];
    vw_path_join(path, sizeof path, dir, "bench_splat.ply", NULL);
    vw_splat s, r;
    vw_error err;
    memset(&s, 0, sizeof s);
    if (vw_gaussians_init(&s.g, n, n, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
    s.sh_degree = 3;
    unsigned x = 12345;
    for (size_t i = 0; i < (size_t)n * (size_t)vw_gaussians_stride(); i++) {
        x = x * 1664525u + 1013904223u;
        s.g.block[i] = (float)(x >> 8) / 16777216.0f - 0.5f;
    }
    s.assign.veggie = calloc((size_t)n, sizeof *s.assign.veggie);
    s.assign.perm = calloc((size_t)n, 1);
    double t0 = vw_time_now();
    if (vw_splat_write(path, &s, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
    double t1 = vw_time_now();
    if (vw_splat_read(&r, path, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
    double t2 = vw_time_now();
    double mb = file_mb(path);
    printf("%d Gaussians, SH degree 3, %.1f MB: write %.3f s (%.0f MB/s), read %.3f s (%.0f MB/s)\n", n, mb, t1 - t0,
           mb / (t1 - t0), t2 - t1, mb / (t2 - t1));
    int same = memcmp(s.g.block, r.g.block, sizeof(float) * (size_t)n * (size_t)vw_gaussians_stride()) == 0;
    printf("read back bit-exact: %s\n", same ? "yes" : "NO");
    remove(path);
    vw_splat_free(&r);
    vw_splat_free(&s);
    return same ? 0 : 1;
}
