#include "closed_solids.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <numeric>
#include <tuple>
#include <unordered_map>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "base/union_find.h"

namespace rad {

std::vector<uint32_t> vertexIds(std::span<const glm::vec3> p, std::span<const uint32_t> surface,
                                const std::vector<uint32_t>& tris) {
  struct Key {
    uint32_t s, x, y, z, at;
    auto tie() const { return std::tie(s, x, y, z); }
  };
  std::vector<Key> keys;
  keys.reserve(3 * tris.size());
  for (uint32_t t : tris)
    for (uint32_t v = 3 * t; v < 3 * t + 3; ++v) {
      const glm::vec3 q = p[v] + glm::vec3(0.0f);
      keys.push_back({surface[t], std::bit_cast<uint32_t>(q.x), std::bit_cast<uint32_t>(q.y),
                      std::bit_cast<uint32_t>(q.z), v});
    }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) { return a.tie() < b.tie(); });
  std::vector<uint32_t> id(p.size(), vk::ClusterSolids::kNoSolid);
  uint32_t next = 0;
  for (size_t i = 0; i < keys.size(); ++i) {
    if (i > 0 && keys[i - 1].tie() < keys[i].tie()) ++next;
    id[keys[i].at] = next;
  }
  return id;
}

namespace {

// The triangles of surfaces that are not flat: a flat one cannot close.
std::vector<uint32_t> curvedSurfaceTriangles(std::span<const glm::vec3> p, std::span<const uint32_t> surface) {
  std::unordered_map<uint32_t, std::pair<glm::dvec3, bool>> first;  // a normal, and whether all match it
  std::vector<glm::dvec3> normal(surface.size());
  for (uint32_t t = 0; t < surface.size(); ++t) {
    const glm::dvec3 a(p[3 * t]), b(p[3 * t + 1]), c(p[3 * t + 2]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    normal[t] = glm::length(n) > 0.0 ? glm::normalize(n) : glm::dvec3(0.0);
    auto [it, fresh] = first.try_emplace(surface[t], normal[t], true);
    if (!fresh && !(glm::dot(it->second.first, normal[t]) > 1.0 - 1e-9)) it->second.second = false;
  }
  std::vector<uint32_t> tris;
  for (uint32_t t = 0; t < surface.size(); ++t)
    if (!first[surface[t]].second) tris.push_back(t);
  return tris;
}

// Joins the triangles `tris` across edges used exactly once each way; marks the triangles
// with any other edge (a boundary, a non-manifold or flipped edge, a degenerate one) open.
void joinAcrossEdges(const std::vector<uint32_t>& id, const std::vector<uint32_t>& tris, UnionFind& pieces,
                     std::vector<bool>& open) {
  struct Use {
    uint64_t key;  // the lower id, then the higher
    uint32_t triangle;
    bool up;  // runs from the lower id to the higher
  };
  std::vector<Use> uses;
  uses.reserve(3 * tris.size());
  for (uint32_t t : tris)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = id[3 * t + k], b = id[3 * t + (k + 1) % 3];
      if (a == b)
        open[t] = true;
      else
        uses.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), t, a < b});
    }
  std::sort(uses.begin(), uses.end(), [](const Use& a, const Use& b) { return a.key < b.key; });
  for (size_t i = 0; i < uses.size();) {
    size_t end = i + 1;
    while (end < uses.size() && uses[end].key == uses[i].key) ++end;
    if (end - i == 2 && uses[i].up != uses[i + 1].up) {
      pieces.join(uses[i].triangle, uses[i + 1].triangle);
    } else {
      for (size_t j = i; j < end; ++j) open[uses[j].triangle] = true;
    }
    i = end;
  }
}

}  // namespace

vk::ClusterSolids closedSolids(std::span<const glm::vec3> p, std::span<const uint32_t> surface) {
  const size_t T = p.size() / 3;
  vk::ClusterSolids out;
  out.solid.assign(T, vk::ClusterSolids::kNoSolid);
  const std::vector<uint32_t> tris = curvedSurfaceTriangles(p, surface);
  out.vertex = vertexIds(p, surface, tris);
  if (tris.empty()) return out;
  UnionFind pieces(T);
  std::vector<bool> open(T, false);
  joinAcrossEdges(out.vertex, tris, pieces, open);
  // Per piece (by its root's index among the roots): open or not, its box, its volume (about
  // its first vertex, in double).
  struct Piece {
    bool open = false;
    glm::vec3 lo{0.0f}, hi{0.0f};
    glm::dvec3 origin{0.0};
    double volume = 0.0;
  };
  std::vector<uint32_t> pieceOf(T);
  std::vector<Piece> piece;
  for (uint32_t t : tris) {  // in increasing order
    const uint32_t root = pieces.find(t);
    if (root == t) {
      pieceOf[t] = uint32_t(piece.size());
      piece.push_back({false, p[3 * t], p[3 * t], glm::dvec3(p[3 * t]), 0.0});
    } else {
      pieceOf[t] = pieceOf[root];  // roots are the least index of their piece: seen first
    }
    Piece& s = piece[pieceOf[t]];
    s.open = s.open || open[t];
    const glm::dvec3 a = glm::dvec3(p[3 * t]) - s.origin, b = glm::dvec3(p[3 * t + 1]) - s.origin,
                     c = glm::dvec3(p[3 * t + 2]) - s.origin;
    s.volume += glm::dot(a, glm::cross(b, c)) / 6.0;
    for (int k = 0; k < 3; ++k) {
      s.lo = glm::min(s.lo, p[3 * t + k]);
      s.hi = glm::max(s.hi, p[3 * t + k]);
    }
  }
  // Closed and enclosing a volume: not a flat pair of back-to-back sheets, not inside out.
  std::vector<uint32_t> solidOf(piece.size(), vk::ClusterSolids::kNoSolid);
  for (size_t i = 0; i < piece.size(); ++i) {
    const Piece& s = piece[i];
    const glm::dvec3 size = glm::dvec3(s.hi) - glm::dvec3(s.lo);
    const double extent = std::max({size.x, size.y, size.z});
    if (s.open || !(s.volume > 1e-6 * extent * extent * extent)) continue;
    solidOf[i] = uint32_t(out.boxMin.size());
    out.boxMin.push_back(s.lo);
    out.boxMax.push_back(s.hi);
  }
  for (uint32_t t : tris) out.solid[t] = solidOf[pieceOf[t]];
  return out;
}

}  // namespace rad
