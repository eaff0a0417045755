#version 460
#extension GL_GOOGLE_include_directive : require
// Camera view with local lighting: lit here per vertex (Gouraud), or passed on for lit.frag.
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 radiance;
layout(location = 3) in vec3 reflectance;
layout(location = 4) in vec3 specular;
layout(location = 5) in float shininess;
layout(location = 6) in vec3 emission;  // radiance the material emits, E / pi

layout(location = 0) out vec3 vColour;
layout(location = 1) out vec3 vPosition;
layout(location = 2) out vec3 vNormal;
layout(location = 3) out vec3 vRadiance;
layout(location = 4) flat out vec3 vReflectance;
layout(location = 5) flat out vec3 vSpecular;
layout(location = 6) flat out float vShininess;
layout(location = 7) flat out vec3 vEmission;

layout(push_constant) uniform Push { LitPush pc; };
layout(std430, set = 0, binding = 0) readonly buffer Lights { ViewLight lights[]; };

#include "shade.glsl"

void main() {
  vec3 q = position - pc.view.eye.xyz;
  gl_Position = vec4(dot(q, pc.view.x.xyz), dot(q, pc.view.y.xyz), pc.view.eye.w, dot(q, pc.view.w.xyz));
  vPosition = position;
  vNormal = normal;
  vRadiance = radiance;
  vReflectance = reflectance;
  vSpecular = specular;
  vShininess = shininess;
  vEmission = emission;
  vColour = (pc.flags.x & RAD_SHADE_PER_PIXEL) != 0u
                ? vec3(0.0)
                : shade(position, normalize(normal), reflectance, specular, shininess, emission, radiance);
}
