#include "demo/backdrop.h"

#include <math.h>

/* The coarse tint changes every this many cells along a ring and across rings. */
enum { TINT_CELL = 6, BOX_CELLS = 4 };

static uint32_t hash_u32(uint32_t x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

static float hash_unit(uint32_t x) {
    return (float)((hash_u32(x) >> 8) & 65535u) / 65535.0f;
}

/* A colour per cell: a random tint per TINT_CELL x TINT_CELL block times a brightness that is
 * either dark or light (sharp, high-contrast corners are what SIFT finds), kept in [24, 232] so
 * the renderer's lighting neither clips nor crushes it. */
static void cell_color(uint8_t rgb[3], int ring, int seg, unsigned seed) {
    uint32_t cell = hash_u32(seed ^ hash_u32((uint32_t)(ring / TINT_CELL) * 7919u + (uint32_t)(seg / TINT_CELL)));
    uint32_t fine = hash_u32(seed * 31u + hash_u32((uint32_t)ring * 104729u + (uint32_t)seg));
    float jitter = (float)((fine >> 1) & 255u) / 255.0f;
    float bright = (fine & 1u) ? 0.8f + 0.2f * jitter : 0.1f + 0.2f * jitter;
    for (int k = 0; k < 3; k++) {
        float tint = 0.35f + 0.65f * (float)((cell >> (8 * k)) & 255u) / 255.0f;
        rgb[k] = (uint8_t)(24.0f + 208.0f * bright * tint + 0.5f);
    }
}

/* Which surface a grid of cells lies on: the sphere, the floor, or face `face` of box `box`. */
typedef struct surface {
    const vw_demo_backdrop *b;
    int box, face;
} surface;

static void sphere_point(float p[3], const surface *sf, int ring, int seg) {
    const vw_demo_backdrop *b = sf->b;
    float polar = (float)M_PI * (float)ring / (float)b->rings, az = (float)M_PI * (float)seg / (float)b->rings;
    p[0] = b->radius * sinf(polar) * cosf(az);
    p[1] = b->radius * cosf(polar);
    p[2] = b->radius * sinf(polar) * sinf(az);
}

static void floor_point(float p[3], const surface *sf, int row, int col) {
    const vw_demo_backdrop *b = sf->b;
    float step = 2.0f * b->floor_half / (float)b->floor_cells;
    p[0] = -b->floor_half + step * (float)col;
    p[1] = b->floor_y;
    p[2] = -b->floor_half + step * (float)row;
}

/* Box k: a random size and turn, standing on the floor at a random distance, the boxes spread
 * evenly in angle. axes[i] is the half-extent vector of local axis i. */
static void box_frame(float centre[3], float axes[3][3], const vw_demo_backdrop *b, int k) {
    uint32_t h = hash_u32(b->seed * 977u + (uint32_t)k);
    float az = 2.0f * (float)M_PI * ((float)k + 0.6f * hash_unit(h)) / (float)b->n_boxes;
    float turn = 1.5f * hash_unit(h + 1), dist = b->box_near + (b->box_far - b->box_near) * hash_unit(h + 2);
    float half = 0.5f * b->box_size * (0.6f + 0.8f * hash_unit(h + 3));
    centre[0] = dist * cosf(az), centre[1] = b->floor_y + half, centre[2] = dist * sinf(az);
    const float ax[3][3] = {{cosf(turn), 0, sinf(turn)}, {0, 1, 0}, {-sinf(turn), 0, cosf(turn)}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            axes[i][j] = half * ax[i][j];
}

/* Corner (i, j) of the BOX_CELLS x BOX_CELLS grid on one box face: face f lies at +- axis f / 2. */
static void box_point(float p[3], const surface *sf, int i, int j) {
    float c[3], ax[3][3];
    box_frame(c, ax, sf->b, sf->box);
    int n = sf->face / 2, a = (n + 1) % 3, d = (n + 2) % 3;
    float sn = (sf->face & 1) ? -1.0f : 1.0f, su = 2.0f * (float)i / BOX_CELLS - 1,
          sv = 2.0f * (float)j / BOX_CELLS - 1;
    for (int k = 0; k < 3; k++)
        p[k] = c[k] + sn * ax[n][k] + su * ax[a][k] + sv * ax[d][k];
}

/* rows x cols cells on a surface, each with its own four corners so that its colour stops at its
 * edges instead of blending into the next. (The renderer shades both sides of a triangle, so the
 * winding does not matter.) */
static void add_cells(vw_mesh *m, int *cell, int rows, int cols, unsigned seed, const surface *sf,
                      void (*corner)(float p[3], const surface *sf, int i, int j)) {
    for (int i = 0; i < rows; i++)
        for (int j = 0; j < cols; j++, (*cell)++) {
            uint32_t a = (uint32_t)(4 * *cell);
            uint8_t rgb[3];
            cell_color(rgb, i, j, seed);
            for (int c = 0; c < 4; c++) {
                corner(m->positions + 3 * (a + (uint32_t)c), sf, i + (c >> 1), j + (c & 1));
                for (int k = 0; k < 3; k++)
                    m->colors[3 * (a + (uint32_t)c) + k] = rgb[k];
            }
            /* corners a (i, j), a+1 (i, j+1), a+2 (i+1, j), a+3 (i+1, j+1) */
            uint32_t *ix = m->indices + 6 * *cell;
            ix[0] = a, ix[1] = a + 2, ix[2] = a + 1, ix[3] = a + 1, ix[4] = a + 2, ix[5] = a + 3;
        }
}

vw_status vw_demo_backdrop_mesh(vw_mesh *out, const vw_demo_backdrop *b, vw_error *err) {
    if (b->rings < 4 || !(b->radius > 0) || b->floor_cells < 0 || !(b->floor_half >= 0) || b->n_boxes < 0)
        return vw_error_set(err, VW_ERR_VALUE, "backdrop", "%d rings, radius %g", b->rings, (double)b->radius);
    int segs = 2 * b->rings;
    int n_cells = b->rings * segs + b->floor_cells * b->floor_cells + b->n_boxes * 6 * BOX_CELLS * BOX_CELLS;
    vw_status s = vw_mesh_alloc(out, 4 * n_cells, 2 * n_cells, err);
    if (s != VW_OK) return s;
    int cell = 0;
    surface sf = {b, 0, 0};
    add_cells(out, &cell, b->rings, segs, b->seed, &sf, sphere_point);
    add_cells(out, &cell, b->floor_cells, b->floor_cells, b->seed + 1, &sf, floor_point);
    for (sf.box = 0; sf.box < b->n_boxes; sf.box++)
        for (sf.face = 0; sf.face < 6; sf.face++)
            add_cells(out, &cell, BOX_CELLS, BOX_CELLS, b->seed + 2 + (unsigned)(6 * sf.box + sf.face), &sf, box_point);
    vw_mesh_compute_normals(out);
    return VW_OK;
}
