// The effect plan (scene/effect_plan.h) on four small scenes, each skip checked against
// simulating the effect anyway: the answer must be the same, and the saving is printed.
// CPU only: ray-cast rows (Embree) and the progressive solver.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "base/clock.h"
#include "formfactor/light_irradiance.h"
#include "formfactor/raycast_source.h"
#include "mesh/geometry.h"
#include "scene/effect_plan.h"
#include "scene/scene.h"
#include "solve/progressive.h"
#include "test_support.h"

using namespace rad;

namespace {

std::string face(const char* name, const char* material, const char* polygon) {
  return std::string(R"({"name": ")") + name + R"(", "material": ")" + material + R"(", "polygon": )" + polygon + "}";
}

// A closed unit box of "wall" (inward faces), with `inside` surfaces and `lights`.
std::string box(const std::string& inside, const std::string& lights, double rho = 0.5) {
  const std::string r = std::to_string(rho);
  return R"({"materials": {"wall": {"reflectance": [)" + r + "," + r + "," + r + R"(]},
      "lamp": {"reflectance": [0, 0, 0], "emission": [4, 4, 4]}, "black": {"reflectance": [0, 0, 0]}},
    "surfaces": [)" +
         face("bottom", "wall", "[[0,0,0],[0,0,1],[1,0,1],[1,0,0]]") + "," +
         face("top", "wall", "[[0,1,0],[1,1,0],[1,1,1],[0,1,1]]") + "," +
         face("front", "wall", "[[0,0,0],[1,0,0],[1,1,0],[0,1,0]]") + "," +
         face("back", "wall", "[[0,0,1],[0,1,1],[1,1,1],[1,0,1]]") + "," +
         face("left", "wall", "[[0,0,0],[0,1,0],[0,1,1],[0,0,1]]") + "," +
         face("right", "wall", "[[1,0,0],[1,0,1],[1,1,1],[1,1,0]]") + inside + R"(],
    "lights": [)" + lights + R"(],
    "solver": {"patch_size": 0.25, "element_size": 0.125, "tolerance": 1e-4}})";
}

const std::string kPointLight = R"({"type": "point", "position": [0.5, 0.5, 0.5], "power": [3, 3, 3]})";

struct Solved {
  Solution solution;
  double seconds = 0.0;
  uint64_t rays = 0;  // the lights' shadow rays
};

// A ray-cast solve, the lights shot first, with the given decisions.
Solved solve(const Scene& scene, const Geometry& g, bool occlusion, bool interreflection) {
  const double t0 = now();
  RaycastOptions ro;
  ro.occlusion = occlusion;
  RaycastSource source(g, ro);
  LightIrradiance lights(scene, g, source.embree(), occlusion);
  SolveOptions so = testing_support::solveOptions(scene);
  so.lightIrradiance = lights.perElement();
  so.interreflection = interreflection;
  ProgressiveSolver solver(scene, g, source, so);
  Solved s{solver.solve(), 0.0, lights.raysCast()};
  s.seconds = now() - t0;
  return s;
}

double worstDifference(const std::vector<glm::dvec3>& a, const std::vector<glm::dvec3>& b) {
  double worst = 0.0, scale = 0.0;
  for (size_t i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(a[i][c] - b[i][c])), scale = std::max(scale, std::abs(b[i][c]));
  return scale > 0.0 ? worst / scale : worst;
}

}  // namespace

TEST(EffectPlan, OcclusionIsSkippedInAConvexEnclosureAndGivesTheSameAnswer) {
  // An empty closed box lit by a point light inside: every face is in front of every other's
  // plane, so no segment between two points of it (or from the light) crosses a face. Without
  // shadow rays the solution is the one with them, within 1e-5 relative: the rows are float,
  // and a few rays between points near a corner graze the other wall's edge (measured 1.8e-6).
  Scene scene = parseScene(box("", kPointLight), "box.json");
  const EffectPlan plan = planEffects(scene);
  EXPECT_FALSE(plan.occlusion.simulated) << plan.occlusion.reason;
  EXPECT_TRUE(plan.interreflection.simulated);
  EXPECT_TRUE(plan.lights.simulated);
  Geometry g = buildGeometry(scene);
  Solved with = solve(scene, g, true, true), without = solve(scene, g, false, true);
  EXPECT_EQ(without.rays, 0u);
  EXPECT_GT(with.rays, 0u);
  EXPECT_LT(worstDifference(without.solution.B, with.solution.B), 1e-5);
  std::printf("occlusion skipped: %.3f s instead of %.3f s (%llu light shadow rays and every row's not cast)\n",
              without.seconds, with.seconds, (unsigned long long)with.rays);
  // solver.effects "all" simulates it anyway, and says why it could have been skipped.
  scene.solver.effects = "all";
  const Effect forced = planEffects(scene).occlusion;
  EXPECT_TRUE(forced.simulated);
  EXPECT_NE(forced.reason.find("simulated anyway"), std::string::npos) << forced.reason;

  // A block inside breaks the enclosure: its faces hide parts of the box from each other.
  Scene blocked = parseScene(box(R"(, {"name": "block", "material": "wall", "box": {"size": [0.2, 0.2, 0.2]},
      "transform": {"translate": [0.5, 0.1, 0.5]}})", kPointLight),
                             "box.json");
  EXPECT_TRUE(planEffects(blocked).occlusion.simulated);
  // So does a light outside it, and a directional light (it shines on the backs of faces).
  EXPECT_TRUE(planEffects(parseScene(box("", R"({"type": "point", "position": [0.5, 2, 0.5], "power": [1, 1, 1]})"),
                                     "box.json")).occlusion.simulated);
  EXPECT_TRUE(planEffects(parseScene(box("", R"({"type": "directional", "direction": [0, -1, 0], "irradiance": [1, 1, 1]})"),
                                     "box.json")).occlusion.simulated);
}

TEST(EffectPlan, InterreflectionIsSkippedWhenNothingLitReflectsAndGivesTheSameAnswer) {
  // A black box (reflectance 0) with a lamp on its floor: whatever light reaches is absorbed,
  // so after the lamp's shots there is nothing to shoot. The plan says so; stopping after the
  // direct transport gives the same B (exactly) as letting the solver run on.
  const std::string lamp = R"(, {"name": "lamp", "material": "lamp",
      "polygon": [[0.4, 0.01, 0.4], [0.4, 0.01, 0.6], [0.6, 0.01, 0.6], [0.6, 0.01, 0.4]]})";
  Scene scene = parseScene(box(lamp, "", 0.0), "box.json");
  const EffectPlan plan = planEffects(scene);
  EXPECT_FALSE(plan.interreflection.simulated) << plan.interreflection.reason;
  EXPECT_TRUE(plan.occlusion.simulated);  // the lamp hides the floor under it
  EXPECT_FALSE(plan.lights.simulated);
  Geometry g = buildGeometry(scene);
  Solved on = solve(scene, g, true, true), off = solve(scene, g, true, false);
  EXPECT_EQ(worstDifference(off.solution.B, on.solution.B), 0.0);
  EXPECT_EQ(off.solution.reason, StopReason::Converged);
  std::printf("interreflection skipped: %lld shots instead of %lld (%.3f s, %.3f s)\n", (long long)off.solution.shots,
              (long long)on.solution.shots, off.seconds, on.seconds);
  // A reflective wall that can see the lamp brings interreflection back.
  EXPECT_TRUE(planEffects(parseScene(box(lamp, "", 0.3), "box.json")).interreflection.simulated);
  // So does a light shining on the front of a reflective face.
  EXPECT_TRUE(planEffects(parseScene(box("", kPointLight, 0.3), "box.json")).interreflection.simulated);
}

TEST(EffectPlan, LightsAndSpecularFollowTheScene) {
  Scene plain = parseScene(box("", kPointLight), "box.json");
  EXPECT_TRUE(planEffects(plain).lights.simulated);
  EXPECT_FALSE(planEffects(plain).specular.simulated) << planEffects(plain).specular.reason;
  // Without lights the lights' first shot gives nothing: the same solution as an empty list.
  Scene dark = parseScene(box(R"(, {"name": "lamp", "material": "lamp",
      "polygon": [[0.4, 0.01, 0.4], [0.4, 0.01, 0.6], [0.6, 0.01, 0.6], [0.6, 0.01, 0.4]]})", ""), "box.json");
  EXPECT_FALSE(planEffects(dark).lights.simulated);
  Geometry g = buildGeometry(dark);
  RaycastSource source(g, RaycastOptions{});
  LightIrradiance lights(dark, g, source.embree());
  for (const glm::dvec3& e : lights.perElement()) EXPECT_EQ(e, glm::dvec3(0.0));
  // Specular: simulated exactly where a material has it (the diffuse solve ignores it).
  plain.materials[0].specular = glm::dvec3(0.04);
  const EffectPlan shiny = planEffects(plain);
  EXPECT_TRUE(shiny.specular.simulated);
  EXPECT_NE(shiny.specular.reason.find("'wall'"), std::string::npos) << shiny.specular.reason;
  EXPECT_EQ(effectSummary(shiny), "effects: interreflection yes, occlusion no, lights yes, specular yes");
}
