#include "output/lightmap.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <numeric>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "output/mesh_export.h"

namespace rad {

namespace {

using glm::dvec2;
using glm::dvec3;

// A texel centre this far outside a chart's triangles (in texels) still takes the nearest
// point's value: more than half a diagonal, so every texel a bilinear lookup on a triangle
// reads is set.
constexpr double kEdgeReach = 0.75;

dvec3 triangleNormal(const Geometry& g, uint32_t t) { return g.elements[g.triangleElement[t]].normal; }

// Chart of each triangle (0, 1, ... in order of seed), grown from a seed triangle
// through shared vertices to the triangles whose normal is within kChartAngleDeg of the seed's
// (a polygon that is not quite planar, such as the Cornell box's left wall, stays one chart; a
// sphere's facets do not merge); a degenerate triangle (no normal) joins any neighbour.
constexpr double kChartAngleDeg = 2.0;
std::vector<uint32_t> groupCharts(const Geometry& g, uint32_t& charts) {
  const size_t T = g.triangleCount();
  std::vector<std::vector<uint32_t>> around(g.vertices.size());
  for (uint32_t t = 0; t < T; ++t)
    for (int k = 0; k < 3; ++k) around[g.triangles[3 * t + k]].push_back(t);
  const double cosLimit = std::cos(kChartAngleDeg * M_PI / 180.0);
  std::vector<uint32_t> chartOf(T, UINT32_MAX), queue;
  charts = 0;
  // Seeds with a normal first; a degenerate triangle left over (no neighbour) is a chart alone.
  for (uint32_t seed = 0; seed < 2 * T; ++seed) {
    const uint32_t t0 = uint32_t(seed % T);
    const dvec3 n = triangleNormal(g, t0);
    const bool anyNormal = glm::dot(n, n) == 0.0;
    if (chartOf[t0] != UINT32_MAX || (seed < T && anyNormal)) continue;
    chartOf[t0] = charts;
    queue.assign(1, t0);
    while (!queue.empty()) {
      const uint32_t t = queue.back();
      queue.pop_back();
      for (int k = 0; k < 3; ++k)
        for (uint32_t u : around[g.triangles[3 * t + k]]) {
          if (chartOf[u] != UINT32_MAX) continue;
          const dvec3 m = triangleNormal(g, u);
          if (!anyNormal && glm::dot(m, m) != 0.0 && glm::dot(m, n) < cosLimit) continue;
          chartOf[u] = charts;
          queue.push_back(u);
        }
    }
    ++charts;
  }
  return chartOf;
}

// A unit vector along edge k of triangle t (or the next non-degenerate one), in its plane.
dvec3 chartAxis(const Geometry& g, uint32_t t, const dvec3& n, int k) {
  for (int i = 0; i < 3; ++i, k = (k + 1) % 3) {
    dvec3 e = g.vertices[g.triangles[3 * t + (k + 1) % 3]] - g.vertices[g.triangles[3 * t + k]];
    e -= glm::dot(e, n) * n;
    if (glm::dot(e, e) > 0.0) return glm::normalize(e);
  }
  const dvec3 other = std::abs(n.x) < 0.9 ? dvec3(1, 0, 0) : dvec3(0, 1, 0);
  return glm::normalize(glm::cross(other, n));
}

// Each chart's frame and extent in scene units (its rectangle's size follows from the texel).
struct ChartFrame {
  uint32_t surface = 0;
  dvec3 origin{0.0}, u{0.0}, v{0.0};
  double extentU = 0.0, extentV = 0.0;
};

// The frame along edge k of each chart's seed (its first triangle), with its bounding box.
std::vector<ChartFrame> framesAlongEdge(const Geometry& g, const std::vector<uint32_t>& chartOf, uint32_t charts, int k) {
  std::vector<ChartFrame> f(charts);
  std::vector<bool> started(charts, false);
  std::vector<dvec2> lo(charts), hi(charts);
  for (uint32_t t = 0; t < g.triangleCount(); ++t) {
    const uint32_t c = chartOf[t];
    if (!started[c]) {
      started[c] = true;
      dvec3 n = triangleNormal(g, t);
      if (glm::dot(n, n) == 0.0) n = dvec3(0, 0, 1);
      f[c].surface = g.elements[g.triangleElement[t]].surface;
      f[c].u = chartAxis(g, t, n, k);
      f[c].v = glm::cross(n, f[c].u);
      f[c].origin = g.vertices[g.triangles[3 * t]];
      lo[c] = dvec2(std::numeric_limits<double>::infinity()), hi[c] = -lo[c];
    }
    for (int j = 0; j < 3; ++j) {
      const dvec3 d = g.vertices[g.triangles[3 * t + j]] - f[c].origin;
      const dvec2 st(glm::dot(d, f[c].u), glm::dot(d, f[c].v));
      lo[c] = glm::min(lo[c], st), hi[c] = glm::max(hi[c], st);
    }
  }
  for (uint32_t c = 0; c < charts; ++c) {
    f[c].origin += lo[c].x * f[c].u + lo[c].y * f[c].v;
    f[c].extentU = hi[c].x - lo[c].x, f[c].extentV = hi[c].y - lo[c].y;
  }
  return f;
}

// Per chart, the seed edge whose frame has the smallest bounding box: a grid's cell side rather
// than a fan's diagonal, so a square floor is a square chart, not a diamond in one.
std::vector<ChartFrame> chartFrames(const Geometry& g, const std::vector<uint32_t>& chartOf, uint32_t charts) {
  std::vector<ChartFrame> best = framesAlongEdge(g, chartOf, charts, 0);
  for (int k = 1; k < 3; ++k) {
    const std::vector<ChartFrame> f = framesAlongEdge(g, chartOf, charts, k);
    for (uint32_t c = 0; c < charts; ++c)
      if (f[c].extentU * f[c].extentV < best[c].extentU * best[c].extentV * (1.0 - 1e-9)) best[c] = f[c];
  }
  return best;
}

int texelsFor(double extent, double texel, int gutter) {
  return int(std::max(1.0, std::ceil(extent / texel - 1e-9))) + 2 * gutter;
}

// Shelf packing, tallest first: each chart's rectangle placed left to right in rows. Returns
// the atlas size.
glm::ivec2 pack(std::vector<LightmapChart>& charts) {
  double area = 0.0;
  int widest = 1;
  for (const LightmapChart& c : charts) area += double(c.width) * c.height, widest = std::max(widest, c.width);
  const int W = std::max(widest, int(std::ceil(std::sqrt(area) * 1.05)));
  std::vector<size_t> order(charts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return charts[a].height > charts[b].height; });
  int x = 0, y = 0, shelf = 0;
  for (size_t i : order) {
    LightmapChart& c = charts[i];
    if (x + c.width > W) x = 0, y += shelf, shelf = 0;
    c.x = x, c.y = y;
    x += c.width, shelf = std::max(shelf, c.height);
  }
  return {W, std::max(1, y + shelf)};
}

// The point of segment ab nearest q, as (distance, weight of b).
std::pair<double, double> nearestOnSegment(dvec2 q, dvec2 a, dvec2 b) {
  const dvec2 ab = b - a;
  const double len2 = glm::dot(ab, ab);
  const double s = len2 > 0.0 ? std::clamp(glm::dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
  return {glm::length(q - (a + s * ab)), s};
}

struct Rasterizer {
  Lightmap& map;
  std::vector<double> best;  // per texel: distance of the value written (0: centre inside)

  void set(size_t texel, double distance, const dvec3& L) {
    if (!(distance < best[texel])) return;
    best[texel] = distance;
    map.texelKind[texel] = distance == 0.0 ? TexelKind::Covered : TexelKind::Edge;
    for (int k = 0; k < 3; ++k) map.image.rgb[3 * texel + k] = float(L[k]);
  }

  // One triangle of chart c, its corners p[] in atlas pixels, radiance L[].
  void triangle(const LightmapChart& c, const dvec2 p[3], const dvec3 L[3]) {
    const dvec2 lo = glm::min(p[0], glm::min(p[1], p[2])) - kEdgeReach, hi = glm::max(p[0], glm::max(p[1], p[2])) + kEdgeReach;
    const int x0 = std::max(c.x, int(std::floor(lo.x))), x1 = std::min(c.x + c.width - 1, int(std::floor(hi.x)));
    const int y0 = std::max(c.y, int(std::floor(lo.y))), y1 = std::min(c.y + c.height - 1, int(std::floor(hi.y)));
    const double area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const dvec2 q(x + 0.5, y + 0.5);
        const size_t texel = size_t(y) * map.image.width + x;
        if (area != 0.0) {
          const double w1 = ((q.x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (q.y - p[0].y)) / area;
          const double w2 = ((p[1].x - p[0].x) * (q.y - p[0].y) - (q.x - p[0].x) * (p[1].y - p[0].y)) / area;
          if (w1 >= 0.0 && w2 >= 0.0 && w1 + w2 <= 1.0) {
            set(texel, 0.0, (1.0 - w1 - w2) * L[0] + w1 * L[1] + w2 * L[2]);
            continue;
          }
        }
        for (int k = 0; k < 3; ++k) {
          const auto [d, s] = nearestOnSegment(q, p[k], p[(k + 1) % 3]);
          if (d <= kEdgeReach) set(texel, d, (1.0 - s) * L[k] + s * L[(k + 1) % 3]);
        }
      }
  }
};

// `passes` rings of unset texels in each chart's rectangle take the mean of their set neighbours.
void dilate(Lightmap& map, int passes) {
  const int W = map.image.width, H = map.image.height;
  for (int pass = 0; pass < passes; ++pass) {
    const std::vector<TexelKind> before = map.texelKind;
    for (const LightmapChart& c : map.charts)
      for (int y = c.y; y < c.y + c.height; ++y)
        for (int x = c.x; x < c.x + c.width; ++x) {
          const size_t texel = size_t(y) * W + x;
          if (before[texel] != TexelKind::Empty) continue;
          dvec3 sum(0.0);
          int n = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int nx = x + dx, ny = y + dy;
              if (nx < c.x || ny < c.y || nx >= c.x + c.width || ny >= c.y + c.height || nx >= W || ny >= H) continue;
              const size_t m = size_t(ny) * W + nx;
              if (before[m] == TexelKind::Empty) continue;
              for (int k = 0; k < 3; ++k) sum[k] += map.image.rgb[3 * m + k];
              ++n;
            }
          if (n == 0) continue;
          map.texelKind[texel] = TexelKind::Dilated;
          for (int k = 0; k < 3; ++k) map.image.rgb[3 * texel + k] = float(sum[k] / n);
        }
  }
}

// The chart rectangles for a texel size, packed; the atlas size.
glm::ivec2 layout(const std::vector<ChartFrame>& frames, double texel, int gutter, std::vector<LightmapChart>& charts) {
  charts.assign(frames.size(), {});
  for (size_t c = 0; c < frames.size(); ++c) {
    const ChartFrame& f = frames[c];
    charts[c].surface = f.surface;
    charts[c].origin = f.origin, charts[c].u = f.u, charts[c].v = f.v;
    charts[c].width = texelsFor(f.extentU, texel, gutter);
    charts[c].height = texelsFor(f.extentV, texel, gutter);
  }
  return pack(charts);
}

}  // namespace

glm::dvec2 atlasPoint(const Lightmap& map, uint32_t chart, const glm::dvec3& p) {
  const LightmapChart& c = map.charts[chart];
  const dvec3 d = p - c.origin;
  return {c.x + map.gutter + glm::dot(d, c.u) / map.texel, c.y + map.gutter + glm::dot(d, c.v) / map.texel};
}

Lightmap buildLightmap(const Geometry& g, const std::vector<glm::dvec3>& vertexL, const LightmapOptions& o,
                       const std::vector<std::optional<glm::dvec3>>& flat) {
  if (!(o.texel > 0.0) || o.gutter < 1 || o.maxSize < 16) throw RuntimeError("lightmap: bad texel, gutter or size");
  if (vertexL.size() != g.vertices.size() || (!flat.empty() && flat.size() != g.triangleCount()))
    throw RuntimeError("lightmap: radiance per vertex or per triangle does not match the mesh");
  Lightmap map;
  map.gutter = o.gutter;
  uint32_t count = 0;
  map.triangleChart = groupCharts(g, count);
  const std::vector<ChartFrame> frames = chartFrames(g, map.triangleChart, count);
  // Grow the texel until the atlas fits maxSize (a huge scene at a fine element size).
  map.texel = o.texel;
  glm::ivec2 size = layout(frames, map.texel, o.gutter, map.charts);
  for (int tries = 0; std::max(size.x, size.y) > o.maxSize; ++tries) {
    if (tries == 32) throw RuntimeError("lightmap: " + std::to_string(count) + " charts do not fit a " +
                                        std::to_string(o.maxSize) + " texel atlas");
    map.texel *= 1.1 * double(std::max(size.x, size.y)) / o.maxSize;
    size = layout(frames, map.texel, o.gutter, map.charts);
  }
  map.image.width = size.x, map.image.height = size.y;
  const size_t texels = size_t(size.x) * size.y;
  map.image.rgb.assign(texels * 3, 0.0f);
  map.texelKind.assign(texels, TexelKind::Empty);
  map.texelChart.assign(texels, -1);
  for (size_t c = 0; c < map.charts.size(); ++c)
    for (int y = map.charts[c].y; y < map.charts[c].y + map.charts[c].height; ++y)
      std::fill_n(map.texelChart.begin() + ptrdiff_t(size_t(y) * size.x + map.charts[c].x), map.charts[c].width,
                  int32_t(c));
  Rasterizer r{map, std::vector<double>(texels, std::numeric_limits<double>::infinity())};
  for (uint32_t t = 0; t < g.triangleCount(); ++t) {
    dvec2 p[3];
    dvec3 L[3];
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = g.triangles[3 * t + k];
      p[k] = atlasPoint(map, map.triangleChart[t], g.vertices[v]);
      L[k] = !flat.empty() && flat[t] ? *flat[t] : vertexL[v];
    }
    r.triangle(map.charts[map.triangleChart[t]], p, L);
  }
  dilate(map, o.gutter);
  return map;
}

ChartedMesh chartedMesh(const Geometry& g, const std::vector<glm::dvec3>& vertexL, const Lightmap& map) {
  ChartedMesh m;
  Geometry& out = m.geometry;
  std::map<std::pair<uint32_t, uint32_t>, uint32_t> split;  // (vertex, chart) -> new vertex
  const dvec2 size(map.image.width, map.image.height);
  for (uint32_t t = 0; t < g.triangleCount(); ++t) {
    const uint32_t chart = map.triangleChart[t];
    const Element& src = g.elements[g.triangleElement[t]];
    Element e = src;
    e.vertexCount = 3;
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = g.triangles[3 * t + k];
      auto [it, added] = split.try_emplace({v, chart}, uint32_t(out.vertices.size()));
      if (added) {
        out.vertices.push_back(g.vertices[v]);
        out.vertexSurface.push_back(g.vertexSurface[v]);
        m.vertexL.push_back(vertexL[v]);
        m.uv.push_back(atlasPoint(map, chart, g.vertices[v]) / size);
      }
      e.vertex[k] = it->second;
      out.triangles.push_back(it->second);
    }
    const dvec3 &a = out.vertices[e.vertex[0]], &b = out.vertices[e.vertex[1]], &c = out.vertices[e.vertex[2]];
    e.area = 0.5 * glm::length(glm::cross(b - a, c - a));
    e.centroid = (a + b + c) / 3.0;
    out.triangleElement.push_back(uint32_t(out.elements.size()));
    out.elements.push_back(e);
  }
  out.boundsMin = g.boundsMin, out.boundsMax = g.boundsMax, out.diagonal = g.diagonal, out.totalArea = g.totalArea;
  return m;
}

Lightmap writeLightmapFiles(const LightmapFiles& files, const Scene& scene, const Geometry& g,
                            const std::vector<glm::dvec3>& vertexL, const ToneMap& toneMap,
                            const LightmapOptions& options, const std::vector<std::optional<glm::dvec3>>& flat) {
  Lightmap map = buildLightmap(g, vertexL, options, flat);
  writeExr(files.exr, map.image);
  writePng(files.png, map.image.width, map.image.height, toneMapSrgb8(map.image, toneMap));
  // The GLB embeds lightmap.png's own bytes.
  std::ifstream in(files.png.tmpPath(), std::ios::binary);
  const ChartedMesh charted = chartedMesh(g, vertexL, map);
  GlbAtlas glbAtlas{charted.uv, std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {})};
  if (!in.good() && !in.eof()) throw RuntimeError(files.png.path() + ": cannot read back for the GLB");
  writeGlb(files.glb, scene, charted.geometry, charted.vertexL, toneMap, &glbAtlas);
  return map;
}

}  // namespace rad
