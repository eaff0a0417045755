// Rows for the adaptive bake: an emitter's rows come from the ray caster, every other
// shooter's from the inner source (the hybrid, or the ray caster).
//
// Most of a scene's light arrives on the emitters' first shots, and a hemicube gives each
// receiver of a far emitter a count of pixels: 0, 1 or 2 for a 5 mm element at R = 128, which
// shows as dots and blotches however the rest is done. The ray caster integrates the emitter
// exactly at every receiver, so direct light has no aliasing at any element size, and there
// are few emitter patches, so its cost is small. The emitter rows are kept, so the direct part
// of the solution can be taken apart from the rest afterwards (directIrradiance).
//
// A patch part of which nothing can light (formfactor/hidden_elements.h: the floor under a
// block) holds its unshot power in the lit part only, but a row made for the whole patch
// spreads it over the whole: a hemicube at a centroid under the block sees the block's inside
// and the power is lost; ray-cast points under the block are blocked and the rest shoots at the
// diluted average. Such a patch shoots from where its power is (Hanrahan, Salzman & Aupperle's
// oracle, in the one case where a patch's elements differ by all they can): the inner source
// gets LitParts (setLit), so its hemicube sits at the lit part's centroid
// (LitParts::shootingPoint) and its near field is ray-cast over the lit elements and the lit
// cells of those a wall crosses (RaycastSource::setHidden). Until 2026-12-18 these patches'
// whole rows were ray-cast here: the same image error (Cornell box: RMS 1.39%), but 36 patches
// x 10,809 receivers were 95% of the ray caster's time and the adaptive bake 0.05-0.17 s slower
// on lavapipe (bench/RESULTS.md).
#pragma once
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/form_factors.h"
#include "formfactor/raycast_source.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace rad {

class DirectFirstSource final : public FormFactorSource {
 public:
  DirectFirstSource(const Scene& scene, const Geometry& geometry, std::unique_ptr<FormFactorSource> inner,
                    std::unique_ptr<RaycastSource> raycast);

  std::string name() const override { return inner_->name(); }
  size_t preferredBatch() const override { return inner_->preferredBatch(); }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override;
  StageTimes stageTimes() const override;
  Counters counters() const override;
  uint64_t rowsComputed() const override { return inner_->rowsComputed() + raycast_->rowsComputed(); }
  size_t deviceBytes() const override { return inner_->deviceBytes(); }

  size_t emitterPatches() const { return emitterRows_.size(); }
  size_t partlyHiddenPatches() const { return partlyHidden_; }
  const std::vector<uint8_t>& hidden() const { return hidden_; }
  const RaycastSource& raycast() const { return *raycast_; }
  // Per element, the irradiance its emitters' first shots delivered: sum over emitter patches
  // e of E_e F(e -> i) A_e / A_i, from the rows those shots used.
  std::vector<glm::dvec3> directIrradiance() const;
  // The first row each emitter patch shot with, for a saved state (solve/solver_state.h); a
  // resumed bake puts them back, so directIrradiance is the straight bake's.
  const std::map<uint32_t, SparseRow>& emitterRows() const { return emitterRows_; }
  void restoreEmitterRows(std::map<uint32_t, SparseRow> rows) { emitterRows_ = std::move(rows); }

 private:
  const Geometry& geo_;
  std::unique_ptr<FormFactorSource> inner_;
  std::unique_ptr<RaycastSource> raycast_;
  std::vector<uint8_t> emitter_;               // per patch: its rows are ray-cast here
  std::vector<uint8_t> hidden_;                // per element (LitParts::hidden)
  size_t partlyHidden_ = 0;
  std::vector<glm::dvec3> patchExitance_;      // per patch, area-weighted emission
  std::map<uint32_t, SparseRow> emitterRows_;  // the first row each emitter patch shot with
};

}  // namespace rad
