/* args.h: one option table per command gives parsing, range checks and --help.
 *
 * Options are long (--iterations 3000, --iterations=3000) with an optional short letter (-o RUN).
 * A numeric option out of [min, max] (when min < max) is an error naming the option and the range.
 * Positional arguments are collected in order.
 */
#ifndef VW_ARGS_H
#define VW_ARGS_H

#include <stdio.h>

typedef enum vw_opt_type {
    VW_OPT_FLAG,   /* int*, set to 1 */
    VW_OPT_INT,    /* int* */
    VW_OPT_FLOAT,  /* float* */
    VW_OPT_STRING, /* const char** */
    VW_OPT_FLOAT3, /* float[3]: "r,g,b" or one number for all three */
    VW_OPT_CHOICE  /* int*: index of the value in `choices` ("repeated|single|none") */
} vw_opt_type;

typedef struct vw_opt {
    const char *name; /* without the dashes */
    char short_name;  /* 0 for none */
    vw_opt_type type;
    void *dest;
    const char *metavar;
    const char *help;
    double min, max;     /* numeric range; ignored when min >= max */
    const char *choices; /* for VW_OPT_CHOICE */
} vw_opt;

typedef struct vw_cmd_spec {
    const char *name;    /* "train" */
    const char *usage;   /* "DATA -o RUN [options]" */
    const char *summary; /* one line */
    const vw_opt *opts;
    int n_opts;
    int min_positional, max_positional;
} vw_cmd_spec;

#define VW_ARGS_MAX_POSITIONAL 16

typedef struct vw_args {
    int n_positional;
    const char *positional[VW_ARGS_MAX_POSITIONAL];
} vw_args;

/* Returns 0 when parsed, 1 when --help was printed (exit 0), 2 after printing an error and the
 * usage to stderr (exit 2). argv[0] is the command name. */
int vw_args_parse(vw_args *out, const vw_cmd_spec *spec, int argc, char **argv);
void vw_args_print_help(const vw_cmd_spec *spec, FILE *fp);

#endif
