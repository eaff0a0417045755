#version 460
#extension GL_GOOGLE_include_directive : require
// Delta form factors: every item-buffer pixel adds its fixed-point weight to the row entry of
// the element it shows. Integer atomics make the sum independent of execution order.
//
// Each invocation takes a run of FF_RUN pixels along a row and adds the weights of neighbours
// that show the same element before one atomic for them: the sum is the same integer (uint64
// addition is associative), with fewer atomics and invocations, which lavapipe pays for one
// lane at a time. The dispatch covers half layers, 6 per shooter (the top face's two halves,
// then the four side faces, which are only R/2 rows high), so no invocation falls below a
// side face's horizon.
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
  uint shooter = g.z / 6u, part = g.z % 6u;
  if (shooter * 5u >= pc.layers) return;
  uint half_ = pc.R / 2u;
  uint face = part < 2u ? 0u : part - 1u;
  uint y = g.y + (part == 1u ? half_ : 0u);
  if (y >= (part == 1u ? pc.R : half_)) return;  // side faces: only above the horizon
  uint layer = shooter * 5u + face;
  uint base = (face == 0u ? 0u : pc.R * pc.R) + y * pc.R;
  uint64_t rowBase = uint64_t(shooter) * pc.numElements;
  uint run = 0xFFFFFFFFu;  // the element of the pixels summed so far (none yet)
  uint64_t sum = 0ul;
  for (uint x = g.x * FF_RUN; x < min(pc.R, (g.x + 1u) * FF_RUN); ++x) {
    uint id = imageLoad(items, ivec3(x, y, layer)).x;
    if (id != run) {
      if (run < pc.numElements) atomicAdd(rows[uint(rowBase) + run], sum);
      run = id;
      sum = 0ul;
    }
    sum += weights[base + x];
  }
  if (run < pc.numElements) atomicAdd(rows[uint(rowBase) + run], sum);
}
