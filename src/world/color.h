/* color.h: the world's colour modes (docs/method.md "Colour modes"), `--color own|tint|mix:W`.
 *
 *   own    each vegetable in its own colours (the paper's; the default): no gain at all;
 *   tint   each vegetable keeps its shading pattern, its colours relative to its mean, carried
 *          onto its Gaussian's base colour (the degree-0 colour, vw_instance.rgb);
 *   mix:W  between the two, W in (0, 1) the tint's share: own^(1-W) * tint^W channel by channel,
 *          so each channel's albedo lies between own's and tint's (mix:0 is parsed as own, mix:1
 *          as tint: their files are those modes' files).
 *
 * The transfer, in linear light: under tint an instance's albedo at a vertex is
 *     base * lum(vertex) / lum(mean)
 * with base the Gaussian's colour, mean the vegetable's area-weighted mean vertex colour and lum
 * the luminance (Rec. 709 weights): the vegetable's light and dark parts, its shading and texture
 * detail, on the Gaussian's hue, and on average exactly the Gaussian's colour. A white Gaussian
 * makes a pale vegetable, a blue one a blue vegetable. The vegetable's own hue pattern (a carrot's
 * green top) is not carried: ratios channel by channel blow up where a vegetable hardly has a
 * channel (a carrot's blue), and measured worse (docs/benchmarks.md "Colour modes").
 *
 * So every client of our files can apply it as a plain product, the mode rewrites the catalog's
 * vertex colours into a pattern and gives each instance one linear gain per channel (linear light):
 *     vertex_c <- K * vertex_c^(1 - W) * (lum(vertex) / lum(mean))^W   (K = 1 / the largest value
 *                                                                      of the rest, at least 1, so
 *                                                                      the pattern fits in a byte)
 *     gain_c    = lin(base_c)^W / K
 * whose product is own_c^(1 - W) * tint_c^W, own_c = vertex_c and tint_c = lin(base_c) * lum(vertex)
 * / lum(mean): a weighted geometric mean, between the two for every vertex and channel (to the byte
 * the pattern is stored in). A weighted arithmetic mean of own and tint is not a pattern times a
 * gain (own's term does not depend on the instance, tint's does). W = 1 is tint's grey pattern
 * K * lum(vertex) / lum(mean) and gain lin(base_c) / K exactly. three.js multiplies
 * vertex colours by an InstancedMesh's instanceColor (the GLB's _COLOR_0), Blender's shader by an
 * instancer attribute, our renderer by world.tint: the three agree by construction. The gain is
 * not clamped (an albedo above one is clamped at the output, as any bright light is). The world
 * stage may then refit every gain to the photos (render/color_fit.h, `--color-from photos`): the
 * pattern stays as above, the gain becomes the one that best matches what the photos show.
 */
#ifndef VW_WORLD_COLOR_H
#define VW_WORLD_COLOR_H

#include <stddef.h>
#include <stdint.h>

#include "core/status.h"
#include "veggie/catalog.h"
#include "veggie/mesh.h"
#include "world/world.h"

typedef enum vw_color_mode { VW_COLOR_OWN, VW_COLOR_TINT, VW_COLOR_MIX } vw_color_mode;

typedef struct vw_color_options {
    vw_color_mode mode;
    float weight;  /* the tint's share: 0 for own, 1 for tint, W for mix:W */
    float flatten; /* tint and mix (--flatten F): the luminance ratio taken to the power 1 - F, so
                      the vegetables' light and dark lose that share of their contrast (in log
                      terms); 0 keeps them whole, 1 leaves each vegetable flat in its colour */
} vw_color_options;

/* The commands' --flatten under tint and mix. The vegetables' light and dark at full contrast is
 * structure the subject does not have: on the demo's held-out views at tint's k, masked SSIM goes
 * 0.791 (F 0), 0.847 (0.5), 0.859 (0.6), 0.904 (1, flat). At 0.6 a ratio of 0.25 (a stone, a
 * shadowed fold) still shows as 0.57 and a highlight of 1.5 as 1.18: each piece still reads as its
 * vegetable, while the subject's colour leads. vw_color_parse itself sets 0 (the pattern whole). */
#define VW_COLOR_FLATTEN_DEFAULT 0.6f

/* The longest name vw_color_name writes ("mix:0.123456" and the terminator). */
#define VW_COLOR_NAME_MAX 24

/* "own", "tint" or "mix:W" (W a number in [0, 1]) into o; NULL is own. VW_ERR_ARG naming the text
 * otherwise. */
vw_status vw_color_parse(vw_color_options *o, const char *text, vw_error *err);
/* The mode as --color takes it: "own", "tint", "mix:0.5". */
void vw_color_name(char out[VW_COLOR_NAME_MAX], const vw_color_options *o);

/* The area-weighted mean vertex colour of m in linear light. */
void vw_color_mesh_mean_linear(float mean[3], const vw_mesh *m);
/* Linear luminance (Rec. 709). */
float vw_color_luminance(const float lin[3]);
/* sRGB in [0, 1] to linear light, and back (clamped to [0, 1]). */
float vw_color_srgb_to_linear(float c);
float vw_color_linear_to_srgb(float c);

/* Rewrites the vegetable's vertex colours (full and low detail) for tint share `weight` as above,
 * the luminance ratio's contrast cut by flatten; *k gets its K. weight 0 leaves them alone (K 1). */
void vw_color_pattern(float *k, vw_vegetable *v, float weight, float flatten);
/* One instance's gain from its base colour (sRGB bytes), its vegetable's K and W. */
void vw_color_gain(float gain[3], const uint8_t rgb[3], float k, float weight);

/* o's mode in two steps, for callers that build several worlds on one catalog: the catalog's
 * vertex colours rewritten once (vw_color_pattern; own leaves them), k [c->n] each vegetable's K
 * (1 under own); then a world's gains from its instances' base colours and those K (tint NULL
 * under own). */
void vw_color_catalog(float *k, vw_catalog *c, const vw_color_options *o);
vw_status vw_world_tint(vw_world *w, const float *k, const vw_color_options *o, vw_error *err);

/* Both steps at once: rewrites c's vertex colours (c must be w's catalog, and is changed for every
 * world that shares it) and sets w->tint. own leaves both alone (tint NULL). */
vw_status vw_world_set_color(vw_world *w, vw_catalog *c, const vw_color_options *o, vw_error *err);

#endif
