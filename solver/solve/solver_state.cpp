#include "solve/solver_state.h"

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "base/error.h"

namespace rad {

static_assert(std::endian::native == std::endian::little, "state.bin is written little-endian as in memory");

namespace {

constexpr char kMagic[8] = {'R', 'A', 'D', 'S', 'T', 'A', 'T', 'E'};
uint64_t fnv1a(const char* p, size_t n, uint64_t h = 0xcbf29ce484222325ull) {
  for (size_t i = 0; i < n; ++i) h = (h ^ uint8_t(p[i])) * 0x100000001b3ull;
  return h;
}

struct Writer {
  std::string out;
  template <class T>
  void put(const T& v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    put(uint64_t(s.size()));
    out += s;
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    put(uint64_t(v.size()));
    out.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
};

struct Reader {
  const std::string& in;
  size_t at = 0;
  std::string file;

  [[noreturn]] void fail(const std::string& why) const {
    throw InputError(file + ": " + why + " (a state file is written by a bake; bake again without --resume)");
  }
  void need(uint64_t bytes) const {
    if (bytes > in.size() - at)
      fail("truncated: " + std::to_string(in.size()) + " bytes, more expected at byte " + std::to_string(at));
  }
  // n records of `each` bytes, checked without overflow before anything is allocated.
  void needCount(uint64_t n, size_t each) const {
    if (n > (in.size() - at) / each)
      fail("truncated: " + std::to_string(in.size()) + " bytes, " + std::to_string(n) + " records at byte " +
           std::to_string(at));
  }
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, in.data() + at, sizeof v);
    at += sizeof v;
    return v;
  }
  std::string str() {
    const uint64_t n = get<uint64_t>();
    need(n);
    std::string s = in.substr(at, n);
    at += n;
    return s;
  }
  template <class T>
  std::vector<T> vec() {
    const uint64_t n = get<uint64_t>();
    needCount(n, sizeof(T));
    std::vector<T> v(n);
    std::memcpy(v.data(), in.data() + at, n * sizeof(T));
    at += n * sizeof(T);
    return v;
  }
};

void hashBytes(uint64_t& h, const void* p, size_t n) { h = fnv1a(static_cast<const char*>(p), n, h); }
template <class T>
void hashValue(uint64_t& h, const T& v) {
  hashBytes(h, &v, sizeof v);
}

// The flattened key settings ("/solver/patch_size" -> 0.05), to name the one that differs.
nlohmann::json flatKey(const std::string& text) {
  try {
    return nlohmann::json::parse(text).flatten();
  } catch (const nlohmann::json::exception&) {
    return nlohmann::json::object();
  }
}

void encodePayload(Writer& w, const SolverState& s) {
  w.str(s.scenePath);
  w.str(s.keySettings);
  w.put(s.meshHash);
  w.vec(s.B);
  w.vec(s.unshot);
  w.vec(s.patchUnshotPower);
  w.put(s.shots);
  w.put(s.rowRequests);
  w.put(s.rowsComputed);
  w.put(s.escaped);
  w.put(uint32_t(s.reason));
  // Field by field: Progress and the pairs have padding, which would make the file differ run to run.
  w.put(uint64_t(s.history.size()));
  for (const Progress& p : s.history) w.put(p.shots), w.put(p.rowsComputed), w.put(p.unshotFraction), w.put(p.seconds);
  w.vec(s.emitterShot);
  w.vec(s.emitterReaches);
  auto rows = [&](const auto& list) {
    w.put(uint64_t(list.size()));
    for (const auto& [patch, row] : list) {
      w.put(patch);
      w.vec(row.element);
      w.vec(row.factor);
      w.vec(row.nearAt);
      w.vec(row.nearWeight);
      w.put(row.shooterElements);
      w.vec(row.shooterGroup);
    }
  };
  rows(s.rows);
  rows(s.directRows);
}

void decodePayload(Reader& r, SolverState& s) {
  s.scenePath = r.str();
  s.keySettings = r.str();
  s.meshHash = r.get<uint64_t>();
  s.B = r.vec<glm::dvec3>();
  s.unshot = r.vec<glm::dvec3>();
  s.patchUnshotPower = r.vec<double>();
  s.shots = r.get<int64_t>();
  s.rowRequests = r.get<uint64_t>();
  s.rowsComputed = r.get<uint64_t>();
  s.escaped = r.get<double>();
  const uint32_t reason = r.get<uint32_t>();
  if (reason > uint32_t(StopReason::NoEnergy)) r.fail("corrupt: stop reason " + std::to_string(reason));
  s.reason = StopReason(reason);
  const uint64_t shots = r.get<uint64_t>();
  r.needCount(shots, 32);
  for (uint64_t k = 0; k < shots; ++k) {
    Progress p;
    p.shots = r.get<int64_t>(), p.rowsComputed = r.get<uint64_t>();
    p.unshotFraction = r.get<double>(), p.seconds = r.get<double>();
    s.history.push_back(p);
  }
  s.emitterShot = r.vec<uint8_t>();
  s.emitterReaches = r.vec<uint8_t>();
  auto rows = [&](auto add) {
    const uint64_t count = r.get<uint64_t>();
    r.needCount(count, 48);
    for (uint64_t k = 0; k < count; ++k) {
      const uint32_t patch = r.get<uint32_t>();
      SparseRow row;
      row.element = r.vec<uint32_t>();
      row.factor = r.vec<float>();
      row.nearAt = r.vec<uint32_t>();
      row.nearWeight = r.vec<float>();
      row.shooterElements = r.get<uint32_t>();
      row.shooterGroup = r.vec<uint8_t>();
      if (row.element.size() != row.factor.size() || patch >= s.patchUnshotPower.size() ||
          std::any_of(row.element.begin(), row.element.end(), [&](uint32_t e) { return e >= s.B.size(); }))
        r.fail("corrupt: a row names a patch or element the state does not have");
      if (uint64_t(row.nearAt.size()) * row.shooterElements != row.nearWeight.size() ||
          std::any_of(row.nearAt.begin(), row.nearAt.end(), [&](uint32_t k) { return k >= row.element.size(); }) ||
          std::any_of(row.shooterGroup.begin(), row.shooterGroup.end(), [&](uint8_t g) { return g >= row.shooterElements; }))
        r.fail("corrupt: a row's near-field weights do not fit it");
      add(patch, std::move(row));
    }
  };
  rows([&](uint32_t patch, SparseRow row) { s.rows.emplace_back(patch, std::move(row)); });
  rows([&](uint32_t patch, SparseRow row) { s.directRows[patch] = std::move(row); });
  if (r.at != r.in.size()) r.fail("corrupt: " + std::to_string(r.in.size() - r.at) + " bytes after the end");
}

}  // namespace

// How rows are made for given settings, where a build changes it: a state saved by a build
// that made them otherwise resumes none (its cached rows would mix with rows made another way).
// 2 (2026-12-18): the adaptive bake's partly hidden patches shot through the hybrid from their
// lit part instead of by whole ray-cast rows. Unset: before.
constexpr int kRowsRevision = 2;

std::string stateKeySettings(const Scene& scene) {
  nlohmann::json solver = settingsJson(scene)["solver"];
  for (const char* free : {"tolerance", "max_shots", "matrix_budget_mb", "batch", "adaptive", "hemicube_culling",
                           "hemicube_occlusion_culling"})
    solver.erase(free);
  return nlohmann::json{{"solver", solver}, {"rows_revision", kRowsRevision}}.dump();
}

uint64_t stateMeshHash(const Scene& scene, const Geometry& g) {
  uint64_t h = 0xcbf29ce484222325ull;
  hashValue(h, g.patches.size());
  for (const Patch& p : g.patches) {
    hashValue(h, p.surface), hashValue(h, p.firstElement), hashValue(h, p.elementCount);
    hashValue(h, p.area), hashValue(h, p.centroid), hashValue(h, p.normal);
  }
  hashValue(h, g.elements.size());
  for (const Element& e : g.elements) {
    hashValue(h, e.surface), hashValue(h, e.patch), hashValue(h, e.area), hashValue(h, e.centroid);
    const Material& m = scene.materials[e.material];
    hashValue(h, m.reflectance), hashValue(h, m.emission);
  }
  hashBytes(h, g.vertices.data(), g.vertices.size() * sizeof(glm::dvec3));
  return h;
}

std::string encodeState(const SolverState& state) {
  // One string, its room reserved (a bake's state holds tens of MB of rows): the header with
  // the payload's size and checksum filled in once the payload follows it.
  size_t rows = 0;
  for (const auto& [patch, row] : state.rows) rows += row.bytes() + 64;
  for (const auto& [patch, row] : state.directRows) rows += row.bytes() + 64;
  Writer w;
  w.out.reserve(rows + 64 * (state.B.size() + state.history.size() + state.patchUnshotPower.size()) + 4096);
  w.out.append(kMagic, sizeof kMagic);
  w.put(kStateFormatVersion);
  w.put(uint32_t(state.version.size()));
  w.out += state.version;
  const size_t sizeAt = w.out.size();
  w.put(uint64_t(0));
  w.put(uint64_t(0));
  const size_t payloadAt = w.out.size();
  encodePayload(w, state);
  const uint64_t size = w.out.size() - payloadAt, checksum = fnv1a(w.out.data() + payloadAt, size);
  std::memcpy(w.out.data() + sizeAt, &size, sizeof size);
  std::memcpy(w.out.data() + sizeAt + sizeof size, &checksum, sizeof checksum);
  return std::move(w.out);
}

SolverState readState(const std::string& path, const std::string& programVersion) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the state to resume from: " + std::strerror(errno));
  std::stringstream buffer;
  buffer << f.rdbuf();
  const std::string bytes = buffer.str();
  Reader r{bytes, 0, path};
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    r.fail("not a radiosity state file (expected the magic number \"RADSTATE\" at its start)");
  r.at = sizeof kMagic;
  const uint32_t format = r.get<uint32_t>();
  if (format != kStateFormatVersion)
    r.fail("state format version " + std::to_string(format) + ", expected " + std::to_string(kStateFormatVersion));
  SolverState s;
  const uint32_t versionBytes = r.get<uint32_t>();
  r.need(versionBytes);
  s.version = bytes.substr(r.at, versionBytes);
  r.at += versionBytes;
  if (s.version != programVersion)
    r.fail("written by radiosity " + s.version + ", this is radiosity " + programVersion +
           ": form factors may differ between versions");
  const uint64_t size = r.get<uint64_t>(), checksum = r.get<uint64_t>();
  if (size != bytes.size() - r.at)
    r.fail(size > bytes.size() - r.at ? "truncated: the payload has " + std::to_string(bytes.size() - r.at) +
                                            " of its " + std::to_string(size) + " bytes"
                                      : "corrupt: " + std::to_string(bytes.size() - r.at - size) +
                                            " bytes after the payload");
  if (fnv1a(bytes.data() + r.at, size) != checksum) r.fail("corrupt: the payload's checksum does not match");
  decodePayload(r, s);
  return s;
}

void checkStateKey(const SolverState& s, const std::string& path, const std::string& keySettings, uint64_t meshHash,
                   const Geometry& g) {
  const std::string hint =
      ": a state resumes only a bake of the same scene, mesh and form-factor settings (bake again without --resume)";
  if (s.keySettings != keySettings) {
    const nlohmann::json was = flatKey(s.keySettings), now = flatKey(keySettings);
    std::string diff;
    for (const auto& [key, value] : now.items())
      if (!was.contains(key) || was[key] != value)
        diff += (diff.empty() ? "" : ", ") + key.substr(1) + " " + (was.contains(key) ? was[key].dump() : "unset") +
                " in the state, " + value.dump() + " here";
    std::replace(diff.begin(), diff.end(), '/', '.');
    throw InputError(path + ": saved from '" + s.scenePath + "' with other settings (" +
                     (diff.empty() ? "keys differ" : diff) + ")" + hint);
  }
  if (s.meshHash != meshHash || s.B.size() != g.elements.size() || s.patchUnshotPower.size() != g.patches.size())
    throw InputError(path + ": saved from '" + s.scenePath + "' with another mesh or materials (" +
                     std::to_string(s.B.size()) + " elements and " + std::to_string(s.patchUnshotPower.size()) +
                     " patches in the state, " + std::to_string(g.elements.size()) + " and " +
                     std::to_string(g.patches.size()) + " here, or the geometry or materials differ)" + hint);
}

}  // namespace rad
