/* gltf.c: the Veggie World as glTF 2.0 binary with EXT_mesh_gpu_instancing (export.h). */
#include <cJSON.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "core/math3.h"
#include "export/export.h"

#define GLB_MAGIC 0x46546C67u /* "glTF" */
#define GLB_VERSION 2u
#define GLB_CHUNK_JSON 0x4E4F534Au /* "JSON" */
#define GLB_CHUNK_BIN 0x004E4942u  /* "BIN\0" */
#define GL_FLOAT 5126
#define GL_UNSIGNED_INT 5125
#define GL_ARRAY_BUFFER 34962
#define GL_ELEMENT_ARRAY_BUFFER 34963

typedef struct bin {
    uint8_t *data;
    size_t size, cap;
} bin;

static size_t pad4(size_t n) {
    return (n + 3) & ~(size_t)3;
}

/* Adds a buffer view of `bytes` (4-byte aligned) and returns its index; *out points at its data. */
static int add_view(cJSON *views, bin *b, size_t bytes, int target, void **out) {
    size_t off = b->size;
    b->size += pad4(bytes);
    *out = b->data + off;
    cJSON *v = cJSON_CreateObject();
    cJSON_AddNumberToObject(v, "buffer", 0);
    cJSON_AddNumberToObject(v, "byteOffset", (double)off);
    cJSON_AddNumberToObject(v, "byteLength", (double)bytes);
    if (target) cJSON_AddNumberToObject(v, "target", target);
    cJSON_AddItemToArray(views, v);
    return cJSON_GetArraySize(views) - 1;
}

static int add_accessor(cJSON *accs, int view, int component, int count, const char *type, const float *mn,
                        const float *mx, int n_minmax) {
    cJSON *a = cJSON_CreateObject();
    cJSON_AddNumberToObject(a, "bufferView", view);
    cJSON_AddNumberToObject(a, "componentType", component);
    cJSON_AddNumberToObject(a, "count", count);
    cJSON_AddStringToObject(a, "type", type);
    if (mn) {
        cJSON *jmn = cJSON_AddArrayToObject(a, "min"), *jmx = cJSON_AddArrayToObject(a, "max");
        for (int i = 0; i < n_minmax; i++) {
            cJSON_AddItemToArray(jmn, cJSON_CreateNumber(mn[i]));
            cJSON_AddItemToArray(jmx, cJSON_CreateNumber(mx[i]));
        }
    }
    cJSON_AddItemToArray(accs, a);
    return cJSON_GetArraySize(accs) - 1;
}

static float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : powf((c + 0.055f) / 1.055f, 2.4f);
}

/* The mesh of vegetable v as one primitive. */
static void add_mesh(cJSON *meshes, cJSON *views, cJSON *accs, bin *b, const vw_vegetable *veg) {
    const vw_mesh *m = &veg->mesh;
    int nv = m->n_vertices, nt = m->n_triangles;
    float *pos, *nrm, *col;
    uint32_t *idx;
    int vp = add_view(views, b, (size_t)nv * 12, GL_ARRAY_BUFFER, (void **)&pos);
    int vn = add_view(views, b, (size_t)nv * 12, GL_ARRAY_BUFFER, (void **)&nrm);
    int vc = add_view(views, b, (size_t)nv * 12, GL_ARRAY_BUFFER, (void **)&col);
    int vi = add_view(views, b, (size_t)nt * 12, GL_ELEMENT_ARRAY_BUFFER, (void **)&idx);
    float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (int i = 0; i < nv; i++) {
        const float *n = m->normals + 3 * i;
        float len = sqrtf(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int a = 0; a < 3; a++) {
            pos[3 * i + a] = m->positions[3 * i + a];
            mn[a] = fminf(mn[a], pos[3 * i + a]);
            mx[a] = fmaxf(mx[a], pos[3 * i + a]);
            /* glTF wants unit normals; a zero one (degenerate) becomes +z. */
            nrm[3 * i + a] = len > 0 ? n[a] / len : (a == 2);
            /* COLOR_0 is linear in glTF; our meshes store sRGB. */
            col[3 * i + a] = srgb_to_linear(m->colors[3 * i + a] / 255.0f);
        }
    }
    memcpy(idx, m->indices, (size_t)nt * 12);
    int ap = add_accessor(accs, vp, GL_FLOAT, nv, "VEC3", mn, mx, 3);
    int an = add_accessor(accs, vn, GL_FLOAT, nv, "VEC3", NULL, NULL, 0);
    int ac = add_accessor(accs, vc, GL_FLOAT, nv, "VEC3", NULL, NULL, 0);
    int ai = add_accessor(accs, vi, GL_UNSIGNED_INT, nt * 3, "SCALAR", NULL, NULL, 0);
    cJSON *mesh = cJSON_CreateObject(), *prims = cJSON_AddArrayToObject(mesh, "primitives");
    cJSON_AddStringToObject(mesh, "name", veg->name);
    cJSON *p = cJSON_CreateObject(), *attr = cJSON_AddObjectToObject(p, "attributes");
    cJSON_AddNumberToObject(attr, "POSITION", ap);
    cJSON_AddNumberToObject(attr, "NORMAL", an);
    cJSON_AddNumberToObject(attr, "COLOR_0", ac);
    cJSON_AddNumberToObject(p, "indices", ai);
    cJSON_AddNumberToObject(p, "material", 0);
    cJSON_AddItemToArray(prims, p);
    cJSON_AddItemToArray(meshes, mesh);
}

/* TRANSLATION, ROTATION (unit xyzw), SCALE of the n instances listed in order [n]. */
static cJSON *add_instancing(cJSON *views, cJSON *accs, bin *b, const vw_world *w, const int *order, int n) {
    float *tr, *ro, *sc;
    int vt = add_view(views, b, (size_t)n * 12, 0, (void **)&tr);
    int vr = add_view(views, b, (size_t)n * 16, 0, (void **)&ro);
    int vs = add_view(views, b, (size_t)n * 12, 0, (void **)&sc);
    for (int k = 0; k < n; k++) {
        const vw_instance *in = &w->inst[order[k]];
        float q[4];
        vw_mat3_to_quat(q, in->rot);
        float len = sqrtf(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        for (int a = 0; a < 4; a++)
            q[a] /= len;
        memcpy(tr + 3 * k, in->pos, 12);
        ro[4 * k] = q[1], ro[4 * k + 1] = q[2], ro[4 * k + 2] = q[3], ro[4 * k + 3] = q[0];
        memcpy(sc + 3 * k, in->scale, 12);
    }
    cJSON *ext = cJSON_CreateObject(), *attr = cJSON_AddObjectToObject(ext, "attributes");
    cJSON_AddNumberToObject(attr, "TRANSLATION", add_accessor(accs, vt, GL_FLOAT, n, "VEC3", NULL, NULL, 0));
    cJSON_AddNumberToObject(attr, "ROTATION", add_accessor(accs, vr, GL_FLOAT, n, "VEC4", NULL, NULL, 0));
    cJSON_AddNumberToObject(attr, "SCALE", add_accessor(accs, vs, GL_FLOAT, n, "VEC3", NULL, NULL, 0));
    if (w->tint) { /* the colour mode's linear gain per instance: three.js's InstancedMesh.instanceColor */
        float *col;
        int vc = add_view(views, b, (size_t)n * 12, 0, (void **)&col);
        for (int k = 0; k < n; k++)
            memcpy(col + 3 * k, w->tint + 3 * (size_t)order[k], 12);
        cJSON_AddNumberToObject(attr, "_COLOR_0", add_accessor(accs, vc, GL_FLOAT, n, "VEC3", NULL, NULL, 0));
    }
    return ext;
}

static int write_u32(FILE *fp, uint32_t v) {
    uint8_t b[4] = {(uint8_t)v, (uint8_t)(v >> 8), (uint8_t)(v >> 16), (uint8_t)(v >> 24)};
    return fwrite(b, 1, 4, fp) == 4 ? 0 : -1;
}

static vw_status write_glb(const char *path, const char *json, const bin *b, vw_error *err) {
    size_t jlen = strlen(json), jpad = pad4(jlen), blen = pad4(b->size);
    size_t total = 12 + 8 + jpad + (blen ? 8 + blen : 0);
    if (total > 0xFFFFFFFFu) return vw_error_set(err, VW_ERR_VALUE, path, "GLB would be %zu bytes, over 4 GiB", total);
    vw_atomic_file f;
    vw_status s = vw_atomic_open(&f, path, err);
    if (s != VW_OK) return s;
    static const char spaces[3] = {' ', ' ', ' '};
    static const uint8_t zeros[3] = {0, 0, 0};
    int bad = write_u32(f.fp, GLB_MAGIC) || write_u32(f.fp, GLB_VERSION) || write_u32(f.fp, (uint32_t)total) ||
              write_u32(f.fp, (uint32_t)jpad) || write_u32(f.fp, GLB_CHUNK_JSON) ||
              fwrite(json, 1, jlen, f.fp) != jlen || fwrite(spaces, 1, jpad - jlen, f.fp) != jpad - jlen;
    if (!bad && blen)
        bad = write_u32(f.fp, (uint32_t)blen) || write_u32(f.fp, GLB_CHUNK_BIN) ||
              fwrite(b->data, 1, b->size, f.fp) != b->size || fwrite(zeros, 1, blen - b->size, f.fp) != blen - b->size;
    if (bad) {
        vw_atomic_abort(&f);
        return vw_error_set(err, VW_ERR_IO, path, "write failed");
    }
    return vw_atomic_commit(&f, err);
}

/* Instances grouped by vegetable (a counting sort keeps their order within a group): group v is
 * order[start[v] .. start[v] + count[v]), and bytes is what the binary chunk will hold. */
typedef struct groups {
    int *count, *start, *order; /* [n_veggies + 1], [n_veggies + 1], [n_instances] */
    size_t bytes;
} groups;

static void groups_free(groups *g) {
    free(g->count), free(g->start), free(g->order);
}

static vw_status groups_make(groups *g, const vw_world *w, const char *path, vw_error *err) {
    memset(g, 0, sizeof *g);
    const vw_catalog *c = w->catalog;
    int nv = c->n;
    g->count = calloc((size_t)nv + 1, sizeof *g->count), g->start = calloc((size_t)nv + 1, sizeof *g->start);
    g->order = malloc((size_t)(w->n > 0 ? w->n : 1) * sizeof *g->order);
    int *fill = calloc((size_t)nv + 1, sizeof *fill);
    if (!g->count || !g->start || !g->order || !fill) {
        free(fill);
        groups_free(g);
        return vw_error_set(err, VW_ERR_NOMEM, path, "no memory");
    }
    for (int i = 0; i < w->n; i++)
        g->count[w->inst[i].veggie]++;
    for (int v = 0; v < nv; v++)
        g->start[v + 1] = g->start[v] + g->count[v];
    g->bytes = 0;
    for (int v = 0; v < nv; v++)
        if (g->count[v]) {
            const vw_mesh *m = &c->items[v].mesh;
            g->bytes +=
                (size_t)m->n_vertices * 36 + (size_t)m->n_triangles * 12 + (size_t)g->count[v] * (w->tint ? 52 : 40);
        }
    for (int i = 0; i < w->n; i++)
        g->order[g->start[w->inst[i].veggie] + fill[w->inst[i].veggie]++] = i;
    free(fill);
    return VW_OK;
}

/* The document's arrays that the meshes and instances go into. */
typedef struct gltf_doc {
    cJSON *root, *scene, *scene_nodes, *nodes, *meshes, *views, *accs;
} gltf_doc;

/* The asset (with the colour mode in its extras when not own), the one scene, the one vertex-colour
 * material (unlit under light capture) and the empty arrays. */
static void doc_begin(gltf_doc *d, const vw_world *w) {
    cJSON *root = d->root = cJSON_CreateObject();
    cJSON *asset = cJSON_AddObjectToObject(root, "asset");
    cJSON_AddStringToObject(asset, "version", "2.0");
    cJSON_AddStringToObject(asset, "generator", "Veggie World (veggie export)");
    if (w->tint) cJSON_AddStringToObject(cJSON_AddObjectToObject(asset, "extras"), "veggie_color", w->color);
    cJSON *used = cJSON_AddArrayToObject(root, "extensionsUsed");
    cJSON_AddItemToArray(used, cJSON_CreateString("EXT_mesh_gpu_instancing"));
    if (w->light == VW_LIGHT_CAPTURE) cJSON_AddItemToArray(used, cJSON_CreateString("KHR_materials_unlit"));
    cJSON_AddNumberToObject(root, "scene", 0);
    cJSON *scenes = cJSON_AddArrayToObject(root, "scenes");
    d->scene = cJSON_CreateObject();
    cJSON_AddStringToObject(d->scene, "name", "Veggie World");
    d->scene_nodes = cJSON_AddArrayToObject(d->scene, "nodes");
    cJSON_AddItemToArray(scenes, d->scene);
    d->nodes = cJSON_AddArrayToObject(root, "nodes"), d->meshes = cJSON_AddArrayToObject(root, "meshes");
    cJSON *mats = cJSON_AddArrayToObject(root, "materials"), *mat = cJSON_CreateObject();
    cJSON_AddStringToObject(mat, "name", "vertex colour");
    cJSON *pbr = cJSON_AddObjectToObject(mat, "pbrMetallicRoughness");
    cJSON_AddNumberToObject(pbr, "metallicFactor", 0.0);
    cJSON_AddNumberToObject(pbr, "roughnessFactor", 0.8);
    /* Light capture (world.h): the colours carry the photos' light, so a viewer must not light
     * them again; KHR_materials_unlit says so (three.js: MeshBasicMaterial). */
    if (w->light == VW_LIGHT_CAPTURE)
        cJSON_AddObjectToObject(cJSON_AddObjectToObject(mat, "extensions"), "KHR_materials_unlit");
    cJSON_AddItemToArray(mats, mat);
    d->views = cJSON_AddArrayToObject(root, "bufferViews"), d->accs = cJSON_AddArrayToObject(root, "accessors");
}

/* One mesh and one instanced node per vegetable that has instances. */
static void doc_add_groups(gltf_doc *d, bin *b, const vw_world *w, const groups *g) {
    const vw_catalog *c = w->catalog;
    for (int v = 0; v < c->n; v++) {
        if (!g->count[v]) continue;
        add_mesh(d->meshes, d->views, d->accs, b, &c->items[v]);
        cJSON *node = cJSON_CreateObject();
        cJSON_AddStringToObject(node, "name", c->items[v].name);
        cJSON_AddNumberToObject(node, "mesh", cJSON_GetArraySize(d->meshes) - 1);
        cJSON *ext = cJSON_AddObjectToObject(node, "extensions");
        cJSON_AddItemToObject(ext, "EXT_mesh_gpu_instancing",
                              add_instancing(d->views, d->accs, b, w, g->order + g->start[v], g->count[v]));
        cJSON_AddItemToArray(d->nodes, node);
        cJSON_AddItemToArray(d->scene_nodes, cJSON_CreateNumber(cJSON_GetArraySize(d->nodes) - 1));
    }
}

/* The buffer's length, or for an empty world no arrays at all (glTF forbids empty ones). */
static void doc_end(gltf_doc *d, const bin *b) {
    if (b->size) {
        cJSON *buffers = cJSON_AddArrayToObject(d->root, "buffers"), *buf = cJSON_CreateObject();
        cJSON_AddNumberToObject(buf, "byteLength", (double)b->size);
        cJSON_AddItemToArray(buffers, buf);
        return;
    }
    cJSON_DeleteItemFromObject(d->root, "bufferViews");
    cJSON_DeleteItemFromObject(d->root, "accessors");
    cJSON_DeleteItemFromObject(d->root, "meshes");
    cJSON_DeleteItemFromObject(d->root, "nodes");
    cJSON_DeleteItemFromObject(d->root, "materials");
    cJSON_DeleteItemFromObject(d->root, "extensionsUsed");
    cJSON_DeleteItemFromObject(d->scene, "nodes");
}

vw_status vw_export_glb(const char *path, const vw_world *w, vw_error *err) {
    groups g;
    vw_status s = groups_make(&g, w, path, err);
    if (s != VW_OK) return s;
    bin b = {malloc(g.bytes > 0 ? g.bytes : 4), 0, g.bytes};
    if (!b.data) {
        groups_free(&g);
        return vw_error_set(err, VW_ERR_NOMEM, path, "no memory for %zu bytes of glTF buffers", g.bytes);
    }
    gltf_doc d;
    doc_begin(&d, w);
    doc_add_groups(&d, &b, w, &g);
    doc_end(&d, &b);
    char *json = cJSON_PrintUnformatted(d.root);
    cJSON_Delete(d.root);
    s = json ? write_glb(path, json, &b, err) : vw_error_set(err, VW_ERR_NOMEM, path, "no memory for JSON");
    free(json);
    free(b.data);
    groups_free(&g);
    return s;
}
