#include "closed_solids.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <numeric>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

namespace rad {

namespace {

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Ids by exact float position (bitwise-equal vertices are rasterized identically; +0 and -0
// are one point), numbered in sorted order.
std::vector<uint32_t> vertexIds(std::span<const glm::vec3> p) {
  struct Key {
    uint32_t x, y, z, at;
  };
  std::vector<Key> keys(p.size());
  for (size_t v = 0; v < p.size(); ++v) {
    const glm::vec3 q = p[v] + glm::vec3(0.0f);
    keys[v] = {std::bit_cast<uint32_t>(q.x), std::bit_cast<uint32_t>(q.y), std::bit_cast<uint32_t>(q.z), uint32_t(v)};
  }
  auto less = [](const Key& a, const Key& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  };
  std::sort(keys.begin(), keys.end(), [&](const Key& a, const Key& b) { return less(a, b) || (!less(b, a) && a.at < b.at); });
  std::vector<uint32_t> id(p.size());
  uint32_t next = 0;
  for (size_t i = 0; i < keys.size(); ++i) {
    if (i > 0 && less(keys[i - 1], keys[i])) ++next;
    id[keys[i].at] = next;
  }
  return id;
}

// Joins the triangles across edges used exactly once each way; marks the triangles with any
// other edge (a boundary, a non-manifold or flipped edge, a degenerate one) open.
void joinAcrossEdges(const std::vector<uint32_t>& id, UnionFind& pieces, std::vector<bool>& open) {
  struct Use {
    uint64_t key;   // the lower id, then the higher
    uint32_t triangle;
    bool up;        // runs from the lower id to the higher
  };
  std::vector<Use> uses;
  uses.reserve(id.size());
  for (uint32_t t = 0; t < id.size() / 3; ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = id[3 * t + k], b = id[3 * t + (k + 1) % 3];
      if (a == b) open[t] = true;
      else uses.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), t, a < b});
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

vk::ClusterSolids closedSolids(std::span<const glm::vec3> p) {
  const size_t T = p.size() / 3;
  vk::ClusterSolids out;
  out.vertex = vertexIds(p);
  UnionFind pieces(T);
  std::vector<bool> open(T, false);
  joinAcrossEdges(out.vertex, pieces, open);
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
  for (uint32_t t = 0; t < T; ++t) {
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
  out.solid.resize(T);
  for (uint32_t t = 0; t < T; ++t) out.solid[t] = solidOf[pieceOf[t]];
  return out;
}

}  // namespace rad
