#include "output/render_data.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <utility>

#include <glm/geometric.hpp>

#include "base/error.h"
#include "base/input_file.h"

namespace rad {

namespace {

constexpr uint32_t kByteOrderMark = 0x01020304;
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8;  // magic, version, byte order, payload bytes, checksum

uint64_t fnv1a(const char* p, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(p[i])) * 1099511628211ull;
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void vec(const glm::dvec3& v) { pod(v.x), pod(v.y), pod(v.z); }
  void count(size_t n) { pod(uint64_t(n)); }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Reads the payload; any shortfall, impossible count or non-finite value is corruption.
class Reader {
 public:
  Reader(const std::string& bytes, size_t at, const std::string& path) : b_(bytes), at_(at), path_(path) {}
  template <class T>
  T pod() {
    if (b_.size() - at_ < sizeof(T)) corrupt("it ends early");
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  double real() {
    double x = pod<double>();
    if (!std::isfinite(x)) corrupt("it holds a non-finite number");
    return x;
  }
  glm::dvec3 vec() {
    glm::dvec3 v;
    v.x = real(), v.y = real(), v.z = real();
    return v;
  }
  // A count of items of at least `itemBytes` each, no more than the bytes left could hold.
  size_t count(size_t itemBytes) {
    uint64_t n = pod<uint64_t>();
    if (n > (b_.size() - at_) / itemBytes) corrupt("a count exceeds what the file holds");
    return size_t(n);
  }
  bool atEnd() const { return at_ == b_.size(); }
  [[noreturn]] void corrupt(const std::string& why) const {
    throw InputError(path_ + ": corrupt saved solution (" + why + "); bake the scene again");
  }

 private:
  const std::string& b_;
  size_t at_;
  const std::string& path_;
};

void writeCamera(Writer& w, const std::optional<Camera>& camera) {
  w.pod(uint32_t(camera ? 1 : 0));
  if (!camera) return;
  w.vec(camera->position), w.vec(camera->look_at), w.vec(camera->up);
  w.pod(camera->fov_y_deg), w.pod(int32_t(camera->width)), w.pod(int32_t(camera->height));
}

std::optional<Camera> readCamera(Reader& r) {
  uint32_t has = r.pod<uint32_t>();
  if (has > 1) r.corrupt("the camera flag is " + std::to_string(has));
  if (!has) return std::nullopt;
  Camera c;
  c.position = r.vec(), c.look_at = r.vec(), c.up = r.vec();
  c.fov_y_deg = r.real();
  c.width = r.pod<int32_t>(), c.height = r.pod<int32_t>();
  if (c.width < 1 || c.height < 1) r.corrupt("the camera size is not positive");
  return c;
}

void writeMaterial(Writer& w, const Material& m) {
  w.vec(m.reflectance), w.vec(m.emission), w.vec(m.specular);
  w.pod(m.shininess);
}

Material readMaterial(Reader& r) {
  Material m;
  m.reflectance = r.vec(), m.emission = r.vec(), m.specular = r.vec();
  m.shininess = r.real();
  return m;
}

void writeLight(Writer& w, const Light& l) {
  w.pod(uint32_t(l.type));
  w.vec(l.position), w.vec(l.direction), w.vec(l.power), w.vec(l.irradiance);
  w.pod(l.cone_angle_deg), w.pod(l.falloff_angle_deg);
}

Light readLight(Reader& r) {
  Light l;
  uint32_t type = r.pod<uint32_t>();
  if (type > uint32_t(LightType::Directional)) r.corrupt("a light has an unknown type " + std::to_string(type));
  l.type = LightType(type);
  l.position = r.vec(), l.direction = r.vec(), l.power = r.vec(), l.irradiance = r.vec();
  l.cone_angle_deg = r.real(), l.falloff_angle_deg = r.real();
  return l;
}

template <class T, class Item>
void writeList(Writer& w, const std::vector<T>& items, Item item) {
  w.count(items.size());
  for (const T& x : items) item(w, x);
}

template <class T, class Item>
std::vector<T> readList(Reader& r, size_t itemBytes, Item item) {
  std::vector<T> out(r.count(itemBytes));
  for (T& x : out) x = item(r);
  return out;
}

std::string payload(const RenderData& d) {
  Writer w;
  writeCamera(w, d.camera);
  w.pod(d.diagonal);
  w.vec(d.ambient);
  for (const auto* list : {&d.vertices, &d.normals, &d.radiance})
    writeList(w, *list, [](Writer& w, const glm::dvec3& v) { w.vec(v); });
  writeList(w, d.triangles, [](Writer& w, uint32_t i) { w.pod(i); });
  writeList(w, d.triangleMaterial, [](Writer& w, uint32_t i) { w.pod(i); });
  writeList(w, d.materials, writeMaterial);
  writeList(w, d.lights, writeLight);
  writeList(w, d.emitters, [](Writer& w, const EmitterLight& e) { w.vec(e.centroid), w.vec(e.normal), w.vec(e.power); });
  return std::move(w.bytes());
}

// Sizes and indices that agree with each other, checked before a renderer trusts them.
void checkConsistent(const RenderData& d, const Reader& r) {
  const size_t nv = d.vertices.size();
  if (d.normals.size() != nv || d.radiance.size() != nv) r.corrupt("per-vertex lists differ in length");
  if (d.triangles.size() % 3 != 0 || d.triangleMaterial.size() * 3 != d.triangles.size())
    r.corrupt("triangle lists differ in length");
  for (uint32_t v : d.triangles)
    if (v >= nv) r.corrupt("a triangle names vertex " + std::to_string(v) + " of " + std::to_string(nv));
  for (uint32_t m : d.triangleMaterial)
    if (m >= d.materials.size()) r.corrupt("a triangle names a material that is not there");
}

}  // namespace

RenderData makeRenderData(const Scene& scene, const Geometry& geo, const Geometry& display,
                          const std::vector<glm::dvec3>& vertexL, const std::vector<glm::dvec3>& elementB) {
  RenderData d;
  d.camera = scene.camera;
  d.diagonal = display.diagonal;
  d.vertices = display.vertices;
  d.normals = vertexNormals(display);
  d.radiance = vertexL;
  d.triangles = display.triangles;
  for (uint32_t e : display.triangleElement) d.triangleMaterial.push_back(display.elements[e].material);
  d.materials = scene.materials;
  d.lights = scene.lights;
  // One emitter light per (surface, material) that emits; the ambient over every element.
  struct Emitter {
    EmitterLight light{glm::dvec3(0.0), glm::dvec3(0.0), glm::dvec3(0.0)};
    double area = 0.0;
  };
  std::map<std::pair<uint32_t, uint32_t>, Emitter> emitters;
  double area = 0.0;
  for (size_t i = 0; i < geo.elements.size(); ++i) {
    const Element& e = geo.elements[i];
    const glm::dvec3 E = scene.materials[e.material].emission;
    area += e.area;
    d.ambient += e.area * (elementB[i] - E) / M_PI;
    if (!(E.x > 0 || E.y > 0 || E.z > 0)) continue;
    Emitter& m = emitters[{e.surface, e.material}];
    m.light.centroid += e.area * e.centroid, m.light.normal += e.area * e.normal, m.light.power += e.area * E;
    m.area += e.area;
  }
  if (area > 0) d.ambient /= area;
  for (auto& [key, m] : emitters) {
    m.light.centroid /= m.area;
    // A curved emitter's normals may cancel (a sphere): its lobe is then left pointing nowhere.
    if (glm::length(m.light.normal) > 0) m.light.normal = glm::normalize(m.light.normal);
    d.emitters.push_back(m.light);
  }
  return d;
}

void writeRenderData(AtomicFile& file, const RenderData& d) {
  const std::string body = payload(d);
  Writer head;
  head.bytes().append(kRenderDataMagic, sizeof kRenderDataMagic);
  head.pod(kRenderDataVersion);
  head.pod(kByteOrderMark);
  head.pod(uint64_t(body.size()));
  head.pod(fnv1a(body.data(), body.size()));
  std::ofstream f(file.tmpPath(), std::ios::binary);
  f << head.bytes() << body;
  f.close();
  if (!f) throw RuntimeError(file.path() + ": cannot write: " + std::strerror(errno ? errno : EIO));
}

RenderData readRenderData(const std::string& path) {
  const std::string bytes = readInputFile(path);
  if (bytes.size() < sizeof kRenderDataMagic || std::memcmp(bytes.data(), kRenderDataMagic, 8) != 0)
    throw InputError(path + ": not a saved solution (no render.bin magic number); expected the render.bin a bake "
                            "writes into its output directory");
  Reader r(bytes, 8, path);
  const uint32_t version = r.pod<uint32_t>();
  if (version != kRenderDataVersion)
    throw InputError(path + ": saved solution version " + std::to_string(version) + ", this radiosity reads version " +
                     std::to_string(kRenderDataVersion) + "; bake the scene again");
  if (r.pod<uint32_t>() != kByteOrderMark) r.corrupt("written on a machine of the other byte order");
  const uint64_t size = r.pod<uint64_t>(), sum = r.pod<uint64_t>();
  if (bytes.size() != kHeaderBytes + size)
    r.corrupt("the payload is " + std::to_string(bytes.size() - std::min(bytes.size(), kHeaderBytes)) +
              " bytes, the header says " + std::to_string(size));
  if (fnv1a(bytes.data() + kHeaderBytes, size) != sum) r.corrupt("the checksum does not match");
  RenderData d;
  d.camera = readCamera(r);
  d.diagonal = r.real();
  d.ambient = r.vec();
  for (auto* list : {&d.vertices, &d.normals, &d.radiance}) *list = readList<glm::dvec3>(r, 24, [](Reader& r) { return r.vec(); });
  d.triangles = readList<uint32_t>(r, 4, [](Reader& r) { return r.pod<uint32_t>(); });
  d.triangleMaterial = readList<uint32_t>(r, 4, [](Reader& r) { return r.pod<uint32_t>(); });
  d.materials = readList<Material>(r, 80, readMaterial);
  d.lights = readList<Light>(r, 116, readLight);
  d.emitters = readList<EmitterLight>(r, 72, [](Reader& r) {
    EmitterLight e;
    e.centroid = r.vec(), e.normal = r.vec(), e.power = r.vec();
    return e;
  });
  if (!r.atEnd()) r.corrupt("bytes are left after the last list");
  checkConsistent(d, r);
  return d;
}

Geometry viewGeometry(const RenderData& d) {
  Geometry g;
  g.vertices = d.vertices;
  g.triangles = d.triangles;
  g.diagonal = d.diagonal;
  return g;
}

}  // namespace rad
