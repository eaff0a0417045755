// Layouts and limits shared by the C++ host code and the GLSL kernels (niagara's config.h
// idea): a change here rebuilds both sides.
#ifndef RAD_FF_LAYOUT_H
#define RAD_FF_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
namespace rad::gpu {
using uint = uint32_t;
#endif

// Item-buffer value for "no element here" (sky, or the back of a one-sided polygon).
#define FF_NO_ELEMENT 0xFFFFFFFFu
// Accumulation runs in FF_TILE x FF_TILE workgroups over each hemicube layer.
#define FF_TILE 16
// Compaction: one invocation per element, FF_COMPACT_GROUP per workgroup.
#define FF_COMPACT_GROUP 256
#define FF_MAX_GROUPS_X 65535u

struct AccumulatePush {
  uint R;            // hemicube resolution
  uint numElements;  // row length
  uint layers;       // 5 per shooter
  uint pad;
};

struct CompactPush {
  uint numElements;
  uint shooters;
  uint pad0;
  uint pad1;
};

#ifdef __cplusplus
}  // namespace rad::gpu
#endif
#endif
