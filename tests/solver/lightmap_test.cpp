// The lightmap atlas (output/lightmap.h) on meshes with a known radiance: charts do not
// overlap, every chart is an isometric copy of its surface, bilinear sampling anywhere on a
// triangle reads only set texels of its own chart (gutters dilated, no black at borders), and
// the area mean of what a viewer samples equals the mesh's own (per-vertex, linear) mean.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <optional>

#include <glm/geometric.hpp>

#include "mesh/geometry.h"
#include "output/lightmap.h"
#include "scene/scene.h"

namespace {

using glm::dvec2;
using glm::dvec3;
using rad::Lightmap;
using rad::TexelKind;

// A polygon floor, a box standing on it, a sphere and a torus (many small planar facets, smooth
// edges shared between charts).
rad::Scene testScene() {
  return rad::parseScene(R"({
    "materials": { "white": { "reflectance": [0.5, 0.5, 0.5] },
                   "light": { "reflectance": [0, 0, 0], "emission": [1, 1, 1] } },
    "surfaces": [
      { "name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,2],[2,0,2],[2,0,0]] },
      { "name": "box", "material": "white", "box": { "size": [0.5, 0.7, 0.4] },
        "transform": { "translate": [0.5, 0.35, 0.5], "rotate": {"axis": [0, 1, 0], "deg": 30} } },
      { "name": "ball", "material": "light", "sphere": { "radius": 0.3, "segments": [12, 6] },
        "transform": { "translate": [1.4, 0.3, 1.2] } },
      { "name": "ring", "material": "white", "torus": { "major_radius": 0.4, "minor_radius": 0.1 },
        "transform": { "translate": [1, 1, 1] } } ],
    "solver": { "patch_size": 0.25, "element_size": 0.125 } })",
                         "lightmap_test.json");
}

// A radiance that varies linearly in space, different per channel, never black.
dvec3 radianceAt(const dvec3& p) { return {1.0 + p.x, 2.0 + 0.5 * p.y, 1.5 + p.z * p.z}; }

struct Fixture {
  rad::Scene scene = testScene();
  rad::Geometry geo = rad::buildGeometry(scene);
  std::vector<dvec3> L;
  Lightmap map;
  Fixture() {
    for (const dvec3& v : geo.vertices) L.push_back(radianceAt(v));
    rad::LightmapOptions o;
    o.texel = 0.125 / 4;
    map = rad::buildLightmap(geo, L, o);
  }
  dvec3 corner(uint32_t t, int k) const { return geo.vertices[geo.triangles[3 * t + k]]; }
  dvec3 value(uint32_t t, int k) const { return L[geo.triangles[3 * t + k]]; }
};

// Bilinear lookup at atlas pixel coordinates (texel centres at i + 0.5), as a GPU sampler does;
// reports the texels it read.
dvec3 bilinear(const Lightmap& m, dvec2 p, std::vector<size_t>* read = nullptr) {
  const double x = p.x - 0.5, y = p.y - 0.5;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  dvec3 out(0.0);
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const int cx = std::clamp(x0 + dx, 0, m.image.width - 1), cy = std::clamp(y0 + dy, 0, m.image.height - 1);
      const size_t t = size_t(cy) * m.image.width + cx;
      if (read) read->push_back(t);
      const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      for (int c = 0; c < 3; ++c) out[c] += w * m.image.rgb[3 * t + c];
    }
  return out;
}

// Barycentric sample points of a triangle: its corners, edge points and inner points.
std::vector<dvec3> samplePoints() {
  std::vector<dvec3> w;
  const int n = 6;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) w.push_back({double(n - i - j) / n, double(i) / n, double(j) / n});
  return w;
}

TEST(Lightmap, ChartsDoNotOverlapAndFitTheAtlas) {
  Fixture f;
  const Lightmap& m = f.map;
  ASSERT_GT(m.charts.size(), 6u);  // floor, 5 box faces seen, sphere and torus facets
  for (size_t a = 0; a < m.charts.size(); ++a) {
    const auto& A = m.charts[a];
    EXPECT_GE(A.x, 0);
    EXPECT_GE(A.y, 0);
    EXPECT_LE(A.x + A.width, m.image.width);
    EXPECT_LE(A.y + A.height, m.image.height);
    for (size_t b = 0; b < a; ++b) {
      const auto& B = m.charts[b];
      const bool apart = A.x + A.width <= B.x || B.x + B.width <= A.x || A.y + A.height <= B.y || B.y + B.height <= A.y;
      EXPECT_TRUE(apart) << "charts " << a << " and " << b << " overlap";
    }
  }
  // Every triangle lies inside its own chart, the gutter kept free around it.
  for (uint32_t t = 0; t < f.geo.triangleCount(); ++t) {
    const auto& c = m.charts[m.triangleChart[t]];
    for (int k = 0; k < 3; ++k) {
      const dvec2 p = rad::atlasPoint(m, m.triangleChart[t], f.corner(t, k));
      EXPECT_GE(p.x, c.x + m.gutter - 1e-9);
      EXPECT_LE(p.x, c.x + c.width - m.gutter + 1e-9);
      EXPECT_GE(p.y, c.y + m.gutter - 1e-9);
      EXPECT_LE(p.y, c.y + c.height - m.gutter + 1e-9);
    }
  }
}

TEST(Lightmap, ChartsAreIsometric) {
  // Each texel covers texel^2 of its surface: an edge's length in texels is its length / texel.
  Fixture f;
  for (uint32_t t = 0; t < f.geo.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t chart = f.map.triangleChart[t];
      const dvec2 a = rad::atlasPoint(f.map, chart, f.corner(t, k)), b = rad::atlasPoint(f.map, chart, f.corner(t, (k + 1) % 3));
      const double world = glm::length(f.corner(t, k) - f.corner(t, (k + 1) % 3));
      EXPECT_NEAR(glm::length(a - b) * f.map.texel, world, 1e-9 * (1.0 + world));
    }
}

TEST(Lightmap, BilinearSamplingOnTrianglesReadsOnlyTheirChart) {
  // Black bleeding at chart borders: a lookup on a triangle reading an unset texel or another
  // chart's. Gutter texels must be set (dilated), and only inside the chart's rectangle.
  Fixture f;
  size_t dilated = 0;
  for (TexelKind k : f.map.texelKind) dilated += k == TexelKind::Dilated;
  EXPECT_GT(dilated, 0u);
  const std::vector<dvec3> weights = samplePoints();
  size_t bad = 0, reads = 0;
  for (uint32_t t = 0; t < f.geo.triangleCount(); ++t) {
    const uint32_t chart = f.map.triangleChart[t];
    for (const dvec3& w : weights) {
      const dvec3 p = w.x * f.corner(t, 0) + w.y * f.corner(t, 1) + w.z * f.corner(t, 2);
      std::vector<size_t> read;
      bilinear(f.map, rad::atlasPoint(f.map, chart, p), &read);
      for (size_t texel : read) {
        ++reads;
        if (f.map.texelKind[texel] == TexelKind::Empty || f.map.texelChart[texel] != int32_t(chart)) ++bad;
      }
    }
  }
  EXPECT_EQ(bad, 0u) << "of " << reads << " texel reads";
}

TEST(Lightmap, AreaMeanPerSurfaceMatchesTheMesh) {
  // The mesh's own mean: per-vertex radiance, linear over each triangle, area-weighted. The
  // atlas holds point samples of it; a viewer's bilinear lookups over each triangle must give
  // the same mean within 0.5% (the bake's stated tolerance; here the field is smooth, so less).
  Fixture f;
  const std::vector<dvec3> weights = samplePoints();
  std::map<uint32_t, std::pair<dvec3, double>> exact, sampled;  // surface -> (sum of L A, A)
  for (uint32_t t = 0; t < f.geo.triangleCount(); ++t) {
    const uint32_t s = f.geo.elements[f.geo.triangleElement[t]].surface, chart = f.map.triangleChart[t];
    const double A = 0.5 * glm::length(glm::cross(f.corner(t, 1) - f.corner(t, 0), f.corner(t, 2) - f.corner(t, 0)));
    exact[s].first += A * (f.value(t, 0) + f.value(t, 1) + f.value(t, 2)) / 3.0;
    exact[s].second += A;
    dvec3 mean(0.0);
    for (const dvec3& w : weights) {
      const dvec3 p = w.x * f.corner(t, 0) + w.y * f.corner(t, 1) + w.z * f.corner(t, 2);
      mean += bilinear(f.map, rad::atlasPoint(f.map, chart, p)) / double(weights.size());
    }
    // The sample points are not equally weighted for a linear field, but their mean of a
    // linear function is its mean over the triangle (the pattern is symmetric).
    sampled[s].first += A * mean;
    sampled[s].second += A;
  }
  for (const auto& [s, e] : exact)
    for (int c = 0; c < 3; ++c) {
      const double want = e.first[c] / e.second, got = sampled[s].first[c] / sampled[s].second;
      EXPECT_NEAR(got, want, 0.005 * want) << f.scene.surfaces[s].name << " channel " << c;
    }
}

TEST(Lightmap, ChartedMeshSplitsVerticesPerChartWithCoordinatesInside) {
  Fixture f;
  const rad::ChartedMesh m = rad::chartedMesh(f.geo, f.L, f.map);
  ASSERT_EQ(m.geometry.triangleCount(), f.geo.triangleCount());
  ASSERT_EQ(m.uv.size(), m.geometry.vertices.size());
  EXPECT_GT(m.geometry.vertices.size(), f.geo.vertices.size());  // the sphere's shared vertices split
  for (const dvec2& uv : m.uv) {
    EXPECT_GE(uv.x, 0.0);
    EXPECT_LE(uv.x, 1.0);
    EXPECT_GE(uv.y, 0.0);
    EXPECT_LE(uv.y, 1.0);
  }
  for (uint32_t t = 0; t < m.geometry.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) {
      const uint32_t v = m.geometry.triangles[3 * t + k];
      EXPECT_EQ(m.geometry.vertices[v], f.corner(t, k));
      const dvec2 want = rad::atlasPoint(f.map, f.map.triangleChart[t], f.corner(t, k)) /
                         dvec2(f.map.image.width, f.map.image.height);
      EXPECT_NEAR(m.uv[v].x, want.x, 1e-12);
      EXPECT_NEAR(m.uv[v].y, want.y, 1e-12);
    }
}

TEST(Lightmap, FlatTrianglesHoldTheirValue) {
  // The bake's hidden elements: their display triangles filled with one value. The box's
  // triangles get a constant; every texel they cover holds it, the floor keeps its gradient.
  Fixture f;
  std::vector<std::optional<dvec3>> flat(f.geo.triangleCount());
  for (uint32_t t = 0; t < f.geo.triangleCount(); ++t)
    if (f.scene.surfaces[f.geo.elements[f.geo.triangleElement[t]].surface].name == "box") flat[t] = dvec3(7.0, 8.0, 9.0);
  rad::LightmapOptions o;
  o.texel = f.map.texel;
  const Lightmap m = rad::buildLightmap(f.geo, f.L, o, flat);
  size_t boxTexels = 0, floorDiffers = 0;
  for (size_t texel = 0; texel < m.texelKind.size(); ++texel) {
    if (m.texelKind[texel] != TexelKind::Covered) continue;
    const uint32_t surface = m.charts[size_t(m.texelChart[texel])].surface;
    const std::string& name = f.scene.surfaces[surface].name;
    if (name == "box") {
      ++boxTexels;
      EXPECT_EQ(m.image.rgb[3 * texel], 7.0f);
      EXPECT_EQ(m.image.rgb[3 * texel + 2], 9.0f);
    } else if (name == "floor") {
      floorDiffers += m.image.rgb[3 * texel] != f.map.image.rgb[3 * texel];
    }
  }
  EXPECT_GT(boxTexels, 100u);
  EXPECT_EQ(floorDiffers, 0u);
}

TEST(Lightmap, GrowsTheTexelToFitTheLargestSide) {
  Fixture f;
  rad::LightmapOptions o;
  o.texel = 1e-4;  // a 20000 texel floor
  o.maxSize = 512;
  const Lightmap m = rad::buildLightmap(f.geo, f.L, o);
  EXPECT_LE(std::max(m.image.width, m.image.height), 512);
  EXPECT_GT(m.texel, o.texel);
}

}  // namespace
