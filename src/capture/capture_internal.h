/* capture_internal.h: what the stages of veggie process share (internal to src/capture). */
#ifndef VW_CAPTURE_INTERNAL_H
#define VW_CAPTURE_INTERNAL_H

#include <stdio.h>

#include "capture/capture.h"
#include "capture/spawn.h"
#include "core/fileio.h"
#include "core/progress.h"

typedef struct vw__capture {
    const vw_process_options *o;
    char work[VW_PATH_MAX];   /* OUT.partial: everything is written here first */
    char images[VW_PATH_MAX]; /* work/images */
    char colmap[VW_PATH_MAX]; /* work/colmap: database, log, the mapper's models */
    char db[VW_PATH_MAX];
    FILE *log; /* work/colmap/log.txt */
    char threads[16];
    /* what the input stage found */
    int n_images;
    int focal_35mm; /* the first photo's, 0 when unknown */
    int same_size;  /* every image has the first one's size */
    char **names;   /* [n_images] file names in images/, sorted */
} vw__capture;

/* Input stage: photos from a folder (photos.c) or frames from a video (video.c) into c->images;
 * fills n_images, names, focal_35mm, same_size. */
vw_status vw__capture_photos(vw__capture *c, const char *dir, vw_error *err);
vw_status vw__capture_video(vw__capture *c, const char *video, vw_error *err);
/* Lists c->images' image files into c->names (sorted) and checks their sizes. */
vw_status vw__capture_list_images(vw__capture *c, vw_error *err);

/* COLMAP stages (colmap_run.c). */
vw_status vw__capture_features(vw__capture *c, vw_capture_model model, int shared, vw_error *err);
vw_status vw__capture_match(vw__capture *c, vw_capture_matcher m, vw_error *err);
vw_status vw__capture_map(vw__capture *c, vw_process_result *res, vw_error *err);
vw_status vw__capture_summary(vw__capture *c, vw_process_result *res, vw_error *err);
/* The one message for "the mapper made no model". */
vw_status vw__capture_no_model(const vw__capture *c, vw_error *err);

/* Runs one COLMAP (or ffmpeg) command with its output in the log, and a progress line for the
 * stage: `parse` reads "done/total" from an output line (returns 1 when it found one). */
typedef int (*vw__progress_parse)(long *done, long *total, const char *line);
vw_status vw__capture_tool(vw__capture *c, char *const *argv, const char *label, long total, const char *unit,
                           vw__progress_parse parse, vw_error *err);

/* images_2, images_4, ... (downscale.c). */
vw_status vw__capture_downscale(vw__capture *c, vw_error *err);

/* rm -rf path (files and folders under it, then it); VW_OK when it is gone. */
vw_status vw__remove_tree(const char *path, vw_error *err);
/* Copies a file (src to dst, dst atomic). */
vw_status vw__copy_file(const char *dst, const char *src, vw_error *err);

#endif
