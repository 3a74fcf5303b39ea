/* args.h: a command's options are the rows of options tables (pipeline/options.h) pointing at the
 * fields of the options struct the command hands to the pipeline; parsing sets those fields and
 * --help prints each option's default read from a struct its vw_x_defaults() filled.
 *
 * Options are long (--iterations 3000, --iterations=3000) with an optional short letter (-o RUN).
 * Positional arguments are collected in order.
 */
#ifndef VW_ARGS_H
#define VW_ARGS_H

#include <stddef.h>
#include <stdio.h>

#include "pipeline/options.h"

/* One table and where, in the command's struct, the struct its offsets are into begins; only
 * names the rows the command takes ("assets|color"; NULL: every row). */
typedef struct vw_opt_group {
    const vw_opt *opts;
    int n;
    size_t offset;
    const char *only;
} vw_opt_group;

#define VW_OPT_GROUP(table, offset)                                                                                    \
    { (table), (int)(sizeof(table) / sizeof((table)[0])), (offset), NULL }
/* Some rows of a table (an options struct shared with other commands, of which this one takes a few). */
#define VW_OPT_GROUP_ONLY(table, offset, names)                                                                        \
    { (table), (int)(sizeof(table) / sizeof((table)[0])), (offset), (names) }

typedef struct vw_cmd_spec {
    const char *name;    /* "train" */
    const char *usage;   /* "DATA -o RUN [options]" */
    const char *summary; /* one line */
    const vw_opt_group *groups;
    int n_groups;
    int min_positional, max_positional;
} vw_cmd_spec;

#define VW_ARGS_MAX_POSITIONAL 16

typedef struct vw_args {
    int n_positional;
    const char *positional[VW_ARGS_MAX_POSITIONAL];
} vw_args;

/* Parses argv into the struct at base. Returns 0 when parsed, 1 when --help was printed (exit 0;
 * the defaults read from `defaults`, a struct of base's type), 2 after printing an error and the
 * usage to stderr (exit 2). argv[0] is the command name. */
int vw_args_parse(vw_args *out, const vw_cmd_spec *spec, void *base, const void *defaults, int argc, char **argv);
void vw_args_print_help(const vw_cmd_spec *spec, const void *defaults, FILE *fp);

/* The value of --name in argv (either spelling), or NULL: for an option that changes what the
 * defaults are (train --resume), looked at before parsing. */
const char *vw_args_peek(int argc, char **argv, const char *name);

#endif
