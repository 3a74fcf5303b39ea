/* sharpness.h: picking the sharp frames of a video, as nerfstudio's ns-process-data does.
 *
 * A phone video has motion blur in some frames and not others. We take a few candidate frames
 * for every one we keep and, in each run of neighbours, keep the one whose grey image has the
 * largest variance of the Laplacian (blur removes the high frequencies the Laplacian responds
 * to; Pech-Pacheco et al. 2000 is the usual reference for the measure).
 */
#ifndef VW_CAPTURE_SHARPNESS_H
#define VW_CAPTURE_SHARPNESS_H

#include <stdint.h>

/* Variance of the 4-neighbour Laplacian of the luma of rgb [h][w][3] (values in [0, 1], as
 * vw_image holds them), over the interior pixels; 0 for images under 3 x 3. */
double vw_laplacian_variance(const float *rgb, int w, int h);

/* keep [n]: 1 for the sharpest frame of each run of `group` consecutive frames (the last run may
 * be shorter), 0 for the others; ties go to the earlier frame. Returns the number kept. */
int vw_select_sharpest(uint8_t *keep, const double *sharpness, int n, int group);

#endif
