// Helpers shared by the test binaries: scene files, solver options from a scene, surface means.
#pragma once
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "mesh/geometry.h"
#include "solve/progressive.h"
#include "scene/scene.h"

namespace testing_support {

inline std::string scenePath(const std::string& name) { return std::string(RADIOSITY_SCENES_DIR) + "/" + name; }

// The solver options the bake would use for this scene.
inline rad::SolveOptions solveOptions(const rad::Scene& scene) {
  rad::SolveOptions so;
  so.tolerance = scene.solver.tolerance;
  so.maxShots = scene.solver.max_shots;
  so.seed = scene.solver.seed;
  return so;
}

// Area-weighted mean of one channel of B over the surfaces called `name`.
inline double surfaceMean(const rad::Scene& scene, const rad::Geometry& geo, const std::vector<glm::dvec3>& B,
                          const std::string& name, int channel = 0) {
  double sum = 0.0, area = 0.0;
  for (size_t i = 0; i < geo.elements.size(); ++i) {
    const rad::Element& e = geo.elements[i];
    if (scene.surfaces[e.surface].name != name) continue;
    sum += e.area * B[i][channel];
    area += e.area;
  }
  return sum / area;
}

}  // namespace testing_support
