#version 460
#extension GL_GOOGLE_include_directive : require
// A light's views (light_view.glsl): instance i draws view i into layer i, all R x R.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"
#include "light_view.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;
layout(location = 0) flat out uint vElement;

layout(set = 0, binding = 0, std430) readonly buffer Faces { FaceProjection faces[]; };

void main() {
  gl_Position = lightClip(faces[gl_InstanceIndex], position);
  gl_Layer = gl_InstanceIndex;
  vElement = element;
}
