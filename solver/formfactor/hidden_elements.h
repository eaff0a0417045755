// Elements nothing can light: the floor under a block, the ceiling above a lamp that hangs just
// below it. Every one of a few cosine-distributed rays from such an element's centroid meets
// the back of a surface. Their radiosity is 0 by construction, and two things must not count
// them: a patch that has some of them shoots its power from the rest (direct_first_source.h),
// and a grid vertex they share with lit elements takes its value from the lit ones
// (solve/adaptive_display.h) - else a ring of a whole element around every contact goes dark.
#pragma once
#include <cstdint>
#include <vector>

#include "formfactor/embree_scene.h"
#include "mesh/geometry.h"

namespace rad {

// 1 per hidden element.
std::vector<uint8_t> hiddenElements(const Geometry& geometry, const EmbreeScene& embree);

}  // namespace rad
