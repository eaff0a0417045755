#version 460
#extension GL_GOOGLE_include_directive : require
// ff_accumulate.comp for views whose every pixel has a weight of its own (a light's cube of six
// full faces, or its one orthographic view: raster/light_source.h): the weight table holds
// `faces` layers of R x R, and each pixel adds its fixed-point weight to its element's entry.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_int64 : require
#include "ff_layout.h"

layout(local_size_x = FF_TILE, local_size_y = FF_TILE, local_size_z = 1) in;

layout(set = 0, binding = 0, r32ui) uniform readonly uimage2DArray items;
layout(set = 0, binding = 1, std430) readonly buffer Weights { uint64_t weights[]; };
layout(set = 0, binding = 2, std430) buffer Rows { uint64_t rows[]; };
layout(push_constant) uniform Push { AccumulatePush pc; };

void main() {
  uvec3 g = gl_GlobalInvocationID;
  if (g.x >= pc.R || g.y >= pc.R || g.z >= pc.layers) return;
  uint id = imageLoad(items, ivec3(g)).x;
  if (id >= pc.numElements) return;
  uint face = g.z % pc.faces;
  uint64_t w = weights[(face * pc.R + g.y) * pc.R + g.x];
  if (w != 0ul) atomicAdd(rows[(g.z / pc.faces) * pc.numElements + id], w);
}
