/* instance_ply.c: the instance PLY and one mesh PLY per vegetable (export.h). */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/math3.h"
#include "export/export.h"

/* PLY binary is little endian by our header; this machine (x86-64) is too. */
#define VW_INSTANCE_PLY_RECORD (10 * 4 + 4 + 3)
#define VW_INSTANCE_PLY_TINT 12 /* float tint_r tint_g tint_b, when the world has a colour mode's gains */

static void put_f32(uint8_t **p, float v) {
    memcpy(*p, &v, 4);
    *p += 4;
}

vw_status vw_export_instance_ply(const char *path, const vw_world *w, vw_error *err) {
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    fprintf(f.fp,
            "ply\nformat binary_little_endian 1.0\ncomment Veggie World instances: x = pos + R(q) * (scale * local)\n"
            "comment veggie indexes the catalog; prototypes/NN_name.ply holds vegetable NN\n");
    for (int v = 0; v < w->catalog->n; v++)
        fprintf(f.fp, "comment veggie %d %s\n", v, w->catalog->items[v].name);
    if (w->tint)
        fprintf(f.fp, "comment color %s: the prototype's linear vertex colours times tint_r tint_g tint_b\n", w->color);
    if (w->light == VW_LIGHT_CAPTURE)
        fprintf(f.fp, "comment light capture: draw the colours unlit (emission), without lights of your own\n");
    fprintf(f.fp,
            "element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
            "property float qw\nproperty float qx\nproperty float qy\nproperty float qz\n"
            "property float scale_x\nproperty float scale_y\nproperty float scale_z\nproperty int veggie\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n%s"
            "end_header\n",
            w->n, w->tint ? "property float tint_r\nproperty float tint_g\nproperty float tint_b\n" : "");
    uint8_t rec[VW_INSTANCE_PLY_RECORD + VW_INSTANCE_PLY_TINT];
    size_t rec_size = VW_INSTANCE_PLY_RECORD + (w->tint ? VW_INSTANCE_PLY_TINT : 0);
    for (int i = 0; i < w->n; i++) {
        const vw_instance *in = &w->inst[i];
        float q[4];
        vw_mat3_to_quat(q, in->rot);
        float len = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        uint8_t *p = rec;
        for (int a = 0; a < 3; a++)
            put_f32(&p, in->pos[a]);
        for (int a = 0; a < 4; a++)
            put_f32(&p, q[a] / len);
        for (int a = 0; a < 3; a++)
            put_f32(&p, in->scale[a]);
        int32_t v = in->veggie;
        memcpy(p, &v, 4);
        p += 4;
        memcpy(p, in->rgb, 3);
        if (w->tint) memcpy(p + 3, w->tint + 3 * (size_t)i, VW_INSTANCE_PLY_TINT);
        if (fwrite(rec, 1, rec_size, f.fp) != rec_size) {
            vw_atomic_abort(&f);
            return vw_error_set(err, VW_ERR_IO, path, "write failed");
        }
    }
    return vw_atomic_commit(&f, err);
}

void vw_export_prototype_name(char *out, size_t size, const vw_catalog *c, int v) {
    int digits = c->n > 100 ? 3 : 2;
    snprintf(out, size, "%0*d_%s.ply", digits, v, c->items[v].name);
}

static vw_status write_mesh_ply(const char *path, const vw_mesh *m, vw_error *err) {
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    fprintf(f.fp,
            "ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
            "property float z\nproperty float nx\nproperty float ny\nproperty float nz\nproperty uchar red\n"
            "property uchar green\nproperty uchar blue\nelement face %d\nproperty list uchar int vertex_indices\n"
            "end_header\n",
            m->n_vertices, m->n_triangles);
    int bad = 0;
    for (int v = 0; v < m->n_vertices && !bad; v++) {
        uint8_t rec[27], *p = rec;
        for (int a = 0; a < 3; a++)
            put_f32(&p, m->positions[3 * v + a]);
        for (int a = 0; a < 3; a++)
            put_f32(&p, m->normals[3 * v + a]);
        memcpy(p, m->colors + 3 * v, 3);
        bad = fwrite(rec, 1, sizeof rec, f.fp) != sizeof rec;
    }
    for (int t = 0; t < m->n_triangles && !bad; t++) {
        uint8_t rec[13];
        rec[0] = 3;
        for (int k = 0; k < 3; k++) {
            int32_t i = (int32_t)m->indices[3 * t + k];
            memcpy(rec + 1 + 4 * k, &i, 4);
        }
        bad = fwrite(rec, 1, sizeof rec, f.fp) != sizeof rec;
    }
    if (bad) {
        vw_atomic_abort(&f);
        return vw_error_set(err, VW_ERR_IO, path, "write failed");
    }
    return vw_atomic_commit(&f, err);
}

vw_status vw_export_prototypes(const char *dir, const vw_catalog *c, vw_error *err) {
    vw_status s = vw_mkdir_p(dir, err);
    for (int v = 0; v < c->n && s == VW_OK; v++) {
        char name[VW_VEGGIE_NAME_MAX + 16], path[VW_PATH_MAX];
        vw_export_prototype_name(name, sizeof name, c, v);
        s = vw_path_join(path, sizeof path, dir, name, err);
        if (s == VW_OK) s = write_mesh_ply(path, &c->items[v].mesh, err);
    }
    return s;
}
