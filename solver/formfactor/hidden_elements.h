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

// The hidden part of lit elements that a wall crosses (the floor along a block's foot): per
// element a mask of the 4 x 4 cells of its (u, v) square (bit u + 4 v, bilinear in its corners)
// whose centres pass the same test; quads only, 0 for hidden elements, triangles and elements
// with no hidden cell or only hidden ones. Such an element's light was caught by its lit part
// only, so it shoots from there (RaycastSource::setHidden): shot from the whole element, the
// rays from under the block are blocked and their power lost.
inline constexpr int kElementCells = 16;
std::vector<uint16_t> hiddenCells(const Geometry& geometry, const EmbreeScene& embree, const std::vector<uint8_t>& hidden);
// The lit share of an element's area by its cell mask.
double litFraction(uint16_t hiddenCells);

}  // namespace rad
