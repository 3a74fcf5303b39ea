/* bench_step: the cost of one training step at a steady state, for profilers. Decoding the fox's
 * 50 photos takes seconds natively and minutes under valgrind, and the state that matters is the
 * one after densification (~28k Gaussians at step 600 of bench_fox's 1000-step run), so the first
 * run prepares a cache: the downscaled images and cameras (a raw dump, this machine only) and a
 * checkpoint after --warm steps; later runs read it and time --steps steps from there.
 *
 *   bench_step CACHE_DIR [--data DIR (default ../shared/data)] [--downscale F (8)] [--warm N (600)]
 *              [--steps N (200)] [--threads N (2)]
 *
 * Under callgrind, count the steps alone:
 *   valgrind --tool=callgrind --toggle-collect=vw_trainer_step bench/bench_step CACHE_DIR --steps 20
 */
#include <sys/stat.h>

#include "bench_train_common.h"
#include "data/ply_points.h"
#include "train/init.h"

#define CACHE_MAGIC 0x56575343u /* "VWSC" */
#define RUN_ITERATIONS 1000     /* bench_fox's run: its schedules (densify to 500, SH every 33) */

typedef struct cache_data {
    int n;
    vw_camera *cams;
    vw_image *images;
    vw_split *split;
    float extent;
    vw_train_data data;
} cache_data;

static int write_cache(const char *file, const bench_data *b) {
    FILE *fp = fopen(file, "wb");
    if (!fp) return -1;
    uint32_t magic = CACHE_MAGIC;
    int n = b->data.n_views;
    fwrite(&magic, sizeof magic, 1, fp);
    fwrite(&n, sizeof n, 1, fp);
    fwrite(&b->data.extent, sizeof b->data.extent, 1, fp);
    fwrite(b->cams, sizeof *b->cams, (size_t)n, fp);
    fwrite(b->split, sizeof *b->split, (size_t)n, fp);
    for (int i = 0; i < n; i++)
        fwrite(b->images[i].rgb, sizeof(float) * 3, (size_t)b->images[i].width * b->images[i].height, fp);
    return fclose(fp) == 0 ? 0 : -1;
}

static int read_cache(cache_data *c, const char *file) {
    memset(c, 0, sizeof *c);
    FILE *fp = fopen(file, "rb");
    if (!fp) return -1;
    uint32_t magic = 0;
    int ok = fread(&magic, sizeof magic, 1, fp) == 1 && magic == CACHE_MAGIC && fread(&c->n, sizeof c->n, 1, fp) == 1 &&
             c->n > 0 && c->n < 100000 && fread(&c->extent, sizeof c->extent, 1, fp) == 1;
    if (ok) {
        c->cams = calloc((size_t)c->n, sizeof *c->cams);
        c->images = calloc((size_t)c->n, sizeof *c->images);
        c->split = calloc((size_t)c->n, sizeof *c->split);
        ok = c->cams && c->images && c->split && fread(c->cams, sizeof *c->cams, (size_t)c->n, fp) == (size_t)c->n &&
             fread(c->split, sizeof *c->split, (size_t)c->n, fp) == (size_t)c->n;
    }
    for (int i = 0; ok && i < c->n; i++) {
        vw_error err;
        ok = vw_image_alloc(&c->images[i], c->cams[i].width, c->cams[i].height, 0, &err) == VW_OK &&
             fread(c->images[i].rgb, sizeof(float) * 3, (size_t)c->cams[i].width * c->cams[i].height, fp) ==
                 (size_t)c->cams[i].width * c->cams[i].height;
    }
    fclose(fp);
    if (!ok) return -1;
    c->data = (vw_train_data){c->n, c->cams, c->images, c->split, NULL, c->extent};
    return 0;
}

static void cache_free(cache_data *c) {
    for (int i = 0; c->images && i < c->n; i++)
        vw_image_free(&c->images[i]);
    free(c->images);
    free(c->cams);
    free(c->split);
}

/* Loads the fox, writes the image cache, trains `warm` steps and checkpoints them. */
static int prepare(const char *dir, const char *root, int downscale, int warm, vw_pool *pool) {
    char path[4096], file[4200];
    snprintf(path, sizeof path, "%s/fox", root);
    const float bg[3] = {0, 0, 0};
    bench_data b;
    if (bench_load(&b, path, downscale, bg, pool)) return 1;
    mkdir(dir, 0755);
    snprintf(file, sizeof file, "%s/images.bin", dir);
    if (write_cache(file, &b)) {
        fprintf(stderr, "%s: cannot write\n", file);
        return 1;
    }
    snprintf(file, sizeof file, "%s/points3D.ply", path);
    vw_error err;
    vw_points pts;
    vw_gaussians init;
    if (vw_points_read(&pts, file, &err) != VW_OK ||
        vw_init_from_points(&init, pts.xyz, pts.rgb, pts.n, pts.n, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = RUN_ITERATIONS, o.checkpoint_every = -1;
    vw_trainer t;
    if (vw_trainer_init(&t, &o, &b.data, &init, pool, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    for (int s = 0; s < warm; s++)
        if (vw_trainer_step(&t, &err) != VW_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
    snprintf(file, sizeof file, "%s/checkpoint.bin", dir);
    if (vw_checkpoint_write(file, &t, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    printf("cache %s: %d views %dx%d, %d Gaussians after %d steps\n", dir, b.data.n_views, b.cams[0].width,
           b.cams[0].height, t.params.n, warm);
    vw_trainer_free(&t);
    vw_gaussians_free(&init);
    vw_points_free(&pts);
    bench_free(&b);
    return 0;
}

/* FNV-1a of the parameters' bytes: two builds that train the same bits print the same hash. */
static unsigned long long params_hash(const vw_gaussians *g) {
    unsigned long long h = 1469598103934665603ULL;
    for (int k = 0; k < VW_G_COUNT; k++) {
        const unsigned char *b = (const unsigned char *)g->group[k];
        for (size_t i = 0; i < (size_t)g->n * vw_group_width[k] * sizeof(float); i++)
            h = (h ^ b[i]) * 1099511628211ULL;
    }
    return h;
}

static int run(const char *dir, int steps, vw_pool *pool) {
    char file[4200];
    snprintf(file, sizeof file, "%s/images.bin", dir);
    cache_data c;
    if (read_cache(&c, file)) {
        fprintf(stderr, "%s: cannot read the cache\n", file);
        return 1;
    }
    vw_error err;
    vw_gaussians one; /* replaced by the checkpoint's */
    if (vw_gaussians_init(&one, 1, 1, &err) != VW_OK) return 1;
    vw_train_options o;
    vw_train_defaults(&o);
    o.use_veggie = 0;
    o.iterations = RUN_ITERATIONS, o.checkpoint_every = -1;
    vw_trainer t;
    snprintf(file, sizeof file, "%s/checkpoint.bin", dir);
    if (vw_trainer_init(&t, &o, &c.data, &one, pool, &err) != VW_OK || vw_checkpoint_read(&t, file, &err) != VW_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return 1;
    }
    long step0 = t.step;
    bench_reset_peak(); /* the peak of the steps, not of reading the cache */
    double rss0 = bench_rss_mb(), c0 = bench_cpu_seconds(), w0 = vw_time_now();
    for (int s = 0; s < steps; s++)
        if (vw_trainer_step(&t, &err) != VW_OK) {
            fprintf(stderr, "%s\n", err.msg);
            return 1;
        }
    double wall = vw_time_now() - w0, cpu = bench_cpu_seconds() - c0;
    printf("steps %ld..%ld, %dx%d, %d threads, %d Gaussians: %.2f ms/step wall, %.2f ms/step CPU; last loss %.5f psnr "
           "%.3f\n",
           step0, t.step, c.cams[0].width, c.cams[0].height, vw_pool_threads(pool), t.params.n, wall * 1000 / steps,
           cpu * 1000 / steps, t.last.loss, t.last.psnr);
    printf("resident %.0f MB before the steps, peak %.0f MB; parameters' hash %016llx\n", rss0, bench_peak_rss_mb(),
           params_hash(&t.params));
    /* the phases are summed over this process's steps only */
    t.step -= step0;
    bench_print_phases(&t);
    t.step += step0;
    vw_trainer_free(&t);
    vw_gaussians_free(&one);
    cache_free(&c);
    return 0;
}

int main(int argc, char **argv) {
    const char *dir = NULL, *root = "../shared/data";
    int downscale = 8, warm = 600, steps = 200, threads = 2;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--data") && i + 1 < argc)
            root = argv[++i];
        else if (!strcmp(argv[i], "--downscale") && i + 1 < argc)
            downscale = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--warm") && i + 1 < argc)
            warm = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--steps") && i + 1 < argc)
            steps = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = atoi(argv[++i]);
        else if (argv[i][0] != '-' && !dir)
            dir = argv[i];
        else
            dir = NULL, i = argc;
    }
    if (!dir || steps < 1) {
        fprintf(stderr,
                "usage: bench_step CACHE_DIR [--data DIR] [--downscale F] [--warm N] [--steps N] [--threads N]\n");
        return 2;
    }
    vw_log_set(NULL, NULL);
    vw_pool *pool = vw_pool_new(threads);
    if (!pool) return 1;
    char file[4200];
    struct stat st;
    snprintf(file, sizeof file, "%s/checkpoint.bin", dir);
    int rc = stat(file, &st) == 0 ? 0 : prepare(dir, root, downscale, warm, pool);
    if (rc == 0) rc = run(dir, steps, pool);
    vw_pool_free(pool);
    return rc;
}
