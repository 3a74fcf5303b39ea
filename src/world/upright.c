/* upright.c: the up axis and the cameras' coverage (upright.h). */
#include "world/upright.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "core/math3.h"
#include "core/sort.h"

const char *const vw_up_source_name[VW_UP_SOURCE_COUNT] = {"default", "cameras", "support plane", "given"};

#define DEG (180.0 / M_PI)

float vw_cameras_up_angle(const vw_camera *cams, int n, const float n3[3]) {
    if (n <= 0) return 90.0f;
    double *ang = malloc((size_t)n * sizeof *ang);
    if (!ang) return 90.0f;
    for (int i = 0; i < n; i++) {
        double d = -(cams[i].R[3] * n3[0] + cams[i].R[4] * n3[1] + cams[i].R[5] * n3[2]); /* camera -y . n */
        ang[i] = acos(fmax(-1.0, fmin(1.0, d))) * DEG;
    }
    qsort(ang, (size_t)n, sizeof *ang, vw_cmp_double);
    float med = (float)(n % 2 ? ang[n / 2] : 0.5 * (ang[n / 2 - 1] + ang[n / 2]));
    free(ang);
    return med;
}

static int cameras_mean_up(float up[3], const vw_camera *cams, int n) {
    double s[3] = {0, 0, 0};
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            s[a] -= cams[i].R[3 + a];
    double len = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    if (!(len > 1e-9)) return -1;
    for (int a = 0; a < 3; a++)
        up[a] = (float)(s[a] / len);
    return 0;
}

/* The direction every camera's x axis (its horizon) is most nearly perpendicular to: the smallest
 * eigenvector of sum x x^T, turned toward the cameras' mean up m (Jacobi rotations on the 3 x 3).
 * A camera's pitch does not move its x axis, so over cameras that look from several azimuths this
 * is the vertical even where their mean up leans; returns -1 when it is not determined (the x axes
 * do not span a plane: cameras all facing one way, or portrait photos stored on their side). The
 * eigenvalues come from vw_sym3_eigen (core/math3.h). */
static int horizon_up(float up[3], const vw_camera *cams, int n, const float m[3]) {
    double A[9] = {0}, vals[3], V[9];
    for (int i = 0; i < n; i++)
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++)
                A[3 * a + b] += cams[i].R[a] * cams[i].R[b] / n;
    vw_sym3_eigen(vals, V, A);
    /* the x axes must span a plane (the middle eigenvalue not noise: cameras facing one way give
     * two near zero, whose ratio says nothing) with one direction clearly off it */
    double trace = vals[0] + vals[1] + vals[2];
    if (!(vals[1] > VW_HORIZON_SPREAD * trace) || !(vals[0] < VW_HORIZON_CONDITION * vals[1])) return -1;
    double d = V[0] * m[0] + V[3] * m[1] + V[6] * m[2];
    for (int a = 0; a < 3; a++)
        up[a] = (float)(d < 0 ? -V[3 * a] : V[3 * a]);
    return 0;
}

/* The support test (upright.h): the cameras see the plane as a floor, and when their horizons
 * say where the vertical is, its normal is within VW_SUPPORT_MAX_TILT_DEG of it. */
static int is_support(const float plane[4], const vw_camera *cams, int n) {
    if (vw_cameras_up_angle(cams, n, plane) > VW_SUPPORT_MAX_ANGLE_DEG) return 0;
    float m[3], h[3];
    if (cameras_mean_up(m, cams, n) != 0 || horizon_up(h, cams, n, m) != 0) return 1;
    double len = sqrt((double)plane[0] * plane[0] + (double)plane[1] * plane[1] + (double)plane[2] * plane[2]);
    double c = (plane[0] * h[0] + plane[1] * h[1] + plane[2] * h[2]) / len;
    return c >= cos(VW_SUPPORT_MAX_TILT_DEG / DEG);
}

vw_up_source vw_choose_up(float up[3], const float given[3], int has_plane, const float plane[4], const vw_camera *cams,
                          int n) {
    double g2 = given ? (double)given[0] * given[0] + (double)given[1] * given[1] + (double)given[2] * given[2] : 0;
    if (g2 > 0) {
        for (int a = 0; a < 3; a++)
            up[a] = (float)(given[a] / sqrt(g2));
        return VW_UP_GIVEN;
    }
    if (has_plane && n > 0 && is_support(plane, cams, n)) {
        double len = sqrt((double)plane[0] * plane[0] + (double)plane[1] * plane[1] + (double)plane[2] * plane[2]);
        for (int a = 0; a < 3; a++)
            up[a] = (float)(plane[a] / len);
        return VW_UP_SUPPORT;
    }
    if (n > 0 && cameras_mean_up(up, cams, n) == 0) return VW_UP_CAMERAS;
    up[0] = up[1] = 0, up[2] = 1;
    return VW_UP_DEFAULT;
}

void vw_up_basis(float e1[3], float e2[3], const float up[3]) {
    float ref[3] = {1, 0, 0};
    if (fabsf(up[0]) > 0.9f) ref[0] = 0, ref[1] = 1;
    float d = ref[0] * up[0] + ref[1] * up[1] + ref[2] * up[2];
    for (int a = 0; a < 3; a++)
        e1[a] = ref[a] - d * up[a];
    float n = sqrtf(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
    if (n > 0) e1[0] /= n, e1[1] /= n, e1[2] /= n;
    e2[0] = up[1] * e1[2] - up[2] * e1[1], e2[1] = up[2] * e1[0] - up[0] * e1[2], e2[2] = up[0] * e1[1] - up[1] * e1[0];
}

/* The covered arc of sorted azimuths az [n] (degrees in [0, 360)): the complement of the widest gap. */
static void covered_arc(vw_view_coverage *c, const double *az, int n) {
    double gap = 360.0 - (az[n - 1] - az[0]);
    int after = 0; /* the arc starts at the camera after the widest gap */
    for (int i = 1; i < n; i++)
        if (az[i] - az[i - 1] > gap) gap = az[i] - az[i - 1], after = i;
    c->largest_gap_deg = (float)gap;
    c->az_start_deg = (float)az[after];
    c->az_arc_deg = (float)(360.0 - gap);
}

vw_status vw_view_coverage_of(vw_view_coverage *c, const vw_camera *cams, int n, const float up[3],
                              const float centre[3], vw_error *err) {
    memset(c, 0, sizeof *c);
    float e1[3], e2[3];
    vw_up_basis(e1, e2, up);
    double *az = malloc((size_t)(n > 0 ? n : 1) * sizeof *az), *el = malloc((size_t)(n > 0 ? n : 1) * sizeof *el);
    if (!az || !el) {
        free(az), free(el);
        return vw_error_set(err, VW_ERR_NOMEM, NULL, "no memory for %d cameras' coverage", n);
    }
    int m = 0;
    for (int i = 0; i < n; i++) {
        double p[3], h = 0, x = 0, y = 0;
        vw_camera_center(p, &cams[i]);
        for (int a = 0; a < 3; a++)
            p[a] -= centre[a], h += p[a] * up[a], x += p[a] * e1[a], y += p[a] * e2[a];
        double r = sqrt(x * x + y * y);
        if (!(r > 1e-9)) continue; /* on the axis: no azimuth */
        double a = atan2(y, x) * DEG;
        az[m] = a < 0 ? a + 360.0 : a, el[m++] = atan2(h, r) * DEG;
    }
    vw_status s = VW_OK;
    if (m < 2) {
        s = vw_error_set(err, VW_ERR_VALUE, NULL, "coverage: %d camera(s) off the up axis, need 2", m);
    } else {
        qsort(az, (size_t)m, sizeof *az, vw_cmp_double);
        qsort(el, (size_t)m, sizeof *el, vw_cmp_double);
        covered_arc(c, az, m);
        c->n = m;
        c->elevation_lo_deg = (float)el[0], c->elevation_hi_deg = (float)el[m - 1];
        c->elevation_median_deg = (float)(m % 2 ? el[m / 2] : 0.5 * (el[m / 2 - 1] + el[m / 2]));
    }
    free(az), free(el);
    return s;
}
