#include "cli/args.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void print_opt(const vw_opt *o, FILE *fp) {
    char left[96];
    if (o->short_name)
        snprintf(left, sizeof left, "-%c, --%s%s%s", o->short_name, o->name, o->metavar ? " " : "",
                 o->metavar ? o->metavar : "");
    else
        snprintf(left, sizeof left, "    --%s%s%s", o->name, o->metavar ? " " : "", o->metavar ? o->metavar : "");
    fprintf(fp, "  %-34s %s", left, o->help);
    if (o->type == VW_OPT_CHOICE) fprintf(fp, " (%s)", o->choices);
    fputc('\n', fp);
}

void vw_args_print_help(const vw_cmd_spec *spec, FILE *fp) {
    fprintf(fp, "usage: veggie %s %s\n\n%s\n\noptions:\n", spec->name, spec->usage, spec->summary);
    for (int i = 0; i < spec->n_opts; i++)
        print_opt(&spec->opts[i], fp);
    fprintf(fp, "  %-34s %s\n", "-h, --help", "show this help");
}

static int fail(const vw_cmd_spec *spec, const char *fmt, const char *a, const char *b) {
    fprintf(stderr, "veggie %s: ", spec->name);
    fprintf(stderr, fmt, a, b);
    fprintf(stderr, "\nusage: veggie %s %s (see veggie %s --help)\n", spec->name, spec->usage, spec->name);
    return 2;
}

static int in_range(const vw_opt *o, double v) {
    return o->min >= o->max || (v >= o->min && v <= o->max);
}

static int range_fail(const vw_cmd_spec *spec, const vw_opt *o, const char *value) {
    fprintf(stderr, "veggie %s: --%s must be between %g and %g, got %s\n", spec->name, o->name, o->min, o->max, value);
    return 2;
}

static int parse_number(double *v, const char *s) {
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return errno == 0 && end != s && *end == 0 && isfinite(*v);
}

static int choice_index(const char *choices, const char *value) {
    size_t len = strlen(value);
    int i = 0;
    for (const char *p = choices; *p; i++) {
        const char *bar = strchr(p, '|');
        size_t n = bar ? (size_t)(bar - p) : strlen(p);
        if (n == len && strncmp(p, value, n) == 0) return i;
        if (!bar) break;
        p = bar + 1;
    }
    return -1;
}

static int set_value(const vw_cmd_spec *spec, const vw_opt *o, const char *value) {
    double v;
    switch (o->type) {
    case VW_OPT_FLAG:
        *(int *)o->dest = 1;
        return 0;
    case VW_OPT_STRING:
        *(const char **)o->dest = value;
        return 0;
    case VW_OPT_INT:
        if (!parse_number(&v, value) || v != floor(v))
            return fail(spec, "--%s expects an integer, got '%s'", o->name, value);
        if (!in_range(o, v)) return range_fail(spec, o, value);
        *(int *)o->dest = (int)v;
        return 0;
    case VW_OPT_FLOAT:
        if (!parse_number(&v, value)) return fail(spec, "--%s expects a number, got '%s'", o->name, value);
        if (!in_range(o, v)) return range_fail(spec, o, value);
        *(float *)o->dest = (float)v;
        return 0;
    case VW_OPT_FLOAT3: {
        float *d = o->dest;
        char buf[128];
        snprintf(buf, sizeof buf, "%s", value);
        char *save = NULL, *tok = strtok_r(buf, ",", &save);
        int k = 0;
        for (; tok && k < 3; k++, tok = strtok_r(NULL, ",", &save)) {
            if (!parse_number(&v, tok) || !in_range(o, v))
                return fail(spec, "--%s expects one or three numbers in range, got '%s'", o->name, value);
            d[k] = (float)v;
        }
        if (tok || (k != 1 && k != 3)) return fail(spec, "--%s expects one or three numbers, got '%s'", o->name, value);
        if (k == 1) d[1] = d[2] = d[0];
        return 0;
    }
    case VW_OPT_CHOICE: {
        int i = choice_index(o->choices, value);
        if (i < 0) {
            fprintf(stderr, "veggie %s: --%s must be one of %s, got '%s'\n", spec->name, o->name, o->choices, value);
            return 2;
        }
        *(int *)o->dest = i;
        return 0;
    }
    }
    return 2;
}

static const vw_opt *find_long(const vw_cmd_spec *spec, const char *name, size_t len) {
    for (int i = 0; i < spec->n_opts; i++)
        if (strlen(spec->opts[i].name) == len && strncmp(spec->opts[i].name, name, len) == 0) return &spec->opts[i];
    return NULL;
}

static const vw_opt *find_short(const vw_cmd_spec *spec, char c) {
    for (int i = 0; i < spec->n_opts; i++)
        if (spec->opts[i].short_name == c) return &spec->opts[i];
    return NULL;
}

int vw_args_parse(vw_args *out, const vw_cmd_spec *spec, int argc, char **argv) {
    memset(out, 0, sizeof *out);
    int only_positional = 0;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (!only_positional && (strcmp(a, "-h") == 0 || strcmp(a, "--help") == 0)) {
            vw_args_print_help(spec, stdout);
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
        const vw_opt *o;
        const char *value = NULL;
        if (a[1] == '-') {
            const char *eq = strchr(a + 2, '=');
            size_t len = eq ? (size_t)(eq - a - 2) : strlen(a + 2);
            o = find_long(spec, a + 2, len);
            if (eq) value = eq + 1;
        } else {
            o = a[2] == 0 ? find_short(spec, a[1]) : NULL;
        }
        if (!o) return fail(spec, "unknown option '%s'%s", a, "");
        if (o->type == VW_OPT_FLAG) {
            if (value) return fail(spec, "--%s takes no value%s", o->name, "");
        } else if (!value) {
            if (i + 1 >= argc) return fail(spec, "--%s needs a value%s", o->name, "");
            value = argv[++i];
        }
        int rc = set_value(spec, o, value);
        if (rc) return rc;
    }
    if (out->n_positional < spec->min_positional) return fail(spec, "missing argument%s%s", "", "");
    return 0;
}
