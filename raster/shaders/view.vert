#version 460
#extension GL_GOOGLE_include_directive : require
// Camera view of the solution: per-vertex radiance, Gouraud-interpolated.
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 radiance;
layout(location = 0) out vec3 vRadiance;

layout(push_constant) uniform Push { ViewPush pc; };

void main() {
  vec3 q = position - pc.eye.xyz;
  gl_Position = vec4(dot(q, pc.x.xyz), dot(q, pc.y.xyz), pc.eye.w, dot(q, pc.w.xyz));
  vRadiance = radiance;
}
