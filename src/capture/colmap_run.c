/* colmap_run.c: the COLMAP stages of veggie process, each one `colmap <command>` process with its
 * output in colmap/log.txt and a progress line read from what it prints:
 *   feature_extractor   "Processed file [i/n]"
 *   exhaustive_matcher  "Matching block [i/b, j/b]"
 *   sequential_matcher  "Matching image [i/n]"
 *   mapper              "Registering image #id (k)" (k registered so far)
 * GPU use is off (Debian's colmap has no CUDA), threads as asked. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "capture/capture_internal.h"
#include "core/fileio.h"

enum { EXHAUSTIVE_BLOCKS_PER_SIDE = 4, BLOCK_MIN = 5, BLOCK_MAX = 50 };

typedef struct tool_progress {
    vw_progress p;
    vw__progress_parse parse;
    long total;
} tool_progress;

static void on_line(void *user, const char *line) {
    tool_progress *tp = user;
    long done = -1, total = tp->total;
    if (!tp->parse(&done, &total, line) || done < 0) return;
    if (total > 0 && total != tp->p.total) tp->p.total = tp->total = total;
    vw_progress_update(&tp->p, done, NULL);
}

vw_status vw__capture_tool(vw__capture *c, char *const *argv, const char *label, long total, const char *unit,
                           vw__progress_parse parse, vw_error *err) {
    tool_progress tp = {.parse = parse, .total = total};
    vw_progress_begin(&tp.p, c->o->progress, label, total, unit);
    if (c->log) {
        fprintf(c->log, "\n$");
        for (int i = 0; argv[i]; i++)
            fprintf(c->log, " %s", argv[i]);
        fprintf(c->log, "\n");
    }
    vw_spawn sp = {.argv = argv, .log = c->log, .line = parse ? on_line : NULL, .user = &tp};
    vw_status s = vw_spawn_run(&sp, err);
    if (s == VW_OK)
        vw_progress_end(&tp.p, NULL);
    else if (c->o->progress)
        fprintf(c->o->progress, "\n");
    return s;
}

/* "[i/n" after `key`: done = i, total = n. */
static int bracket_count(long *done, long *total, const char *line, const char *key) {
    const char *at = strstr(line, key);
    if (!at) return 0;
    char *end;
    long i = strtol(at + strlen(key), &end, 10);
    if (*end != '/') return 0;
    long n = strtol(end + 1, NULL, 10);
    if (n <= 0) return 0;
    *done = i, *total = n;
    return 1;
}

static int parse_extract(long *done, long *total, const char *line) {
    return bracket_count(done, total, line, "Processed file [");
}

static int parse_sequential(long *done, long *total, const char *line) {
    return bracket_count(done, total, line, "Matching image [");
}

/* "Matching block [i/b, j/b]": block (i, j) of b x b. */
static int parse_exhaustive(long *done, long *total, const char *line) {
    long i, b;
    if (!bracket_count(&i, &b, line, "Matching block [")) return 0;
    const char *comma = strchr(strstr(line, "Matching block ["), ',');
    long j = comma ? strtol(comma + 1, NULL, 10) : 1;
    *done = (i - 1) * b + j, *total = b * b;
    return 1;
}

static int parse_mapper(long *done, long *total, const char *line) {
    const char *at = strstr(line, "Registering image #");
    const char *open = at ? strchr(at, '(') : NULL;
    if (!open) return 0;
    (void)total;
    *done = strtol(open + 1, NULL, 10);
    return 1;
}

vw_status vw__capture_features(vw__capture *c, vw_capture_model model, int shared, vw_error *err) {
    char size[16], feats[16];
    snprintf(size, sizeof size, "%d", c->o->feature_size);
    snprintf(feats, sizeof feats, "%d", c->o->max_features);
    char *argv[] = {"colmap",
                    "feature_extractor",
                    "--database_path",
                    c->db,
                    "--image_path",
                    c->images,
                    "--ImageReader.camera_model",
                    (char *)vw_capture_model_name[model],
                    "--ImageReader.single_camera",
                    shared ? "1" : "0",
                    "--SiftExtraction.use_gpu",
                    "0",
                    "--SiftExtraction.num_threads",
                    c->threads,
                    "--SiftExtraction.max_image_size",
                    size,
                    "--SiftExtraction.max_num_features",
                    feats,
                    NULL};
    return vw__capture_tool(c, argv, "features", c->n_images, "images", parse_extract, err);
}

vw_status vw__capture_match(vw__capture *c, vw_capture_matcher m, vw_error *err) {
    char overlap[16];
    snprintf(overlap, sizeof overlap, "%d", c->o->overlap);
    if (m == VW_CAPTURE_MATCHER_SEQUENTIAL) {
        char *argv[] = {"colmap",
                        "sequential_matcher",
                        "--database_path",
                        c->db,
                        "--SiftMatching.use_gpu",
                        "0",
                        "--SiftMatching.num_threads",
                        c->threads,
                        "--SequentialMatching.overlap",
                        overlap,
                        NULL};
        return vw__capture_tool(c, argv, "matching", c->n_images, "images", parse_sequential, err);
    }
    /* blocks of ~a quarter of the images (COLMAP's default is 50) so the progress line moves */
    int block = c->n_images / EXHAUSTIVE_BLOCKS_PER_SIDE;
    char bs[16];
    snprintf(bs, sizeof bs, "%d", block < BLOCK_MIN ? BLOCK_MIN : block > BLOCK_MAX ? BLOCK_MAX : block);
    char *argv[] = {"colmap",
                    "exhaustive_matcher",
                    "--database_path",
                    c->db,
                    "--SiftMatching.use_gpu",
                    "0",
                    "--SiftMatching.num_threads",
                    c->threads,
                    "--ExhaustiveMatching.block_size",
                    bs,
                    NULL};
    return vw__capture_tool(c, argv, "matching", 0, "blocks", parse_exhaustive, err);
}

vw_status vw__capture_map(vw__capture *c, vw_process_result *res, vw_error *err) {
    char sparse[VW_PATH_MAX];
    vw_status s = vw_path_join(sparse, sizeof sparse, c->colmap, "sparse", err);
    if (s == VW_OK) s = vw_mkdir_p(sparse, err);
    if (s != VW_OK) return s;
    /* nerfstudio's setting: a looser global bundle adjustment tolerance, much faster, the same poses */
    char *argv[] = {"colmap",
                    "mapper",
                    "--database_path",
                    c->db,
                    "--image_path",
                    c->images,
                    "--output_path",
                    sparse,
                    "--Mapper.num_threads",
                    c->threads,
                    "--Mapper.ba_global_function_tolerance",
                    "1e-6",
                    NULL};
    s = vw__capture_tool(c, argv, "mapping", c->n_images, "images", parse_mapper, err);
    char first[VW_PATH_MAX];
    if (s != VW_OK && vw_path_join(first, sizeof first, sparse, "0", NULL) == VW_OK && !vw_path_is_dir(first))
        return vw__capture_no_model(c, err);
    return s;
}
