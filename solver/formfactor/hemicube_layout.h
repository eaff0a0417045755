// What the hemicube's C++ (solver/, compute/, raster/) and GLSL (compute/ and raster/ shaders)
// must agree on, written once: the no-element sentinel and a face's projection. Plain C/GLSL
// so that both can include it; the shader builds list it as a dependency.
#ifndef RAD_HEMICUBE_LAYOUT_H
#define RAD_HEMICUBE_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/vec4.hpp>
namespace rad::gpu {
using uint = uint32_t;
using vec4 = glm::vec4;
#endif

// Item-buffer value for "no element here" (sky, the back of a one-sided polygon, a skirt seen
// from where it does not count).
#define RAD_NO_ELEMENT 0xFFFFFFFFu

// One face's projection as the vertex shader applies it to q = p - eye (eye-relative first, so
// large coordinates keep precision): clip = (dot(q, x.xyz), dot(q, y.xyz), near, dot(q, w.xyz)).
// Reverse-Z with an infinite far plane (depth = near / distance), so depth precision is
// relative to the scene. The cluster culler tests boxes against the same frustum:
// -w <= x <= w, -w <= y <= w, w >= near.
struct FaceProjection {
  vec4 eyeNear;  // xyz: eye, w: near plane distance
  vec4 x;
  vec4 y;
  vec4 w;
};

#ifdef __cplusplus
}  // namespace rad::gpu
namespace rad {
using gpu::FaceProjection;
}  // namespace rad
#endif
#endif
