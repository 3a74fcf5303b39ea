/* cmd_veggify.c: `veggie veggify SPLAT.ply -o OUT.ply`: vegetables for a splat trained anywhere.
 * Every Gaussian gets its vegetable and permutation (the regularizer's assignment with dropout,
 * no training, no images); the splat is written back with `veggie` and `veggie_perm`. */
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/args.h"
#include "cli/commands.h"
#include "core/pool.h"
#include "data/splat_ply.h"
#include "veggie/catalog.h"
#include "veggie/regularizer.h"

#define BAR_WIDTH 30

static void print_stats_line(const char *label, const vw_veggie_stats *st, float tol) {
    printf("%-10s max share %.3f  mean D %.4f  median D %.4f  fit (D <= %.2f) %.3f  entropy %.3f  colour error %.3f"
           "  capped/dropped %d\n",
           label, (double)st->max_share, (double)st->mean_d, (double)st->median_d, (double)tol, (double)st->frac_fit,
           (double)st->entropy_norm, (double)st->mean_color_d, st->n_dropped);
}

static void print_distribution(const vw_catalog *c, const vw_veggie_stats *st, int n) {
    printf("%-22s %9s %7s\n", "vegetable", "count", "share");
    for (int v = 0; v < c->n; v++) {
        double share = (double)st->counts[v] / n;
        char bar[BAR_WIDTH + 1];
        int len = (int)lrint(share * BAR_WIDTH / (st->max_share > 0 ? st->max_share : 1));
        memset(bar, '#', (size_t)len);
        bar[len] = 0;
        printf("%-22s %9d %7.3f %s%s\n", c->items[v].name, st->counts[v], share, bar,
               st->dropped[v] ? "  (capped)" : "");
    }
}

/* All three dropout rules side by side (the Figure 3 comparison, for one splat). */
static int print_comparison(const vw_splat *s, const vw_catalog *c, const vw_veggie_options *o, vw_pool *pool) {
    int n = s->g.n;
    vw_assignment a = {0};
    vw_veggie_stats *st = malloc(VW_DROPOUT_COUNT * sizeof *st);
    vw_error err;
    vw_status status = st ? VW_OK : vw_error_set(&err, VW_ERR_NOMEM, NULL, "out of memory");
    for (int d = 0; d < VW_DROPOUT_COUNT && status == VW_OK; d++) {
        vw_veggie_options od = *o;
        od.dropout = (vw_dropout)d;
        status = vw_veggie_assign_once(&a, NULL, &st[d], &s->g, c, &od, pool, &err);
    }
    vw_assignment_free(&a);
    if (status != VW_OK) {
        free(st);
        return vw_cli_fail("veggify", err.msg);
    }
    printf("\ncomparison of the dropout rules (share of the Gaussians):\n%-22s", "vegetable");
    for (int d = VW_DROPOUT_COUNT - 1; d >= 0; d--)
        printf(" %9s", vw_dropout_name[d]);
    printf("\n");
    for (int v = 0; v < c->n; v++) {
        printf("%-22s", c->items[v].name);
        for (int d = VW_DROPOUT_COUNT - 1; d >= 0; d--)
            printf(" %9.3f", (double)st[d].counts[v] / n);
        printf("\n");
    }
    for (int d = VW_DROPOUT_COUNT - 1; d >= 0; d--)
        print_stats_line(vw_dropout_name[d], &st[d], o->tolerance);
    free(st);
    return 0;
}

static int check_splat(const vw_splat *s, const char *path) {
    const float *ls = vw_log_scales(&s->g);
    for (int i = 0; i < s->g.n; i++)
        for (int k = 0; k < 3; k++)
            if (!isfinite(ls[3 * i + k])) {
                char msg[4300];
                snprintf(msg, sizeof msg, "%s: Gaussian %d: scale_%d is %g (not finite)", path, i, k,
                         (double)ls[3 * i + k]);
                return vw_cli_fail("veggify", msg);
            }
    if (s->g.n == 0) {
        char msg[4200];
        snprintf(msg, sizeof msg, "%s: the splat has no Gaussians", path);
        return vw_cli_fail("veggify", msg);
    }
    return 0;
}

typedef struct veggify_cli {
    const char *out, *assets;
    vw_veggie_options o;
    int threads, compare;
} veggify_cli;

#define C(field) offsetof(veggify_cli, field)
static const vw_opt veggify_opts[] = {
    {"output", 'o', VW_OPT_STRING, C(out), "OUT.ply", "the splat with veggie and veggie_perm (required)", 0, 0, NULL,
     0},
    {"assets", 0, VW_OPT_STRING, C(assets), "SPEC",
     "vegetables: builtin, builtin:full, kenney:DIR or a folder of meshes (pass the same to render/export)", 0, 0, NULL,
     0},
    {"dropout", 0, VW_OPT_CHOICE, C(o.dropout), "RULE", "veggie dropout", .choices = "repeated|single|none"},
    {"rho", 0, VW_OPT_FLOAT, C(o.rho), "R", "dropout cap on a vegetable's share", 0, 1, NULL, 0},
    {"color-weight", 0, VW_OPT_FLOAT, C(o.color_weight), "W",
     "colour-aware assignment: weight of the colour distance (0: shape only)", 0, 100, NULL, 0},
    {"tolerance", 0, VW_OPT_FLOAT, C(o.tolerance), "T", "a Gaussian fits when D <= T (statistics only)", 0, 100, NULL,
     0},
    {"threads", 0, VW_OPT_INT, C(threads), "N", "threads (0: all CPUs)", 0, 1024, NULL, 0},
    {"compare", 0, VW_OPT_FLAG, C(compare), NULL, "also print the distribution under all three dropout rules", 0, 0,
     NULL, 0},
};
static const vw_opt_group veggify_groups[] = {VW_OPT_GROUP(veggify_opts, 0)};

int vw_cmd_veggify(int argc, char **argv) {
    veggify_cli cli, defaults;
    memset(&cli, 0, sizeof cli);
    vw_veggie_options_default(&cli.o);
    defaults = cli;
    const vw_cmd_spec spec = {
        "veggify",
        "SPLAT.ply -o OUT.ply [options]",
        "Assign a vegetable and an axis permutation to every Gaussian of a 3DGS splat (post hoc, no images).",
        veggify_groups,
        1,
        1,
        1};
    vw_args args;
    int rc = vw_args_parse(&args, &spec, &cli, &defaults, argc, argv);
    if (rc) return rc == 1 ? 0 : rc;
    const char *out = cli.out, *assets = cli.assets;
    vw_veggie_options o = cli.o;
    int threads = cli.threads, compare = cli.compare;
    if (!out) {
        fprintf(stderr, "veggie veggify: -o OUT.ply is required\n");
        vw_args_print_help(&spec, &defaults, stderr);
        return 2;
    }
    if (!(o.rho > 0)) {
        fprintf(stderr, "veggie veggify: --rho must be in (0, 1], got %g\n", (double)o.rho);
        return 2;
    }
    const char *in = args.positional[0];
    vw_error err;
    vw_catalog c;
    vw_status s = vw_catalog_open(&c, assets, &err);
    if (s) return vw_cli_fail("veggify", err.msg);
    vw_splat sp;
    memset(&sp, 0, sizeof sp);
    s = vw_splat_read(&sp, in, &err);
    if (s) {
        vw_catalog_free(&c);
        return vw_cli_fail("veggify", err.msg);
    }
    rc = check_splat(&sp, in);
    vw_pool *pool = rc ? NULL : vw_pool_new(threads);
    if (!rc && !pool) rc = vw_cli_fail("veggify", "cannot start the worker threads");
    if (!rc) {
        vw_veggie_stats *st = malloc(sizeof *st);
        if (!st) rc = vw_cli_fail("veggify", "out of memory");
        vw_assignment_free(&sp.assign); /* a file's own assignment is replaced */
        if (!rc && (s = vw_veggie_assign_once(&sp.assign, NULL, st, &sp.g, &c, &o, pool, &err)) != VW_OK)
            rc = vw_cli_fail("veggify", err.msg);
        if (!rc && (s = vw_splat_write(out, &sp, &err)) != VW_OK) rc = vw_cli_fail("veggify", err.msg);
        if (!rc) {
            printf("%s: %d Gaussians, %d vegetables (%s), dropout %s, rho %.4g, colour weight %g\n", in, sp.g.n, c.n,
                   assets ? assets : "built-in", vw_dropout_name[o.dropout], (double)o.rho, (double)o.color_weight);
            print_distribution(&c, st, sp.g.n);
            print_stats_line(vw_dropout_name[o.dropout], st, o.tolerance);
            if (compare) rc = print_comparison(&sp, &c, &o, pool);
            printf("wrote %s\n", out);
        }
        free(st);
    }
    vw_pool_free(pool);
    vw_splat_free(&sp);
    vw_catalog_free(&c);
    return rc;
}
