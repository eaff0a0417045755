#version 460
#extension GL_GOOGLE_include_directive : require
// Row compaction: each non-zero entry of a dense fixed-point row becomes an (element, F) pair
// in that shooter's slice of the output, and the dense entry is cleared for the next batch.
// Pairs arrive in any order; the host sorts them by element.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "ff_layout.h"

layout(local_size_x = FF_COMPACT_GROUP) in;

layout(set = 0, binding = 0, std430) buffer Rows { uint64_t rows[]; };
layout(set = 0, binding = 1, std430) buffer Counts { uint counts[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Pairs { uvec2 pairs[]; };
layout(push_constant) uniform Push { CompactPush pc; };

const float kInvFixedOne = 1.0 / 1099511627776.0;  // 2^-40

void main() {
  uint shooter = gl_WorkGroupID.y;
  uint stride = gl_NumWorkGroups.x * FF_COMPACT_GROUP;
  for (uint e = gl_GlobalInvocationID.x; e < pc.numElements; e += stride) {
    uint at = shooter * pc.numElements + e;  // < 2^32: rows fit one storage buffer range
    uint64_t v = rows[at];
    if (v == 0ul) continue;
    rows[at] = 0ul;
    uint slot = atomicAdd(counts[shooter], 1u);
    pairs[at - e + slot] = uvec2(e, floatBitsToUint(float(v) * kInvFixedOne));
  }
}
