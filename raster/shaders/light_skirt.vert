#version 460
#extension GL_GOOGLE_include_directive : require
// Skirts in a light's views: as hemicube_skirt.vert, counting for their element only where the
// eye (the light; a point far behind the scene for a directional light) sees that element's side.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"
#include "light_view.glsl"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;
layout(location = 2) in vec4 plane0;
layout(location = 3) in vec4 plane1;
layout(location = 0) flat out uint vElement;

layout(set = 0, binding = 0, std430) readonly buffer Faces { FaceProjection faces[]; };

void main() {
  FaceProjection f = faces[gl_InstanceIndex];
  gl_Position = lightClip(f, position);
  gl_Layer = gl_InstanceIndex;
  vec3 e = f.eyeNear.xyz;
  bool seen = dot(plane0.xyz, e) + plane0.w > 0.0 && dot(plane1.xyz, e) + plane1.w > 0.0;
  vElement = seen ? element : RAD_NO_ELEMENT;
}
