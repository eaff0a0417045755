#version 460
#extension GL_GOOGLE_include_directive : require
// hemicube.frag for the patch draw: a patch's element is the cell of the grid that holds the
// fragment's point, found by inverting the patch's bilinear map (hemicube_patch.vert).
#include "raster_layout.h"

layout(location = 0) flat in uint vElement;
layout(location = 1) in vec2 vPoint;
layout(location = 2) flat in vec4 vEdges;
layout(location = 3) flat in vec2 vTwist;
layout(location = 4) flat in uvec4 vGrid;

#include "hemicube_item.glsl"

float cross2(vec2 a, vec2 b) { return a.x * b.y - a.y * b.x; }

// (u, v) with h = e u + f v + g u v: v solves k2 v^2 + k1 v + k0 = 0 (the root nearer [0, 1],
// from the form that stays exact where g and so k2 vanish), then u by least squares.
vec2 inverseBilinear(vec2 h, vec2 e, vec2 f, vec2 g) {
  float k2 = cross2(g, f), k1 = cross2(e, f) + cross2(h, g), k0 = cross2(h, e);
  float w = sqrt(max(k1 * k1 - 4.0 * k0 * k2, 0.0));
  float q = -0.5 * (k1 + (k1 < 0.0 ? -w : w));
  float va = k0 / q, vb = q / k2;  // k2 = 0: vb is infinite
  float v = abs(vb - 0.5) < abs(va - 0.5) ? vb : va;
  vec2 d = e + g * v;
  return vec2(dot(h - f * v, d) / dot(d, d), v);
}

void main() {
  uint id = vElement;
  if (vGrid.y != 0u) {
    vec2 uv = inverseBilinear(vPoint, vEdges.xy, vEdges.zw, vTwist);
    uvec2 n = vGrid.yz;
    uvec2 cell = uvec2(clamp(uv * vec2(n), vec2(0.0), vec2(n) - 0.5));  // truncation: floor, in the grid
    id = vGrid.x + (vGrid.w != 0u ? cell.x * n.y + cell.y : cell.y * n.x + cell.x);
  }
  writeItem(id);
}
