// Layouts and limits shared by the C++ host code and the GLSL kernels (niagara's config.h
// idea): a change here rebuilds both sides.
#ifndef RAD_FF_LAYOUT_H
#define RAD_FF_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
namespace rad::gpu {
using uint = uint32_t;
#endif

// Accumulation runs in FF_TILE x FF_TILE workgroups over each hemicube layer.
#define FF_TILE 16
// ff_accumulate.comp: pixels per invocation, along a row.
#define FF_RUN 8
// Compaction: one invocation per element, FF_COMPACT_GROUP per workgroup.
#define FF_COMPACT_GROUP 256

struct AccumulatePush {
  uint R;            // hemicube resolution
  uint numElements;  // row length
  uint layers;       // 5 per shooter (hemicubes); `faces` per shooter (ff_accumulate_pixels.comp)
  uint faces;        // ff_accumulate_pixels.comp: full R x R layers per shooter; 0 elsewhere
};

struct CompactPush {
  uint numElements;
  uint shooters;  // rows to compact
  uint samples;   // dense rows summed into each (ff_compact_samples.comp; 1 elsewhere)
  uint pad;
};

#ifdef __cplusplus
}  // namespace rad::gpu
#endif
#endif
