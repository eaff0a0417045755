// The hybrid form-factor source: hemicube rows, with the entries of the receivers in the
// shooter's near field replaced by the ray-cast value. A hemicube at the shooter's centre
// measures a point-to-area factor, which is worst right beside the shooter (unit squares one
// apart: 0.2395 from the centre against the area factor 0.1998; perpendicular squares sharing
// an edge: 0.1901 against 0.2000); the ray caster integrates the shooter exactly.
//
// Near field of shooter patch i: the elements j (of other surfaces, if i's is flat) whose
// centroid is closer to i's polygon than near_field x diam(i) (diam: the largest distance
// between two of i's corners), or that touch i (a vertex of j within 1e-6 x the scene
// diagonal of i's polygon). Distances are to the polygon (its closest point), not to its
// centroid. Receivers the hemicube missed entirely are included.
//
// keepRowSum (the default) scales the remaining hemicube entries so the row keeps the
// hemicube's sum: the centre's view and the patch's view of the scene differ mostly in how
// they split it between near and far (beside a perpendicular wall the centre sees the
// touching receivers too little and the far field too much, by about as much), while the sum,
// the covered part of the hemisphere, is nearly the same. Where a shooter sees only its near
// field (nothing left to scale) the row is the ray caster's; the scale is kept within
// [0.5, 2], so a far field that is a sliver of the row does not absorb the rest. Without it the far field's excess stays and the row gains
// energy: +0.8% in a closed box (near_field 1), where rows must sum to 1. With it a closed
// box keeps B = E / (1 - rho) on average exactly, and the per-element spread shrinks from the
// hemicube's -8%..+5% to -0.6%..+1.2% (tests/raster/hybrid_test.cpp).
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
#include "formfactor/raycast_source.h"

namespace rad {

// Distance from x to a convex polygon (counter-clockwise about normal n, near-planar).
double distanceToPolygon(const glm::dvec3& x, std::span<const glm::dvec3> polygon, const glm::dvec3& n);

class HybridSource final : public FormFactorSource {
 public:
  // Uses the two sources, which must outlive it.
  HybridSource(FormFactorSource& hemicube, RaycastSource& raycast, const Geometry& geometry, double nearField,
               bool keepRowSum = true);
  // Owns them.
  HybridSource(std::unique_ptr<FormFactorSource> hemicube, std::unique_ptr<RaycastSource> raycast,
               const Geometry& geometry, double nearField, bool keepRowSum = true);

  std::string name() const override { return "hybrid"; }
  size_t preferredBatch() const override { return hemicube_.preferredBatch(); }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override;
  StageTimes stageTimes() const override;
  // The hemicube's, and receivers_occluded: near-field receivers an occluder hides (RaycastSource).
  Counters counters() const override {
    Counters c = hemicube_.counters();
    c["receivers_occluded"] += raycast_.receiversCulled();
    return c;
  }
  uint64_t rowsComputed() const override { return hemicube_.rowsComputed(); }
  size_t deviceBytes() const override { return hemicube_.deviceBytes(); }
  // A partly hidden patch's hemicube from its shooting point, its near field over its lit part.
  void setLit(const LitParts& lit) override {
    hemicube_.setLit(lit);
    raycast_.setLit(lit);
  }

  // The near field of a patch, sorted by element id.
  std::vector<uint32_t> nearField(uint32_t patch) const;
  // Row entries that took the ray-cast value so far.
  uint64_t nearEntries() const { return nearEntries_; }

 private:
  std::unique_ptr<FormFactorSource> ownedHemicube_;
  std::unique_ptr<RaycastSource> ownedRaycast_;
  FormFactorSource& hemicube_;
  RaycastSource& raycast_;
  const Geometry& geo_;
  double nearField_;
  bool keepRowSum_;
  std::vector<uint8_t> flat_;           // flatSurfaces
  std::vector<double> elementRadius_;  // largest centroid-to-vertex distance per element
  double maxElementRadius_ = 0.0;
  std::vector<double> patchRadius_, patchDiameter_;  // per patch: largest centroid-to-corner, corner-to-corner
  // Element centroids binned in a uniform grid (cell side cell_, dims_ cells a side, from
  // gridMin_), elements of cell c at gridElement_[gridStart_[c] .. gridStart_[c + 1]): nearField
  // tests the elements of the cells its reach overlaps instead of every element.
  glm::dvec3 gridMin_{0.0};
  double cell_ = 1.0;
  int dims_[3] = {1, 1, 1};
  std::vector<uint32_t> gridStart_, gridElement_;
  uint64_t nearEntries_ = 0;
  void buildGrid();
  int gridCoord(int axis, double x) const;  // the grid cell along an axis holding coordinate x
  double queryRadius(uint32_t patch) const;
  double selectSeconds_ = 0.0, raycastSeconds_ = 0.0;
};

}  // namespace rad
