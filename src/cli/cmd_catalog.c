/* cmd_catalog.c: `veggie catalog [--assets SPEC] [-o contact.png]`: the vegetable table. */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/pool.h"
#include "veggie/catalog.h"
#include "report/contact_sheet.h"

static void print_table(const vw_catalog *c, FILE *fp) {
    fprintf(fp, "%-22s %22s %22s %14s %14s\n", "vegetable", "extents x y z", "ratios (sorted)", "triangles",
            "mean colour");
    for (int i = 0; i < c->n; i++) {
        const vw_vegetable *v = &c->items[i];
        float sorted[3], r[3];
        vw_vegetable_sorted_ratios(sorted, r, v);
        char tris[32];
        snprintf(tris, sizeof tris, "%d/%d", v->mesh.n_triangles, v->mesh_low.n_triangles);
        fprintf(fp, "%-22s %6.3f %6.3f %6.3f   %6.3f %6.3f %6.3f  %14s   #%02x%02x%02x\n", v->name,
                (double)v->extents[0], (double)v->extents[1], (double)v->extents[2], (double)r[0], (double)r[1],
                (double)r[2], tris, (int)(v->mean_color[0] * 255 + 0.5f), (int)(v->mean_color[1] * 255 + 0.5f),
                (int)(v->mean_color[2] * 255 + 0.5f));
    }
}

/* Near pairs (vw_catalog_is_near_pair): a warning each; pairs near in shape only are noted. */
static int print_near_pairs(const vw_catalog *c, FILE *fp) {
    int n_near = 0;
    for (int i = 0; i < c->n; i++)
        for (int j = i + 1; j < c->n; j++) {
            const vw_vegetable *a = &c->items[i], *b = &c->items[j];
            float d = vw_catalog_pair_distance(a, b), dc = vw_catalog_color_distance(a, b);
            if (d >= VW_CATALOG_NEAR_DISTANCE) continue;
            if (dc < VW_CATALOG_NEAR_COLOR) {
                fprintf(fp,
                        "warning: %s and %s are a near pair (ratio distance %.3f < %.2f, colour distance %.3f < %.2f): "
                        "neither the regularizer nor a viewer can tell them apart well\n",
                        a->name, b->name, (double)d, (double)VW_CATALOG_NEAR_DISTANCE, (double)dc,
                        (double)VW_CATALOG_NEAR_COLOR);
                n_near++;
            } else {
                fprintf(fp,
                        "note: %s and %s have nearly the same ratios (distance %.3f < %.2f) but differ in colour "
                        "(%.3f): only colour-aware assignment (--veggie-color-weight > 0) tells them apart\n",
                        a->name, b->name, (double)d, (double)VW_CATALOG_NEAR_DISTANCE, (double)dc);
            }
        }
    return n_near;
}

typedef struct catalog_cli {
    const char *assets, *out;
    vw_contact_options co;
    int threads;
} catalog_cli;

#define C(field) offsetof(catalog_cli, field)
static const vw_opt catalog_opts[] = {
    {"assets", 0, VW_OPT_STRING, C(assets), "SPEC",
     "builtin (the default sixteen), builtin:full, kenney:DIR, or every OBJ/glTF/GLB/PLY/FBX/STL in a folder", 0, 0,
     NULL, 0},
    {"output", 'o', VW_OPT_STRING, C(out), "PNG", "also render a contact sheet of every vegetable to this PNG", 0, 0,
     NULL, 0},
    {"cell", 0, VW_OPT_INT, C(co.cell), "PX", "contact sheet: pixels per vegetable (default 256)", 32, 2048,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"spp", 0, VW_OPT_INT, C(co.spp), "N", "contact sheet: samples per pixel (default the renderer's)", 1, 1024,
     .flags = VW_OPT_HIDE_DEFAULT},
    {"up", 0, VW_OPT_FLOAT3, C(co.up), "X,Y,Z",
     "contact sheet: the vegetables' up axis (default 0,0,1 built-in, 0,1,0 assets)", .flags = VW_OPT_HIDE_DEFAULT},
    {"low", 0, VW_OPT_FLAG, C(co.low_detail), NULL, "contact sheet: show the low-detail meshes", 0, 0, NULL, 0},
    {"threads", 0, VW_OPT_INT, C(threads), "N", "threads (0: all CPUs)", 0, 1024, NULL, 0},
};
static const vw_opt_group catalog_groups[] = {VW_OPT_GROUP(catalog_opts, 0)};

int vw_cmd_catalog(int argc, char **argv) {
    catalog_cli cli, defaults;
    memset(&cli, 0, sizeof cli);
    defaults = cli;
    const vw_cmd_spec spec = {"catalog",
                              "[--assets SPEC] [-o contact.png]",
                              "List the vegetables: extents, ratios, triangle counts (full/low), near pairs.",
                              catalog_groups,
                              1,
                              0,
                              0};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &cli, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    const char *assets = cli.assets, *out = cli.out;
    vw_contact_options co = cli.co;
    int threads = cli.threads;
    vw_catalog c;
    vw_error err;
    vw_status s = vw_catalog_open(&c, assets, &err);
    if (s) return vw_cli_fail("catalog", err.msg);
    printf("%d vegetables (%s)\n", c.n, assets ? assets : "builtin");
    print_table(&c, stdout);
    int n_near = print_near_pairs(&c, stdout);
    printf("%d near pair%s (ratio distance < %.2f and colour distance < %.2f)\n", n_near, n_near == 1 ? "" : "s",
           (double)VW_CATALOG_NEAR_DISTANCE, (double)VW_CATALOG_NEAR_COLOR);
    rc = 0;
    if (out) {
        if (!vw_catalog_spec_is_builtin(assets) && co.up[0] == 0 && co.up[1] == 0 && co.up[2] == 0)
            co.up[1] = 1; /* glTF / OBJ: y up */
        vw_pool *pool = vw_pool_new(threads);
        if (!pool)
            rc = vw_cli_fail("catalog", "cannot start the worker threads");
        else if ((s = vw_catalog_sheet_write(out, &c, &co, pool, &err)) != VW_OK)
            rc = vw_cli_fail("catalog", err.msg);
        else
            printf("wrote %s\n", out);
        vw_pool_free(pool);
    }
    vw_catalog_free(&c);
    return rc;
}
