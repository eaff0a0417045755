#include "skirts.h"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <glm/geometric.hpp>

namespace rad {

namespace {

struct Edge {
  uint32_t a, b, element;
};

// Boundary edges: used by one element only (a surface's elements share its grid vertices,
// surfaces share none), directed as their element runs (counter-clockwise), in vertex order.
std::vector<Edge> boundaryEdges(const Geometry& g) {
  std::unordered_map<uint64_t, std::pair<uint32_t, Edge>> uses;  // key (min, max)
  for (uint32_t e = 0; e < g.elements.size(); ++e) {
    const Element& el = g.elements[e];
    if (!(el.area > 0.0)) continue;
    for (uint32_t k = 0; k < el.vertexCount; ++k) {
      uint32_t a = el.vertex[k], b = el.vertex[(k + 1) % el.vertexCount];
      uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      ++uses.try_emplace(key, 0u, Edge{a, b, e}).first->second.first;
    }
  }
  std::vector<Edge> edges;
  for (const auto& [key, use] : uses)
    if (use.first == 1) edges.push_back(use.second);
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; });
  return edges;
}

}  // namespace

std::vector<Skirt> hemicubeSkirts(const Geometry& g, double width) {
  const std::vector<Edge> edges = boundaryEdges(g);
  // Straight runs: an edge continues the one ending where it starts when that vertex has one
  // boundary edge in and one out, the two are collinear and their elements face alike. One
  // skirt per run (a quad has four); it counts for the element in the middle of the run, which
  // misplaces along the edge only the few pixels that the skirt catches.
  std::unordered_map<uint32_t, std::vector<uint32_t>> from, to;
  for (uint32_t i = 0; i < edges.size(); ++i) {
    from[edges[i].a].push_back(i);
    to[edges[i].b].push_back(i);
  }
  auto next = [&](uint32_t i) -> int64_t {
    auto f = from.find(edges[i].b);
    if (f == from.end() || f->second.size() != 1 || to[edges[i].b].size() != 1) return -1;
    const Edge &x = edges[i], &y = edges[f->second[0]];
    glm::dvec3 dx = g.vertices[x.b] - g.vertices[x.a], dy = g.vertices[y.b] - g.vertices[y.a];
    bool straight = glm::dot(dx, dy) > 0 && glm::length(glm::cross(dx, dy)) <= 1e-9 * glm::length(dx) * glm::length(dy);
    bool alike = glm::dot(g.elements[x.element].normal, g.elements[y.element].normal) > 0.999;
    return straight && alike ? int64_t(f->second[0]) : -1;
  };
  std::vector<int64_t> succ(edges.size());
  std::vector<bool> hasPrev(edges.size(), false), used(edges.size(), false);
  for (uint32_t i = 0; i < edges.size(); ++i)
    if ((succ[i] = next(i)) >= 0) hasPrev[size_t(succ[i])] = true;
  std::vector<Skirt> out;
  // Skirts are at most a tenth of the smallest element along their run wide, so that a tiny
  // surface is not hidden behind its own, and at most 400 times as long as wide: long thin
  // skirts are rasterized with gaps of their own (docs/hemicube-notes.md: where lavapipe leaked).
  auto emit = [&](uint32_t first) -> int64_t {  // returns the edge after the run, or -1
    std::vector<uint32_t> run;
    double length = 0.0, w = width;
    int64_t i = first;
    for (; i >= 0 && !used[size_t(i)]; i = succ[size_t(i)]) {
      const Edge& e = edges[size_t(i)];
      double l = glm::distance(g.vertices[e.a], g.vertices[e.b]);
      double wi = std::min(w, 0.1 * std::sqrt(g.elements[e.element].area));
      if (!run.empty() && length + l > 400.0 * wi) break;
      used[size_t(i)] = true;
      run.push_back(uint32_t(i));
      length += l;
      w = wi;
    }
    glm::dvec3 n(0.0);
    for (uint32_t k : run) n += g.elements[edges[k].element].normal;
    const glm::dvec3 &a = g.vertices[edges[run.front()].a], &b = g.vertices[edges[run.back()].b];
    glm::dvec3 in = glm::cross(n, b - a);
    if (glm::length(in) > 0 && glm::length(n) > 0) {
      n = glm::normalize(n);
      in = glm::normalize(in);
      // Slanted 45 degrees in under its own surface (the interior is to the left of a
      // counter-clockwise edge: n x edge), so it is never coplanar with a neighbour meeting it
      // at a right angle, and straddling the edge, so the seam lies inside the skirt, not on an
      // edge of it; overhanging both ends, so that the skirts along an edge and around a corner
      // overlap.
      glm::dvec3 slant = glm::normalize(in - n);
      glm::dvec3 along = w * glm::normalize(b - a), a0 = a - along, b0 = b + along;
      out.push_back({{a0 - w * slant, b0 - w * slant, b0 + w * slant, a0 + w * slant},
                     edges[run[run.size() / 2]].element,
                     glm::dvec4(n, -glm::dot(n, a)),
                     glm::dvec4(in, -glm::dot(in, a))});
    }
    return i >= 0 && !used[size_t(i)] ? i : -1;
  };
  for (uint32_t i = 0; i < edges.size(); ++i)
    if (!hasPrev[i])
      for (int64_t at = i; at >= 0;) at = emit(uint32_t(at));
  for (uint32_t i = 0; i < edges.size(); ++i)  // loops with no start (none in practice)
    for (int64_t at = i; at >= 0 && !used[size_t(at)];) at = emit(uint32_t(at));
  return out;
}

}  // namespace rad
