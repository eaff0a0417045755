// The ray-cast form-factor source (Embree, CPU only): for a shooter patch i and each receiver
// element j, the exact unoccluded factor from j's centroid to i's polygon (Lambert's
// point-to-polygon formula) times the visible fraction of i seen from j (shadow rays between
// stratified points on j and on i), turned into the shooting row by reciprocity:
//   F(i -> j) = F(dA_j -> A_i) * V_ij * A_j / A_i.
// It integrates the shooter exactly, so it has no hemicube aliasing and none of the hemicube's
// near-field error (a point-to-area factor at the shooter's centre): it is the reference the
// raster path is judged against.
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/embree_scene.h"
#include "formfactor/form_factors.h"
#include "formfactor/occluders.h"
#include "mesh/geometry.h"

namespace rad {

// Unoccluded form factor from a differential area at p with unit normal n to a polygon
// (Lambert 1760): F = |sum_k theta_k n . unit(R_k x R_k+1)| / (2 pi), R_k = polygon[k] - p,
// theta_k the angle between R_k and R_k+1. The polygon is first clipped to the half-space in
// front of p's tangent plane, so a polygon that crosses the horizon counts only its visible
// part; a vertex within 1e-12 (relative) of the plane counts as on it. Either orientation.
double pointToPolygonFactor(const glm::dvec3& p, const glm::dvec3& n, std::span<const glm::dvec3> polygon);

// The same for a union of polygons of one plane, all wound the same way, given by the edges of
// its contour (each piece's edges, those two pieces share cancelled; runs along a line may be
// merged), which p's tangent plane may cut: equal, up to rounding, to the sum of
// pointToPolygonFactor over the pieces, at the cost of the contour's edges (a partly hidden
// patch of the Cornell box: 29 pieces on average against 16 edges).
double pointToContourFactor(const glm::dvec3& p, const glm::dvec3& n,
                            const std::vector<std::pair<glm::dvec3, glm::dvec3>>& contour);

// Per surface: 1 when all its elements face the same way (within 2.6 degrees, either side),
// so its elements cannot see each other (a polygon, or a flat mesh) and pairs within it are
// skipped; 0 for curved surfaces (a sphere sees itself).
std::vector<uint8_t> flatSurfaces(const Geometry& geometry);

struct RaycastOptions {
  int shadowRays = 16;  // shadow rays per receiver, between stratified points of it and the shooter
  unsigned threads = 0;  // 0: every core
  RayBatching batching = RayBatching::Packet16;
  // Receivers within kNearWeightReach shooter diameters also get the shooter's factor split
  // over its elements (SparseRow::nearWeight): the adaptive bake's element-wise near field.
  bool elementWeights = false;
  // false (the effect plan: nothing can block anything): no shadow rays, visibility 1.
  bool occlusion = true;
  // Receivers that a large convex occluder hides from the whole shooter get 0 without shadow
  // rays (formfactor/occluders.h: exact, the rays would all be blocked).
  bool occluderCulling = true;
  // Where rows are ray-cast on host threads while a device on the same cores (lavapipe) draws
  // others (hybrid_source.h, direct_first_source.h): those threads' nice value goes up by this,
  // so the device's threads, a chain its queue thread feeds, take the cores first and the rays
  // fill what they leave (at one priority they share the cores with the queue thread, which the
  // rasterizer threads wait on). 0: the same priority.
  int besideDeviceNice = 0;
};
inline constexpr double kNearWeightReach = 1.0;

class RaycastSource final : public FormFactorSource {
 public:
  RaycastSource(const Geometry& geometry, const RaycastOptions& options);
  ~RaycastSource() override;

  std::string name() const override { return "raycast"; }
  size_t preferredBatch() const override { return 4; }
  void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) override;
  StageTimes stageTimes() const override;
  uint64_t rowsComputed() const override { return rows_; }
  // Receivers found hidden by an occluder (no shadow rays cast), over all rows so far.
  uint64_t receiversCulled() const { return culled_.load(std::memory_order_relaxed); }

  // F(shooter -> receivers[k]) into out[k] (0 where j cannot see the shooter), for each
  // shooter of the batch: the near-field values of the hybrid source. With elementWeights,
  // weights[s] gets SparseRow's near entries of those receivers (nearAt indexes receivers[s]).
  struct NearWeights {
    std::vector<uint32_t> at;
    std::vector<float> weight;
    uint32_t shooterElements = 0;
    std::vector<uint8_t> shooterGroup;  // as SparseRow's
  };
  void factors(std::span<const ShooterRequest> shooters, std::span<const std::vector<uint32_t>> receivers,
               std::span<std::vector<float>> out, std::span<NearWeights> weights = {});

  const EmbreeScene& embree() const { return *embree_; }
  bool occlusion() const { return opt_.occlusion; }
  int besideDeviceNice() const { return opt_.besideDeviceNice; }
  // Elements nothing can light and the hidden cells of lit ones (formfactor/hidden_elements.h;
  // cells may be empty): a patch with some shoots from the rest only, its power spread over
  // their area (their union is the shooter).
  void setHidden(std::vector<uint8_t> hidden, std::vector<uint64_t> cells = {}) {
    hidden_ = std::move(hidden);
    hiddenCells_ = std::move(cells);
  }
  void setLit(const LitParts& lit) override { setHidden(lit.hidden, lit.cells); }

 private:
  struct Shooter;
  Shooter prepare(const ShooterRequest& r) const;
  glm::dvec3 shooterPoint(const Shooter& s, double u, double v, double& jacobian) const;
  // Shooter::lit and the lit area, from hidden_ and hiddenCells_.
  void litPieces(Shooter& s) const;
  // Element id's hidden cells (hidden_elements.h): from hiddenCells_, else all or none by hidden_.
  uint64_t hiddenMask(uint32_t id) const {
    return !hiddenCells_.empty() ? hiddenCells_[id] : !hidden_.empty() && hidden_[id] ? ~uint64_t(0) : uint64_t(0);
  }
  // F(i -> j) for one receiver, shadow rays included.
  double factor(const Shooter& s, uint32_t j, std::vector<WorldRay>& rays, std::vector<double>& weight,
                std::vector<uint8_t>& blocked) const;
  // factor(), and with elementWeights on, a receiver within reach gets the shooter's factor
  // split over its elements into `near` (SparseRow::nearWeight's units): isNear true.
  double factorNear(const Shooter& s, uint32_t j, std::vector<WorldRay>& rays, std::vector<double>& weight,
                    std::vector<uint8_t>& blocked, std::vector<float>& near, bool& isNear) const;
  // The unoccluded factor from receiver j's centroid to each group of the shooter's elements
  // (SparseRow::shooterGroup; 0 for hidden ones), normalised into SparseRow::nearWeight's
  // units, into w (the shooter's group count).
  void elementWeights(const Shooter& s, const Element& receiver, float* w) const;
  // The shooter's element groups: one per element, or 4 x 4 by position on a quad patch of more
  // than kMaxShooterGroups elements.
  void groupElements(Shooter& s) const;

  const Geometry& geo_;
  RaycastOptions opt_;
  std::unique_ptr<EmbreeScene> embree_;
  std::vector<uint8_t> flat_;  // flatSurfaces
  std::vector<ConvexOccluder> occluders_;  // findOccluders; empty: culling off
  mutable std::atomic<uint64_t> culled_{0};
  std::vector<uint8_t> hidden_;  // per element; empty: none
  std::vector<uint64_t> hiddenCells_;  // per element; empty: none
  struct Cell {
    double u, v, du, dv, area;  // a stratum of the unit square
  };
  std::vector<Cell> cells_;  // shadowRays strata, for the shooter's and the receiver's points
  unsigned threads_ = 1;
  uint64_t rows_ = 0;
  double seconds_ = 0.0, buildSeconds_ = 0.0;
};

}  // namespace rad
