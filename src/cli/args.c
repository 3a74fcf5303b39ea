#include "cli/args.h"

#include <string.h>

static void print_opt(const vw_opt *o, const void *defaults, FILE *fp) {
    char left[96], def[96] = "";
    if (o->short_name)
        snprintf(left, sizeof left, "-%c, --%s%s%s", o->short_name, o->name, o->metavar ? " " : "",
                 o->metavar ? o->metavar : "");
    else
        snprintf(left, sizeof left, "    --%s%s%s", o->name, o->metavar ? " " : "", o->metavar ? o->metavar : "");
    fprintf(fp, "  %-34s %s", left, o->help);
    if (o->type == VW_OPT_CHOICE) fprintf(fp, " (%s)", o->choices);
    int flag = o->type == VW_OPT_FLAG || o->type == VW_OPT_FLAG_OFF;
    if (defaults && !flag && !(o->flags & VW_OPT_HIDE_DEFAULT)) vw_opt_format(def, sizeof def, o, defaults);
    if (def[0]) fprintf(fp, " [default %s]", def);
    fputc('\n', fp);
}

/* The group takes the option (its only list names it, or it has none). */
static int takes(const vw_opt_group *gr, const vw_opt *o) {
    return !gr->only || vw_opt_choice_index(gr->only, o->name) >= 0;
}

void vw_args_print_help(const vw_cmd_spec *spec, const void *defaults, FILE *fp) {
    fprintf(fp, "usage: veggie %s %s\n\n%s\n\noptions:\n", spec->name, spec->usage, spec->summary);
    for (int g = 0; g < spec->n_groups; g++) {
        const vw_opt_group *gr = &spec->groups[g];
        for (int i = 0; i < gr->n; i++)
            if (takes(gr, &gr->opts[i]))
                print_opt(&gr->opts[i], defaults ? (const char *)defaults + gr->offset : NULL, fp);
    }
    fprintf(fp, "  %-34s %s\n", "-h, --help", "show this help");
}

static int fail(const vw_cmd_spec *spec, const char *fmt, const char *a, const char *b) {
    fprintf(stderr, "veggie %s: ", spec->name);
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, "\nusage: veggie %s %s (see veggie %s --help)\n", spec->name, spec->usage, spec->name);
    return 2;
}

/* The option named (long or short) and its group's offset. */
static const vw_opt *find(const vw_cmd_spec *spec, const char *name, size_t len, char short_name, size_t *offset) {
    for (int g = 0; g < spec->n_groups; g++) {
        const vw_opt_group *gr = &spec->groups[g];
        for (int i = 0; i < gr->n; i++) {
            const vw_opt *o = &gr->opts[i];
            int hit = name ? strlen(o->name) == len && strncmp(o->name, name, len) == 0 : o->short_name == short_name;
            if (hit && takes(gr, o)) {
                *offset = gr->offset;
                return o;
            }
        }
    }
    return NULL;
}

const char *vw_args_peek(int argc, char **argv, const char *name) {
    size_t len = strlen(name);
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--") == 0) break;
        if (strncmp(a, "--", 2) != 0 || strncmp(a + 2, name, len) != 0) continue;
        if (a[2 + len] == '=') return a + 3 + len;
        if (a[2 + len] == 0 && i + 1 < argc) return argv[i + 1];
    }
    return NULL;
}

/* One option at argv[*i] (and its value after it); returns 0 or the exit code. */
static int parse_option(const vw_cmd_spec *spec, void *base, int argc, char **argv, int *i) {
    const char *a = argv[*i], *value = NULL;
    const vw_opt *o;
    size_t offset = 0;
    if (a[1] == '-') {
        const char *eq = strchr(a + 2, '=');
        size_t len = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
        o = find(spec, a + 2, len, 0, &offset);
        if (eq) value = eq + 1;
    } else {
        o = a[2] == 0 ? find(spec, NULL, 0, a[1], &offset) : NULL;
    }
    if (!o) return fail(spec, "unknown option '%s'%s", a, "");
    if (o->type == VW_OPT_FLAG || o->type == VW_OPT_FLAG_OFF) {
        if (value) return fail(spec, "--%s takes no value%s", o->name, "");
    } else if (!value) {
        if (*i + 1 >= argc) return fail(spec, "--%s needs a value%s", o->name, "");
        value = argv[++*i];
    }
    vw_error err;
    if (vw_opt_set(o, (char *)base + offset, value, &err) == VW_OK) return 0;
    fprintf(stderr, "veggie %s: %s\n", spec->name, err.msg);
    return 2;
}

int vw_args_parse(vw_args *out, const vw_cmd_spec *spec, void *base, const void *defaults, int argc, char **argv) {
    memset(out, 0, sizeof *out);
    int only_positional = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!only_positional && (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0)) {
            vw_args_print_help(spec, defaults, stdout);
            return 1;
        }
        if (!only_positional && strcmp(a, "--") == 0) {
            only_positional = 1;
            continue;
        }
        if (only_positional || a[0] != '-' || a[1] == 0) {
            if (out->n_positional >= VW_ARGS_MAX_POSITIONAL || out->n_positional >= spec->max_positional)
                return fail(spec, "unexpected argument '%s'%s", a, "");
            out->positional[out->n_positional++] = a;
            continue;
        }
        int rc = parse_option(spec, base, argc, argv, &i);
        if (rc) return rc;
    }
    if (out->n_positional < spec->min_positional) return fail(spec, "missing argument%s%s", "", "");
    return 0;
}
