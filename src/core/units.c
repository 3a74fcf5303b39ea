/* units.c: byte sizes read and written (see units.h). */
#include "core/units.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int vw_parse_size(double *bytes, const char *s) {
    char *end;
    double v = strtod(s, &end);
    if (end == s || !isfinite(v) || v <= 0) return -1;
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
    if (*end) return -1;
    *bytes = v * unit;
    return 0;
}

void vw_format_bytes(char *out, size_t size, double bytes) {
    if (bytes >= 1024.0 * 1024 * 1024)
        snprintf(out, size, "%.2f GiB", bytes / (1024.0 * 1024 * 1024));
    else if (bytes >= 1024.0 * 1024)
        snprintf(out, size, "%.0f MiB", bytes / (1024.0 * 1024));
    else
        snprintf(out, size, "%.0f KiB", bytes / 1024.0);
}
