#version 460
#extension GL_GOOGLE_include_directive : require
// Camera view lit per pixel (Phong shading): position, normal and radiance interpolated for
// lit_pixel.frag, the material (the same at a triangle's three vertices) flat.
#include "raster_layout.h"
#include "lit_inputs.glsl"

layout(location = 0) out vec3 vPosition;
layout(location = 1) out vec3 vNormal;
layout(location = 2) out vec3 vRadiance;
layout(location = 3) flat out vec3 vReflectance;
layout(location = 4) flat out vec3 vSpecular;
layout(location = 5) flat out float vShininess;
layout(location = 6) flat out vec3 vEmission;

void main() {
  gl_Position = clipPosition();
  vPosition = position;
  vNormal = normal;
  vRadiance = radiance;
  vReflectance = reflectance;
  vSpecular = specular;
  vShininess = shininess;
  vEmission = emission;
}
