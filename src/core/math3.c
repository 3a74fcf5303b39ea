/* math3.c: the 3x3 symmetric eigen solver (math3.h); the rest of math3.h is inline. */
#include "core/math3.h"

void vw_sym3_eigen(double vals[3], double vecs[9], const double c0[9]) {
    double c[9], e[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    for (int k = 0; k < 9; k++)
        c[k] = c0[k];
    for (int sweep = 0; sweep < 16; sweep++)
        for (int p = 0; p < 2; p++)
            for (int q = p + 1; q < 3; q++) {
                if (fabs(c[3 * p + q]) < 1e-300) continue;
                double th = 0.5 * atan2(2 * c[3 * p + q], c[3 * q + q] - c[3 * p + p]), cs = cos(th), sn = sin(th);
                for (int k = 0; k < 3; k++) { /* c = J^T c J, e = e J */
                    double a = c[3 * k + p], b = c[3 * k + q];
                    c[3 * k + p] = cs * a - sn * b, c[3 * k + q] = sn * a + cs * b;
                }
                for (int k = 0; k < 3; k++) {
                    double a = c[3 * p + k], b = c[3 * q + k];
                    c[3 * p + k] = cs * a - sn * b, c[3 * q + k] = sn * a + cs * b;
                }
                for (int k = 0; k < 3; k++) {
                    double a = e[3 * k + p], b = e[3 * k + q];
                    e[3 * k + p] = cs * a - sn * b, e[3 * k + q] = sn * a + cs * b;
                }
            }
    int lo = c[0] <= c[4] && c[0] <= c[8] ? 0 : c[4] <= c[8] ? 1 : 2;
    int a = lo == 0 ? 1 : 0, b = lo == 2 ? 1 : 2; /* the other two, in order */
    int mid = c[4 * a] <= c[4 * b] ? a : b, hi = mid == a ? b : a;
    const int order[3] = {lo, mid, hi};
    for (int j = 0; j < 3; j++) {
        vals[j] = c[4 * order[j]];
        for (int k = 0; k < 3; k++)
            vecs[3 * k + j] = e[3 * k + order[j]];
    }
}
