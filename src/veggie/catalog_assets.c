/* catalog_assets.c: any folder of meshes as vegetables, through assimp.
 *
 * Every OBJ, glTF/GLB, PLY, FBX and STL in the folder becomes one vegetable named after its file.
 * The whole scene of a file is flattened (aiProcess_PreTransformVertices) into one mesh. Colours:
 * vertex colours when the file has them, else the material's base-colour texture sampled at each
 * vertex's UV (embedded, or an external image relative to the file, as in the Kenney kit's palette),
 * times the material's diffuse / base colour factor. The result is recentred on its bounding box
 * and measured (vw_vegetable_finish). Assets have no separate low-detail mesh (the low mesh is a
 * copy): assimp does not simplify, and the kits we know are low-poly already.
 */
#include <assimp/cimport.h>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <dirent.h>
#include <math.h>
#include <stb_image.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "core/fileio.h"
#include "veggie/catalog.h"

static const char *const ASSET_EXTS[] = {"obj", "gltf", "glb", "ply", "fbx", "stl"};

#define VW_ASSET_FLAGS                                                                                                 \
    (aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_GenSmoothNormals |                            \
     aiProcess_PreTransformVertices | aiProcess_SortByPType)

typedef struct texture {
    int width, height;
    uint8_t *rgba; /* stb-owned, or NULL when the material has no texture */
} texture;

static int is_asset(const char *name) {
    if (name[0] == '.') return 0;
    for (size_t i = 0; i < sizeof ASSET_EXTS / sizeof ASSET_EXTS[0]; i++)
        if (vw_path_has_ext(name, ASSET_EXTS[i])) return 1;
    return 0;
}

/* The base colour factor: glTF's base colour, else the diffuse colour, else white. */
static void material_color(float rgb[3], const struct aiMaterial *mat) {
    struct aiColor4D c;
    rgb[0] = rgb[1] = rgb[2] = 1.0f;
    if (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) == AI_SUCCESS ||
        aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
        rgb[0] = c.r;
        rgb[1] = c.g;
        rgb[2] = c.b;
    }
}

/* Loads the material's base-colour (or diffuse) texture: "*N" embedded, or a path relative to the
 * asset's folder. A texture that is named but cannot be read is an error naming it. */
static vw_status material_texture(texture *t, const struct aiScene *sc, const struct aiMaterial *mat, const char *asset,
                                  vw_error *err) {
    memset(t, 0, sizeof *t);
    struct aiString path;
    if (aiGetMaterialTexture(mat, aiTextureType_BASE_COLOR, 0, &path, NULL, NULL, NULL, NULL, NULL, NULL) !=
            AI_SUCCESS &&
        aiGetMaterialTexture(mat, aiTextureType_DIFFUSE, 0, &path, NULL, NULL, NULL, NULL, NULL, NULL) != AI_SUCCESS)
        return VW_OK;
    int n;
    if (path.data[0] == '*') {
        int k = atoi(path.data + 1);
        if (k < 0 || k >= (int)sc->mNumTextures)
            return vw_error_set(err, VW_ERR_FORMAT, asset, "embedded texture %s does not exist", path.data);
        const struct aiTexture *tex = sc->mTextures[k];
        if (tex->mHeight == 0) {
            t->rgba =
                stbi_load_from_memory((const stbi_uc *)tex->pcData, (int)tex->mWidth, &t->width, &t->height, &n, 4);
            if (!t->rgba)
                return vw_error_set(err, VW_ERR_FORMAT, asset, "embedded texture %s: %s", path.data,
                                    stbi_failure_reason());
        } else {
            t->width = (int)tex->mWidth;
            t->height = (int)tex->mHeight;
            t->rgba = malloc((size_t)t->width * t->height * 4);
            if (!t->rgba) return vw_error_set(err, VW_ERR_NOMEM, asset, "embedded texture %s", path.data);
            for (size_t i = 0; i < (size_t)t->width * t->height; i++) {
                t->rgba[4 * i] = tex->pcData[i].r;
                t->rgba[4 * i + 1] = tex->pcData[i].g;
                t->rgba[4 * i + 2] = tex->pcData[i].b;
                t->rgba[4 * i + 3] = tex->pcData[i].a;
            }
        }
        return VW_OK;
    }
    char dir[VW_PATH_MAX], full[VW_PATH_MAX];
    vw_status s = vw_path_dirname(dir, sizeof dir, asset, err);
    if (!s) s = vw_path_join(full, sizeof full, dir, path.data, err); /* an absolute texture path stays as it is */
    if (s) {
        vw_error_prefix(err, asset);
        return s;
    }
    t->rgba = stbi_load(full, &t->width, &t->height, &n, 4);
    if (!t->rgba)
        return vw_error_set(err, VW_ERR_IO, asset, "texture %s (%s): %s", path.data, full, stbi_failure_reason());
    return VW_OK;
}

/* Nearest texel at (u, v), wrapping; v = 0 is the bottom row (assimp's convention). */
static void sample(float rgb[3], const texture *t, float u, float v) {
    u -= floorf(u);
    v -= floorf(v);
    int x = (int)(u * t->width), y = (int)((1.0f - v) * t->height);
    x = x < 0 ? 0 : x >= t->width ? t->width - 1 : x;
    y = y < 0 ? 0 : y >= t->height ? t->height - 1 : y;
    const uint8_t *p = t->rgba + 4 * ((size_t)y * t->width + x);
    for (int k = 0; k < 3; k++)
        rgb[k] = p[k] / 255.0f;
}

static uint8_t to_u8(float x) {
    return x <= 0 ? 0 : x >= 1 ? 255 : (uint8_t)lrintf(x * 255.0f);
}

/* Appends one assimp mesh (triangles only) to m with its colours. */
static vw_status append_ai_mesh(vw_mesh *m, const struct aiScene *sc, const struct aiMesh *am, const char *asset,
                                vw_error *err) {
    if (!(am->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || am->mNumVertices == 0) return VW_OK;
    int nt = 0;
    for (unsigned f = 0; f < am->mNumFaces; f++)
        nt += am->mFaces[f].mNumIndices == 3;
    vw_mesh part;
    vw_status s = vw_mesh_alloc(&part, (int)am->mNumVertices, nt, err);
    if (s) return s;
    const struct aiMaterial *mat = am->mMaterialIndex < sc->mNumMaterials ? sc->mMaterials[am->mMaterialIndex] : NULL;
    float base[3] = {1, 1, 1};
    texture tex = {0, 0, NULL};
    if (mat) {
        material_color(base, mat);
        if (am->mTextureCoords[0]) s = material_texture(&tex, sc, mat, asset, err);
    }
    for (unsigned i = 0; i < am->mNumVertices && !s; i++) {
        const struct aiVector3D *p = &am->mVertices[i];
        if (!isfinite(p->x) || !isfinite(p->y) || !isfinite(p->z)) {
            s = vw_error_set(err, VW_ERR_VALUE, asset, "vertex %u is not finite", i);
            break;
        }
        part.positions[3 * i] = p->x;
        part.positions[3 * i + 1] = p->y;
        part.positions[3 * i + 2] = p->z;
        float c[3] = {1, 1, 1};
        if (am->mColors[0]) {
            c[0] = am->mColors[0][i].r;
            c[1] = am->mColors[0][i].g;
            c[2] = am->mColors[0][i].b;
        } else if (tex.rgba) {
            sample(c, &tex, am->mTextureCoords[0][i].x, am->mTextureCoords[0][i].y);
        }
        for (int k = 0; k < 3; k++)
            part.colors[3 * i + k] = to_u8(c[k] * base[k]);
    }
    free(tex.rgba);
    int t = 0;
    for (unsigned f = 0; f < am->mNumFaces && !s; f++) {
        const struct aiFace *face = &am->mFaces[f];
        if (face->mNumIndices != 3) continue;
        for (int j = 0; j < 3; j++) {
            if (face->mIndices[j] >= am->mNumVertices) {
                s = vw_error_set(err, VW_ERR_FORMAT, asset, "face %u: index %u out of range", f, face->mIndices[j]);
                break;
            }
            part.indices[3 * t + j] = face->mIndices[j];
        }
        t++;
    }
    if (!s) {
        vw_mesh_compute_normals(&part);
        s = vw_mesh_append(m, &part, err);
    }
    vw_mesh_free(&part);
    return s;
}

/* glTF 2.0 binary container (glTF spec, "GLB File Format"): a 12-byte header (magic "glTF",
 * version, total length) and chunks of (length, type, data). assimp 5.2.4 allocates whatever the
 * first chunk declares (fuzz_assets: a 14 KB file declaring 2.5 GB), so the lengths are checked
 * against the file first. */
static vw_status check_glb(const char *path, vw_error *err) {
    FILE *fp = fopen(path, "rb");
    if (!fp) return vw_error_set(err, VW_ERR_IO, path, "cannot open");
    uint32_t h[5] = {0};
    size_t got = fread(h, 4, 5, fp);
    fseek(fp, 0, SEEK_END);
    long size = ftell(fp);
    fclose(fp);
    if (got < 5 || memcmp(h, "glTF", 4) != 0)
        return vw_error_set(err, VW_ERR_FORMAT, path, "not a GLB file (no glTF header)");
    if (h[2] > (uint64_t)size)
        return vw_error_set(err, VW_ERR_FORMAT, path, "GLB header declares %u bytes, the file has %ld", h[2], size);
    if ((uint64_t)h[3] + 20 > h[2])
        return vw_error_set(err, VW_ERR_FORMAT, path, "GLB first chunk of %u bytes runs past the %u-byte file", h[3],
                            h[2]);
    return VW_OK;
}

/* Closes the asset's mesh (vw_mesh_repair) or fails naming the file. */
static vw_status repair_asset(vw_mesh *m, const char *path, vw_error *err) {
    vw_mesh_repair_report rep;
    vw_status s = vw_mesh_repair(m, &rep, err);
    if (s) {
        vw_error_prefix(err, "not a closed surface, rejected");
        vw_error_prefix(err, path);
    }
    return s;
}

static vw_status load_asset(vw_vegetable *v, const char *path, const char *name, int repair, vw_error *err) {
    memset(v, 0, sizeof *v);
    if (vw_path_has_ext(path, "glb")) {
        vw_status g = check_glb(path, err);
        if (g != VW_OK) return g;
    }
    snprintf(v->name, sizeof v->name, "%s", name);
    char *dot = strrchr(v->name, '.');
    if (dot && dot != v->name) *dot = 0;
    const struct aiScene *sc = aiImportFile(path, VW_ASSET_FLAGS);
    if (!sc) return vw_error_set(err, VW_ERR_FORMAT, path, "cannot read the asset: %s", aiGetErrorString());
    vw_status s = VW_OK;
    for (unsigned i = 0; i < sc->mNumMeshes && !s; i++)
        s = append_ai_mesh(&v->mesh, sc, sc->mMeshes[i], path, err);
    aiReleaseImport(sc);
    if (!s && v->mesh.n_triangles == 0) s = vw_error_set(err, VW_ERR_FORMAT, path, "the asset has no triangles");
    if (!s && repair) s = repair_asset(&v->mesh, path, err);
    if (!s) {
        s = vw_vegetable_finish(v, 0, err);
        if (s) vw_error_prefix(err, path);
    }
    if (s) {
        vw_mesh_free(&v->mesh);
        vw_mesh_free(&v->mesh_low);
    }
    return s;
}

static int cmp_str(const void *a, const void *b) {
    return strcmp(*(char *const *)a, *(char *const *)b);
}

static void free_names(char **names, int n) {
    for (int i = 0; i < n; i++)
        free(names[i]);
    free(names);
}

/* The asset file names in dir, sorted. */
static vw_status list_assets(char ***out, int *n_out, const char *dir, vw_error *err) {
    *out = NULL;
    *n_out = 0;
    DIR *d = opendir(dir);
    if (!d) return vw_error_set(err, VW_ERR_IO, dir, "cannot open the assets folder");
    char **names = NULL;
    int n = 0, cap = 0;
    vw_status s = VW_OK;
    struct dirent *e;
    while ((e = readdir(d)) != NULL && !s) {
        if (!is_asset(e->d_name)) continue;
        char full[VW_PATH_MAX];
        s = vw_path_join(full, sizeof full, dir, e->d_name, err);
        if (s) break;
        if (!vw_path_is_file(full)) continue;
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **grown = realloc(names, (size_t)cap * sizeof *names);
            if (!grown) {
                s = vw_error_set(err, VW_ERR_NOMEM, dir, "listing assets");
                break;
            }
            names = grown;
        }
        names[n] = strdup(e->d_name);
        if (!names[n])
            s = vw_error_set(err, VW_ERR_NOMEM, dir, "listing assets");
        else
            n++;
    }
    closedir(d);
    if (s) {
        free_names(names, n);
        return s;
    }
    if (n == 0) return vw_error_set(err, VW_ERR_VALUE, dir, "no OBJ, glTF, GLB, PLY, FBX or STL files in the folder");
    if (n > VW_CATALOG_MAX) {
        free_names(names, n);
        return vw_error_set(err, VW_ERR_VALUE, dir, "%d assets, at most %d are supported", n, VW_CATALOG_MAX);
    }
    qsort(names, (size_t)n, sizeof *names, cmp_str);
    *out = names;
    *n_out = n;
    return VW_OK;
}

vw_status vw_catalog_load_assets(vw_catalog *c, const char *dir, vw_error *err) {
    memset(c, 0, sizeof *c);
    char **names;
    int n;
    vw_status s = list_assets(&names, &n, dir, err);
    if (s) return s;
    c->items = calloc((size_t)n, sizeof *c->items);
    if (!c->items) s = vw_error_set(err, VW_ERR_NOMEM, dir, "catalog of %d assets", n);
    for (int i = 0; i < n && !s; i++) {
        char full[VW_PATH_MAX];
        s = vw_path_join(full, sizeof full, dir, names[i], err);
        if (!s) s = load_asset(&c->items[i], full, names[i], 0, err);
        if (!s) {
            c->n = i + 1;
            /* Two files with the same stem (apple.obj, apple.glb): keep the extension in the name. */
            for (int j = 0; j < i; j++)
                if (strcmp(c->items[j].name, c->items[i].name) == 0)
                    snprintf(c->items[i].name, sizeof c->items[i].name, "%s", names[i]);
        }
    }
    free_names(names, n);
    if (s) vw_catalog_free(c);
    return s;
}

/* The Kenney food kit's whole vegetables and fruit (no halves, slices or dishes) that are closed
 * surfaces. Left out: broccoli, grapes, orange, radish, watermelon, open where a leaf or a rind is a
 * single sheet (vw_mesh_repair rejects them), and cauliflower, the cabbage's mesh recoloured (a near
 * pair of it: ratio distance 0, colour 0.14). */
const char *const vw_catalog_kenney_files[VW_CATALOG_KENNEY_N] = {
    "apple.glb",        "avocado.glb",  "banana.glb",        "beet.glb",       "cabbage.glb",  "carrot.glb",
    "celery-stick.glb", "cherries.glb", "coconut.glb",       "corn.glb",       "eggplant.glb", "leek.glb",
    "lemon.glb",        "mushroom.glb", "onion.glb",         "paprika.glb",    "pear.glb",     "pepper.glb",
    "pineapple.glb",    "pumpkin.glb",  "pumpkin-basic.glb", "strawberry.glb", "tomato.glb",
};

/* The folder that holds the kit's GLB files: dir itself, or dir/Models/GLB format. */
static vw_status kenney_folder(char *out, size_t cap, const char *dir, vw_error *err) {
    char probe[VW_PATH_MAX];
    vw_status s = vw_path_join(probe, sizeof probe, dir, vw_catalog_kenney_files[0], err);
    if (s) return s;
    if (vw_path_is_file(probe)) {
        if ((size_t)snprintf(out, cap, "%s", dir) >= cap) return vw_error_set(err, VW_ERR_VALUE, dir, "path too long");
        return VW_OK;
    }
    s = vw_path_join(out, cap, dir, "Models/GLB format", err);
    if (s) return s;
    s = vw_path_join(probe, sizeof probe, out, vw_catalog_kenney_files[0], err);
    if (!s && !vw_path_is_file(probe))
        s = vw_error_set(err, VW_ERR_IO, dir, "not the Kenney food kit (no %s here nor in Models/GLB format)",
                         vw_catalog_kenney_files[0]);
    return s;
}

vw_status vw_catalog_load_kenney(vw_catalog *c, const char *dir, vw_error *err) {
    memset(c, 0, sizeof *c);
    char folder[VW_PATH_MAX];
    vw_status s = kenney_folder(folder, sizeof folder, dir, err);
    if (s) return s;
    c->items = calloc(VW_CATALOG_KENNEY_N, sizeof *c->items);
    if (!c->items) return vw_error_set(err, VW_ERR_NOMEM, dir, "catalog of %d assets", VW_CATALOG_KENNEY_N);
    for (int i = 0; i < VW_CATALOG_KENNEY_N && !s; i++) {
        char full[VW_PATH_MAX];
        s = vw_path_join(full, sizeof full, folder, vw_catalog_kenney_files[i], err);
        if (!s) s = load_asset(&c->items[i], full, vw_catalog_kenney_files[i], 1, err);
        if (!s) c->n = i + 1;
    }
    if (s) vw_catalog_free(c);
    return s;
}
