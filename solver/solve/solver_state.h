// state.bin: what a progressive solve needs to go on from where it stopped (`radiosity bake
// --resume DIR`): per-element B and unshot B, per-patch unshot power, the shot count and
// history, the form-factor rows it had cached (rows are nearly all of a bake's time, and the
// patches that shoot again need theirs again: about run.json's matrix_bytes, 22 MB for the
// Cornell box) and the emitters' direct rows of the adaptive bake (DirectFirstSource), plus a
// key: the program version, a hash of the mesh and materials, and the settings that shape the
// mesh and the form factors. A state whose key differs from the
// bake's is refused (InputError, exit 2) naming what differs; a truncated or corrupt file too.
//
// Layout (little-endian): "RADSTATE", u32 format version, u32 n + n bytes of the program
// version, u64 payload bytes, u64 FNV-1a of the payload, payload. The header is read first, so
// another format or version is named as such before the payload is trusted.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/vec3.hpp>

#include "formfactor/form_factors.h"
#include "mesh/geometry.h"
#include "scene/scene.h"
#include "solve/progressive.h"

namespace rad {

inline constexpr uint32_t kStateFormatVersion = 1;

struct SolverState {
  // The key.
  std::string version;      // RADIOSITY_VERSION of the writer
  std::string scenePath;    // as the bake that wrote it was given it, for messages
  std::string keySettings;  // stateKeySettings(scene), JSON text
  uint64_t meshHash = 0;    // stateMeshHash(scene, geometry)
  // The solve.
  std::vector<glm::dvec3> B, unshot;        // per element
  std::vector<double> patchUnshotPower;     // per patch
  int64_t shots = 0;
  uint64_t rowRequests = 0;  // rows asked of the source so far: the next row's seed follows
  uint64_t rowsComputed = 0;
  double escaped = 0.0;
  StopReason reason = StopReason::Converged;
  std::vector<Progress> history;
  std::vector<uint8_t> emitterShot, emitterReaches;       // per surface
  std::vector<std::pair<uint32_t, SparseRow>> rows;       // the cached rows, least recently used first
  std::map<uint32_t, SparseRow> directRows;               // DirectFirstSource::emitterRows
};

// The solver settings that shape the mesh or the form factors (not tolerance, max_shots,
// batch, the budget, the display's "adaptive" keys): a resumed bake must match them.
std::string stateKeySettings(const Scene& scene);
// Hash of the patches, elements, vertices and each element's reflectance and emission.
uint64_t stateMeshHash(const Scene& scene, const Geometry& geometry);

std::string encodeState(const SolverState& state);
// Reads and checks `path` (magic, format and program version, size, checksum). Throws
// InputError naming the file and what was expected.
SolverState readState(const std::string& path, const std::string& programVersion);
// Throws InputError naming the file and what differs when `state` was not saved by a bake of
// this scene, mesh and form-factor settings.
void checkStateKey(const SolverState& state, const std::string& path, const std::string& keySettings,
                   uint64_t meshHash, const Geometry& geometry);

}  // namespace rad
