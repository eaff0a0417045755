#include "formfactor/receiver_split.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

#include "base/clock.h"
#include "base/parallel.h"

namespace rad {

namespace {

using glm::dvec3;

// Footprints at grazing receivers are long and thin: the reach is kept within 1 / sqrt(0.1).
constexpr double kMinCosine = 0.1;
// What a shadow takes back of the dilation, in footprints (see split).
constexpr double kErode = 0.75;

}  // namespace

ReceiverSplitSource::ReceiverSplitSource(std::unique_ptr<FormFactorSource> hemicube, const Geometry& geometry,
                                         int resolution)
    : inner_(std::move(hemicube)), geo_(geometry), pixel_(2.0 / double(resolution)) {
  for (const Element& e : geo_.elements) surfaces_ = std::max(surfaces_, e.surface + 1);
  // Elements by vertex, then each element's neighbours: those sharing a vertex with it.
  std::vector<uint32_t> start(geo_.vertices.size() + 1, 0), byVertex;
  for (const Element& e : geo_.elements)
    for (uint32_t k = 0; k < e.vertexCount; ++k) ++start[e.vertex[k] + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  byVertex.resize(start.back());
  std::vector<uint32_t> fill(start.begin(), start.end() - 1);
  for (uint32_t i = 0; i < geo_.elements.size(); ++i)
    for (uint32_t k = 0; k < geo_.elements[i].vertexCount; ++k) byVertex[fill[geo_.elements[i].vertex[k]]++] = i;
  neighbourStart_.push_back(0);
  std::vector<uint32_t> mine;
  for (uint32_t i = 0; i < geo_.elements.size(); ++i) {
    mine.clear();
    const Element& e = geo_.elements[i];
    for (uint32_t k = 0; k < e.vertexCount; ++k)
      for (uint32_t a = start[e.vertex[k]]; a < start[e.vertex[k] + 1]; ++a)
        if (byVertex[a] != i && geo_.elements[byVertex[a]].surface == e.surface) mine.push_back(byVertex[a]);
    std::sort(mine.begin(), mine.end());
    mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
    neighbour_.insert(neighbour_.end(), mine.begin(), mine.end());
    neighbourStart_.push_back(uint32_t(neighbour_.size()));
  }
}

StageTimes ReceiverSplitSource::stageTimes() const {
  StageTimes t = inner_->stageTimes();
  t["receiver_split"] = seconds_;
  return t;
}

SparseRow ReceiverSplitSource::split(uint32_t patchId, const SparseRow& row, std::vector<int32_t>& nearest) const {
  if (!row.nearAt.empty()) return row;  // not a hemicube row
  const Patch& p = geo_.patches[patchId];
  const dvec3& origin = from_.empty() ? p.centroid : from_[patchId];
  // The elements reached (nearest[j]: the index of element j here, -1 if not reached): their
  // analytic factor (0 where they face away or are hidden) and squared footprint.
  std::vector<uint32_t> element;
  std::vector<double> factor, reach2;
  auto reach = [&](uint32_t j) {
    const Element& e = geo_.elements[j];
    const dvec3 d = e.centroid - origin;
    const double r2 = glm::dot(d, d), r = std::sqrt(r2);
    const double cs = glm::dot(d, p.normal) / r, cr = -glm::dot(d, e.normal) / r;
    const double lit = lit_.empty() ? 1.0 : lit_[j];
    const bool faces = cs > 0.0 && cr > 0.0 && lit > 0.0;
    nearest[j] = int32_t(element.size());
    element.push_back(j);
    factor.push_back(faces ? lit * cs * cr * e.area / (M_PI * r2) : 0.0);
    reach2.push_back(faces ? r2 * pixel_ * pixel_ / std::max(cr, kMinCosine) : 0.0);
  };
  // From the sources in `queue` (each its own source, distance 0) over the adjacency to every
  // element within scale x its footprint of one, reached ones only unless `grow`: per reached
  // element the squared distance to its nearest source (INFINITY: none in reach).
  auto spread = [&](std::vector<uint32_t> queue, double scale2, bool grow, auto&& allowed) {
    std::vector<double> dist(element.size(), INFINITY);
    std::vector<uint32_t> from(element.size(), 0);
    for (uint32_t k : queue) dist[k] = 0.0, from[k] = element[k];
    for (size_t q = 0; q < queue.size(); ++q) {
      const uint32_t k = queue[q];
      const dvec3& source = geo_.elements[from[k]].centroid;
      for (uint32_t a = neighbourStart_[element[k]]; a < neighbourStart_[element[k] + 1]; ++a) {
        const uint32_t n = neighbour_[a];
        if (nearest[n] < 0 && !grow) continue;
        if (nearest[n] < 0) reach(n), dist.push_back(INFINITY), from.push_back(0);
        const uint32_t m = uint32_t(nearest[n]);
        const dvec3 d = geo_.elements[n].centroid - source;
        const double d2 = glm::dot(d, d);
        if (allowed(m) && d2 <= scale2 * reach2[m] && d2 < dist[m]) dist[m] = d2, from[m] = from[k], queue.push_back(m);
      }
    }
    return dist;
  };
  std::vector<uint32_t> hits;
  for (uint32_t h = 0; h < row.element.size(); ++h)
    if (row.factor[h] > 0.0f) reach(row.element[h]), hits.push_back(uint32_t(element.size() - 1));
  // Seen: the hits, and what lies within a footprint of one (the pixels' centres leave no larger
  // holes) but not within 3/4 of a footprint of an element facing the shooter that no pixel
  // came near (a shadow: the dilation alone moved its edge into it; 3/4 measured, Cornell 5 mm
  // image RMS 1.19% at 0, 1.01% at 3/4, 1.02% at 1, against 1.03% without the split).
  const std::vector<double> toHit = spread(hits, 1.0, true, [&](uint32_t m) { return factor[m] > 0.0; });
  std::vector<uint32_t> dark;
  for (uint32_t m = 0; m < element.size(); ++m)
    if (factor[m] > 0.0 && !(toHit[m] <= reach2[m])) dark.push_back(m);
  const std::vector<double> toDark =
      spread(dark, kErode * kErode, false, [&](uint32_t m) { return factor[m] > 0.0 && toHit[m] <= reach2[m]; });
  std::vector<uint8_t> seen(element.size(), 0);
  for (uint32_t m = 0; m < element.size(); ++m)
    seen[m] = factor[m] > 0.0 && (toHit[m] == 0.0 || (toHit[m] <= reach2[m] && !(toDark[m] <= kErode * kErode * reach2[m])));
  // Per receiving surface: the hemicube's sum and the analytic factors of the elements seen.
  std::vector<std::pair<double, double>> sums(surfaces_, {0.0, 0.0});
  for (uint32_t h = 0; h < row.element.size(); ++h) sums[geo_.elements[row.element[h]].surface].first += row.factor[h];
  for (uint32_t m = 0; m < element.size(); ++m)
    if (seen[m]) sums[geo_.elements[element[m]].surface].second += factor[m];
  SparseRow out;
  for (uint32_t m = 0; m < element.size(); ++m) {
    nearest[element[m]] = -1;
    const auto& [hemicube, analytic] = sums[geo_.elements[element[m]].surface];
    float f = 0.0f;
    if (!(analytic > 0.0)) {  // nothing to split by: the hemicube's entries as they are
      if (toHit[m] == 0.0) f = row.factor[std::lower_bound(row.element.begin(), row.element.end(), element[m]) - row.element.begin()];
    } else if (seen[m]) {
      f = float(hemicube * factor[m] / analytic);
    }
    if (f > 0.0f) out.element.push_back(element[m]), out.factor.push_back(f);
  }
  std::vector<uint32_t> order(out.element.size());
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return out.element[a] < out.element[b]; });
  SparseRow sorted;
  for (uint32_t k : order) sorted.element.push_back(out.element[k]), sorted.factor.push_back(out.factor[k]);
  return sorted;
}

void ReceiverSplitSource::computeRows(std::span<const ShooterRequest> shooters, std::span<SparseRow> rows) {
  inner_->computeRows(shooters, rows);
  const double t0 = now();
  parallelFor(rows.size(), [&](size_t s) {
    thread_local std::vector<int32_t> nearest;  // -1 between rows
    nearest.resize(geo_.elements.size(), -1);
    rows[s] = split(shooters[s].patch, rows[s], nearest);
  });
  seconds_ += now() - t0;
}

}  // namespace rad
