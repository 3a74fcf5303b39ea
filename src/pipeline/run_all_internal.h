/* run_all_internal.h: what the stages of vw_run_all share (run_all.c orchestrates and stamps,
 * run_all_stages.c does each stage's work). */
#ifndef VW_PIPELINE_RUN_ALL_INTERNAL_H
#define VW_PIPELINE_RUN_ALL_INTERNAL_H

#include "core/fileio.h"
#include "pipeline/run_all.h"

typedef struct vw__run_all {
    const vw_run_all_options *o;
    vw_run_all_result *res;
    const char *input;
    int is_capture;                                   /* photos or a video: the process stage applies */
    int fresh;                                        /* a stage before training ran again: training starts over */
    int mp4;                                          /* turntable.mp4 wanted and ffmpeg there */
    int iterations, max_gaussians, frames, size, spp; /* resolved: the preset, then the options */
    int downscale;                                    /* resolved at the train stage (needs the photos) */
    int n_held_out;  /* the views training leaves out (resolved with downscale): 0, no eval stage */
    int n_views;     /* the dataset's views (resolved with downscale): the views stage renders them all */
    int split_named; /* the data names its split (transforms_train.json ...): --holdout-every does nothing */
    double t_start;
    char color[VW_COLOR_NAME_MAX]; /* --color as its name ("own", "tint", "mix:0.5") */
    const char *assets;            /* --assets; NULL for the default (builtin) */
    float world_k;                 /* the hull scale the first world stage of this run took (0: none yet): the later
                                      ones take it too, rather than choose it again */
    char stamps[VW_PATH_MAX], render[VW_PATH_MAX];
} vw__run_all;

/* A stage's settings as its stamp holds them ("iterations 1000 downscale 2 ..."); the train
 * stage's resolves r->downscale from the photos' size and r->n_held_out from their split. */
vw_status vw__run_all_key(vw__run_all *r, int stage, char *key, size_t size, vw_error *err);
/* Whether the stage's outputs are there. */
int vw__run_all_outputs(const vw__run_all *r, int stage);
/* 1 for the eval stage of a dataset without held-out views: nothing to evaluate against. */
int vw__run_all_no_eval(const vw__run_all *r, int stage);
/* Says why there is no evaluation and how to get one (the eval stage of vw__run_all_no_eval). */
void vw__run_all_note_no_eval(const vw__run_all *r);
/* Does the stage's work. */
vw_status vw__run_all_stage(vw__run_all *r, int stage, vw_error *err);

/* OUT/stamps/<name>: its content in buf (NUL-terminated; "" when absent). */
void vw__run_all_stamp_read(const vw__run_all *r, const char *name, char *buf, size_t size);
vw_status vw__run_all_stamp_write(const vw__run_all *r, const char *name, const char *text, vw_error *err);

#endif
