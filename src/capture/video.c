/* video.c: the input stage for a video: ffprobe counts its frames, ffmpeg writes every S-th frame
 * as a candidate (S chosen for `candidates` candidates per kept frame), and of each run of
 * `candidates` neighbours the sharpest (sharpness.h) becomes images/frame_<video frame>.png.
 * ffmpeg applies a phone video's rotation tag itself, so the frames come out upright. */
#include <stdlib.h>
#include <string.h>

#include "capture/capture_internal.h"
#include "capture/sharpness.h"
#include "core/fileio.h"
#include "data/image.h"

static vw_status count_frames(long *n, vw__capture *c, const char *video, vw_error *err) {
    char out[256];
    char *argv[] = {"ffprobe",       "-v",
                    "error",         "-select_streams",
                    "v:0",           "-count_packets",
                    "-show_entries", "stream=nb_read_packets",
                    "-of",           "csv=p=0",
                    (char *)video,   NULL};
    vw_spawn sp = {.argv = argv, .log = c->log, .capture = out, .capture_size = sizeof out};
    vw_status s = vw_spawn_run(&sp, err);
    if (s != VW_OK) {
        vw_error_prefix(err, video);
        return s;
    }
    *n = strtol(out, NULL, 10);
    if (*n < 2)
        return vw_error_set(err, VW_ERR_FORMAT, video, "ffprobe finds %ld video frames in it (is it a video?)", *n);
    return VW_OK;
}

static int parse_ffmpeg_progress(long *done, long *total, const char *line) {
    (void)total;
    if (strncmp(line, "frame=", 6) != 0) return 0;
    *done = strtol(line + 6, NULL, 10);
    return 1;
}

/* Writes every step-th frame of the video to dir/%06d.png (numbered from 1). */
static vw_status extract(vw__capture *c, const char *video, const char *dir, long step, long expected, vw_error *err) {
    char filter[64], pattern[VW_PATH_MAX];
    snprintf(filter, sizeof filter, "select=not(mod(n\\,%ld))", step);
    vw_status s = vw_path_join(pattern, sizeof pattern, dir, "%06d.png", err);
    if (s != VW_OK) return s;
    char *argv[] = {"ffmpeg", "-nostdin", "-v",     "error", "-progress",     "pipe:1", "-i",    (char *)video,
                    "-vf",    filter,     "-vsync", "vfr",   "-start_number", "1",      pattern, NULL};
    return vw__capture_tool(c, argv, "frames", expected, "frames", parse_ffmpeg_progress, err);
}

/* The candidates ffmpeg wrote (the packet count is an estimate for some containers). */
static int count_candidates(const char *dir, int expected) {
    int n = 0;
    for (;; n++) {
        char name[32], path[VW_PATH_MAX];
        snprintf(name, sizeof name, "%06d.png", n + 1);
        if (vw_path_join(path, sizeof path, dir, name, NULL) != VW_OK || !vw_path_is_file(path)) return n;
        if (n > 4 * expected + 16) return n; /* far more than asked: stop counting */
    }
}

/* Sharpness of each candidate dir/%06d.png, i = 1..n. */
static vw_status measure(double *sharp, vw__capture *c, const char *dir, int n, vw_error *err) {
    vw_progress p;
    vw_progress_begin(&p, c->o->progress, "sharpness", n, "frames");
    vw_status s = VW_OK;
    for (int i = 0; s == VW_OK && i < n; i++) {
        char name[32], path[VW_PATH_MAX];
        snprintf(name, sizeof name, "%06d.png", i + 1);
        vw_image img;
        s = vw_path_join(path, sizeof path, dir, name, err);
        if (s == VW_OK) s = vw_image_read(&img, path, err);
        if (s != VW_OK) break;
        sharp[i] = vw_laplacian_variance(img.rgb, img.width, img.height);
        vw_image_free(&img);
        vw_progress_update(&p, i + 1, NULL);
    }
    if (s == VW_OK) vw_progress_end(&p, NULL);
    return s;
}

/* Moves the kept candidates to images/frame_<video frame>.png and removes the others. */
static vw_status keep_sharpest(vw__capture *c, const char *dir, const uint8_t *keep, int n, long step, vw_error *err) {
    for (int i = 0; i < n; i++) {
        char name[32], from[VW_PATH_MAX], to[VW_PATH_MAX];
        snprintf(name, sizeof name, "%06d.png", i + 1);
        vw_status s = vw_path_join(from, sizeof from, dir, name, err);
        snprintf(name, sizeof name, "frame_%05ld.png", (long)i * step);
        if (s == VW_OK) s = vw_path_join(to, sizeof to, c->images, name, err);
        if (s != VW_OK) return s;
        if (keep[i] ? rename(from, to) != 0 : remove(from) != 0)
            return vw_error_set(err, VW_ERR_IO, from, "cannot %s it", keep[i] ? "move" : "remove");
    }
    return vw__remove_tree(dir, err);
}

vw_status vw__capture_video(vw__capture *c, const char *video, vw_error *err) {
    long n_frames;
    vw_status s = count_frames(&n_frames, c, video, err);
    if (s != VW_OK) return s;
    long want = (long)c->o->frames * c->o->candidates, step = want < n_frames ? n_frames / want : 1;
    int n_cand = (int)((n_frames + step - 1) / step), group;
    char dir[VW_PATH_MAX];
    s = vw_path_join(dir, sizeof dir, c->colmap, "candidates", err);
    if (s == VW_OK) s = vw_mkdir_p(dir, err);
    if (s == VW_OK) s = extract(c, video, dir, step, n_cand, err);
    if (s == VW_OK) n_cand = count_candidates(dir, n_cand);
    if (s == VW_OK && n_cand < 2) s = vw_error_set(err, VW_ERR_FORMAT, video, "ffmpeg wrote %d frames", n_cand);
    group = n_cand / c->o->frames;
    if (group < 1) group = 1;
    double *sharp = malloc((size_t)n_cand * sizeof *sharp);
    uint8_t *keep = malloc((size_t)n_cand);
    if (s == VW_OK && (!sharp || !keep)) s = vw_error_set(err, VW_ERR_NOMEM, video, "%d frames", n_cand);
    if (s == VW_OK) s = measure(sharp, c, dir, n_cand, err);
    if (s == VW_OK) {
        int kept = vw_select_sharpest(keep, sharp, n_cand, group);
        if (c->o->progress)
            fprintf(c->o->progress,
                    "video: %ld frames, one in %ld looked at (%d), the sharpest of each run of %d kept: %d\n", n_frames,
                    step, n_cand, group, kept);
        s = keep_sharpest(c, dir, keep, n_cand, step, err);
    }
    free(sharp);
    free(keep);
    return s == VW_OK ? vw__capture_list_images(c, err) : s;
}
