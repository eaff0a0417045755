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
#include "formfactor/form_factors.h"
#include "mesh/geometry.h"

namespace rad {

// 1 per hidden element.
std::vector<uint8_t> hiddenElements(const Geometry& geometry, const EmbreeScene& embree);

// The hidden part of elements that a wall crosses (the floor along a block's foot): per element
// a mask of the 8 x 8 cells of its (u, v) square (bit u + 8 v, bilinear in its corners) whose
// centres pass the same test; kAllCells for a hidden element and 0 for a lit one where no cell
// says otherwise, or where it is not a quad. The light such an element caught fell on its lit
// part, so it shoots from there (RaycastSource::setHidden): shot from the whole element, the
// rays from under the block are blocked and their power lost; an element hidden by its
// centroid would not shoot at all. Cost: 16 rays per quad element, and for those a wall may
// cross 64 more and 12 per cell found under a surface.
inline constexpr int kCellSide = 8, kElementCells = kCellSide * kCellSide;
inline constexpr uint64_t kAllCells = ~uint64_t(0);
std::vector<uint64_t> hiddenCells(const Geometry& geometry, const EmbreeScene& embree, const std::vector<uint8_t>& hidden);
// The lit share of an element's area by its cell mask.
double litFraction(uint64_t hiddenCells);

// LitParts from the hidden elements and their cells (hiddenCells; empty: all lit): the lit
// shares, the partly hidden patches, and each patch's shooting point.
LitParts litParts(const Geometry& geometry, std::vector<uint8_t> hidden, std::vector<uint64_t> cells);
// The same, the hidden elements and cells found by casting rays (hiddenElements, hiddenCells).
LitParts litParts(const Geometry& geometry, const EmbreeScene& embree);

}  // namespace rad
