// libFuzzer target: any text through the scene parser and validator must either give a scene
// that keeps the validator's promises or throw InputError; nothing else (no crash, no other
// exception, no sanitizer report). Valid scenes also go through the pre-bake checks
// (solver/mesh/diagnostics.h) and, when small, meshing, as the bake does them.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include <nlohmann/json.hpp>

#include "mesh/diagnostics.h"
#include "base/error.h"
#include "mesh/geometry.h"
#include "scene/scene.h"

namespace {

void require(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "scene_fuzz: validated scene breaks a promise: %s\n", what);
    std::abort();
  }
}

bool finite3(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    rad::Scene s = rad::parseScene(text, "fuzz.json");
    require(!s.materials.empty() && !s.surfaces.empty(), "materials and surfaces present");
    for (const rad::Material& m : s.materials)
      for (int c = 0; c < 3; ++c) {
        require(m.reflectance[c] >= 0 && m.reflectance[c] < 1, "reflectance in [0, 1)");
        require(std::isfinite(m.emission[c]) && m.emission[c] >= 0, "emission finite and >= 0");
      }
    for (const rad::Surface& surface : s.surfaces) {
      require(surface.material < s.materials.size(), "material index in range");
      require(surface.polygon.empty() || surface.polygon.size() >= 3, "polygons have 3 vertices or more");
      for (const glm::dvec3& v : surface.polygon) require(finite3(v), "finite vertices");
      for (const rad::Facet& f : surface.facets) {
        require(f.polygon.size() >= 3, "facets have 3 vertices or more");
        require(f.material < s.materials.size(), "facet material in range");
        for (const glm::dvec3& v : f.polygon) require(finite3(v), "finite facet vertices");
      }
    }
    require(s.solver.patch_size > 0 && s.solver.element_size > 0, "sizes > 0");
#ifdef SCENE_FUZZ_UNGUARDED  // meshing counts without the bake's pre-checks (how the countMesh overflow was found)
    (void)rad::countMesh(s);
#endif
    (void)rad::settingsJson(s);
    (void)rad::sceneWarnings(s, 5);
    rad::checkRepresentable(s);
    const double elements = rad::estimateElementCount(s);
    rad::checkElementBudget(s, elements, {uint64_t(1) << 32, 0, 0});
    if (elements <= 20000) {  // as the bake: meshed only once the counts are known to fit
      rad::Geometry g = rad::buildGeometry(s, 20000);
      require(double(g.elements.size()) == elements, "estimateElementCount matches the mesher");
      for (const rad::Element& e : g.elements) require(std::isfinite(e.area) && finite3(e.centroid), "finite elements");
    }
  } catch (const rad::InputError&) {
  }
  return 0;
}
