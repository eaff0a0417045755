#include "mesh/display_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <unordered_set>

#include <glm/geometric.hpp>

namespace rad {

namespace {

using glm::dvec3;

// What a point is, so both sides of a shared edge name it alike:
//   Corner: a grid vertex (a = vertex id); Edge: on the edge between grid vertices a < b, at
//   t / G from a; Interior: inside element a at (b, t) of its G x G grid; Center: the centre
//   of a cell or triangle that needs a fan (a = element, b, t in half units of the grid).
enum class Kind : uint32_t { Corner, Edge, Interior, Center };
struct Key {
  Kind kind;
  uint32_t a, b, t;
  bool operator==(const Key&) const = default;
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    uint64_t h = (uint64_t(k.kind) << 62) ^ (uint64_t(k.a) * 0x9E3779B97F4A7C15ull);
    h ^= (uint64_t(k.b) << 32 | k.t) * 0xBF58476D1CE4E5B9ull;
    return size_t(h ^ (h >> 29));
  }
};

struct Cell {
  uint32_t element;
  uint32_t x, y, size;  // in grid units of the element's G x G square
};

double luminance(const dvec3& c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

class Refiner {
 public:
  Refiner(const Geometry& g, const DisplayRefineOptions& o, const DisplayEvaluator& evaluate)
      : g_(g), o_(o), evaluate_(evaluate), G_(1u << std::clamp(o.maxDepth, 0, 16)) {
    classOf_ = positionClasses();
    index_.reserve(2 * g.vertices.size() + 4 * g.elements.size());
    points_.reserve(2 * g.vertices.size() + 4 * g.elements.size());
  }

  DisplayMesh run();

 private:
  void refine();               // levels of splitting, from the grid vertices down
  void registerLeafCorners();  // exists_: every leaf's corners
  void queueFanPoints();       // hanging vertices and fan centres to evaluate
  // The grid vertex ids of element e's corners, and edge k's ends (k: 0 bottom, 1 right, 2 top,
  // 3 left for quads, counter-clockwise).
  uint32_t corner(const Element& e, uint32_t k) const { return e.vertex[k % e.vertexCount]; }

  // The point at grid coordinates (x, y) of quad element `el`, named canonically.
  Key keyOf(uint32_t el, uint32_t x, uint32_t y, bool byClass) const {
    const Element& e = g_.elements[el];
    auto id = [&](uint32_t v) { return byClass ? classOf_[v] : v; };
    const uint32_t G = G_;
    if ((x == 0 || x == G) && (y == 0 || y == G)) {
      uint32_t k = y == 0 ? (x == 0 ? 0 : 1) : (x == G ? 2 : 3);
      return {Kind::Corner, id(corner(e, k)), 0, 0};
    }
    uint32_t from, to, s;
    if (y == 0) from = corner(e, 0), to = corner(e, 1), s = x;
    else if (x == G) from = corner(e, 1), to = corner(e, 2), s = y;
    else if (y == G) from = corner(e, 2), to = corner(e, 3), s = G - x;
    else if (x == 0) from = corner(e, 3), to = corner(e, 0), s = G - y;
    else return {Kind::Interior, el, x, y};
    return edgeKey(id(from), id(to), s);
  }
  Key edgeKey(uint32_t from, uint32_t to, uint32_t s) const {
    return from < to ? Key{Kind::Edge, from, to, s} : Key{Kind::Edge, to, from, G_ - s};
  }

  dvec3 position(uint32_t el, uint32_t x, uint32_t y) const {
    const Key k = keyOf(el, x, y, false);
    if (k.kind == Kind::Corner) return g_.vertices[k.a];
    if (k.kind == Kind::Edge) {
      const dvec3 &a = g_.vertices[k.a], &b = g_.vertices[k.b];
      return a + (b - a) * (double(k.t) / double(G_));
    }
    return elementPoint(g_, g_.elements[el], double(x) / G_, double(y) / G_);
  }

  // Queues the point for evaluation unless it has a value or is queued: the points are numbered
  // as first asked for, and those since the last flush() are evaluated there, in that order.
  void need(uint32_t el, uint32_t x, uint32_t y) {
    const Key k = keyOf(el, x, y, false);
    if (index_.try_emplace(k, uint32_t(points_.size())).second)
      points_.push_back({el, double(x) / G_, double(y) / G_, position(el, x, y)});
  }
  void needPoint(const Key& k, const DisplayPoint& p) {
    if (index_.try_emplace(k, uint32_t(points_.size())).second) points_.push_back(p);
  }
  void flush() {
    const size_t first = values_.size(), n = points_.size() - first;
    if (n == 0) return;
    values_.resize(points_.size(), dvec3(0.0));
    evaluate_(std::span<const DisplayPoint>(points_.data() + first, n), std::span<dvec3>(values_.data() + first, n));
    evaluations_ += n;
  }
  dvec3 value(uint32_t el, uint32_t x, uint32_t y) const { return values_.at(index_.at(keyOf(el, x, y, false))); }

  bool shouldSplit(const Cell& c) const;
  std::vector<uint32_t> classesByPosition() const;
  std::vector<uint32_t> positionClasses() const { return classesByPosition(); }
  // The points on the edge of leaf cell c from local (x0, y0) to (x1, y1), exclusive of the
  // ends, in order, that are corners of other leaves (the hanging vertices).
  void hanging(uint32_t el, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, std::vector<std::pair<uint32_t, uint32_t>>& out) const;
  void hangingOnTriangleEdge(uint32_t from, uint32_t to, uint32_t s0, uint32_t s1, std::vector<uint32_t>& out) const;
  uint32_t vertexFor(const Key& k, uint32_t surface);
  void emitTriangle(DisplayMesh& d, uint32_t a, uint32_t b, uint32_t c, uint32_t sourceElement);
  void emitCell(DisplayMesh& d, const Cell& c);
  void emitTriangleElement(DisplayMesh& d, uint32_t el);

  const Geometry& g_;
  DisplayRefineOptions o_;
  const DisplayEvaluator& evaluate_;
  const uint32_t G_;
  std::vector<uint32_t> classOf_;
  // Every point asked for: its number by its key, and by number the point, its value (for
  // those evaluated: the first values_.size()) and its display vertex (~0u: none yet).
  std::unordered_map<Key, uint32_t, KeyHash> index_;
  std::vector<DisplayPoint> points_;
  std::vector<dvec3> values_;
  std::vector<uint32_t> vertexOf_;
  std::unordered_set<Key, KeyHash> exists_;  // leaf corners, by position class
  std::vector<Cell> leaves_;
  uint64_t evaluations_ = 0;
  DisplayMesh* out_ = nullptr;
};

std::vector<uint32_t> Refiner::classesByPosition() const {
  struct PosHash {
    size_t operator()(const dvec3& p) const {
      uint64_t h = 0;
      for (int k = 0; k < 3; ++k) {
        uint64_t bits;
        std::memcpy(&bits, &p[k], 8);
        h = (h ^ bits) * 0x100000001B3ull;
      }
      return size_t(h ^ (h >> 31));
    }
  };
  std::unordered_map<dvec3, uint32_t, PosHash> first;
  std::vector<uint32_t> cls(g_.vertices.size());
  for (uint32_t v = 0; v < g_.vertices.size(); ++v) cls[v] = first.emplace(g_.vertices[v], v).first->second;
  return cls;
}

bool Refiner::shouldSplit(const Cell& c) const {
  const uint32_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size, xm = c.x + c.size / 2, ym = c.y + c.size / 2;
  const dvec3 v00 = value(c.element, x0, y0), v10 = value(c.element, x1, y0), v11 = value(c.element, x1, y1),
              v01 = value(c.element, x0, y1);
  const std::pair<dvec3, dvec3> tests[5] = {{value(c.element, xm, y0), 0.5 * (v00 + v10)},
                                            {value(c.element, x1, ym), 0.5 * (v10 + v11)},
                                            {value(c.element, xm, y1), 0.5 * (v11 + v01)},
                                            {value(c.element, x0, ym), 0.5 * (v01 + v00)},
                                            {value(c.element, xm, ym), 0.25 * (v00 + v10 + v11 + v01)}};
  for (const auto& [exact, shown] : tests) {
    const double ye = luminance(exact), ys = luminance(shown);
    if (std::abs(ye - ys) > o_.tolerance * std::max({ys, ye, o_.floor})) return true;
  }
  return false;
}

void Refiner::hanging(uint32_t el, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1,
                      std::vector<std::pair<uint32_t, uint32_t>>& out) const {
  const uint32_t len = std::max(x0 > x1 ? x0 - x1 : x1 - x0, y0 > y1 ? y0 - y1 : y1 - y0);
  if (len < 2) return;
  const uint32_t xm = (x0 + x1) / 2, ym = (y0 + y1) / 2;
  if (!exists_.count(keyOf(el, xm, ym, true))) return;
  hanging(el, x0, y0, xm, ym, out);
  out.push_back({xm, ym});
  hanging(el, xm, ym, x1, y1, out);
}

void Refiner::hangingOnTriangleEdge(uint32_t from, uint32_t to, uint32_t s0, uint32_t s1, std::vector<uint32_t>& out) const {
  if (s1 - s0 < 2) return;
  const uint32_t sm = (s0 + s1) / 2;
  if (!exists_.count(edgeKey(classOf_[from], classOf_[to], sm))) return;
  hangingOnTriangleEdge(from, to, s0, sm, out);
  out.push_back(sm);
  hangingOnTriangleEdge(from, to, sm, s1, out);
}

uint32_t Refiner::vertexFor(const Key& k, uint32_t surface) {
  const uint32_t i = index_.at(k);
  if (vertexOf_[i] == ~0u) {
    const DisplayPoint& p = points_[i];
    vertexOf_[i] = uint32_t(out_->values.size());
    out_->points.push_back(p);
    out_->values.push_back(values_.at(i));
    out_->geometry.vertices.push_back(p.position);
    out_->geometry.vertexSurface.push_back(surface);
  }
  return vertexOf_[i];
}

void Refiner::emitTriangle(DisplayMesh& d, uint32_t a, uint32_t b, uint32_t c, uint32_t sourceElement) {
  Geometry& dg = d.geometry;
  const Element& src = g_.elements[sourceElement];
  Element t;
  t.surface = src.surface;
  t.patch = src.patch;
  t.material = src.material;
  const dvec3 &pa = dg.vertices[a], &pb = dg.vertices[b], &pc = dg.vertices[c];
  t.area = 0.5 * glm::length(glm::cross(pb - pa, pc - pa));
  t.centroid = (pa + pb + pc) / 3.0;
  t.normal = src.normal;
  t.vertex[0] = a, t.vertex[1] = b, t.vertex[2] = c;
  t.vertexCount = 3;
  dg.triangleElement.push_back(uint32_t(dg.elements.size()));
  dg.elements.push_back(t);
  dg.triangles.insert(dg.triangles.end(), {a, b, c});
  d.sourceElement.push_back(sourceElement);
}

void Refiner::emitCell(DisplayMesh& d, const Cell& c) {
  const uint32_t el = c.element, surface = g_.elements[el].surface;
  const uint32_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size;
  const std::pair<uint32_t, uint32_t> corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  std::vector<std::pair<uint32_t, uint32_t>> ring;
  for (int k = 0; k < 4; ++k) {
    ring.push_back(corners[k]);
    hanging(el, corners[k].first, corners[k].second, corners[(k + 1) % 4].first, corners[(k + 1) % 4].second, ring);
  }
  std::vector<uint32_t> ids;
  for (const auto& [x, y] : ring) ids.push_back(vertexFor(keyOf(el, x, y, false), surface));
  if (ids.size() == 4) {
    emitTriangle(d, ids[0], ids[1], ids[2], el);
    emitTriangle(d, ids[0], ids[2], ids[3], el);
    return;
  }
  const uint32_t centre = vertexFor({Kind::Center, el, 2 * x0 + c.size, 2 * y0 + c.size}, surface);
  for (size_t k = 0; k < ids.size(); ++k) emitTriangle(d, centre, ids[k], ids[(k + 1) % ids.size()], el);
}

void Refiner::emitTriangleElement(DisplayMesh& d, uint32_t el) {
  const Element& e = g_.elements[el];
  std::vector<uint32_t> ids;
  for (uint32_t k = 0; k < 3; ++k) {
    const uint32_t from = e.vertex[k], to = e.vertex[(k + 1) % 3];
    ids.push_back(vertexFor({Kind::Corner, from, 0, 0}, e.surface));
    std::vector<uint32_t> s;
    hangingOnTriangleEdge(from, to, 0, G_, s);
    for (uint32_t t : s) ids.push_back(vertexFor(edgeKey(from, to, t), e.surface));
  }
  if (ids.size() == 3) return emitTriangle(d, ids[0], ids[1], ids[2], el);
  const uint32_t centre = vertexFor({Kind::Center, el, 0, 0}, e.surface);
  for (size_t k = 0; k < ids.size(); ++k) emitTriangle(d, centre, ids[k], ids[(k + 1) % ids.size()], el);
}

void Refiner::refine() {
  // Level 0: every grid vertex, named as the first element that has it.
  std::vector<Cell> active;
  for (uint32_t el = 0; el < g_.elements.size(); ++el) {
    const Element& e = g_.elements[el];
    if (e.vertexCount == 4) {
      for (auto [x, y] : {std::pair{0u, 0u}, {G_, 0u}, {G_, G_}, {0u, G_}}) need(el, x, y);
      active.push_back({el, 0, 0, G_});
    } else {
      for (uint32_t k = 0; k < e.vertexCount; ++k)
        needPoint({Kind::Corner, e.vertex[k], 0, 0}, {el, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0, g_.vertices[e.vertex[k]]});
      leaves_.push_back({el, 0, 0, 0});  // size 0 marks a triangle
    }
  }
  flush();
  // Each level: evaluate the midpoints and centres of the active cells, split those that
  // interpolation would show wrong.
  while (!active.empty()) {
    std::vector<Cell> next;
    for (const Cell& c : active) {
      if (c.size < 2) {
        leaves_.push_back(c);
        continue;
      }
      const uint32_t h = c.size / 2;
      need(c.element, c.x + h, c.y), need(c.element, c.x + c.size, c.y + h), need(c.element, c.x + h, c.y + c.size),
          need(c.element, c.x, c.y + h), need(c.element, c.x + h, c.y + h);
    }
    flush();
    for (const Cell& c : active) {
      if (c.size < 2) continue;
      const bool forced = !o_.minDepth.empty() && c.size > (G_ >> std::min<uint32_t>(o_.minDepth[c.element], 16));
      if (!forced && !shouldSplit(c)) {
        leaves_.push_back(c);
        continue;
      }
      const uint32_t h = c.size / 2;
      for (auto [dx, dy] : {std::pair{0u, 0u}, {h, 0u}, {h, h}, {0u, h}}) next.push_back({c.element, c.x + dx, c.y + dy, h});
    }
    active.swap(next);
  }
}

void Refiner::registerLeafCorners() {
  // Leaf corners, by position class: what a neighbouring leaf's edge must include.
  for (const Cell& c : leaves_) {
    const Element& e = g_.elements[c.element];
    if (c.size == 0) {
      for (uint32_t k = 0; k < 3; ++k) exists_.insert({Kind::Corner, classOf_[e.vertex[k]], 0, 0});
      continue;
    }
    for (auto [x, y] : {std::pair{c.x, c.y}, {c.x + c.size, c.y}, {c.x + c.size, c.y + c.size}, {c.x, c.y + c.size}})
      exists_.insert(keyOf(c.element, x, y, true));
  }
}

void Refiner::queueFanPoints() {
  // Hanging vertices that this side has not evaluated (the finer side is across a crease, with
  // vertices of its own) and the centres of the cells that get a fan, in one batch.
  for (const Cell& c : leaves_) {
    const Element& e = g_.elements[c.element];
    if (c.size == 0) {
      bool fan = false;
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t from = e.vertex[k], to = e.vertex[(k + 1) % 3];
        std::vector<uint32_t> s;
        hangingOnTriangleEdge(from, to, 0, G_, s);
        for (uint32_t t : s) {
          const double a = double(t) / G_;
          const dvec3 pf = g_.vertices[from], pt = g_.vertices[to];
          double w[3] = {0.0, 0.0, 0.0};
          w[k] = 1.0 - a, w[(k + 1) % 3] = a;
          const Key key = edgeKey(from, to, t);
          const dvec3 pos = key.a == from ? pf + (pt - pf) * a : pt + (pf - pt) * (1.0 - a);
          needPoint(key, {c.element, w[1], w[2], pos});
        }
        fan = fan || !s.empty();
      }
      if (fan) needPoint({Kind::Center, c.element, 0, 0}, {c.element, 1.0 / 3, 1.0 / 3, elementPoint(g_, e, 1.0 / 3, 1.0 / 3)});
      continue;
    }
    std::vector<std::pair<uint32_t, uint32_t>> ring;
    const uint32_t x0 = c.x, y0 = c.y, x1 = c.x + c.size, y1 = c.y + c.size;
    hanging(c.element, x0, y0, x1, y0, ring), hanging(c.element, x1, y0, x1, y1, ring);
    hanging(c.element, x1, y1, x0, y1, ring), hanging(c.element, x0, y1, x0, y0, ring);
    if (ring.empty()) continue;
    for (const auto& [x, y] : ring) need(c.element, x, y);
    const double u = (x0 + 0.5 * c.size) / G_, v = (y0 + 0.5 * c.size) / G_;
    needPoint({Kind::Center, c.element, 2 * x0 + c.size, 2 * y0 + c.size}, {c.element, u, v, elementPoint(g_, e, u, v)});
  }
}

DisplayMesh Refiner::run() {
  DisplayMesh d;
  out_ = &d;
  refine();
  registerLeafCorners();
  queueFanPoints();
  flush();
  vertexOf_.assign(points_.size(), ~0u);  // every point is asked for by now
  d.cellsPerElement.assign(g_.elements.size(), 0);
  for (const Cell& c : leaves_) {
    ++d.cellsPerElement[c.element];
    if (c.size == 0) emitTriangleElement(d, c.element);
    else emitCell(d, c);
  }
  Geometry& dg = d.geometry;
  dg.boundsMin = g_.boundsMin, dg.boundsMax = g_.boundsMax, dg.diagonal = g_.diagonal, dg.totalArea = g_.totalArea;
  d.evaluations = evaluations_;
  out_ = nullptr;
  return d;
}

}  // namespace

// Weights of an element's corners at (u, v): bilinear for quads, barycentric for triangles.
void cornerWeights(const Element& e, double u, double v, double w[4]) {
  if (e.vertexCount == 3) {
    w[0] = 1.0 - u - v, w[1] = u, w[2] = v, w[3] = 0.0;
    return;
  }
  w[0] = (1 - u) * (1 - v), w[1] = u * (1 - v), w[2] = u * v, w[3] = (1 - u) * v;
}

glm::dvec3 elementPoint(const Geometry& g, const Element& e, double u, double v) {
  const dvec3 &c0 = g.vertices[e.vertex[0]], &c1 = g.vertices[e.vertex[1]], &c2 = g.vertices[e.vertex[2]];
  if (e.vertexCount == 3) return (1.0 - u - v) * c0 + u * c1 + v * c2;
  const dvec3& c3 = g.vertices[e.vertex[3]];
  return (1 - u) * (1 - v) * c0 + u * (1 - v) * c1 + u * v * c2 + (1 - u) * v * c3;
}

DisplayMesh refineDisplayMesh(const Geometry& g, const DisplayRefineOptions& options, const DisplayEvaluator& evaluate) {
  return Refiner(g, options, evaluate).run();
}

std::vector<RefineCounts> refineCountsPerSurface(const Geometry& g, const DisplayMesh& d) {
  uint32_t surfaces = 0;
  for (const Element& e : g.elements) surfaces = std::max(surfaces, e.surface + 1);
  std::vector<RefineCounts> c(surfaces);
  for (uint32_t el = 0; el < g.elements.size() && el < d.cellsPerElement.size(); ++el) {
    RefineCounts& s = c[g.elements[el].surface];
    ++s.elements;
    s.cells += d.cellsPerElement[el];
    if (d.cellsPerElement[el] > 1) ++s.splitElements;
  }
  return c;
}

}  // namespace rad
