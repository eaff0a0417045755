// Receiver-side split of hemicube rows for elements smaller than a pixel's footprint (issue 11;
// Wallace, Elmquist & Haines 1989: the shooter's factor to a receiver taken analytically,
// visibility from the item buffer).
//
// A hemicube counts pixels: an element a sixteenth of a pixel's footprint gets 0 or 1 of them
// from a shooter, so its factor is 0 or 16 times its share, and what it ends with depends on
// how the pixel grid happened to fall. This source keeps the hemicube's sum over each receiving
// surface (the covered part of the hemisphere, which the pixel count measures well) and splits
// it over the surface's elements by their analytic point-to-element factors from the shooter's
// centre (a partly hidden patch's shooting point, LitParts), cos_s cos_r A / (pi r^2) times the
// element's lit share (setLit: 0 for hidden elements, the lit cells' share for those a wall
// crosses), among the elements the hemicube
// saw: those that caught a pixel, and those within one pixel footprint of one (footprint at
// distance r: r x 2/R / sqrt(cos_r)) but not within 3/4 of a footprint of a facing element
// that no pixel came near (a shadow), found by spreading over the surface's element adjacency.
// Visibility is so taken at the hemicube's resolution, the split below it; the row's sum per
// surface is the hemicube's (to float rounding), so power is conserved as before.
//
// The adaptive bake wraps its hemicube rows in it where elements catch less than a pixel at the
// scene's scale (splitsReceivers), the same test that turns on the display's smoothing.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "formfactor/form_factors.h"
#include "mesh/geometry.h"

namespace rad {

// Elements smaller than a hemicube pixel's footprint at the scene's scale (diagonal / R).
inline bool splitsReceivers(double diagonal, int resolution, double elementSize) {
  return elementSize > 0.0 && elementSize < diagonal / double(resolution);
}

class ReceiverSplitSource final : public FormFactorSource {
 public:
  ReceiverSplitSource(std::unique_ptr<FormFactorSource> hemicube, const Geometry& geometry, int resolution);

  std::string name() const override { return inner_->name(); }
  size_t preferredBatch() const override { return inner_->preferredBatch(); }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override;
  StageTimes stageTimes() const override;
  Counters counters() const override { return inner_->counters(); }
  uint64_t rowsComputed() const override { return inner_->rowsComputed(); }
  size_t deviceBytes() const override { return inner_->deviceBytes(); }

  // Weights each element's analytic factor by its lit share (hidden elements get none; 1 until
  // set), taken from the shooter's shooting point; and hands it on to the hemicube.
  void setLit(const LitParts& lit) override {
    lit_ = lit.share;
    from_ = lit.shootingPoint;
    inner_->setLit(lit);
  }

  // One row split (public for tests): `row` holds the hemicube's entries of shooter `patch`.
  SparseRow split(uint32_t patch, const SparseRow& row, std::vector<int32_t>& nearest) const;

 private:
  std::unique_ptr<FormFactorSource> inner_;
  const Geometry& geo_;
  double pixel_;                                  // a top-face pixel's side at unit distance: 2 / R
  std::vector<double> lit_;
  std::vector<glm::dvec3> from_;                  // per patch: LitParts::shootingPoint; empty: centroids
  uint32_t surfaces_ = 0;
  std::vector<uint32_t> neighbourStart_, neighbour_;  // elements sharing a vertex, same surface
  double seconds_ = 0.0;
};

}  // namespace rad
