#version 460
#extension GL_GOOGLE_include_directive : require
// Camera view lit per pixel, the normal interpolated. Backs of one-sided polygons are black, as
// in view.frag.
#include "raster_layout.h"

layout(location = 0) in vec3 vPosition;
layout(location = 1) in vec3 vNormal;
layout(location = 2) in vec3 vRadiance;
layout(location = 3) flat in vec3 vReflectance;
layout(location = 4) flat in vec3 vSpecular;
layout(location = 5) flat in float vShininess;
layout(location = 6) flat in vec3 vEmission;
layout(location = 0) out vec4 outColor;

layout(push_constant) uniform Push { LitPush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Lights { ViewLight lights[]; };

#include "shade.glsl"

void main() {
  outColor = gl_FrontFacing
                 ? vec4(shade(vPosition, normalize(vNormal), vReflectance, vSpecular, vShininess, vEmission, vRadiance), 1.0)
                 : vec4(0.0, 0.0, 0.0, 1.0);
}
