#include "capture/sharpness.h"

#include <stddef.h>

double vw_laplacian_variance(const float *rgb, int w, int h) {
    if (w < 3 || h < 3) return 0;
    double sum = 0, sum2 = 0;
    long n = 0;
    for (int y = 1; y + 1 < h; y++)
        for (int x = 1; x + 1 < w; x++) {
            const float *c = rgb + ((size_t)y * w + x) * 3;
            const float *px[4] = {c - 3, c + 3, c - (size_t)w * 3, c + (size_t)w * 3};
            /* Rec. 601 luma weights */
            double l = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2], lap = -4 * l;
            for (int k = 0; k < 4; k++)
                lap += 0.299 * px[k][0] + 0.587 * px[k][1] + 0.114 * px[k][2];
            sum += lap;
            sum2 += lap * lap;
            n++;
        }
    double mean = sum / (double)n;
    return sum2 / (double)n - mean * mean;
}

int vw_select_sharpest(uint8_t *keep, const double *sharpness, int n, int group) {
    if (group < 1) group = 1;
    int kept = 0;
    for (int start = 0; start < n; start += group) {
        int best = start;
        for (int i = start; i < n && i < start + group; i++) {
            keep[i] = 0;
            if (sharpness[i] > sharpness[best]) best = i;
        }
        keep[best] = 1;
        kept++;
    }
    return kept;
}
