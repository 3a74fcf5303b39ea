/* cmd_view.c: `veggie view RUN_OR_FILE`: the web viewer (view.h); the world it shows is built with
 * render's and export's selection and k options. */
#include <signal.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/fileio.h"
#include "export/export.h"
#include "pipeline/run_folder.h"
#include "pipeline/world_run.h"
#include "view/view.h"

#ifndef VW_WEB_DIR
#define VW_WEB_DIR "web"
#endif

typedef struct view_world {
    vw_run_world_options wo;
    vw_pool *pool;
    const char *run; /* what is viewed: a run folder gives the world its pantry */
} view_world;

static vw_status build_world(void *user, const char *splat, const char *glb, int *n_instances, int *n_veggies,
                             vw_error *err) {
    view_world *vw = user;
    vw_run_world_options wo = vw->wo;
    wo.run = vw->run; /* the checkpoint's run: its training size for the colours from the photos */
    char spec[VW_PATH_MAX] = "";
    if (!wo.assets && vw_run_assets(spec, sizeof spec, vw->run, err) != VW_OK) return err ? err->code : VW_ERR_FORMAT;
    if (spec[0]) wo.assets = spec; /* the splat's indices are into it */
    vw_run_world cw;
    if (vw_run_world_build(&cw, splat, &wo, vw->pool, NULL, err) != VW_OK) {
        vw_run_world_free(&cw);
        return err ? err->code : VW_ERR_VALUE;
    }
    vw_status s = vw_export_glb(glb, &cw.world, err);
    *n_instances = cw.world.n;
    int used[1024] = {0};
    *n_veggies = 0;
    for (int i = 0; i < cw.world.n; i++) {
        int k = cw.world.inst[i].veggie;
        if (k >= 0 && k < 1024 && !used[k]) used[k] = 1, (*n_veggies)++;
    }
    vw_run_world_free(&cw);
    return s;
}

/* The world options given, as the command line spells them, for the page's status line: every
 * argument but the input and the server's own options. */
static void world_label(char *out, size_t size, int argc, char **argv, const char *input) {
    static const char *const server_opts[] = {"--port", "-p", "--host", "--max-connections"};
    size_t used = 0;
    out[0] = 0;
    for (int i = 1; i < argc; i++) {
        int skip = argv[i] == input;
        for (int k = 0; k < 4 && !skip; k++) {
            size_t len = strlen(server_opts[k]);
            if (strcmp(argv[i], server_opts[k]) == 0)
                skip = 2;
            else if (strncmp(argv[i], server_opts[k], len) == 0 && argv[i][len] == '=')
                skip = 1;
        }
        if (skip) {
            i += skip - 1;
            continue;
        }
        int n = snprintf(out + used, size - used, "%s%s", used ? " " : "", argv[i]);
        if (n < 0 || (size_t)n >= size - used) break;
        used += (size_t)n;
    }
}

static volatile sig_atomic_t stop_flag;
static void on_signal(int sig) {
    stop_flag = sig;
}

typedef struct view_cli {
    vw_view_options o;
    view_world vw;
} view_cli;

#define V(field) offsetof(view_cli, field)
static const vw_opt view_opts[] = {
    {"port", 'p', VW_OPT_INT, V(o.port), "N", "port to listen on (0: any free one)", 0, 65535, NULL, 0},
    {"host", 0, VW_OPT_STRING, V(o.host), "ADDR", "address to bind (127.0.0.1: this machine only)", 0, 0, NULL, 0},
    {"max-connections", 0, VW_OPT_INT, V(o.max_connections), "N", "open connections at once", 1, 1024, NULL, 0},
};
static const vw_opt_group view_groups[] = {VW_OPT_GROUP(view_opts, 0), VW_OPT_GROUP(vw_run_world_opts, V(vw.wo))};

int vw_cmd_view(int argc, char **argv) {
    view_cli cli, defaults;
    memset(&cli, 0, sizeof cli);
    vw_run_world_defaults(&cli.vw.wo);
    vw_view_defaults(&cli.o);
    const char *env_assets = getenv("VW_WEB_DIR");
    cli.o.assets = env_assets && env_assets[0] ? env_assets : VW_WEB_DIR;
    defaults = cli;
    const vw_cmd_spec spec = {"view",
                              "RUN_OR_FILE [--port N] [--host ADDR] [world options]",
                              "A local web viewer of the splat and the Veggie World, live while training runs.",
                              view_groups,
                              2,
                              1,
                              1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &cli, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    vw_view_options o = cli.o;
    view_world vw = cli.vw;
    o.input = args.positional[0];
    vw.run = o.input; /* a run folder gives its pantry (vw_run_assets: none for a file) */
    char lib[VW_PATH_MAX];
    vw_error err;
    if (vw_path_join(lib, sizeof lib, o.assets, "lib/three/build/three.module.js", &err) != VW_OK)
        return vw_cli_fail("view", err.msg);
    if (!vw_path_is_file(lib)) {
        vw_error_set(&err, VW_ERR_IO, o.assets,
                     "the viewer's JavaScript is not built (make runs npm ci in web/ and the build)");
        return vw_cli_fail("view", err.msg);
    }
    o.data = vw.wo.data;
    if (strcmp(o.host, VW_VIEW_HOST_DEFAULT) != 0)
        fprintf(stderr, "veggie view: warning: listening on %s: anyone who can reach this address can see the run\n",
                o.host);
    vw.pool = vw_pool_new(vw.wo.threads);
    if (!vw.pool) return vw_cli_fail("view", "cannot start threads");
    o.world = build_world, o.world_user = &vw;
    char label[512];
    world_label(label, sizeof label, argc, argv, o.input);
    o.world_label = label;
    signal(SIGPIPE, SIG_IGN); /* a browser that goes away mid-response */
    vw_viewer *v;
    if (vw_view_start(&v, &o, &err) != VW_OK) {
        vw_pool_free(vw.pool);
        return vw_cli_fail("view", err.msg);
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    printf("veggie view: http://%s:%d/  (Ctrl-C stops)\n", o.host, vw_view_port(v));
    fflush(stdout);
    vw_view_serve(v, &stop_flag);
    vw_view_free(v);
    vw_pool_free(vw.pool);
    printf("veggie view: stopped\n");
    return 0;
}
