/* options.h: an options table describes one options struct field by field: its command-line name,
 * its type, where it lives (offsetof), its range and its help. The CLI parses arguments into the
 * struct through it and prints --help with the defaults read from a struct its vw_x_defaults()
 * filled; a run folder's config.json is the same table written out (and read back on resume).
 *
 * A numeric option out of [min, max] (when min < max) is refused, naming the option and the range.
 */
#ifndef VW_PIPELINE_OPTIONS_H
#define VW_PIPELINE_OPTIONS_H

#include <cJSON.h>
#include <stddef.h>
#include <stdio.h>

#include "core/status.h"

typedef enum vw_opt_type {
    VW_OPT_FLAG,     /* int, set to 1 */
    VW_OPT_FLAG_OFF, /* int, set to 0 ("--no-veggie" for use_veggie); written out as the flag's value */
    VW_OPT_INT,      /* int */
    VW_OPT_LONG,     /* long */
    VW_OPT_U64,      /* uint64_t */
    VW_OPT_FLOAT,    /* float */
    VW_OPT_STRING,   /* const char * (not owned) */
    VW_OPT_FLOAT3,   /* float[3]: "r,g,b", or one number for all three */
    VW_OPT_CHOICE    /* int (or an enum of int size): the index of the value in `choices` ("a|b|c") */
} vw_opt_type;

enum {
    VW_OPT_HIDE_DEFAULT = 1, /* --help prints no default: the help says what the default means */
    VW_OPT_NOT_RESUMED = 2   /* written to config.json but not taken back from it (-o, --resume, --stop-after) */
};

typedef struct vw_opt {
    const char *name; /* without the dashes */
    char short_name;  /* 0 for none */
    vw_opt_type type;
    size_t offset; /* of the field in the options struct */
    const char *metavar;
    const char *help;
    double min, max;     /* numeric range; ignored when min >= max */
    const char *choices; /* VW_OPT_CHOICE */
    int flags;
} vw_opt;

/* Sets the field from its command-line text. Returns VW_ERR_ARG with a message naming the option
 * ("--iterations must be between 1 and 1e+08, got -5") when the text does not parse or is out of
 * range. A string option keeps the pointer `value`. */
vw_status vw_opt_set(const vw_opt *o, void *base, const char *value, vw_error *err);

/* The field's value as the command line would write it ("30000", "0.2", "1,1,1", "repeated"); ""
 * for a NULL string. */
void vw_opt_format(char *out, size_t size, const vw_opt *o, const void *base);

/* The value's index in "a|b|c", or -1. */
int vw_opt_choice_index(const char *choices, const char *value);

/* {"name": value, ...} of every option; NULL when out of memory. */
cJSON *vw_opts_to_json(const vw_opt *t, int n, const void *base);

/* Sets the fields named in `obj` but those marked VW_OPT_NOT_RESUMED (the rest keep their values);
 * strings point into obj, which must
 * outlive base's use. A value of the wrong type is VW_ERR_FORMAT naming `where` and the option. */
vw_status vw_opts_from_json(const vw_opt *t, int n, void *base, const cJSON *obj, const char *where, vw_error *err);

#endif
