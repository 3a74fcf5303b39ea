/* options.c: options tables (options.h): parsing one value, formatting it, config.json. */
#include "pipeline/options.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FIELD(type, o, base) ((type *)((char *)(base) + (o)->offset))
#define CFIELD(type, o, base) ((const type *)((const char *)(base) + (o)->offset))

static int parse_number(double *v, const char *s) {
    char *end;
    errno = 0;
    *v = strtod(s, &end);
    return errno == 0 && end != s && *end == 0 && isfinite(*v);
}

static int in_range(const vw_opt *o, double v) {
    return o->min >= o->max || (v >= o->min && v <= o->max);
}

int vw_opt_choice_index(const char *choices, const char *value) {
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

static void choice_name(char *out, size_t size, const char *choices, int idx) {
    int k = 0;
    out[0] = 0;
    for (const char *s = choices; *s; k++) {
        const char *bar = strchr(s, '|');
        size_t len = bar ? (size_t)(bar - s) : strlen(s);
        if (k == idx) snprintf(out, size, "%.*s", (int)len, s);
        if (!bar) break;
        s = bar + 1;
    }
}

static vw_status range_error(const vw_opt *o, const char *value, vw_error *err) {
    return vw_error_set(err, VW_ERR_ARG, NULL, "--%s must be between %g and %g, got %s", o->name, o->min, o->max,
                        value);
}

static vw_status set_float3(const vw_opt *o, void *base, const char *value, vw_error *err) {
    float *d = FIELD(float, o, base), f[3];
    char buf[128];
    snprintf(buf, sizeof buf, "%s", value);
    char *save = NULL, *tok = strtok_r(buf, ",", &save);
    int k = 0;
    double v;
    for (; tok && k < 3; k++, tok = strtok_r(NULL, ",", &save)) {
        if (!parse_number(&v, tok) || !in_range(o, v))
            return vw_error_set(err, VW_ERR_ARG, NULL, "--%s expects one or three numbers in range, got '%s'", o->name,
                                value);
        f[k] = (float)v;
    }
    if (tok || (k != 1 && k != 3))
        return vw_error_set(err, VW_ERR_ARG, NULL, "--%s expects one or three numbers, got '%s'", o->name, value);
    if (k == 1) f[1] = f[2] = f[0];
    memcpy(d, f, sizeof f);
    return VW_OK;
}

static vw_status set_integer(const vw_opt *o, void *base, const char *value, vw_error *err) {
    double v;
    if (!parse_number(&v, value) || v != floor(v))
        return vw_error_set(err, VW_ERR_ARG, NULL, "--%s expects an integer, got '%s'", o->name, value);
    if (!in_range(o, v)) return range_error(o, value, err);
    if (o->type == VW_OPT_INT)
        *FIELD(int, o, base) = (int)v;
    else if (o->type == VW_OPT_LONG)
        *FIELD(long, o, base) = (long)v;
    else if (v < 0)
        return vw_error_set(err, VW_ERR_ARG, NULL, "--%s expects a non-negative integer, got '%s'", o->name, value);
    else
        *FIELD(uint64_t, o, base) = (uint64_t)v;
    return VW_OK;
}

vw_status vw_opt_set(const vw_opt *o, void *base, const char *value, vw_error *err) {
    double v;
    switch (o->type) {
    case VW_OPT_FLAG:
    case VW_OPT_FLAG_OFF:
        *FIELD(int, o, base) = o->type == VW_OPT_FLAG;
        return VW_OK;
    case VW_OPT_STRING:
        *FIELD(const char *, o, base) = value;
        return VW_OK;
    case VW_OPT_INT:
    case VW_OPT_LONG:
    case VW_OPT_U64:
        return set_integer(o, base, value, err);
    case VW_OPT_FLOAT:
        if (!parse_number(&v, value))
            return vw_error_set(err, VW_ERR_ARG, NULL, "--%s expects a number, got '%s'", o->name, value);
        if (!in_range(o, v)) return range_error(o, value, err);
        *FIELD(float, o, base) = (float)v;
        return VW_OK;
    case VW_OPT_FLOAT3:
        return set_float3(o, base, value, err);
    case VW_OPT_CHOICE: {
        int i = vw_opt_choice_index(o->choices, value);
        if (i < 0)
            return vw_error_set(err, VW_ERR_ARG, NULL, "--%s must be one of %s, got '%s'", o->name, o->choices, value);
        *FIELD(int, o, base) = i;
        return VW_OK;
    }
    }
    return vw_error_set(err, VW_ERR_ARG, NULL, "--%s: unknown option type", o->name);
}

void vw_opt_format(char *out, size_t size, const vw_opt *o, const void *base) {
    switch (o->type) {
    case VW_OPT_FLAG:
    case VW_OPT_FLAG_OFF:
    case VW_OPT_INT:
        snprintf(out, size, "%d", *CFIELD(int, o, base));
        return;
    case VW_OPT_LONG:
        snprintf(out, size, "%ld", *CFIELD(long, o, base));
        return;
    case VW_OPT_U64:
        snprintf(out, size, "%llu", (unsigned long long)*CFIELD(uint64_t, o, base));
        return;
    case VW_OPT_FLOAT:
        snprintf(out, size, "%g", (double)*CFIELD(float, o, base));
        return;
    case VW_OPT_STRING: {
        const char *s = *CFIELD(const char *, o, base);
        snprintf(out, size, "%s", s ? s : "");
        return;
    }
    case VW_OPT_FLOAT3: {
        const float *f = CFIELD(float, o, base);
        if (f[0] == f[1] && f[1] == f[2])
            snprintf(out, size, "%g", (double)f[0]);
        else
            snprintf(out, size, "%g,%g,%g", (double)f[0], (double)f[1], (double)f[2]);
        return;
    }
    case VW_OPT_CHOICE:
        choice_name(out, size, o->choices, *CFIELD(int, o, base));
        return;
    }
    if (size) out[0] = 0;
}

static cJSON *value_json(const vw_opt *p, const void *base) {
    char buf[64];
    switch (p->type) {
    case VW_OPT_FLAG:
    case VW_OPT_INT:
        return cJSON_CreateNumber(*CFIELD(int, p, base));
    case VW_OPT_FLAG_OFF: /* written as the command-line flag: 1 when it was given */
        return cJSON_CreateNumber(!*CFIELD(int, p, base));
    case VW_OPT_LONG:
        return cJSON_CreateNumber((double)*CFIELD(long, p, base));
    case VW_OPT_U64:
        return cJSON_CreateNumber((double)*CFIELD(uint64_t, p, base));
    case VW_OPT_FLOAT:
        return cJSON_CreateNumber(*CFIELD(float, p, base));
    case VW_OPT_STRING: {
        const char *s = *CFIELD(const char *, p, base);
        return s ? cJSON_CreateString(s) : cJSON_CreateNull();
    }
    case VW_OPT_FLOAT3: {
        const float *f = CFIELD(float, p, base);
        cJSON *a = cJSON_CreateArray();
        for (int k = 0; a && k < 3; k++)
            cJSON_AddItemToArray(a, cJSON_CreateNumber(f[k]));
        return a;
    }
    case VW_OPT_CHOICE:
        choice_name(buf, sizeof buf, p->choices, *CFIELD(int, p, base));
        return cJSON_CreateString(buf);
    }
    return NULL;
}

cJSON *vw_opts_to_json(const vw_opt *t, int n, const void *base) {
    cJSON *o = cJSON_CreateObject();
    for (int i = 0; o && i < n; i++) {
        cJSON *v = value_json(&t[i], base);
        if (!v || !cJSON_AddItemToObject(o, t[i].name, v)) {
            cJSON_Delete(v);
            cJSON_Delete(o);
            return NULL;
        }
    }
    return o;
}

static int value_from_json(const vw_opt *p, void *base, const cJSON *v) {
    switch (p->type) {
    case VW_OPT_FLAG:
    case VW_OPT_INT:
        if (cJSON_IsNumber(v)) *FIELD(int, p, base) = v->valueint;
        return cJSON_IsNumber(v);
    case VW_OPT_FLAG_OFF:
        if (cJSON_IsNumber(v)) *FIELD(int, p, base) = !v->valueint;
        return cJSON_IsNumber(v);
    case VW_OPT_LONG:
        if (cJSON_IsNumber(v)) *FIELD(long, p, base) = (long)v->valuedouble;
        return cJSON_IsNumber(v);
    case VW_OPT_U64:
        if (cJSON_IsNumber(v) && v->valuedouble >= 0) *FIELD(uint64_t, p, base) = (uint64_t)v->valuedouble;
        return cJSON_IsNumber(v) && v->valuedouble >= 0;
    case VW_OPT_FLOAT:
        if (cJSON_IsNumber(v)) *FIELD(float, p, base) = (float)v->valuedouble;
        return cJSON_IsNumber(v);
    case VW_OPT_STRING:
        if (cJSON_IsString(v)) *FIELD(const char *, p, base) = v->valuestring;
        return cJSON_IsString(v);
    case VW_OPT_FLOAT3: {
        if (!cJSON_IsArray(v) || cJSON_GetArraySize(v) != 3) return 0;
        float f[3];
        for (int k = 0; k < 3; k++) {
            const cJSON *e = cJSON_GetArrayItem(v, k);
            if (!cJSON_IsNumber(e)) return 0;
            f[k] = (float)e->valuedouble;
        }
        memcpy(FIELD(float, p, base), f, sizeof f);
        return 1;
    }
    case VW_OPT_CHOICE: {
        int k = cJSON_IsString(v) ? vw_opt_choice_index(p->choices, v->valuestring) : -1;
        if (k >= 0) *FIELD(int, p, base) = k;
        return k >= 0;
    }
    }
    return 0;
}

vw_status vw_opts_from_json(const vw_opt *t, int n, void *base, const cJSON *obj, const char *where, vw_error *err) {
    for (int i = 0; i < n; i++) {
        if (t[i].flags & VW_OPT_NOT_RESUMED) continue;
        const cJSON *v = cJSON_GetObjectItemCaseSensitive(obj, t[i].name);
        if (!v || cJSON_IsNull(v)) continue;
        if (!value_from_json(&t[i], base, v))
            return vw_error_set(err, VW_ERR_FORMAT, where, "option \"%s\" has a bad value", t[i].name);
    }
    return VW_OK;
}
