#version 460
#extension GL_GOOGLE_include_directive : require
// hemicube.vert for the patch draw (raster/patch_draw.h): the same position, and for a patch's
// triangles the point in the patch's 2D frame (linear on its plane, so perspective-correct
// interpolation gives it exactly) and the patch's quad and grid, flat.
#extension GL_ARB_shader_viewport_layer_array : require
#include "raster_layout.h"

layout(location = 0) in vec3 position;
layout(location = 1) in uint element;  // an element id, or RAD_PATCH_DRAW | a PatchDraw
layout(location = 0) flat out uint vElement;
layout(location = 1) out vec2 vPoint;
layout(location = 2) flat out vec4 vEdges;
layout(location = 3) flat out vec2 vTwist;
layout(location = 4) flat out uvec4 vGrid;  // y = 0: an element's triangle

#include "hemicube_face.glsl"
layout(set = 0, binding = 1, std430) readonly buffer Patches { PatchDraw patches[]; };

void main() {
  placeOnFace(position);
  vElement = element;
  vPoint = vec2(0.0);
  vEdges = vec4(0.0);
  vTwist = vec2(0.0);
  vGrid = uvec4(0u);
  if ((element & RAD_PATCH_DRAW) != 0u) {
    PatchDraw d = patches[element & ~RAD_PATCH_DRAW];
    vec3 r = position - d.origin.xyz;
    vPoint = vec2(dot(r, d.axisX.xyz), dot(r, d.axisY.xyz));
    vEdges = d.edges;
    vTwist = d.twist.xy;
    vGrid = d.grid;
  }
}
