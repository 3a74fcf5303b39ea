/* sheep.h: the built-in demo subject, a sheep made by code (the paper's favourite subject was one).
 *
 * One mesh of closed parts: a woolly body (an ellipsoid with lumpy displacement and cream colours
 * that vary lump by lump), a dark face with a muzzle and eyes, ears, four legs with hooves, and a
 * tuft on top. Units: the sheep stands on y = 0 (y up, OpenGL-style world like NeRF-synthetic),
 * faces +z, is about 1.6 long, 1.2 high. Deterministic: same mesh every call.
 */
#ifndef VW_SHEEP_H
#define VW_SHEEP_H

#include "core/status.h"
#include "veggie/mesh.h"

/* detail: rings per part (16 is the demo's default; 8 for tests). */
vw_status vw_demo_sheep_mesh(vw_mesh *out, int detail, vw_error *err);

#endif
