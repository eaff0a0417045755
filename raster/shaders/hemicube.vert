#version 460
#extension GL_GOOGLE_include_directive : require
// The scene's triangles into the faces of a batch (hemicube_face.glsl), tagged with their element.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;
layout(location = 0) flat out uint vElement;

#include "hemicube_face.glsl"

void main() {
  placeOnFace(position);
  vElement = element;
}
