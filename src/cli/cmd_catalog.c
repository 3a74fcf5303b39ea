/* cmd_catalog.c: `veggie catalog [--assets DIR] [-o contact.png]`: the vegetable table. */
#include <stdio.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "veggie/catalog.h"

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

static int print_near_pairs(const vw_catalog *c, FILE *fp) {
    int n_near = 0;
    for (int i = 0; i < c->n; i++)
        for (int j = i + 1; j < c->n; j++) {
            float d = vw_catalog_pair_distance(&c->items[i], &c->items[j]);
            if (d < VW_CATALOG_NEAR_DISTANCE) {
                fprintf(fp, "warning: %s and %s have nearly the same ratios (distance %.3f < %.2f): the regularizer "
                            "can hardly tell them apart\n",
                        c->items[i].name, c->items[j].name, (double)d, (double)VW_CATALOG_NEAR_DISTANCE);
                n_near++;
            }
        }
    return n_near;
}

int vw_cmd_catalog(int argc, char **argv) {
    const char *assets = NULL, *out = NULL;
    const vw_opt opts[] = {
        {"assets", 0, VW_OPT_STRING, &assets, "DIR", "load every OBJ/glTF/GLB/PLY/FBX/STL in DIR instead of the built-in set", 0, 0, NULL},
        {"output", 'o', VW_OPT_STRING, &out, "PNG", "contact sheet image (needs the renderer)", 0, 0, NULL},
    };
    const vw_cmd_spec spec = {"catalog", "[--assets DIR] [-o contact.png]",
                              "List the vegetables: extents, ratios, triangle counts (full/low), near pairs.", opts,
                              (int)(sizeof opts / sizeof opts[0]), 0, 0};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    vw_catalog c;
    vw_error err;
    vw_status s = assets ? vw_catalog_load_assets(&c, assets, &err) : vw_catalog_builtin(&c, &err);
    if (s) return vw_cli_fail("catalog", err.msg);
    printf("%d vegetables (%s)\n", c.n, assets ? assets : "built-in");
    print_table(&c, stdout);
    int n_near = print_near_pairs(&c, stdout);
    printf("%d near pair%s (ratio distance < %.2f)\n", n_near, n_near == 1 ? "" : "s", (double)VW_CATALOG_NEAR_DISTANCE);
    vw_catalog_free(&c);
    if (out) return vw_cli_not_yet("catalog", "the contact sheet (-o) needs the renderer, which");
    return 0;
}
