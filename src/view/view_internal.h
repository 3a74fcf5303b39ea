/* view_internal.h: the server's state, shared by server.c and watch.c (view.h). */
#ifndef VW_VIEW_INTERNAL_H
#define VW_VIEW_INTERNAL_H

#include <limits.h>
#include <pthread.h>
#include <sys/types.h>

#include "data/scene.h"
#include "view/view.h"

/* What a source file was when it was last looked at: a change in any field is a new version. */
typedef struct vw_view_stamp {
    dev_t dev;
    ino_t ino;
    off_t size;
    long long mtime_ns;
} vw_view_stamp;

struct vw_viewer {
    vw_view_options o;
    char run[PATH_MAX];    /* the run folder's real path; "" when the input is one file */
    char file[PATH_MAX];   /* the input splat's real path in single-file mode */
    char assets[PATH_MAX]; /* real path of the page's files */
    char cache[PATH_MAX];  /* RUN/.view or a temporary folder */
    int cache_is_temp;
    int sh_degree;        /* the run's SH degree, for a converted checkpoint */
    vw_view_stamp config; /* the run's config.json when its dataset was last looked for */
    struct MHD_Daemon *daemon;
    int port;
    pthread_mutex_t lock; /* guards the fields below, which the watcher changes */
    vw_scene scene;       /* set once: when the server starts, or when a new run's config.json appears */
    int has_scene;
    float up[3];
    char *cameras_json;
    vw_view_stamp source;
    char splat[PATH_MAX]; /* the current splat: the run's splat.ply or a converted checkpoint */
    char world[PATH_MAX]; /* the current world GLB, "" before the first */
    int splat_version, world_version;
    long step;       /* the checkpoint's step, -1 for a finished splat.ply */
    int n_gaussians; /* in the current splat */
    int n_instances, n_veggies;
    const char *splat_kind; /* "splat.ply", "checkpoint" or "file" */
    char error[VW_ERROR_MSG_SIZE];
};

/* watch.c */
vw_status vw_view_load_cameras(vw_viewer *v, vw_error *err);
char *vw_view_state_json(vw_viewer *v); /* malloc'd; NULL on no memory */

#endif
