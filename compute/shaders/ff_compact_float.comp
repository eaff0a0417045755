#version 460
#extension GL_GOOGLE_include_directive : require
// Row compaction for the float rows of ff_accumulate_float.comp: as ff_compact.comp, but the
// dense entries are already form factors.
#include "ff_layout.h"

layout(local_size_x = FF_COMPACT_GROUP) in;

layout(set = 0, binding = 0, std430) buffer Rows { float rows[]; };
layout(set = 0, binding = 1, std430) buffer Counts { uint counts[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Pairs { uvec2 pairs[]; };
layout(push_constant) uniform Push { CompactPush pc; };

void main() {
  uint shooter = gl_WorkGroupID.y;
  uint stride = gl_NumWorkGroups.x * FF_COMPACT_GROUP;
  for (uint e = gl_GlobalInvocationID.x; e < pc.numElements; e += stride) {
    uint at = shooter * pc.numElements + e;
    float v = rows[at];
    if (v == 0.0) continue;
    rows[at] = 0.0;
    uint slot = atomicAdd(counts[shooter], 1u);
    pairs[at - e + slot] = uvec2(e, floatBitsToUint(v));
  }
}
