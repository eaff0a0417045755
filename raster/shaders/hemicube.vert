#version 460
#extension GL_GOOGLE_include_directive : require
// One instance per hemicube face: instance i draws face i % 5 of shooter i / 5 into layer i,
// with the viewport its face's draws set (hemicube_mesh.h's ViewGroup): R x R for the top
// face, R x R/2 for the upper half of a side face.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;
layout(location = 0) flat out uint vElement;

layout(set = 0, binding = 0, std430) readonly buffer Faces { FaceProjection faces[]; };

void main() {
  FaceProjection f = faces[gl_InstanceIndex];
  vec3 q = position - f.eyeNear.xyz;  // eye-relative first, so large coordinates keep precision
  gl_Position = vec4(dot(q, f.x.xyz), dot(q, f.y.xyz), f.eyeNear.w, dot(q, f.w.xyz));
  gl_Layer = gl_InstanceIndex;
  vElement = element;
}
