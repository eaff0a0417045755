#include "scene/shapes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/matrix.hpp>

#include "scene/setting_table.h"

namespace rad {

using glm::dvec3;
using namespace scene_json;

namespace {

constexpr int kMaxSegments = 4096;        // given
constexpr int64_t kMaxFacets = 1'000'000;  // given segments, u x v
constexpr int kMaxDerivedSegments = 1024;  // derived from a patch size far below the shape's size

glm::dmat4 parseMatrix(const Node& n) {
  if (!n.value.is_array() || n.value.size() != 4)
    n.fail("expected 4 rows of 4 numbers (row-major), got " +
           (n.value.is_array() ? "an array of " + std::to_string(n.value.size()) : kind(n.value)));
  glm::dmat4 m(1.0);
  for (size_t r = 0; r < 4; ++r) {
    Node row = n[r];
    if (!row.value.is_array() || row.value.size() != 4)
      row.fail("expected a row of 4 numbers, got " +
               (row.value.is_array() ? "an array of " + std::to_string(row.value.size()) : kind(row.value)));
    for (size_t c = 0; c < 4; ++c) m[c][r] = number(row[c]);  // glm is column-major
  }
  if (m[0][3] != 0 || m[1][3] != 0 || m[2][3] != 0 || m[3][3] != 1)
    n[3].fail("the last row must be [0, 0, 0, 1] (an affine transform)");
  glm::dmat3 l(m);
  double scale = std::max({glm::length(l[0]), glm::length(l[1]), glm::length(l[2])});
  if (!(std::abs(glm::determinant(l)) > 1e-12 * scale * scale * scale))
    n.fail("the matrix is singular (it flattens the surface)");
  return m;
}

glm::dmat4 parseRotation(const Node& n) {
  expectKeys(n, {"axis", "deg"}, {"axis", "deg"});
  dvec3 axis = vec3(n["axis"]);
  if (!(glm::length(axis) > 0)) n["axis"].fail("the rotation axis must not be [0, 0, 0]");
  double deg = number(n["deg"]);
  return glm::rotate(glm::dmat4(1.0), deg * std::numbers::pi / 180.0, glm::normalize(axis));
}

// The largest stretch of the transform's linear part (an upper bound, for deriving segments).
double stretch(const glm::dmat4& m) {
  glm::dmat3 l(m);
  return std::max({glm::length(l[0]), glm::length(l[1]), glm::length(l[2])});
}

int derived(double length, double facetSize, int minimum) {
  if (!(facetSize > 0)) return minimum;
  double n = std::ceil(length / facetSize - 1e-9);
  return std::clamp(n > double(kMaxDerivedSegments) ? kMaxDerivedSegments : int(n), minimum, kMaxDerivedSegments);
}

// "segments": [u, v], each in [minU or minV, kMaxSegments], u x v at most kMaxFacets.
void parseSegments(const Node& v, ShapeSpec& s, int minU, int minV) {
  if (!v.value.is_array() || v.value.size() != 2)
    v.fail("expected an array of 2 integers, got " +
           (v.value.is_array() ? "an array of " + std::to_string(v.value.size()) : kind(v.value)));
  s.segmentsU = integer(v[0], minU, kMaxSegments);
  s.segmentsV = integer(v[1], minV, kMaxSegments);
  // Refuse before building: facets are made while the scene is parsed.
  if (int64_t(s.segmentsU) * s.segmentsV > kMaxFacets)
    v.fail("segments [" + std::to_string(s.segmentsU) + ", " + std::to_string(s.segmentsV) + "] would make " +
           std::to_string(int64_t(s.segmentsU) * s.segmentsV) + " facets, more than the limit of " +
           std::to_string(kMaxFacets));
}

using Rows = scene_json::Rows<ShapeSpec>;

Setting<ShapeSpec> segmentsRow(const std::string& shape, int minU, int minV, const std::string& doc) {
  const std::string max = std::to_string(kMaxSegments);
  const std::string range = minU == minV ? "each in [" + std::to_string(minU) + ", " + max + "]"
                                         : "[" + std::to_string(minU) + ", " + max + "], [" + std::to_string(minV) +
                                               ", " + max + "]";
  return Rows::custom(
      shape + ".segments", "2 integers", range + "; at most " + std::to_string(kMaxFacets) + " facets",
      [minU, minV](const Node& n, ShapeSpec& s) { parseSegments(n, s, minU, minV); },
      [](const ShapeSpec& s) { return nlohmann::json::array({s.segmentsU, s.segmentsV}); }, doc,
      "derived (below)");
}

// box "materials": an object of face -> material name; the names are resolved with the scene's
// materials (scene.cpp), the faces checked here.
Setting<ShapeSpec> boxMaterialsRow() {
  std::string faces;
  for (const char* f : kBoxFaces) faces += (faces.empty() ? "`\"" : ", `\"") + std::string(f) + "\"`";
  return Rows::custom(
      "box.materials", "object", "keys among " + faces + ", each a material name",
      [](const Node& n, ShapeSpec& s) {
        expectObject(n);
        for (const auto& item : n.value.items()) {
          const std::string& face = item.key();  // not a structured binding: clang 14 cannot capture one
          if (std::find_if(std::begin(kBoxFaces), std::end(kBoxFaces), [&](const char* f) { return face == f; }) ==
              std::end(kBoxFaces))
            unknownKey(n, face, "-x, +x, -y, +y, -z, +z");
          s.faceMaterialNames[face] = string(n[face], false);
        }
      },
      [](const ShapeSpec& s) { return nlohmann::json(s.faceMaterialNames); },
      "a material per face, by the side of the box it faces (before `transform`); faces not named take the "
      "surface's `material`",
      "`{}`: every face the surface's `material`");
}

// The keys of "box", "sphere" and "torus", once: parsing, the unknown-key check, the docs
// table and the fuzz dictionary come from here.
const std::vector<Setting<ShapeSpec>>& shapeTable() {
  using S = ShapeSpec;
  const Reals positive{0.0, std::numeric_limits<double>::infinity(), true, false, ""};
  static const std::vector<Setting<S>> table = {
      Rows::reals3("box.size", member(&S::size), positive, "edge lengths along x, y, z"),
      Rows::boolean("box.inward", member(&S::inward), "`true`: the faces point into the box (a room)"),
      boxMaterialsRow(),
      Rows::real("sphere.radius", member(&S::radius), positive, "centred on the origin"),
      segmentsRow("sphere", 3, 2, "around the y axis, and pole to pole"),
      Rows::real("torus.major_radius", member(&S::majorRadius), positive, "the tube's centre circle, in the xz-plane"),
      Rows::real("torus.minor_radius", member(&S::minorRadius), positive, "the tube's", {}, ", < `major_radius`"),
      segmentsRow("torus", 3, 3, "around the y axis, and around the tube"),
  };
  return table;
}

// Facets from a grid of local points: transform the points once (so a point shared by
// neighbouring facets stays bitwise the same), then orient each facet so that its normal
// points away from `inside(centroid)` and drop repeated corners (the poles).
struct FacetMaker {
  const ShapeSpec& s;
  std::vector<Facet> out;

  template <class Inside>
  void add(std::vector<dvec3> local, Inside inside, uint32_t material) {
    local.erase(std::unique(local.begin(), local.end()), local.end());
    while (local.size() > 3 && local.back() == local.front()) local.pop_back();
    if (local.size() < 3) return;
    dvec3 c(0.0);
    for (const dvec3& p : local) c += p / double(local.size());
    if (glm::dot(newellNormal(local), c - inside(c)) < 0) std::reverse(local.begin() + 1, local.end());
    Facet f;
    f.material = material;
    for (const dvec3& p : local) f.polygon.push_back(applyTransform(s.transform, p));
    if (mirrors(s.transform)) std::reverse(f.polygon.begin() + 1, f.polygon.end());
    out.push_back(std::move(f));
  }
};

}  // namespace

dvec3 applyTransform(const glm::dmat4& m, const dvec3& p) { return dvec3(m * glm::dvec4(p, 1.0)); }

bool mirrors(const glm::dmat4& m) { return glm::determinant(glm::dmat3(m)) < 0; }

dvec3 newellNormal(const std::vector<dvec3>& p) {
  dvec3 c(0.0), n(0.0);
  for (const dvec3& v : p) c += v / double(p.size());
  for (size_t i = 0; i < p.size(); ++i) n += glm::cross(p[i] - c, p[(i + 1) % p.size()] - c);
  return n;
}

glm::dmat4 parseTransform(const Node& n) {
  expectKeys(n, {"translate", "rotate", "scale", "matrix"});
  if (auto m = n.find("matrix")) {
    for (const char* other : {"translate", "rotate", "scale"})
      if (n.value.contains(other))
        n[other].fail(std::string("'") + other + "' cannot be combined with 'matrix' (put it in the matrix)");
    return parseMatrix(*m);
  }
  glm::dmat4 scale(1.0), rotate(1.0), translate(1.0);
  if (auto v = n.find("scale")) {
    const std::string expected = "a finite non-zero number";
    auto nonZero = [](double x) { return x != 0; };
    dvec3 f = v->value.is_number() ? dvec3(number(*v, expected, nonZero)) : vec3(*v, expected, nonZero);
    scale = glm::scale(glm::dmat4(1.0), f);
  }
  if (auto v = n.find("rotate")) {
    if (v->value.is_array()) {
      for (size_t i = 0; i < v->value.size(); ++i) rotate = parseRotation((*v)[i]) * rotate;
    } else {
      rotate = parseRotation(*v);
    }
  }
  if (auto v = n.find("translate")) translate = glm::translate(glm::dmat4(1.0), vec3(*v));
  return translate * rotate * scale;
}

ShapeSpec parseShape(const Node& n, const std::string& type, uint32_t material, const glm::dmat4& transform) {
  ShapeSpec s;
  s.type = type;
  s.material = material;
  s.transform = transform;
  parseSettings<ShapeSpec>(n, shapeTable(), s, type + ".");
  if (type == "torus" && !(s.minorRadius < s.majorRadius))
    n.fail("minor_radius " + show(s.minorRadius) + " must be below major_radius " + show(s.majorRadius) +
           " (the tube would cross the axis)");
  return s;
}

std::vector<SettingDoc> shapeSettingDocs() { return describeSettings<ShapeSpec>(shapeTable()); }

std::vector<Facet> tessellate(const ShapeSpec& s, double facetSize) {
  FacetMaker m{s, {}};
  const double pi = std::numbers::pi, k = stretch(s.transform);
  if (s.type == "box") {
    const dvec3 h = s.size / 2.0;
    for (int axis = 0; axis < 3; ++axis)
      for (int sign = -1; sign <= 1; sign += 2) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // cross(e_u, e_v) = e_axis
        std::vector<dvec3> q(4, dvec3(0.0));
        const double du[4] = {-1, 1, 1, -1}, dv[4] = {-1, -1, 1, 1};
        for (int i = 0; i < 4; ++i) q[i][axis] = sign * h[axis], q[i][u] = du[i] * h[u], q[i][v] = dv[i] * h[v];
        const size_t face = size_t(2 * axis + (sign > 0));
        m.add(q, [&](const dvec3& c) { return s.inward ? 2.0 * c : dvec3(0.0); },
              face < s.faceMaterials.size() ? s.faceMaterials[face] : s.material);
      }
    return m.out;  // box faces plan from their own edges, which neighbouring faces share
  }
  if (s.type == "sphere") {
    const double r = s.radius;
    const int nu = s.segmentsU ? s.segmentsU : derived(2 * pi * r * k, facetSize, kMinCircleSegments);
    const int nv = s.segmentsV ? s.segmentsV : derived(pi * r * k, facetSize, kMinCircleSegments / 2);
    auto at = [&](int i, int j) {  // j = 0: the north pole (+y); exactly the same point for every i
      if (j == 0) return dvec3(0, r, 0);
      if (j == nv) return dvec3(0, -r, 0);
      double theta = pi * j / nv, phi = 2 * pi * (i % nu) / nu;
      return dvec3(r * std::sin(theta) * std::cos(phi), r * std::cos(theta), r * std::sin(theta) * std::sin(phi));
    };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        m.add({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, [](const dvec3&) { return dvec3(0.0); },
              s.material);
  } else {
    const double R = s.majorRadius, r = s.minorRadius;
    const int nu = s.segmentsU ? s.segmentsU : derived(2 * pi * (R + r) * k, facetSize, kMinCircleSegments);
    const int nv = s.segmentsV ? s.segmentsV : derived(2 * pi * r * k, facetSize, kMinCircleSegments);
    auto at = [&](int i, int j) {
      double phi = 2 * pi * (i % nu) / nu, psi = 2 * pi * (j % nv) / nv, rho = R + r * std::cos(psi);
      return dvec3(rho * std::cos(phi), r * std::sin(psi), rho * std::sin(phi));
    };
    auto axisPoint = [&](const dvec3& c) {  // the nearest point of the tube's centre circle
      double len = std::hypot(c.x, c.z);
      return len > 0 ? dvec3(R * c.x / len, 0, R * c.z / len) : dvec3(R, 0, 0);
    };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        m.add({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, axisPoint, s.material);
  }
  planUniformly(m.out);
  return m.out;
}

void planUniformly(std::vector<Facet>& facets) {
  double longest = 0.0;
  for (const Facet& f : facets)
    for (size_t i = 0; i < f.polygon.size(); ++i)
      longest = std::max(longest, glm::distance(f.polygon[i], f.polygon[(i + 1) % f.polygon.size()]));
  for (Facet& f : facets) f.planLength = longest;
}

}  // namespace rad
