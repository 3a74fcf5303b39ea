/* catalog_pantry.c: the full pantry's eleven vegetables beyond the paper's sixteen, generated.
 *
 * They fill the holes of the sixteen's colour range: dark (aubergine, black olive), white (onion,
 * cauliflower, mushroom), blue-purple (plum, grapes, red cabbage) and yellow (lemon, banana, corn).
 * Made like the sixteen (catalog_builtin.c): closed shells from vw_veg_surface, sizes in apple
 * units, extents chosen to sit apart from the others in ratio space where the real vegetable allows
 * (veggie catalog --assets builtin:full prints the table and the near pairs).
 */
#include <math.h>
#include <string.h>

#include "veggie/veg_shapes.h"

static const float ID3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};

static float gauss(float x, float w) {
    return expf(-(x / w) * (x / w));
}

/* A glossy highlight factor in [0, 1] toward a fixed light direction. */
static float gloss(const float d[3], float e0) {
    return vw_veg_smoothstep(e0, 1.0f, 0.45f * d[0] + 0.35f * d[1] + 0.82f * d[2]);
}

/* ---- aubergine: a long glossy teardrop, bent, nearly black-purple, green calyx ---- */
static void aubergine_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float z = 0.68f * d[2];
    float w = 0.3f * (1.0f - 0.5f * vw_veg_smoothstep(-0.35f, 0.6f, z));
    pos[0] = w * d[0] + 0.22f * z * z;
    pos[1] = w * d[1];
    pos[2] = z;
    const float purple[3] = {0.2f, 0.05f, 0.17f}, hi[3] = {0.62f, 0.45f, 0.62f};
    float n = 0.5f + 0.5f * vw_veg_noise3(3 * d[0], 3 * d[1], 3 * d[2], 40);
    float tmp[3] = {purple[0] * (0.85f + 0.3f * n), purple[1], purple[2] * (0.85f + 0.3f * n)};
    vw_veg_mix(rgb, tmp, hi, 0.7f * gloss(d, 0.8f));
}

static vw_status build_aubergine(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    vw_status s = vw_veg_surface(m, dt->rings, dt->segs, aubergine_fn, NULL, err);
    const float green[3] = {0.3f, 0.45f, 0.18f};
    const float radii[3] = {0.17f, 0.17f, 0.07f}, c[3] = {0.1f, 0, 0.64f};
    if (!s) s = vw_veg_add_ellipsoid(m, dt->part_rings, dt->part_segs, radii, ID3, c, green, 0.15f, err);
    const float a[3] = {0.1f, 0, 0.64f}, b[3] = {0.14f, 0, 0.84f};
    if (!s) s = vw_veg_add_stalk(m, dt->part_rings, dt->part_segs, a, b, 0.045f, 0.035f, green, err);
    return s;
}

/* ---- black olive: a small smooth ellipsoid, near black with a purple sheen ---- */
static void olive_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    pos[0] = 0.36f * d[0];
    pos[1] = 0.31f * d[1];
    pos[2] = 0.5f * d[2] - 0.03f * gauss(1.0f - u, 0.1f);
    const float black[3] = {0.08f, 0.06f, 0.07f}, sheen[3] = {0.42f, 0.33f, 0.42f}, pit[3] = {0.3f, 0.22f, 0.12f};
    float tmp[3];
    vw_veg_mix(tmp, black, sheen, 0.8f * gloss(d, 0.75f));
    vw_veg_mix(rgb, tmp, pit, gauss(1.0f - u, 0.05f));
}

static vw_status build_black_olive(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    return vw_veg_surface(m, dt->rings, dt->segs, olive_fn, NULL, err);
}

/* ---- onion: a white bulb with a pointed neck, a root disc below, papery stripes ---- */
static void onion_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float upper = fmaxf(d[2], 0.0f);
    float r = 0.5f * (1.0f - 0.8f * powf(upper, 3.0f));
    pos[0] = r * d[0];
    pos[1] = r * d[1];
    pos[2] = 0.34f * d[2] + 0.16f * powf(upper, 6.0f) + 0.04f * gauss(u, 0.12f); /* wider than tall */
    const float white[3] = {0.96f, 0.94f, 0.88f}, stripe[3] = {0.86f, 0.82f, 0.68f}, root[3] = {0.62f, 0.52f, 0.36f};
    float lines = powf(fabsf(cosf(2 * VW_PI * v * 9 + 0.6f * vw_veg_noise3(2 * d[0], 2 * d[1], 2 * d[2], 41))), 12.f);
    float tmp[3];
    vw_veg_mix(tmp, white, stripe, 0.7f * lines);
    vw_veg_mix(rgb, tmp, root, gauss(u, 0.09f));
}

static vw_status build_onion(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    return vw_veg_surface(m, dt->rings, dt->segs, onion_fn, NULL, err);
}

/* ---- cauliflower: a dome of creamy white curds above a ring of green leaves ---- */
static vw_status build_cauliflower(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    const float leaf[3] = {0.36f, 0.58f, 0.24f}, curd[3] = {0.95f, 0.93f, 0.83f};
    vw_status s = VW_OK;
    for (int i = 0; i < 5 && !s; i++) { /* leaves: flat ellipsoids tilted outward, under the dome */
        float az = 2 * VW_PI * (float)i / 5 + 0.3f, Rz[9], Ry[9], R[9];
        vw_veg_rot_z(Rz, az);
        vw_veg_rot_y(Ry, 1.0f);
        vw_veg_mat_mul(R, Rz, Ry);
        const float radii[3] = {0.16f, 0.3f, 0.03f};
        float c[3] = {0.3f * cosf(az), 0.3f * sinf(az), -0.22f};
        s = vw_veg_add_ellipsoid(m, dt->part_rings, dt->part_segs, radii, R, c, leaf, 0.1f, err);
    }
    for (int i = 0; i < 13 && !s; i++) { /* curds: a dome of bumpy balls, one on top */
        float el = i == 0 ? 1.57f : i < 7 ? 0.95f : 0.35f, az = 2 * VW_PI * (float)i / 6 + (i >= 7 ? 0.5f : 0.0f);
        float r = i == 0 ? 0.24f : i < 7 ? 0.22f : 0.2f;
        float c[3] = {0.34f * cosf(el) * cosf(az), 0.34f * cosf(el) * sinf(az), -0.12f + 0.3f * sinf(el)};
        const float radii[3] = {r, r, 0.85f * r};
        float col[3];
        for (int k = 0; k < 3; k++)
            col[k] = curd[k] * (0.93f + 0.025f * (float)(i % 3));
        s = vw_veg_add_ellipsoid(m, dt->part_rings + dt->part_rings / 4, dt->part_segs + dt->part_segs / 4, radii, ID3,
                                 c, col, 0.14f, err);
    }
    return s;
}

/* ---- mushroom: a wide beige-white cap with a brown top, on a short thick white stem ---- */
static void mushroom_cap_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float below = fmaxf(-d[2], 0.0f);
    pos[0] = 0.5f * d[0];
    pos[1] = 0.5f * d[1];
    pos[2] = 0.12f + 0.3f * fmaxf(d[2], 0.0f) - 0.1f * below * below;
    const float white[3] = {0.93f, 0.9f, 0.84f}, brown[3] = {0.7f, 0.58f, 0.45f}, gill[3] = {0.55f, 0.45f, 0.38f};
    float tmp[3];
    vw_veg_mix(tmp, white, brown, 0.6f * vw_veg_smoothstep(0.5f, 1.0f, d[2]));
    vw_veg_mix(rgb, tmp, gill, vw_veg_smoothstep(-0.3f, -0.7f, d[2]));
}

static vw_status build_mushroom(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    vw_status s = vw_veg_surface(m, dt->rings, dt->segs, mushroom_cap_fn, NULL, err);
    const float stem[3] = {0.9f, 0.87f, 0.8f};
    const float a[3] = {0, 0, -0.34f}, b[3] = {0, 0, 0.1f};
    if (!s) s = vw_veg_add_stalk(m, dt->part_rings, dt->part_segs, a, b, 0.17f, 0.14f, stem, err);
    return s;
}

/* ---- plum: a ball with a side crease, deep blue-purple with a dusty bloom ---- */
static void plum_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float phi = 2 * VW_PI * v;
    float crease = gauss(atan2f(sinf(phi), cosf(phi)), 0.25f) * sqrtf(fmaxf(0.0f, 1.0f - d[2] * d[2]));
    float r = 0.5f * (1.0f - 0.05f * crease);
    pos[0] = r * d[0];
    pos[1] = 0.92f * r * d[1];
    pos[2] = 0.5f * d[2] - 0.05f * gauss(1.0f - u, 0.1f);
    const float blue[3] = {0.24f, 0.12f, 0.38f}, bloom[3] = {0.5f, 0.45f, 0.62f}, dark[3] = {0.14f, 0.05f, 0.22f};
    float tmp[3];
    vw_veg_mix(tmp, blue, dark, 0.5f + 0.5f * vw_veg_noise3(4 * d[0], 4 * d[1], 4 * d[2], 42));
    vw_veg_mix(rgb, tmp, bloom, 0.4f * (0.5f + 0.5f * vw_veg_noise3(12 * d[0], 12 * d[1], 12 * d[2], 43)));
}

static vw_status build_plum(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    vw_status s = vw_veg_surface(m, dt->rings, dt->segs, plum_fn, NULL, err);
    const float brown[3] = {0.36f, 0.26f, 0.12f};
    const float a[3] = {0, 0, 0.4f}, b[3] = {-0.03f, 0, 0.58f};
    if (!s) s = vw_veg_add_stalk(m, dt->part_rings, dt->part_segs, a, b, 0.018f, 0.014f, brown, err);
    return s;
}

/* ---- grapes: a tapering bunch of purple berries on a green stalk ---- */
static vw_status build_grapes(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    const float purple[3] = {0.33f, 0.12f, 0.36f}, stalk[3] = {0.4f, 0.45f, 0.2f};
    const float a[3] = {0, 0, 0.0f}, b[3] = {0.03f, 0, 0.66f};
    vw_status s = vw_veg_add_stalk(m, dt->part_rings, dt->part_segs, a, b, 0.03f, 0.022f, stalk, err);
    /* Rows from the top (wide) down to one berry at the tip; the bunch is flattened along y. */
    static const int per_row[5] = {6, 6, 5, 3, 1};
    for (int row = 0; row < 5 && !s; row++)
        for (int k = 0; k < per_row[row] && !s; k++) {
            float ring = 0.26f * (1.0f - 0.22f * (float)row), az = 2 * VW_PI * (float)k / per_row[row] + 0.4f * row;
            if (per_row[row] == 1) ring = 0;
            float c[3] = {ring * cosf(az), 0.7f * ring * sinf(az), 0.42f - 0.19f * (float)row};
            const float radii[3] = {0.12f, 0.12f, 0.13f};
            float col[3];
            for (int j = 0; j < 3; j++)
                col[j] = purple[j] * (0.8f + 0.1f * (float)((row + k) % 4));
            s = vw_veg_add_ellipsoid(m, dt->part_rings, dt->part_segs, radii, ID3, c, col, 0.0f, err);
        }
    return s;
}

/* ---- red cabbage: the cabbage's ball of leaves, taller, purple-red with pale veins ---- */
static void red_cabbage_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float n = vw_veg_noise3(2.5f * d[0], 2.5f * d[1], 2.5f * d[2], 44);
    pos[0] = 0.5f * d[0] * (1.0f + 0.03f * n);
    pos[1] = 0.43f * d[1] * (1.0f + 0.03f * n);
    pos[2] = 0.56f * d[2] * (1.0f + 0.03f * n);
    const float leaf[3] = {0.45f, 0.16f, 0.4f}, vein[3] = {0.82f, 0.7f, 0.85f}, dark[3] = {0.3f, 0.08f, 0.3f};
    float phi = 2 * VW_PI * v + 1.5f * vw_veg_noise3(1.5f * d[0], 1.5f * d[1], 1.5f * d[2], 45);
    float veins = powf(fabsf(cosf(6 * phi)), 40.0f);
    float tmp[3];
    vw_veg_mix(tmp, leaf, dark, 0.5f + 0.5f * n);
    vw_veg_mix(rgb, tmp, vein, 0.8f * veins);
}

static vw_status build_red_cabbage(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    return vw_veg_surface(m, dt->rings, dt->segs, red_cabbage_fn, NULL, err);
}

/* ---- lemon: an ellipsoid with a nipple at each end, bright yellow, dimpled ---- */
static void lemon_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float d[3];
    vw_veg_sphere_dir(d, u, v);
    float pits = vw_veg_noise3(14 * d[0], 14 * d[1], 14 * d[2], 46);
    float r = 1.0f + 0.01f * pits;
    pos[0] = 0.34f * d[0] * r;
    pos[1] = 0.34f * d[1] * r;
    pos[2] = (0.44f * d[2] + 0.1f * powf(fabsf(d[2]), 12.0f) * (d[2] > 0 ? 1.0f : -1.0f)) * r;
    const float yellow[3] = {0.98f, 0.86f, 0.12f}, dark[3] = {0.88f, 0.72f, 0.05f}, tip[3] = {0.7f, 0.72f, 0.2f};
    float tmp[3];
    vw_veg_mix(tmp, yellow, dark, 0.5f + 0.5f * pits);
    vw_veg_mix(rgb, tmp, tip, gauss(1.0f - u, 0.05f));
}

static vw_status build_lemon(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    return vw_veg_surface(m, dt->rings, dt->segs, lemon_fn, NULL, err);
}

/* ---- banana: a long curved five-sided finger, yellow with brown tips ---- */
static void banana_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float phi = 2 * VW_PI * v;
    float r = 0.12f * powf(fmaxf(sinf(VW_PI * u), 0.0f), 0.6f) * (1.0f + 0.06f * cosf(5 * phi));
    float t = (u - 0.5f) * 1.9f; /* the arc's angle */
    float R = 0.8f;              /* the arc's radius */
    float cx = R * (1.0f - cosf(t)), cz = R * sinf(t);
    pos[0] = cx + r * cosf(phi) * cosf(t);
    pos[1] = 0.85f * r * sinf(phi);
    pos[2] = cz - r * cosf(phi) * sinf(t);
    const float yellow[3] = {0.96f, 0.82f, 0.2f}, green[3] = {0.62f, 0.68f, 0.2f}, brown[3] = {0.35f, 0.25f, 0.1f};
    float tmp[3];
    vw_veg_mix(tmp, yellow, green, 0.5f * vw_veg_smoothstep(0.75f, 0.95f, u));
    vw_veg_mix(rgb, tmp, brown, fmaxf(gauss(u, 0.05f), gauss(1.0f - u, 0.04f)));
}

static vw_status build_banana(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    return vw_veg_surface(m, dt->rings, dt->segs, banana_fn, NULL, err);
}

/* ---- corn: a cob of kernel rows, yellow, wrapped at the base by two green husk leaves ---- */
static void corn_fn(float pos[3], float rgb[3], float u, float v, const void *ctx) {
    (void)ctx;
    float phi = 2 * VW_PI * v;
    float z = -0.55f + 1.1f * u;
    float r = 0.17f * powf(fmaxf(sinf(VW_PI * u), 0.0f), 0.35f) * (1.0f - 0.25f * vw_veg_smoothstep(-0.1f, 0.55f, z));
    float kernels = fabsf(sinf(8 * phi)) * fabsf(sinf(40 * u));
    r *= 1.0f + 0.08f * kernels;
    pos[0] = r * cosf(phi);
    pos[1] = r * sinf(phi);
    pos[2] = z;
    const float yellow[3] = {0.98f, 0.8f, 0.18f}, gap[3] = {0.78f, 0.56f, 0.08f};
    vw_veg_mix(rgb, gap, yellow, kernels);
}

static vw_status build_corn(vw_mesh *m, const vw_veg_detail *dt, vw_error *err) {
    vw_status s = vw_veg_surface(m, dt->rings, dt->segs, corn_fn, NULL, err);
    const float husk[3] = {0.45f, 0.62f, 0.25f};
    for (int i = 0; i < 2 && !s; i++) {
        float side = i ? 1.0f : -1.0f, R[9];
        vw_veg_rot_y(R, 0.22f * side);
        const float radii[3] = {0.05f, 0.14f, 0.42f}, c[3] = {0.15f * side, 0, -0.25f};
        s = vw_veg_add_ellipsoid(m, dt->part_rings, dt->part_segs, radii, R, c, husk, 0.05f, err);
    }
    return s;
}

const vw_veg_recipe vw_veg_pantry_extra[] = {
    {"aubergine", build_aubergine}, {"black_olive", build_black_olive},
    {"onion", build_onion},         {"cauliflower", build_cauliflower},
    {"mushroom", build_mushroom},   {"plum", build_plum},
    {"grapes", build_grapes},       {"red_cabbage", build_red_cabbage},
    {"lemon", build_lemon},         {"banana", build_banana},
    {"corn", build_corn},
};
const int vw_veg_pantry_extra_n = (int)(sizeof vw_veg_pantry_extra / sizeof vw_veg_pantry_extra[0]);
