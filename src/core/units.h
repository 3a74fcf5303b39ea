/* units.h: byte sizes as people write them ("2G", "512M") and as we print them ("1.23 GiB"). */
#ifndef VW_CORE_UNITS_H
#define VW_CORE_UNITS_H

#include <stddef.h>

#include "core/status.h"

/* Parses "2G", "512M", "64k", "1.5G" or a plain byte count (binary units: K = 1024) into *bytes.
 * Fails with VW_ERR_ARG (*bytes untouched) when s is not a positive size; err names s and why. */
vw_status vw_parse_size(double *bytes, const char *s, vw_error *err);

/* Formats bytes as "1.23 GiB", "456 MiB" or "12 KiB". */
void vw_format_bytes(char *out, size_t size, double bytes);

#endif
