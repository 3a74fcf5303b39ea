/* export.h: the Veggie World for other tools (docs/formats.md, `veggie export`).
 *
 *   gltf.c           glTF 2.0 binary (.glb): one mesh per vegetable used (POSITION, NORMAL,
 *                    COLOR_0 linear, indices) and one node per vegetable carrying
 *                    EXT_mesh_gpu_instancing (TRANSLATION, ROTATION, SCALE accessors). The
 *                    extension is listed in extensionsUsed, not extensionsRequired, so a viewer
 *                    without it still loads each prototype once. JSON via cJSON; our own GLB
 *                    container (12-byte header, JSON chunk padded with spaces, BIN chunk padded
 *                    with zeros, every chunk and buffer view 4-byte aligned).
 *   instance_ply.c   an instance PLY for Blender Geometry Nodes and Houdini "Copy to Points":
 *                    binary little endian, one vertex per instance with
 *                      float x y z, float qw qx qy qz (unit, w first), float scale_x scale_y scale_z,
 *                      int veggie, uchar red green blue (the Gaussian's own colour);
 *                    and one mesh PLY per vegetable (prototypes/NN_name.ply: x y z nx ny nz
 *                    red green blue, faces) for tools that instance from files.
 *   blender_script.c a Blender 3.4 Python script (build_scene.py) that reads both with numpy,
 *                    builds the prototypes, a Geometry Nodes "Instance on Points" tree (Euler
 *                    rotations, prototypes named with index prefixes: Collection Info orders by
 *                    name; docs/formats.md), a sun and a sky, a camera, and renders with Cycles.
 * Under a colour mode (world/color.h: w->tint set) the GLB's instancing also has _COLOR_0 (the
 * gain, float3 linear; three.js's instanceColor), the instance PLY float tint_r tint_g tint_b and
 * a `comment color MODE` line, and the script multiplies by them; under own all are as before.
 * The world frame is the input's (no axis change); the Blender script takes --up.
 */
#ifndef VW_EXPORT_H
#define VW_EXPORT_H

#include "core/status.h"
#include "world/world.h"

vw_status vw_export_glb(const char *path, const vw_world *w, vw_error *err);

vw_status vw_export_instance_ply(const char *path, const vw_world *w, vw_error *err);

/* Writes every vegetable of the catalog as DIR/NN_name.ply (NN: index, zero-padded so that names
 * sort in index order). */
vw_status vw_export_prototypes(const char *dir, const vw_catalog *c, vw_error *err);
/* The file name vw_export_prototypes gives vegetable v (e.g. "03_carrot.ply"). */
void vw_export_prototype_name(char *out, size_t size, const vw_catalog *c, int v);

typedef struct vw_blender_options {
    const char *instances; /* the instance PLY, relative to the script's folder */
    const char *prototypes_dir;
    float up[3];        /* world up; zero: +z */
    int samples;        /* Cycles samples; 0: 16 */
    int width, height;  /* 0: 512 */
    float lo[3], hi[3]; /* the world's bounds, to place the camera */
    vw_light light;     /* capture: emission materials (world.h) */
} vw_blender_options;

vw_status vw_export_blender_script(const char *path, const vw_blender_options *o, vw_error *err);

#endif
