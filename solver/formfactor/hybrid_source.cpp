#include "formfactor/hybrid_source.h"
#include "base/clock.h"
#include "base/parallel.h"
#include "base/thread_priority.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>

#include <glm/geometric.hpp>

namespace rad {

namespace {

using glm::dvec3;

double distanceToSegment(const dvec3& x, const dvec3& a, const dvec3& b) {
  dvec3 ab = b - a;
  double len2 = glm::dot(ab, ab);
  double t = len2 > 0.0 ? std::clamp(glm::dot(x - a, ab) / len2, 0.0, 1.0) : 0.0;
  return glm::length(x - (a + t * ab));
}

constexpr double kTouch = 1e-6;  // x the scene diagonal: closer than this is touching

}  // namespace

double distanceToPolygon(const dvec3& x, std::span<const dvec3> polygon, const dvec3& n) {
  const size_t m = polygon.size();
  dvec3 c(0.0);
  for (const dvec3& v : polygon) c += v;
  c /= double(m);
  const double h = glm::dot(x - c, n);
  const dvec3 q = x - h * n;  // x projected onto the polygon's plane
  bool inside = true;
  for (size_t k = 0; k < m && inside; ++k)
    inside = glm::dot(glm::cross(polygon[(k + 1) % m] - polygon[k], q - polygon[k]), n) >= 0.0;
  if (inside) return std::abs(h);
  double d = INFINITY;
  for (size_t k = 0; k < m; ++k) d = std::min(d, distanceToSegment(x, polygon[k], polygon[(k + 1) % m]));
  return d;
}

HybridSource::HybridSource(FormFactorSource& hemicube, RaycastSource& raycast, const Geometry& geometry,
                           double nearField, bool keepRowSum)
    : hemicube_(hemicube),
      raycast_(raycast),
      geo_(geometry),
      nearField_(nearField),
      keepRowSum_(keepRowSum),
      flat_(flatSurfaces(geometry)),
      elementRadius_(elementRadii(geometry)) {
  for (double r : elementRadius_) maxElementRadius_ = std::max(maxElementRadius_, r);
  patchRadius_.reserve(geo_.patches.size());
  patchDiameter_.reserve(geo_.patches.size());
  for (const Patch& p : geo_.patches) {
    double diam = 0.0, radius = 0.0;
    for (uint32_t a = 0; a < p.cornerCount; ++a) {
      radius = std::max(radius, glm::length(p.corner[a] - p.centroid));
      for (uint32_t b = a + 1; b < p.cornerCount; ++b) diam = std::max(diam, glm::length(p.corner[a] - p.corner[b]));
    }
    patchRadius_.push_back(radius);
    patchDiameter_.push_back(diam);
  }
  buildGrid();
}

int HybridSource::gridCoord(int axis, double x) const {
  return std::clamp(int(std::floor((x - gridMin_[axis]) / cell_)), 0, dims_[axis] - 1);
}

// The grid's cell is half the median patch's query radius (queryRadius), so a query visits
// about 5 x 5 x 5 cells; at most kMaxDims cells a side.
void HybridSource::buildGrid() {
  constexpr int kMaxDims = 64;
  gridMin_ = geo_.boundsMin;
  const glm::dvec3 extent = geo_.boundsMax - geo_.boundsMin;
  const double longest = std::max({extent.x, extent.y, extent.z, 1e-300});
  std::vector<double> radii;
  radii.reserve(geo_.patches.size());
  for (uint32_t p = 0; p < geo_.patches.size(); ++p) radii.push_back(queryRadius(p));
  double median = longest;
  if (!radii.empty()) {
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    median = radii[radii.size() / 2];
  }
  cell_ = std::max(0.5 * median, longest / kMaxDims);
  for (int a = 0; a < 3; ++a) dims_[a] = std::clamp(int(std::ceil(extent[a] / cell_)), 1, kMaxDims);
  const size_t cells = size_t(dims_[0]) * dims_[1] * dims_[2];
  std::vector<uint32_t> cellOf(geo_.elements.size());
  gridStart_.assign(cells + 1, 0);
  for (uint32_t j = 0; j < geo_.elements.size(); ++j) {
    int c[3];
    for (int a = 0; a < 3; ++a) c[a] = gridCoord(a, geo_.elements[j].centroid[a]);
    cellOf[j] = uint32_t((size_t(c[2]) * dims_[1] + c[1]) * dims_[0] + c[0]);
    ++gridStart_[cellOf[j] + 1];
  }
  for (size_t c = 0; c < cells; ++c) gridStart_[c + 1] += gridStart_[c];
  gridElement_.resize(geo_.elements.size());
  std::vector<uint32_t> at(gridStart_.begin(), gridStart_.end() - 1);
  for (uint32_t j = 0; j < geo_.elements.size(); ++j) gridElement_[at[cellOf[j]]++] = j;
}

// How far from patch p's centroid an element's centroid may lie and still be in its near field
// (nearField's bounding-sphere test, with the largest element radius).
double HybridSource::queryRadius(uint32_t p) const {
  return patchRadius_[p] + std::max(nearField_ * patchDiameter_[p], maxElementRadius_ + kTouch * geo_.diagonal);
}

HybridSource::HybridSource(std::unique_ptr<FormFactorSource> hemicube, std::unique_ptr<RaycastSource> raycast,
                           const Geometry& geometry, double nearField, bool keepRowSum)
    : HybridSource(*hemicube, *raycast, geometry, nearField, keepRowSum) {
  ownedHemicube_ = std::move(hemicube);
  ownedRaycast_ = std::move(raycast);
}

StageTimes HybridSource::stageTimes() const {
  StageTimes t = hemicube_.stageTimes();
  t["near_field_select"] = selectSeconds_;
  t["near_field_raycast"] = raycastSeconds_;
  return t;
}

std::vector<uint32_t> HybridSource::nearField(uint32_t patchId) const {
  const Patch& p = geo_.patches[patchId];
  std::span<const dvec3> poly(p.corner, p.cornerCount);
  const double radius = patchRadius_[patchId], reach = nearField_ * patchDiameter_[patchId], touch = kTouch * geo_.diagonal;
  std::vector<uint32_t> out;
  auto test = [&](uint32_t j) {
    const Element& e = geo_.elements[j];
    if (e.surface == p.surface && flat_[p.surface]) return;  // a flat surface does not see itself
    // Bounding spheres first: most candidates are far from both thresholds.
    const double gap = glm::length(e.centroid - p.centroid) - radius;
    if (gap >= reach && gap - elementRadius_[j] > touch) return;
    bool near = distanceToPolygon(e.centroid, poly, p.normal) < reach;
    for (uint32_t k = 0; k < e.vertexCount && !near; ++k)
      near = distanceToPolygon(geo_.vertices[e.vertex[k]], poly, p.normal) <= touch;
    if (near) out.push_back(j);
  };
  // The candidates: the elements of the grid cells that the box of the query ball overlaps
  // (every element the bounding-sphere test can pass has its centroid in that ball).
  const double query = queryRadius(patchId) + 1e-9 * geo_.diagonal;
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) lo[a] = gridCoord(a, p.centroid[a] - query), hi[a] = gridCoord(a, p.centroid[a] + query);
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const size_t c = (size_t(z) * dims_[1] + y) * dims_[0] + x;
        for (uint32_t k = gridStart_[c]; k < gridStart_[c + 1]; ++k) test(gridElement_[k]);
      }
  std::sort(out.begin(), out.end());
  return out;
}

void HybridSource::computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) {
  std::vector<std::vector<uint32_t>> near(shooters.size());
  std::vector<std::vector<float>> values(shooters.size());
  std::vector<RaycastSource::NearWeights> weights(shooters.size());
  // The near field is ray-cast on the host while the device draws the hemicubes: neither reads
  // what the other makes, so the rows are those of making them one after the other. (A device
  // on the CPU, lavapipe, keeps about 1.4 of 2 cores busy drawing: the ray caster takes the rest.)
  std::future<void> nearDone = std::async(std::launch::async, [&] {
    if (raycast_.besideDeviceNice()) lowerThisThread(raycast_.besideDeviceNice());  // a thread of its own
    const double t0 = now();
    parallelFor(shooters.size(), [&](size_t s) { near[s] = nearField(shooters[s].patch); });
    const double t1 = now();
    raycast_.factors(shooters, near, values, weights);
    selectSeconds_ += t1 - t0;
    raycastSeconds_ += now() - t1;
  });
  try {
    hemicube_.computeRows(shooters, rows);
  } catch (...) {
    nearDone.wait();
    throw;
  }
  nearDone.get();
  // Merge: the hemicube's entries outside the near field, the ray-cast ones inside it.
  for (size_t s = 0; s < shooters.size(); ++s) {
    const SparseRow& h = rows[s];
    const std::vector<uint32_t>& nf = near[s];
    // With keepRowSum the far entries are scaled so the row keeps the hemicube's sum (see the
    // header): hemicube total H, its near part Hn, the ray-cast near part Rn.
    double scale = 1.0;
    if (keepRowSum_) {
      double H = 0.0, Hn = 0.0, Rn = 0.0;
      for (size_t a = 0, b = 0; a < h.element.size(); ++a) {
        H += h.factor[a];
        while (b < nf.size() && nf[b] < h.element[a]) ++b;
        if (b < nf.size() && nf[b] == h.element[a]) Hn += h.factor[a];
      }
      for (float v : values[s]) Rn += v;
      // Within a factor 2: a far field that is a sliver of the row does not absorb the rest.
      if (H - Hn > 0.0) scale = std::clamp((H - Rn) / (H - Hn), 0.5, 2.0);
    }
    SparseRow merged;
    merged.element.reserve(h.element.size() + nf.size());
    merged.factor.reserve(h.element.size() + nf.size());
    const RaycastSource::NearWeights& nw = weights[s];
    size_t a = 0, b = 0, w = 0;
    while (a < h.element.size() || b < nf.size()) {
      uint32_t ea = a < h.element.size() ? h.element[a] : UINT32_MAX, eb = b < nf.size() ? nf[b] : UINT32_MAX;
      if (eb <= ea) {
        if (values[s][b] > 0.0f) {
          if (w < nw.at.size() && nw.at[w] == b) {  // resolved over the shooter's elements
            merged.nearAt.push_back(uint32_t(merged.element.size()));
            const float* first = nw.weight.data() + w * nw.shooterElements;
            merged.nearWeight.insert(merged.nearWeight.end(), first, first + nw.shooterElements);
            merged.shooterElements = nw.shooterElements;
            merged.shooterGroup = nw.shooterGroup;
            ++w;
          }
          merged.element.push_back(eb);
          merged.factor.push_back(values[s][b]);
        }
        if (ea == eb) ++a;
        ++b;
      } else {
        float f = float(h.factor[a] * scale);
        if (f > 0.0f) {
          merged.element.push_back(ea);
          merged.factor.push_back(f);
        }
        ++a;
      }
    }
    nearEntries_ += nf.size();
    rows[s] = std::move(merged);
  }
}

}  // namespace rad
