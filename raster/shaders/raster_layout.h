// Layouts shared by raster/'s C++ and GLSL.
#ifndef RAD_RASTER_LAYOUT_H
#define RAD_RASTER_LAYOUT_H

#include "formfactor/hemicube_layout.h"  // FaceProjection, RAD_NO_ELEMENT

#ifdef __cplusplus
#include <glm/vec4.hpp>
namespace rad::gpu {
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
#endif

// Back faces are pushed this fraction of their distance farther, so a back face coincident
// with a front face (a wall modelled as two back-to-back polygons) never wins: more than the
// depth difference of two triangulations of one plane (docs/hemicube-notes.md), less
// than kTwoSidedOffset and any wall thickness worth modelling at hemicube distances (1e-4).
#define RASTER_BACK_FACE_PUSH (1.0 / 65536.0)

// The hemicube's patch draw (raster/patch_draw.h): a planar grid patch drawn as its 2 triangles,
// the element found per fragment. A triangle's tag is an element id, or RAD_PATCH_DRAW | the
// index of its PatchDraw (element ids stay below 2^31: buildGeometry allows 5 x 10^7).
#define RAD_PATCH_DRAW 0x80000000u

// In the patch's 2D frame (origin corner 0, unit = the patch's longer diagonal), its corners
// are c0 = 0, c1 = e, c3 = f and c2 = e + f + g; its elements are the nu x nv cells of that
// quad's bilinear map, row by row from c0 (u along e, v along f), or column by column.
struct PatchDraw {
  vec4 origin;  // xyz: corner 0 (world)
  vec4 axisX;   // xyz: the frame's x axis / the patch diagonal (world to frame)
  vec4 axisY;   // xyz: its y axis (normal x axisX) / the diagonal
  vec4 edges;   // xy: e, zw: f
  vec4 twist;   // xy: g (0 for a parallelogram)
  uvec4 grid;   // x: first element, y: nu, z: nv, w: 1 where column by column (patch_draw.h)
};

struct ViewPush {
  vec4 eye;  // xyz camera position, w near plane
  vec4 x;    // right / tan(half fov x)
  vec4 y;    // down / tan(half fov y)
  vec4 w;    // forward
};

// The terms of a lit view (`radiosity render`'s techniques, docs/render.md), LitPush::flags.x.
#define RAD_SHADE_COLOUR 1u     // the material colour (reflectance) alone, unlit
#define RAD_SHADE_AMBIENT 2u    // emission / pi + reflectance x the ambient radiance
#define RAD_SHADE_DIFFUSE 4u    // + reflectance / pi x each light's irradiance
#define RAD_SHADE_SPECULAR 8u   // + normalized Phong highlight of each light
#define RAD_SHADE_RADIOSITY 16u // + the solution's radiance L
#define RAD_SHADE_PER_PIXEL 32u // lit_pixel's shaders (Phong shading), else lit_vertex.vert (Gouraud)

// Kinds of local light source, ViewLight::position.w.
#define RAD_LIGHT_POINT 0.0       // intensity I (W/sr), isotropic
#define RAD_LIGHT_SPOT 1.0        // intensity I along direction, smooth edge from cos inner to cos outer
#define RAD_LIGHT_DIRECTIONAL 2.0 // intensity is the irradiance (W/m^2) facing it; no position
#define RAD_LIGHT_LOBE 3.0        // an emitter's centroid: intensity I0 x cos to direction (its normal)

struct ViewLight {
  vec4 position;   // xyz; w the kind
  vec4 direction;  // xyz the way the light travels (a lobe: its normal); w cos outer (spot)
  vec4 intensity;  // rgb; w cos inner (spot)
};

struct LitPush {
  ViewPush view;
  vec4 ambient;  // rgb ambient radiance
  uvec4 flags;   // x RAD_SHADE_* bits, y light count
};

#ifdef __cplusplus
}  // namespace rad::gpu
#endif
#endif
