/* run_folder.h: what a run folder holds and how it is recognised.
 *
 * A run folder is what `veggie train DATA -o RUN` makes: config.json first (the options, the
 * dataset's path and the values resolved from them), then metrics.csv and checkpoint.bin while it
 * trains, and splat.ply, eval.json and eval/ (held-out side-by-sides) when it is done; `veggie
 * eval` adds veggie_eval.json and eval_veggie/, `veggie render` render/, and every stage
 * timings.json and report.html. A folder is a run when its config.json names "data" and "options".
 *
 * The held-out images of eval/ and eval_veggie/ are named "<held-out index>_<view stem>.png", the
 * same whoever writes them; a stage that writes one of those folders removes its PNGs first, so
 * a folder never mixes an earlier evaluation's images with a later one's.
 */
#ifndef VW_PIPELINE_RUN_FOLDER_H
#define VW_PIPELINE_RUN_FOLDER_H

#include <cJSON.h>
#include <stdio.h>

#include "core/fileio.h"
#include "core/status.h"

/* What a run holds, for messages that refuse a folder. */
#define VW_RUN_FOLDER_HOLDS "a run folder holds config.json and splat.ply, as veggie train DATA -o RUN writes them"

typedef enum vw_run_state {
    VW_RUN_ABSENT,    /* no such path, or an empty folder: a new run may go there */
    VW_RUN_NOT_A_RUN, /* a file, or a folder with files but no config.json */
    VW_RUN_STARTED,   /* config.json but no splat.ply: training stopped or was interrupted */
    VW_RUN_TRAINED    /* config.json and splat.ply */
} vw_run_state;

vw_run_state vw_run_state_of(const char *dir);

/* VW_OK when dir is a run (started or trained); else VW_ERR_IO "DIR: not a run folder (...)" saying
 * what is missing and what a run folder holds. */
vw_status vw_run_check(const char *dir, vw_error *err);

/* Where a new run may be written: an absent path, an empty folder or an earlier run (whose outputs
 * are then removed by vw_run_clear_outputs); a folder of other files is refused. */
vw_status vw_run_check_new(const char *dir, vw_error *err);

/* Removes the files an earlier run left in dir (checkpoint, metrics, splat, evaluations and their
 * PNGs, timings, report), so a new run does not mix with them. */
vw_status vw_run_clear_outputs(const char *dir, vw_error *err);

/* Removes the *.png files of the folder dir (absent: nothing to do). */
vw_status vw_run_clear_pngs(const char *dir, vw_error *err);

/* Removes "<file>.tmp.<pid>" files (core/fileio.h) of processes that no longer exist, naming each
 * on log (may be NULL). */
void vw_run_remove_stale_temporaries(const char *dir, FILE *log);

/* Room a run folder's path must leave for the names of the files under it (eval_veggie/VIEW.png,
 * checkpoint.bin.tmp.PID, figures/...), within VW_PATH_MAX. */
#define VW_RUN_NAME_ROOM 256

/* VW_ERR_ARG naming dir when its path leaves less than room bytes for what goes under it: a
 * command that would make it refuses before it writes anything (a run folder at the limit was made,
 * and its config.json then could not be written, which left an empty folder behind). */
vw_status vw_run_check_room(const char *dir, size_t room, vw_error *err);

/* A run's config.json, parsed. */
typedef struct vw_run_config {
    cJSON *root;
    const cJSON *options;   /* {"iterations": 30000, ...} by command-line name */
    const char *data;       /* the dataset the run was trained on */
    char path[VW_PATH_MAX]; /* RUN/config.json */
} vw_run_config;

/* Reads dir/config.json; refuses a folder that is not a run as vw_run_check does. */
vw_status vw_run_config_read(vw_run_config *c, const char *dir, vw_error *err);
void vw_run_config_free(vw_run_config *c);

/* The pantry a run was trained with (config.json's "assets") into spec [size]; "" when dir is no
 * run folder (NULL, a file, a folder without config.json) or its config names none. The splat's
 * vegetable indices point into it, so a run's config.json that cannot be read, or an "assets" that
 * is no string or does not fit, fails (spec then ""), rather than pass for the built-in pantry. */
vw_status vw_run_assets(char *spec, size_t size, const char *dir, vw_error *err);

/* A pantry spec with its folder absolute ("kenney:DIR", or DIR) into out [size], as a run's
 * config.json keeps it; NULL and "" become "builtin", builtin specs stay as they are, and a folder
 * that does not resolve is kept as written. */
void vw_assets_canonical(char *out, size_t size, const char *spec);

/* 1 when the two specs name the same pantry (after vw_assets_canonical), else 0. */
int vw_assets_same(const char *a, const char *b);

#endif
