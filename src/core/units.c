/* units.c: byte sizes read and written (see units.h). */
#include "core/units.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

vw_status vw_parse_size(double *bytes, const char *s, vw_error *err) {
    char *end;
    double v = strtod(s, &end);
    if (end == s || !isfinite(v))
        return vw_error_set(err, VW_ERR_ARG, NULL, "'%s' is not a size (e.g. 2G, 512M, 100000000)", s);
    if (v <= 0) return vw_error_set(err, VW_ERR_ARG, NULL, "'%s': a size must be above 0", s);
    double unit = 1;
    switch (toupper((unsigned char)*end)) {
    case 'K':
        unit = 1024.0;
        end++;
        break;
    case 'M':
        unit = 1024.0 * 1024;
        end++;
        break;
    case 'G':
        unit = 1024.0 * 1024 * 1024;
        end++;
        break;
    case 'T':
        unit = 1024.0 * 1024 * 1024 * 1024;
        end++;
        break;
    default:
        break;
    }
    if (unit > 1 && (*end == 'i' || *end == 'I')) end++;
    if (unit > 1 && (*end == 'b' || *end == 'B')) end++;
    if (*end)
        return vw_error_set(err, VW_ERR_ARG, NULL, "'%s': '%s' is no unit (K, M, G or T, e.g. 2G, 512M, 100000000)", s,
                            end);
    *bytes = v * unit;
    return VW_OK;
}

void vw_format_bytes(char *out, size_t size, double bytes) {
    if (bytes >= 1024.0 * 1024 * 1024)
        snprintf(out, size, "%.2f GiB", bytes / (1024.0 * 1024 * 1024));
    else if (bytes >= 1024.0 * 1024)
        snprintf(out, size, "%.0f MiB", bytes / (1024.0 * 1024));
    else
        snprintf(out, size, "%.0f KiB", bytes / 1024.0);
}
