/* outliers.h: statistical outlier removal (outliers.c), PCL's SOR filter: a point is a floater
 * when its mean distance to its VW_OUTLIER_NEIGHBOURS nearest neighbours exceeds the mean of that
 * over all points by more than n_std standard deviations.
 */
#ifndef VW_WORLD_OUTLIERS_H
#define VW_WORLD_OUTLIERS_H

#include <stdint.h>

#include "core/alloc.h"
#include "core/status.h"

/* 2 standard deviations is PCL's usual setting. */
#define VW_OUTLIER_STD_DEFAULT 2.0f
#define VW_OUTLIER_NEIGHBOURS 8

/* Over pts [m][3]: out[i] = 1 marks a floater; median_knn (NULL: not wanted) gets the median over
 * the points of their mean distance to their VW_OUTLIER_NEIGHBOURS nearest (0 for m <= that).
 * alloc: where its work buffers come from (NULL: malloc); all are handed back before it returns.
 * Fails only without memory (VW_ERR_NOMEM; out then marks nothing). */
vw_status vw_outliers(uint8_t *out, float *median_knn, const float *pts, int m, float n_std, const vw_allocator *alloc,
                      vw_error *err);

#endif
