#include "debug_views.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "camera_view.h"

namespace rad {

namespace {

using glm::dvec3;

// One cell of a view: a convex polygon of 3 or 4 corners and its colour.
struct Cell {
  dvec3 corner[4];
  uint32_t count = 0;
  dvec3 colour{0.0};
};

dvec3 hsv(double h, double s, double v) {
  const double k[3] = {5.0, 3.0, 1.0};
  dvec3 out;
  for (int c = 0; c < 3; ++c) {
    const double x = std::fmod(k[c] + h * 6.0, 6.0);
    out[c] = v - v * s * std::clamp(std::min(x, 4.0 - x), 0.0, 1.0);
  }
  return out;
}

// A colour of its own for each id: neighbours differ in hue (golden-ratio steps).
dvec3 idColour(uint32_t id) {
  const double h = std::fmod(double(id) * 0.6180339887498949, 1.0);
  return hsv(h, 0.45 + 0.3 * double((id * 2654435761u) >> 30) / 3.0, 0.9);
}

// t in [0, 1]: `from` to `to`.
dvec3 ramp(const dvec3& from, const dvec3& to, double t) { return from + (to - from) * std::clamp(t, 0.0, 1.0); }

Cell cellOf(const dvec3* corners, uint32_t count, const dvec3& colour) {
  Cell c;
  c.count = count;
  std::copy(corners, corners + count, c.corner);
  c.colour = colour;
  return c;
}

Cell elementCell(const Geometry& g, uint32_t e, const dvec3& colour) {
  const Element& el = g.elements[e];
  dvec3 corners[4];
  for (uint32_t k = 0; k < el.vertexCount; ++k) corners[k] = g.vertices[el.vertex[k]];
  return cellOf(corners, el.vertexCount, colour);
}

std::vector<Cell> elementsView(const DebugInputs& in) {
  std::vector<Cell> cells;
  for (uint32_t e = 0; e < in.geo.elements.size(); ++e) cells.push_back(elementCell(in.geo, e, idColour(e)));
  return cells;
}

std::vector<Cell> patchesView(const DebugInputs& in) {
  std::vector<Cell> cells;
  for (uint32_t p = 0; p < in.geo.patches.size(); ++p)
    cells.push_back(cellOf(in.geo.patches[p].corner, in.geo.patches[p].cornerCount, idColour(p)));
  return cells;
}

std::vector<Cell> shotsView(const DebugInputs& in) {
  const uint32_t most = in.patchShots.empty() ? 0 : *std::max_element(in.patchShots.begin(), in.patchShots.end());
  std::vector<Cell> cells;
  for (uint32_t p = 0; p < in.geo.patches.size(); ++p) {
    const uint32_t n = p < in.patchShots.size() ? in.patchShots[p] : 0;
    const double t = most > 1 ? std::log(double(n)) / std::log(double(most)) : 1.0;
    const dvec3 colour = n == 0 ? dvec3(0.02) : ramp({0.02, 0.1, 0.9}, {1.0, 0.85, 0.05}, t);
    cells.push_back(cellOf(in.geo.patches[p].corner, in.geo.patches[p].cornerCount, colour));
  }
  return cells;
}

std::vector<Cell> leaksView(const DebugInputs& in) {
  if (!in.elementLeaks) throw RuntimeError("debug view leaks: no audit data");
  const std::vector<double>& w = *in.elementLeaks;
  const double most = w.empty() ? 0.0 : *std::max_element(w.begin(), w.end());
  std::vector<Cell> cells;
  for (uint32_t e = 0; e < in.geo.elements.size(); ++e) {
    const double v = e < w.size() ? w[e] : 0.0;
    const dvec3 colour = v > 0.0 ? ramp({0.6, 0.0, 0.0}, {1.0, 1.0, 0.1}, (std::log10(v / most) + 4.0) / 4.0) : dvec3(0.18);
    cells.push_back(elementCell(in.geo, e, colour));
  }
  return cells;
}

struct ViewRow {
  const char* name;
  std::vector<Cell> (*cells)(const DebugInputs&);
};
constexpr ViewRow kViews[] = {
    {"elements", elementsView}, {"patches", patchesView}, {"shots", shotsView}, {"leaks", leaksView}};

// Each cell as an inner polygon in its colour inside a ring: black from the edge to `band`
// inwards, then a ramp to the colour over another `band`; band = 15% of the cell's inradius,
// at most 0.4% of the scene's diagonal. Vertices are not shared between cells.
struct OutlinedMesh {
  Geometry geometry;
  std::vector<dvec3> colour;
};
OutlinedMesh outlined(const std::vector<Cell>& cells, double diagonal) {
  OutlinedMesh m;
  Geometry& g = m.geometry;
  for (const Cell& c : cells) {
    dvec3 centre(0.0);
    for (uint32_t k = 0; k < c.count; ++k) centre += c.corner[k] / double(c.count);
    double r = std::numeric_limits<double>::infinity();
    for (uint32_t k = 0; k < c.count; ++k) {
      const dvec3 a = c.corner[k], e = c.corner[(k + 1) % c.count] - a;
      const double len2 = glm::dot(e, e);
      if (len2 > 0.0) r = std::min(r, glm::length(centre - a - e * (glm::dot(centre - a, e) / len2)));
    }
    if (!(r > 0.0) || !std::isfinite(r)) continue;
    const double band = std::min(0.15 * r, 0.004 * diagonal);
    const double scale[3] = {1.0, 1.0 - band / r, 1.0 - 2.0 * band / r};
    const uint32_t base = uint32_t(g.vertices.size());
    for (int ring = 0; ring < 3; ++ring)
      for (uint32_t k = 0; k < c.count; ++k) {
        g.vertices.push_back(centre + (c.corner[k] - centre) * scale[ring]);
        g.vertexSurface.push_back(0);
        m.colour.push_back(ring == 2 ? c.colour : dvec3(0.0));
      }
    auto at = [&](int ring, uint32_t k) { return base + uint32_t(ring) * c.count + k % c.count; };
    for (uint32_t k = 1; k + 1 < c.count; ++k) g.triangles.insert(g.triangles.end(), {at(2, 0), at(2, k), at(2, k + 1)});
    for (int ring = 0; ring < 2; ++ring)
      for (uint32_t k = 0; k < c.count; ++k)
        g.triangles.insert(g.triangles.end(), {at(ring, k), at(ring, k + 1), at(ring + 1, k + 1), at(ring, k),
                                               at(ring + 1, k + 1), at(ring + 1, k)});
  }
  g.triangleElement.assign(g.triangles.size() / 3, 0);
  g.diagonal = diagonal;  // the camera view's near plane is relative to it
  return m;
}

}  // namespace

std::vector<std::string> debugViewNames() {
  std::vector<std::string> names;
  for (const ViewRow& v : kViews) names.emplace_back(v.name);
  return names;
}

bool isDebugView(std::string_view name) {
  return std::any_of(std::begin(kViews), std::end(kViews), [&](const ViewRow& v) { return name == v.name; });
}

std::string debugViewFile(std::string_view name) { return "debug_" + std::string(name) + ".png"; }

ImageRGB renderDebugView(std::string_view name, const DebugInputs& in) {
  if (!in.scene.camera) throw InputError(locate(in.scene.file, "/camera", "--debug-view needs a camera"));
  for (const ViewRow& v : kViews)
    if (name == v.name) {
      const OutlinedMesh m = outlined(v.cells(in), in.geo.diagonal);
      return renderCameraView(in.ctx, m.geometry, m.colour, *in.scene.camera);
    }
  throw RuntimeError("unknown debug view '" + std::string(name) + "'");
}

std::vector<uint8_t> debugViewSrgb8(const ImageRGB& image) {
  std::vector<uint8_t> out(image.rgb.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = uint8_t(std::lround(linearToSrgb(image.rgb[i]) * 255.0f));
  return out;
}

std::string patchShotsCsv(const Scene& scene, const Geometry& geo, const std::vector<uint32_t>& patchShots) {
  std::ostringstream s;
  s << "patch,surface,shots\n";
  for (uint32_t p = 0; p < geo.patches.size(); ++p)
    s << p << ',' << csvField(scene.surfaces[geo.patches[p].surface].name) << ',' << (p < patchShots.size() ? patchShots[p] : 0)
      << '\n';
  return s.str();
}

}  // namespace rad
