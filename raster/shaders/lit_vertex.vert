#version 460
#extension GL_GOOGLE_include_directive : require
// Camera view lit per vertex (Gouraud): the colour is computed here and interpolated, drawn with
// view.frag. Only the colour is passed on, so the rasterizer interpolates three values, not 22.
#include "raster_layout.h"
#include "lit_inputs.glsl"

layout(location = 0) out vec3 vColour;

void main() {
  gl_Position = clipPosition();
  vColour = shade(position, normalize(normal), reflectance, specular, shininess, emission, radiance);
}
