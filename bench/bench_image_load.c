/* bench_image_load: time to load a dataset's photos (vw_images_load), and, for the first few
 * distorted photos, undistort + downscale as two steps against the fused pass that
 * vw_images_load uses. Prints wall and CPU (user, system) seconds.
 * Usage: bench_image_load DATA [downscale=4] [threads=2] [photos_for_the_comparison=8] */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>

#include "core/pool.h"
#include "core/progress.h"
#include "data/image.h"
#include "data/scene.h"
#include "data/scene_load.h"

typedef struct clock3 {
    double wall, user, sys;
} clock3;

static clock3 now3(void) {
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (clock3){vw_time_now(), (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec,
                    (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec};
}

static void report(const char *what, clock3 a, clock3 b) {
    printf("%-44s wall %7.3f s  user %7.3f s  sys %6.3f s\n", what, b.wall - a.wall, b.user - a.user, b.sys - a.sys);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: bench_image_load DATA [downscale=4] [threads=2] [photos=8]\n");
        return 2;
    }
    int ds = argc > 2 ? atoi(argv[2]) : 4, threads = argc > 3 ? atoi(argv[3]) : 2, n_cmp = argc > 4 ? atoi(argv[4]) : 8;
    vw_scene sc;
    vw_error err;
    vw_log_set(NULL, NULL);
    if (vw_scene_load(&sc, argv[1], NULL, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
    if (n_cmp > sc.n_views) n_cmp = sc.n_views;
    printf("%s: %d views, %dx%d, distortion %s, downscale %d, %d threads\n", argv[1], sc.n_views, sc.views[0].cam.width,
           sc.views[0].cam.height, sc.views[0].cam.dist.active ? "on" : "off", ds, threads);

    /* The two ways of one photo's undistort + downscale, serially, on already-read photos. */
    double two_s = 0, fused_s = 0;
    for (int i = 0; i < n_cmp; i++) {
        vw_image raw, und, a, b;
        if (vw_image_read(&raw, sc.views[i].image_path, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
        clock3 t0 = now3();
        vw_image_undistort(&und, &raw, &sc.views[i].cam, &err);
        vw_image_downscale(&a, &und, ds, &err);
        vw_image_free(&und);
        clock3 t1 = now3();
        vw_image_undistort_downscale(&b, &raw, &sc.views[i].cam, ds, &err);
        clock3 t2 = now3();
        two_s += (t1.user + t1.sys) - (t0.user + t0.sys);
        fused_s += (t2.user + t2.sys) - (t1.user + t1.sys);
        vw_image_free(&raw);
        vw_image_free(&a);
        vw_image_free(&b);
    }
    if (n_cmp)
        printf("undistort + downscale, per photo (CPU): two steps %.1f ms, fused %.1f ms\n", 1e3 * two_s / n_cmp,
               1e3 * fused_s / n_cmp);

    vw_pool *pool = vw_pool_new(threads);
    vw_image *imgs = calloc((size_t)sc.n_views, sizeof *imgs);
    if (!pool || !imgs) return fprintf(stderr, "out of memory\n"), 1;
    vw_image_load_options opt = {.downscale = ds};
    clock3 t0 = now3();
    if (vw_images_load(imgs, &sc, &opt, pool, &err) != VW_OK) return fprintf(stderr, "%s\n", err.msg), 1;
    clock3 t1 = now3();
    report("vw_images_load (all views)", t0, t1);
    for (int i = 0; i < sc.n_views; i++)
        vw_image_free(&imgs[i]);
    free(imgs);
    vw_pool_free(pool);
    vw_scene_free(&sc);
    return 0;
}
