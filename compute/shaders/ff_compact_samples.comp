#version 460
#extension GL_GOOGLE_include_directive : require
// Row compaction for shooters of pc.samples hemicubes each (solver.hemicube_samples > 1): a
// shooter's dense rows are summed here, before the readback, so S times fewer entries come
// back. Each sample becomes the float ff_compact.comp would have written for it (the same
// expression, so the same rounding whatever the driver's conversion does), decoded exactly
// back to 2^-40 units; the exact integer sum of those goes back (element, low, high), so the
// host's float(sum / S) is bit for bit the average it would have made of the S compact rows.
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "ff_layout.h"

layout(local_size_x = FF_COMPACT_GROUP) in;

layout(set = 0, binding = 0, std430) buffer Rows { uint64_t rows[]; };
layout(set = 0, binding = 1, std430) buffer Counts { uint counts[]; };
layout(set = 0, binding = 2, std430) writeonly buffer Triples { uint words[]; };
layout(push_constant) uniform Push { CompactPush pc; };

const float kInvFixedOne = 1.0 / 1099511627776.0;  // 2^-40, as in ff_compact.comp

// A positive normal float that is an integer number of 2^-40 units, as that integer.
uint64_t units(uint bits) {
  uint64_t mantissa = uint64_t((bits & 0x7FFFFFu) | 0x800000u);
  int shift = int((bits >> 23) & 0xFFu) - 127 - 23 + 40;
  return shift >= 0 ? mantissa << shift : mantissa >> (-shift);  // exact either way
}

void main() {
  uint shooter = gl_WorkGroupID.y;
  uint stride = gl_NumWorkGroups.x * FF_COMPACT_GROUP;
  for (uint e = gl_GlobalInvocationID.x; e < pc.numElements; e += stride) {
    uint64_t sum = 0ul;
    for (uint k = 0u; k < pc.samples; ++k) {
      uint at = (shooter * pc.samples + k) * pc.numElements + e;  // < 2^32: as in ff_compact.comp
      uint64_t v = rows[at];
      if (v == 0ul) continue;
      rows[at] = 0ul;
      sum += units(floatBitsToUint(float(v) * kInvFixedOne));
    }
    if (sum == 0ul) continue;
    uint slot = atomicAdd(counts[shooter], 1u);
    uint at = 3u * (shooter * pc.numElements + slot);  // 12 bytes per entry: fits the pair buffer for S >= 2
    words[at] = e;
    words[at + 1u] = uint(sum);
    words[at + 2u] = uint(sum >> 32);
  }
}
