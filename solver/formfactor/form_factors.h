// The interface a form-factor source implements (the hemicube rasterizer in raster/, the
// Embree ray caster in solver/): rows of form factors from a batch of shooter patches.
#pragma once
#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

namespace rad {

// F(patch -> element) for the elements that receive anything, sorted by element id.
inline constexpr uint32_t kMaxShooterGroups = 16;  // 4 x 4

struct SparseRow {
  std::vector<uint32_t> element;
  std::vector<float> factor;
  // Near receivers resolved over the shooter's elements (ray-cast rows of the adaptive bake):
  // entry nearAt[n] (an index into element/factor, ascending) receives the power
  //   P = sum_e nearWeight[n * shooterElements + e] * (unshot B_e * A_e)
  // over the patch's elements e instead of the patch's whole unshot power, so a near receiver
  // sees the shooter's bright and dark parts where they are (Hanrahan, Salzman & Aupperle 1991:
  // refine the shooter where its receivers are near). The weights are 1 on average: for a
  // uniform unshot B they give the patch's power.
  // shooterElements is the number of weights per entry: the patch's elements, or, for a patch
  // of more than kMaxShooterGroups elements, groups of them (shooterGroup[e]: the group of the
  // patch's element e; empty: one group per element), which bounds rows' memory and the work
  // at small elements.
  std::vector<uint32_t> nearAt;
  std::vector<float> nearWeight;
  uint32_t shooterElements = 0;
  std::vector<uint8_t> shooterGroup;

  size_t bytes() const {
    return element.capacity() * sizeof(uint32_t) + factor.capacity() * sizeof(float) +
           nearAt.capacity() * sizeof(uint32_t) + nearWeight.capacity() * sizeof(float) + shooterGroup.capacity();
  }
  double sum() const {
    double s = 0.0;
    for (float f : factor) s += f;
    return s;
  }
};

struct ShooterRequest {
  uint32_t patch = 0;
  uint64_t seed = 0;  // drives the random parts (hemicube rotation, sample jitter)
};

// Seconds spent per stage, summed over all calls, e.g. "raster_gpu", "accumulate_gpu",
// "readback", "submit_wait". Device stages come from timestamp queries.
using StageTimes = std::map<std::string, double>;
// Counts a source keeps, summed over all calls (e.g. the hemicube's triangles drawn).
using Counters = std::map<std::string, uint64_t>;

// What anything can light (formfactor/hidden_elements.h, litParts): the floor under a block is
// hidden, and a patch part of which is shoots its power from the rest.
struct LitParts {
  std::vector<uint8_t> hidden;   // per element: 1 where nothing can light it
  std::vector<uint64_t> cells;   // per element: its hidden cells (hiddenCells)
  std::vector<double> share;     // per element: the lit share of its area (litFraction of its cells)
  // Per patch: where a shot estimated at one point (a hemicube, a receiver's point-to-point
  // factor) leaves from: the centroid of its lit part, or, where that lies on a hidden part (an
  // L-shaped lit part), the nearest wholly lit element's centroid (else lit cell's centre); the
  // patch's centroid where all is lit or nothing is.
  std::vector<glm::dvec3> shootingPoint;
  // Per patch: 1 where some but not all of its area is lit.
  std::vector<uint8_t> partlyHidden;
};

class FormFactorSource {
 public:
  virtual ~FormFactorSource() = default;
  virtual std::string name() const = 0;
  // How many shooters one call should ideally get.
  virtual size_t preferredBatch() const = 0;
  // rows.size() == shooters.size(); rows[i] is overwritten.
  virtual void computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) = 0;
  virtual StageTimes stageTimes() const { return {}; }
  virtual Counters counters() const { return {}; }
  // Hemicubes (or ray-cast rows) computed so far.
  virtual uint64_t rowsComputed() const = 0;
  // Device memory held (buffers and images), 0 for CPU sources.
  virtual size_t deviceBytes() const { return 0; }
  // What of the scene anything can light (LitParts), for the sources that shoot a partly hidden
  // patch from its lit part; the adaptive bake's DirectFirstSource hands it on.
  virtual void setLit(const LitParts&) {}
};

}  // namespace rad
