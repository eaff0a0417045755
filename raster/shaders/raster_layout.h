// Layouts shared by raster/'s C++ and GLSL.
#ifndef RAD_RASTER_LAYOUT_H
#define RAD_RASTER_LAYOUT_H

#include "formfactor/hemicube_layout.h"  // FaceProjection, RAD_NO_ELEMENT

#ifdef __cplusplus
#include <glm/vec4.hpp>
namespace rad::gpu {
using vec4 = glm::vec4;
#endif

// Back faces are pushed this fraction of their distance farther, so a back face coincident
// with a front face (a wall modelled as two back-to-back polygons) never wins: more than the
// depth difference of two triangulations of one plane (docs/hemicube-notes.md), less
// than kTwoSidedOffset and any wall thickness worth modelling at hemicube distances (1e-4).
#define RASTER_BACK_FACE_PUSH (1.0 / 65536.0)

struct ViewPush {
  vec4 eye;  // xyz camera position, w near plane
  vec4 x;    // right / tan(half fov x)
  vec4 y;    // down / tan(half fov y)
  vec4 w;    // forward
};

#ifdef __cplusplus
}  // namespace rad::gpu
#endif
#endif
