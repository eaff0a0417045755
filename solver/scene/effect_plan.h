// The effect plan: which effects a scene calls for, decided from the scene alone before solving
// (pure: no mesh, no device), written to run.json "effects" and the bake summary. An effect
// not simulated is one whose work cannot change the answer:
//   - interreflection: no surface with reflectance > 0 can receive light (from an emitter
//     polygon or a light, ignoring occlusion): only the emitters shoot, the solve stops after
//     the direct transport;
//   - occlusion: nothing can block anything: every polygon lies on the front side of every
//     other's plane (one convex enclosure seen from inside, nothing inside it), every point or
//     spot light is in front of every plane and every directional light shines on the front
//     of every polygon. A segment between two points in the front half-spaces of every plane
//     stays in them (they are convex), so it crosses no polygon: the ray casters cast no
//     shadow rays (visibility is 1), the hemicube has nothing to cull or hide;
//   - lights: the scene has point, spot or directional lights (shot first);
//   - specular: some material has specular > 0 (Phong highlights, shown by renders only).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace rad {

struct Effect {
  bool simulated = true;
  std::string reason;
};

struct EffectPlan {
  Effect interreflection, occlusion, lights, specular;
  // In run.json's order, with their names.
  std::vector<std::pair<std::string, const Effect*>> entries() const {
    return {{"interreflection", &interreflection}, {"occlusion", &occlusion}, {"lights", &lights},
            {"specular", &specular}};
  }
};

// With solver.effects "all", interreflection and occlusion are simulated whatever the scene.
EffectPlan planEffects(const Scene& scene);

// "effects: interreflection yes, occlusion no (one convex enclosure ...), ...": the bake summary.
std::string effectSummary(const EffectPlan& plan);

}  // namespace rad
