#version 460
#extension GL_GOOGLE_include_directive : require
// The order-dependent twin of ff_accumulate.comp, kept only to measure what determinism costs:
// every pixel adds its delta form factor to its element's entry with a float atomicAdd
// (VK_EXT_shader_atomic_float). Float addition is not associative, so the sums depend on the
// order the device runs the invocations in: rows differ in their last bits from run to run.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#extension GL_EXT_shader_atomic_float : require
#include "ff_layout.h"

layout(local_size_x = FF_TILE, local_size_y = FF_TILE, local_size_z = 1) in;

layout(set = 0, binding = 0, r32ui) uniform readonly uimage2DArray items;
layout(set = 0, binding = 1, std430) readonly buffer Weights { uint64_t weights[]; };
layout(set = 0, binding = 2, std430) buffer Rows { float rows[]; };
layout(push_constant) uniform Push { AccumulatePush pc; };

const float kInvFixedOne = 1.0 / 1099511627776.0;  // 2^-40: the same weights, as fractions

void main() {
  uvec3 g = gl_GlobalInvocationID;
  if (g.x >= pc.R || g.y >= pc.R || g.z >= pc.layers) return;
  uint face = g.z % 5u;
  uint shooter = g.z / 5u;
  if (face != 0u && g.y >= pc.R / 2u) return;  // side faces: only above the horizon
  uint id = imageLoad(items, ivec3(g)).x;
  if (id >= pc.numElements) return;
  uint index = (face == 0u ? 0u : pc.R * pc.R) + g.y * pc.R + g.x;
  atomicAdd(rows[shooter * pc.numElements + id], float(weights[index]) * kInvFixedOne);
}
