/* view.h: `veggie view`: a local web server for the viewer page (web/), over libmicrohttpd.
 *
 *   server.c     the daemon and its routes (below), read-only: GET and HEAD, nothing else.
 *   safe_path.c  URL path -> file under a root: "..", ".", empty or hidden segments, characters
 *                outside [A-Za-z0-9._+-] and anything whose real path (symlinks resolved) leaves
 *                the root are refused (403); directories and names outside the allow-list are 404.
 *   watch.c      the run's current splat (splat.ply, or checkpoint.bin converted while training
 *                runs), the world built from it through a callback (the caller's world options),
 *                the dataset's cameras, and the state the page polls.
 *
 * Routes: /                 the page (ASSETS/index.html)
 *         /app/PATH         the page's own files (ASSETS/PATH: html js css map json png svg wasm)
 *         /run/PATH         the run's files (json csv ply png jpg gif mp4 glb; no hidden folders)
 *         /api/state.json   versions of splat and world, instance counts, up axis, last error
 *         /api/cameras.json the dataset's views (intrinsics, world-to-camera R and t, split)
 *         /api/photo/N      the photo of view N (by index: no path from the client)
 *         /api/splat.ply    the current splat
 *         /api/world.glb    the Veggie World built from it
 * Caches (the converted checkpoint, the world) go to RUN/.view/, or to a temporary folder when the
 * input is a single file or the run is read-only; they are written by temp file and rename, so a
 * response never sees half a file.
 */
#ifndef VW_VIEW_H
#define VW_VIEW_H

#include <signal.h>

#include "core/status.h"

/* Builds the Veggie World of the splat at splat_path as a GLB at glb_path (written atomically);
 * sets *n_instances and *n_veggies. The caller's world options (selection, k) live in user. */
typedef vw_status (*vw_view_world_fn)(void *user, const char *splat_path, const char *glb_path, int *n_instances,
                                      int *n_veggies, vw_error *err);

typedef struct vw_view_options {
    const char *input;      /* a run folder, or a splat .ply */
    const char *data;       /* the dataset for the cameras; NULL: the run's config.json "data" */
    const char *assets;     /* the page's files (the build's web/ folder) */
    const char *host;       /* numeric IPv4 address to bind */
    int port;               /* 0: any free port (vw_view_port tells which) */
    int max_connections;    /* open connections at once; more are refused */
    int timeout_s;          /* idle connections are closed after this */
    double poll_s;          /* how often the run folder is looked at */
    vw_view_world_fn world; /* NULL: no world */
    void *world_user;
    const char *world_label; /* the world options in words, for the page ("k 1.5, --isolate"); may be NULL */
} vw_view_options;

#define VW_VIEW_PORT_DEFAULT 8080
#define VW_VIEW_HOST_DEFAULT "127.0.0.1"

void vw_view_defaults(vw_view_options *o);

typedef struct vw_viewer vw_viewer;

/* Loads the dataset's cameras (when there is one), brings the caches up to date and starts the
 * server. The caller keeps o's strings alive until vw_view_free. */
vw_status vw_view_start(vw_viewer **v, const vw_view_options *o, vw_error *err);
/* The port the server listens on. */
int vw_view_port(const vw_viewer *v);
/* Looks at the run folder every poll_s seconds and rebuilds what changed, until *stop is set (a
 * signal handler's flag). Progress and build errors go to the page's state, not to stdout. */
void vw_view_serve(vw_viewer *v, const volatile sig_atomic_t *stop);
/* One look at the run folder: rebuilds the splat and world caches if their sources changed.
 * Returns 1 when something was rebuilt. */
int vw_view_refresh(vw_viewer *v);
/* Stops the server (open connections are closed) and frees everything. */
void vw_view_free(vw_viewer *v);

/* safe_path.c */
typedef enum vw_view_files { VW_VIEW_FILES_ASSETS, VW_VIEW_FILES_RUN } vw_view_files;
/* Resolves rel (a URL path after its route, no leading '/') under root_real (a real path) into out.
 * Returns 200, 403 (malformed, traversal, outside the root) or 404 (absent, not a regular file,
 * a kind of file the route does not serve). */
int vw_view_resolve(char *out, size_t size, const char *root_real, const char *rel, vw_view_files kind);
/* The Content-Type for a file name ("application/octet-stream" when unknown). */
const char *vw_view_mime(const char *name);

#endif
