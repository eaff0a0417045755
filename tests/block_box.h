// A closed unit box (reflectance 0.5, no light) with a closed block 0.36 wide and 0.4 high
// standing on its floor at [0.3, 0.66] in x and z (open only at its foot), meshed in patches of
// 1/4 and elements of 1/16: the block's walls cross floor elements at 0.8 and 0.56 of their
// width, and the four floor patches they cross each have an L-shaped lit part whose centroid
// lies under the block. For the tests of partly hidden patches (formfactor/hidden_elements.h).
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace testing_support {

inline constexpr double kBlockLow = 0.3, kBlockHigh = 0.66, kBlockHeight = 0.4;

inline rad::Scene blockBox() {
  using nlohmann::json;
  auto quad = [](json a, json b, json c, json d) { return json::array({a, b, c, d}); };
  const double a = kBlockLow, b = kBlockHigh, h = kBlockHeight;
  json walls = {
      {{"name", "bottom"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0})}},
      {{"name", "top"}, {"material", "white"}, {"polygon", quad({0, 1, 0}, {1, 1, 0}, {1, 1, 1}, {0, 1, 1})}},
      {{"name", "front"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0})}},
      {{"name", "back"}, {"material", "white"}, {"polygon", quad({0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1})}},
      {{"name", "left"}, {"material", "white"}, {"polygon", quad({0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1})}},
      {{"name", "right"}, {"material", "white"}, {"polygon", quad({1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0})}},
      {{"name", "block"}, {"material", "white"}, {"polygon", quad({a, h, a}, {a, h, b}, {b, h, b}, {b, h, a})}},
      {{"name", "block"}, {"material", "white"}, {"polygon", quad({a, 0, a}, {a, 0, b}, {a, h, b}, {a, h, a})}},
      {{"name", "block"}, {"material", "white"}, {"polygon", quad({b, 0, a}, {b, h, a}, {b, h, b}, {b, 0, b})}},
      {{"name", "block"}, {"material", "white"}, {"polygon", quad({a, 0, a}, {a, h, a}, {b, h, a}, {b, 0, a})}},
      {{"name", "block"}, {"material", "white"}, {"polygon", quad({a, 0, b}, {b, 0, b}, {b, h, b}, {a, h, b})}}};
  json j = {{"materials", {{"white", {{"reflectance", {0.5, 0.5, 0.5}}}}}},
            {"surfaces", walls},
            {"solver", {{"patch_size", 0.25}, {"element_size", 1.0 / 16}, {"tolerance", 1e-4}}}};
  return rad::parseScene(j.dump(), "block_box.json");
}

}  // namespace testing_support
