#version 460
#extension GL_GOOGLE_include_directive : require
// Skirts (hemicube_source.h), drawn like hemicube.vert's triangles but counting for their
// element only when the eye is where that element's surface is seen from: in front of it
// (plane 0) and on its side of the edge the skirt hangs from (plane 1). From anywhere else
// (the room next door) a skirt is an occluder that shows no element.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;
layout(location = 2) in vec4 plane0;
layout(location = 3) in vec4 plane1;
layout(location = 0) flat out uint vElement;

#include "hemicube_face.glsl"

void main() {
  FaceProjection f = placeOnFace(position);
  vec3 e = f.eyeNear.xyz;
  bool seen = dot(plane0.xyz, e) + plane0.w > 0.0 && dot(plane1.xyz, e) + plane1.w > 0.0;
  vElement = seen ? element : RAD_NO_ELEMENT;
}
