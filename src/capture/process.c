/* process.c: veggie process's stages in order (capture.h), the "auto" rules, process.json. */
#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "capture/capture_internal.h"
#include "core/fileio.h"

const char *const vw_capture_matcher_name[VW_CAPTURE_MATCHER_COUNT] = {"auto", "exhaustive", "sequential"};
const char *const vw_capture_model_name[VW_CAPTURE_MODEL_COUNT] = {"auto", "SIMPLE_RADIAL", "OPENCV", "PINHOLE"};

enum { STAGE_INPUT, STAGE_FEATURES, STAGE_MATCHING, STAGE_MAPPING, STAGE_SUMMARY };

void vw_process_defaults(vw_process_options *o) {
    memset(o, 0, sizeof *o);
    o->feature_size = 1600; /* COLMAP's 3200 quadruples CPU SIFT's time for little gain in pose */
    o->max_features = 8192; /* COLMAP's default */
    o->overlap = 10;        /* COLMAP's default */
    o->frames = 120;        /* within nerfstudio's 100-300 for a video */
    o->candidates = 3;
}

vw_capture_matcher vw_capture_pick_matcher(vw_capture_matcher asked, int is_video, int n_images) {
    if (asked != VW_CAPTURE_MATCHER_AUTO) return asked;
    return is_video || n_images > VW_CAPTURE_EXHAUSTIVE_MAX ? VW_CAPTURE_MATCHER_SEQUENTIAL
                                                            : VW_CAPTURE_MATCHER_EXHAUSTIVE;
}

vw_capture_model vw_capture_pick_model(vw_capture_model asked, int focal_35mm) {
    if (asked != VW_CAPTURE_MODEL_AUTO) return asked;
    /* unknown lens (no EXIF: renders, video frames, stripped photos): one radial term, the
     * model with the fewest parameters that still absorbs mild distortion */
    return focal_35mm > 0 && focal_35mm < VW_CAPTURE_WIDE_FOCAL_35MM ? VW_CAPTURE_MODEL_OPENCV
                                                                     : VW_CAPTURE_MODEL_SIMPLE_RADIAL;
}

static int dir_is_empty(const char *path) {
    DIR *d = opendir(path);
    if (!d) return 1;
    int empty = 1;
    for (struct dirent *e; empty && (e = readdir(d));)
        empty = strcmp(e->d_name, ".") == 0 || strcmp(e->d_name, "..") == 0;
    closedir(d);
    return empty;
}

/* Checks the input, the output and the tools before any work. */
static vw_status check_paths(int *is_video, const char *input, const char *out, const vw_process_options *o,
                             vw_error *err) {
    *is_video = vw_path_is_file(input);
    if (!*is_video && !vw_path_is_dir(input))
        return vw_error_set(err, VW_ERR_IO, input, "no such folder of photos or video file");
    if (vw_path_is_file(out)) return vw_error_set(err, VW_ERR_IO, out, "is a file; -o names the folder to write");
    if (vw_path_is_dir(out) && !dir_is_empty(out) && !o->overwrite)
        return vw_error_set(err, VW_ERR_IO, out, "exists and is not empty (remove it, pick another, or --overwrite)");
    static const vw_tool photo_tools[] = {{"colmap", "colmap"}};
    static const vw_tool video_tools[] = {{"colmap", "colmap"}, {"ffmpeg", "ffmpeg"}, {"ffprobe", "ffmpeg"}};
    vw_status s = *is_video ? vw_tools_check(video_tools, 3, err) : vw_tools_check(photo_tools, 1, err);
    return s == VW_OK ? vw_path_check_creatable(out, err) : s;
}

static vw_status open_work(vw__capture *c, const char *out, const vw_process_options *o, vw_error *err) {
    memset(c, 0, sizeof *c);
    c->o = o;
    if (snprintf(c->work, sizeof c->work, "%s.partial", out) >= (int)sizeof c->work - 64)
        return vw_error_set(err, VW_ERR_ARG, out, "path too long");
    char log[VW_PATH_MAX];
    vw_status s = vw_path_join(c->images, sizeof c->images, c->work, "images", err);
    if (s == VW_OK) s = vw_path_join(c->colmap, sizeof c->colmap, c->work, "colmap", err);
    if (s == VW_OK) s = vw_path_join(c->db, sizeof c->db, c->colmap, "database.db", err);
    if (s == VW_OK) s = vw_path_join(log, sizeof log, c->colmap, "log.txt", err);
    snprintf(c->threads, sizeof c->threads, "%d", o->threads > 0 ? o->threads : -1);
    if (s == VW_OK) s = vw__remove_tree(c->work, err); /* a failed run's leftovers */
    if (s == VW_OK) s = vw_mkdir_p(c->images, err);
    if (s == VW_OK) s = vw_mkdir_p(c->colmap, err);
    if (s != VW_OK) return s;
    c->log = fopen(log, "w");
    return c->log ? VW_OK : vw_error_set(err, VW_ERR_IO, log, "cannot write: %s", strerror(errno));
}

static void close_work(vw__capture *c) {
    if (c->log) fclose(c->log);
    for (int i = 0; i < c->n_images; i++)
        free(c->names[i]);
    free(c->names);
    c->log = NULL;
    c->names = NULL;
}

static vw_status write_summary(const vw__capture *c, const vw_process_result *r, vw_error *err) {
    cJSON *root = cJSON_CreateObject(), *un = cJSON_CreateArray();
    cJSON_AddStringToObject(root, "input", r->is_video ? "video" : "photos");
    cJSON_AddNumberToObject(root, "images_given", r->n_given);
    cJSON_AddNumberToObject(root, "images_registered", r->n_registered);
    cJSON_AddNumberToObject(root, "models", r->n_models);
    cJSON_AddNumberToObject(root, "points", (double)r->n_points);
    cJSON_AddNumberToObject(root, "mean_reprojection_error_px", r->mean_reproj_px);
    cJSON_AddStringToObject(root, "camera_model", vw_capture_model_name[r->camera_model]);
    cJSON_AddBoolToObject(root, "shared_camera", r->shared_camera);
    cJSON_AddStringToObject(root, "matcher", vw_capture_matcher_name[r->matcher]);
    static const char *const stage[5] = {"input", "features", "matching", "mapping", "summary"};
    cJSON *sec = cJSON_AddObjectToObject(root, "seconds");
    for (int k = 0; k < 5; k++)
        cJSON_AddNumberToObject(sec, stage[k], r->seconds[k]);
    for (int i = 0; i < r->n_unregistered && i < VW_CAPTURE_MAX_LISTED; i++)
        cJSON_AddItemToArray(un, cJSON_CreateString(r->unregistered[i]));
    cJSON_AddItemToObject(root, "unregistered_first", un);
    cJSON_AddNumberToObject(root, "unregistered", r->n_unregistered);
    char *text = cJSON_Print(root), path[VW_PATH_MAX];
    cJSON_Delete(root);
    vw_status s = text ? vw_path_join(path, sizeof path, c->work, "process.json", err)
                       : vw_error_set(err, VW_ERR_NOMEM, c->work, "process.json");
    if (s == VW_OK) s = vw_write_file(path, text, strlen(text), err);
    free(text);
    return s;
}

static void stage_done(vw_process_result *r, int stage, double *t) {
    double now = vw_time_now();
    r->seconds[stage] = now - *t;
    *t = now;
}

static vw_status run_stages(vw__capture *c, vw_process_result *r, const char *input, vw_error *err) {
    double t = vw_time_now();
    vw_status s = r->is_video ? vw__capture_video(c, input, err) : vw__capture_photos(c, input, err);
    if (s != VW_OK) return s;
    stage_done(r, STAGE_INPUT, &t);
    r->camera_model = vw_capture_pick_model(c->o->camera_model, c->focal_35mm);
    r->matcher = vw_capture_pick_matcher(c->o->matcher, r->is_video, c->n_images);
    r->shared_camera = !c->o->per_image_camera && c->same_size;
    if (c->o->progress)
        fprintf(c->o->progress, "%d images; camera %s (%s), %s matching\n", c->n_images,
                vw_capture_model_name[r->camera_model],
                r->shared_camera ? "one shared"
                : c->same_size   ? "one per image"
                                 : "one per image: sizes differ",
                vw_capture_matcher_name[r->matcher]);
    s = vw__capture_features(c, r->camera_model, r->shared_camera, err);
    if (s == VW_OK) stage_done(r, STAGE_FEATURES, &t), s = vw__capture_match(c, r->matcher, err);
    if (s == VW_OK) stage_done(r, STAGE_MATCHING, &t), s = vw__capture_map(c, r, err);
    if (s == VW_OK) stage_done(r, STAGE_MAPPING, &t), s = vw__capture_summary(c, r, err);
    if (s == VW_OK) s = vw__capture_downscale(c, err);
    if (s == VW_OK) stage_done(r, STAGE_SUMMARY, &t), s = write_summary(c, r, err);
    return s;
}

/* Puts the finished work folder at out (replacing an old one only now that the new one is done). */
static vw_status commit_work(const vw__capture *c, const char *out, vw_error *err) {
    if (vw_path_is_dir(out)) {
        char old[VW_PATH_MAX];
        snprintf(old, sizeof old, "%s.old", out);
        vw_status s = vw__remove_tree(old, err);
        if (s != VW_OK) return s;
        if (rename(out, old) != 0)
            return vw_error_set(err, VW_ERR_IO, out, "cannot move it aside: %s", strerror(errno));
        if (rename(c->work, out) != 0)
            return vw_error_set(err, VW_ERR_IO, c->work, "cannot rename: %s", strerror(errno));
        return vw__remove_tree(old, err);
    }
    if (rename(c->work, out) != 0) return vw_error_set(err, VW_ERR_IO, c->work, "cannot rename: %s", strerror(errno));
    return VW_OK;
}

/* "... (the tools' output: OUT.partial/colmap/log.txt)" after a failed stage's message. */
static void append_log_hint(vw_error *err, const char *colmap_dir) {
    size_t n = strlen(err->msg);
    if (n + 1 < sizeof err->msg &&
        snprintf(err->msg + n, sizeof err->msg - n, " (the tools' output: %s/log.txt)", colmap_dir) < 0)
        err->msg[n] = 0; /* a long path is cut at the message's end */
}

vw_status vw_process_run(vw_process_result *res, const char *input, const char *out_dir, const vw_process_options *o,
                         vw_error *err) {
    memset(res, 0, sizeof *res);
    vw_status s = check_paths(&res->is_video, input, out_dir, o, err);
    if (s != VW_OK) return s;
    vw__capture c;
    s = open_work(&c, out_dir, o, err);
    if (s == VW_OK) s = run_stages(&c, res, input, err);
    close_work(&c);
    if (s == VW_OK)
        s = commit_work(&c, out_dir, err);
    else if (err && c.work[0] && vw_path_is_dir(c.colmap) && !strstr(err->msg, "log.txt"))
        append_log_hint(err, c.colmap);
    return s;
}
