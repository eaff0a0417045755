// OBJ import: a first pass over the text checks what tinyobjloader would accept silently (a
// vertex "nan" reads as 0 there, an index past the end is kept) and notes line numbers;
// tinyobjloader then parses faces, groups and usemtl names; faces are cleaned into facets.
#include "scene/obj_import.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <glm/geometric.hpp>
#include <tiny_obj_loader.h>

#include "base/error.h"
#include "base/input_file.h"
#include "base/stop.h"
#include "scene/shapes.h"

namespace rad {
namespace {

using glm::dvec3;

// A face's corners may lie this far (times its size) off its plane and still be one facet;
// beyond it a quad is split into two triangles, which costs nothing.
constexpr double kPlanarTolerance = 1e-4;
// Warn when the largest face's edge exceeds the median face's by this: every face gets the
// element grid of the largest.
constexpr double kSizeSpreadWarning = 8.0;

struct Scan {
  std::vector<dvec3> positions;
  std::vector<size_t> faceLines;  // lines of the faces of 3 or more vertices, in order
  std::vector<std::string> materialNames;
  size_t shortFaces = 0;          // faces of fewer than 3 vertices
};

std::vector<std::string> tokens(const std::string& line, size_t from) {
  std::vector<std::string> out;
  std::istringstream s(line.substr(from));
  std::string t;
  while (s >> t) out.push_back(t);
  return out;
}

struct Reader {
  const ObjImport& o;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(locate(o.sceneFile, o.jsonPath, "'" + o.shownName + "' " + what));
  }

  Scan scan(const std::string& text) const {
    Scan s;
    std::set<std::string> names;
    struct Ref {
      long index;
      size_t line;
    };
    std::vector<Ref> forward;  // positive indices, checked once every vertex is known
    size_t lineNo = 0, start = 0;
    while (start < text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(start, end - start);
      start = end + 1;
      ++lineNo;
      if ((lineNo & 0xffff) == 0) throwIfStopped("reading an OBJ mesh");
      if (!line.empty() && line.back() == '\r') line.pop_back();
      size_t at = line.find_first_not_of(" \t");
      if (at == std::string::npos) continue;
      auto is = [&](const char* key) {
        size_t n = std::strlen(key);
        return line.compare(at, n, key) == 0 && at + n < line.size() && (line[at + n] == ' ' || line[at + n] == '\t');
      };
      const std::string where = "line " + std::to_string(lineNo) + ": ";
      if (is("v")) {
        std::vector<std::string> t = tokens(line, at + 1);
        const std::string vertex = "vertex " + std::to_string(s.positions.size() + 1);
        if (t.size() < 3) fail(where + vertex + " has " + std::to_string(t.size()) + " coordinates, expected 3");
        dvec3 p;
        for (int k = 0; k < 3; ++k) {
          char* stop = nullptr;
          errno = 0;
          double x = std::strtod(t[k].c_str(), &stop);
          if (stop == t[k].c_str() || *stop != '\0') fail(where + vertex + ": '" + t[k] + "' is not a number");
          if (!std::isfinite(x)) fail(where + vertex + " is not finite ('" + t[k] + "')");
          if (std::abs(x) > FLT_MAX) fail(where + vertex + " is out of range ('" + t[k] + "'; the device holds 32-bit floats)");
          p[k] = x;
        }
        s.positions.push_back(p);
      } else if (is("f")) {
        std::vector<std::string> t = tokens(line, at + 1);
        for (const std::string& tok : t) {
          char* stop = nullptr;
          errno = 0;
          long index = std::strtol(tok.c_str(), &stop, 10);
          if (stop == tok.c_str() || (*stop != '\0' && *stop != '/') || errno == ERANGE || index == 0 ||
              std::abs(index) > long(INT32_MAX))
            fail(where + "face vertex '" + tok + "' is not a vertex index (indices count from 1; negative ones from the end)");
          if (index < 0 && long(s.positions.size()) + index < 0)
            fail(where + "face vertex " + tok + " refers to a vertex before the first (only " +
                 std::to_string(s.positions.size()) + " are defined above it)");
          if (index > 0) forward.push_back({index, lineNo});
        }
        if (t.size() >= 3) s.faceLines.push_back(lineNo);
        else ++s.shortFaces;
      } else if (line.compare(at, 6, "usemtl") == 0) {
        std::vector<std::string> t = tokens(line, at + 6);
        if (!t.empty() && names.insert(t[0]).second) s.materialNames.push_back(t[0]);
      }
    }
    for (const Ref& r : forward)
      if (size_t(r.index) > s.positions.size())
        fail("line " + std::to_string(r.line) + ": face vertex " + std::to_string(r.index) + " is past the last vertex (the file has " +
             std::to_string(s.positions.size()) + ")");
    return s;
  }
};

double diameter(const std::vector<dvec3>& p) {
  double d = 0.0;
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = i + 1; j < p.size(); ++j) d = std::max(d, glm::distance(p[i], p[j]));
  return d;
}

bool planarConvex(const std::vector<dvec3>& p) {
  const dvec3 n = newellNormal(p);
  const double size = diameter(p), len = glm::length(n);
  if (!(len > 0)) return false;
  dvec3 c(0.0);
  for (const dvec3& v : p) c += v / double(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    if (std::abs(glm::dot(p[i] - c, n / len)) > kPlanarTolerance * size) return false;
    dvec3 a = p[i] - p[(i + p.size() - 1) % p.size()], b = p[(i + 1) % p.size()] - p[i];
    if (!(glm::dot(glm::cross(a, b), n) > 1e-9 * glm::length(a) * glm::length(b) * len)) return false;
  }
  return true;
}

// Ear clipping in the plane of the Newell normal; false when no ear is left (the polygon
// crosses itself).
bool earClip(std::vector<dvec3> p, std::vector<std::vector<dvec3>>& out) {
  const dvec3 n = newellNormal(p);
  auto convex = [&](const dvec3& a, const dvec3& b, const dvec3& c) {
    return glm::dot(glm::cross(b - a, c - b), n) > 0;
  };
  auto inside = [&](const dvec3& q, const dvec3& a, const dvec3& b, const dvec3& c) {
    return glm::dot(glm::cross(b - a, q - a), n) >= 0 && glm::dot(glm::cross(c - b, q - b), n) >= 0 &&
           glm::dot(glm::cross(a - c, q - c), n) >= 0;
  };
  while (p.size() > 3) {
    bool clipped = false;
    for (size_t i = 0; i < p.size() && !clipped; ++i) {
      const size_t a = (i + p.size() - 1) % p.size(), c = (i + 1) % p.size();
      if (!convex(p[a], p[i], p[c])) continue;
      bool empty = true;
      for (size_t k = 0; k < p.size() && empty; ++k)
        if (k != a && k != i && k != c && p[k] != p[a] && p[k] != p[i] && p[k] != p[c])
          empty = !inside(p[k], p[a], p[i], p[c]);
      if (!empty) continue;
      out.push_back({p[a], p[i], p[c]});
      p.erase(p.begin() + long(i));
      clipped = true;
    }
    if (!clipped) return false;
  }
  out.push_back(p);
  return true;
}

// tinyobjloader does not read the .mtl (importObj does): a made-up one names every usemtl
// material, so that it keeps the names (it drops those its .mtl lacks). Lines keep their
// numbers but one.
void parseWithNames(const Reader& reader, const std::string& text, const Scan& scan, tinyobj::ObjReader& parser) {
  std::string mtl, obj = "mtllib radiosity-names.mtl\n";
  for (const std::string& name : scan.materialNames) mtl += "newmtl " + name + "\n";
  {
    size_t start = 0;
    while (start <= text.size()) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(start, end - start);
      size_t at = line.find_first_not_of(" \t");
      if (at != std::string::npos && line.compare(at, 6, "mtllib") == 0) line = "# " + line;
      obj += line + "\n";
      start = end + 1;
    }
  }
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;
  config.vertex_color = false;
  if (!parser.ParseFromString(obj, mtl, config)) {
    std::string err = parser.Error();
    while (!err.empty() && (err.back() == '\n' || err.back() == '.')) err.pop_back();
    // Its line numbers count the mtllib line put in front.
    for (size_t at = err.find("line "); at != std::string::npos; at = err.find("line ", at + 5)) {
      size_t digits = at + 5, end = digits;
      while (end < err.size() && std::isdigit(static_cast<unsigned char>(err[end]))) ++end;
      if (end > digits) err.replace(digits, end - digits, std::to_string(std::stoul(err.substr(digits, end - digits)) - 1));
    }
    reader.fail("cannot be read: " + (err.empty() ? std::string("tinyobjloader failed") : err));
  }
  const tinyobj::attrib_t& attrib = parser.GetAttrib();
  if (attrib.vertices.size() != 3 * scan.positions.size())
    reader.fail("cannot be read: tinyobjloader found " + std::to_string(attrib.vertices.size() / 3) +
                " vertices where " + std::to_string(scan.positions.size()) + " were expected");
}

// "face 12 (line 40)": the line only when every face tinyobjloader found has a line in the scan.
struct FaceNames {
  const Scan& scan;
  bool linesKnown;  // then face k is on scan.faceLines[k]
  std::string operator()(size_t k) const {
    std::string s = "face " + std::to_string(k + 1);
    if (linesKnown && k < scan.faceLines.size()) s += " (line " + std::to_string(scan.faceLines[k]) + ")";
    return s;
  }
};

struct FaceCounts {
  size_t faceNo = 0, degenerate = 0, split = 0, unsplittable = 0, firstDegenerate = 0;
  std::set<std::string> usedNames;
  std::map<std::string, size_t> unmapped;  // usemtl name without a mesh.materials or .mtl entry -> faces
  const std::map<std::string, Material>* mtl = nullptr;
  std::map<std::string, uint32_t> fromMtl;  // usemtl name -> scene index of its .mtl material
};

// The mesh.materials entry of face f's usemtl name, else its .mtl material, else the surface's.
uint32_t faceMaterial(const ObjImport& o, const tinyobj::shape_t& shape, size_t f,
                      const std::vector<tinyobj::material_t>& materials, FaceCounts& c, ObjMesh& mesh) {
  int id = f < shape.mesh.material_ids.size() ? shape.mesh.material_ids[f] : -1;
  if (id < 0 || size_t(id) >= materials.size()) return o.material;
  const std::string& name = materials[size_t(id)].name;
  if (auto it = o.byName.find(name); it != o.byName.end()) {
    c.usedNames.insert(it->first);
    return it->second;
  }
  if (auto it = c.fromMtl.find(name); it != c.fromMtl.end()) return it->second;
  if (auto it = c.mtl->find(name); it != c.mtl->end()) {
    const uint32_t index = o.firstNewMaterial + uint32_t(mesh.materials.size());
    mesh.materials.push_back(it->second);
    mesh.materials.back().name = o.shownName + ":" + name;
    return c.fromMtl[name] = index;
  }
  if (!name.empty()) ++c.unmapped[name];
  return o.material;
}

// Cleans face c.faceNo (mirrored, repeated vertices dropped) and adds it as facets: whole when
// a triangle or a planar convex quad, else ear-clipped; degenerate ones are counted and skipped.
void addFace(std::vector<dvec3> p, uint32_t material, bool mirror, FaceCounts& c, ObjMesh& mesh) {
  if (mirror) std::reverse(p.begin() + (p.empty() ? 0 : 1), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  while (p.size() > 1 && p.back() == p.front()) p.pop_back();
  const double size = diameter(p);
  if (p.size() < 3 || !(0.5 * glm::length(newellNormal(p)) > 1e-12 * size * size)) {
    if (c.degenerate++ == 0) c.firstDegenerate = c.faceNo;
    return;
  }
  std::vector<std::vector<dvec3>> pieces;
  if (p.size() == 3 || (p.size() == 4 && planarConvex(p))) {
    pieces.push_back(p);
  } else if (earClip(p, pieces)) {
    ++c.split;
  } else {
    ++c.unsplittable;
    return;
  }
  for (auto& piece : pieces) {
    const double s = diameter(piece);
    if (!(0.5 * glm::length(glm::cross(piece[1] - piece[0], piece[2] - piece[0])) > 1e-12 * s * s)) continue;
    mesh.facets.push_back({std::move(piece), material, 0.0});
  }
}

void addFaces(const Reader& reader, const tinyobj::ObjReader& parser, const std::vector<dvec3>& world,
              const FaceNames& faceName, FaceCounts& c, ObjMesh& mesh) {
  const ObjImport& o = reader.o;
  const bool mirror = mirrors(o.transform);
  const auto& materials = parser.GetMaterials();
  for (const tinyobj::shape_t& shape : parser.GetShapes()) {
    size_t offset = 0;
    for (size_t f = 0; f < shape.mesh.num_face_vertices.size(); ++f, ++c.faceNo) {
      const size_t count = shape.mesh.num_face_vertices[f];
      std::vector<dvec3> p;
      if (offset + count > shape.mesh.indices.size()) reader.fail(faceName(c.faceNo) + " is cut short");
      for (size_t k = 0; k < count; ++k) {
        int vi = shape.mesh.indices[offset + k].vertex_index;
        if (vi < 0 || size_t(vi) >= world.size()) reader.fail(faceName(c.faceNo) + " refers to a vertex that does not exist");
        p.push_back(world[size_t(vi)]);
      }
      offset += count;
      const uint32_t material = faceMaterial(o, shape, f, materials, c, mesh);
      if ((c.faceNo & 0xffff) == 0) throwIfStopped("loading an OBJ mesh");
      addFace(std::move(p), material, mirror, c, mesh);
    }
  }
}

void importWarnings(const ObjImport& o, const Scan& scan, const FaceCounts& c, const FaceNames& faceName,
                    ObjMesh& mesh) {
  auto warn = [&](const std::string& what) { mesh.warnings.push_back(o.jsonPath + ": '" + o.shownName + "': " + what); };
  if (scan.shortFaces)
    warn(std::to_string(scan.shortFaces) + " faces of fewer than 3 vertices skipped");
  if (c.degenerate)
    warn(std::to_string(c.degenerate) + " degenerate faces (zero area or repeated vertices) skipped, the first " +
         faceName(c.firstDegenerate));
  if (c.split) warn(std::to_string(c.split) + " non-planar or non-convex faces split into triangles");
  if (c.unsplittable) warn(std::to_string(c.unsplittable) + " self-crossing faces skipped");
  for (const auto& [name, index] : o.byName)
    if (!c.usedNames.count(name)) warn("no face uses the OBJ material '" + name + "' that mesh.materials maps");
  for (const auto& [name, faces] : c.unmapped)
    warn(std::to_string(faces) + " faces use the OBJ material '" + name +
         "' (usemtl), which neither mesh.materials maps nor a .mtl defines: they take the surface's material");

  std::vector<double> longest;
  for (const Facet& f : mesh.facets) {
    double l = 0.0;
    for (size_t i = 0; i < f.polygon.size(); ++i)
      l = std::max(l, glm::distance(f.polygon[i], f.polygon[(i + 1) % f.polygon.size()]));
    longest.push_back(l);
  }
  std::nth_element(longest.begin(), longest.begin() + long(longest.size() / 2), longest.end());
  const double median = longest[longest.size() / 2];
  const double largest = *std::max_element(longest.begin(), longest.end());
  if (largest > kSizeSpreadWarning * median) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.3g", largest / median);
    warn(std::string("face sizes differ: the longest edge is ") + ratio +
         "x the median face's; every face gets the element grid of the largest (no T-vertices), so small faces "
         "get many small elements (remesh to even sizes to save them)");
  }
}

}  // namespace

ObjMesh importObjText(const std::string& text, const ObjImport& o, const std::map<std::string, Material>& mtl) {
  Reader reader{o};
  Scan scan = reader.scan(text);
  tinyobj::ObjReader parser;
  parseWithNames(reader, text, scan, parser);

  ObjMesh mesh;
  std::vector<dvec3> world;
  world.reserve(scan.positions.size());
  for (const dvec3& p : scan.positions) world.push_back(applyTransform(o.transform, p));  // double precision

  size_t faceTotal = 0;
  for (const tinyobj::shape_t& shape : parser.GetShapes()) faceTotal += shape.mesh.num_face_vertices.size();
  const FaceNames faceName{scan, faceTotal == scan.faceLines.size()};
  FaceCounts counts;
  counts.mtl = &mtl;
  addFaces(reader, parser, world, faceName, counts, mesh);
  if (counts.faceNo == 0) reader.fail("has no faces");
  if (mesh.facets.empty())
    reader.fail("has no faces with an area (all " + std::to_string(counts.faceNo) + " are degenerate)");

  importWarnings(o, scan, counts, faceName, mesh);
  planUniformly(mesh.facets);
  return mesh;
}

std::map<std::string, Material> parseMtl(const std::string& text, const std::string& sceneFile,
                                         const std::string& where, std::vector<std::string>& warnings) {
  std::map<std::string, Material> out;
  Material* current = nullptr;
  std::istringstream in(text);
  std::string line;
  for (size_t lineNo = 1; std::getline(in, line); ++lineNo) {
    std::vector<std::string> t = tokens(line, 0);
    if (t.empty() || t[0][0] == '#') continue;
    const std::string at = where + " line " + std::to_string(lineNo) + ": ";
    auto fail = [&](const std::string& what) { throw InputError(sceneFile + ": " + at + what); };
    if (t[0] == "newmtl") {
      if (t.size() < 2) fail("newmtl without a name");
      current = &out[t[1]];
      current->name = t[1];
      continue;
    }
    if (t[0] != "Kd" && t[0] != "Ke") continue;
    if (!current) fail(t[0] + " before the first newmtl");
    glm::dvec3 v(0.0);
    for (int k = 0; k < 3; ++k) {
      char* stop = nullptr;
      const char* text = size_t(k + 1) < t.size() ? t[size_t(k + 1)].c_str() : "";
      v[k] = std::strtod(text, &stop);
      if (stop == text || *stop != '\0' || !std::isfinite(v[k]) || v[k] < 0)
        fail(t[0] + ": expected 3 finite numbers >= 0 (r g b)");
    }
    if (t[0] == "Ke") {
      current->emission = v;
      continue;
    }
    if (v.x >= 1 || v.y >= 1 || v.z >= 1)
      warnings.push_back(at + "Kd of material '" + current->name + "' has components of 1 or more, taken as 0.99 (a "
                         "reflectance is below 1, or the light would never settle)");
    current->reflectance = glm::min(v, glm::dvec3(0.99));
  }
  return out;
}

namespace {

// The files the mtllib lines name, in order (a quick pass: the full scan comes later).
std::vector<std::string> mtlLibs(const std::string& text) {
  std::vector<std::string> out;
  for (size_t at = text.find("mtllib"); at != std::string::npos; at = text.find("mtllib", at + 6)) {
    const size_t lineStart = text.rfind('\n', at) == std::string::npos ? 0 : text.rfind('\n', at) + 1;
    if (text.find_first_not_of(" \t", lineStart) != at) continue;  // not the line's first word
    const size_t end = std::min(text.find('\n', at), text.size());
    for (std::string& t : tokens(text.substr(at, end - at), 6)) {
      if (!t.empty() && t.back() == '\r') t.pop_back();
      if (!t.empty()) out.push_back(t);
    }
  }
  return out;
}

}  // namespace

ObjMesh importObj(const std::string& path, const ObjImport& o) {
  const std::string where = locate(o.sceneFile, o.jsonPath, "");
  const std::string text = readInputFile(path, where, o.shownName);
  std::map<std::string, Material> mtl;
  std::vector<std::string> warnings, read;
  for (const std::string& lib : mtlLibs(text)) {
    const std::filesystem::path file = std::filesystem::path(path).parent_path() / lib;
    // A missing .mtl is common and harmless: its names fall to the surface's material, and
    // those faces are counted in the unmapped-name warning.
    if (!std::filesystem::exists(file)) continue;
    const std::string shown = o.jsonPath + ": '" + o.shownName + "': mtllib '" + lib + "'";
    for (auto& [name, m] : parseMtl(readInputFile(file.string(), where, lib), o.sceneFile, shown, warnings))
      mtl.try_emplace(name, m);  // the first library that defines a name wins
    read.push_back(file.string());
  }
  ObjMesh mesh = importObjText(text, o, mtl);
  mesh.warnings.insert(mesh.warnings.begin(), warnings.begin(), warnings.end());
  mesh.inputFiles = read;
  return mesh;
}

}  // namespace rad
