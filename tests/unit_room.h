// A closed unit room of six inward-facing walls (reflectance 0.5): the "materials" and
// "surfaces" members of a scene, for tests that light it with lights of their own.
#pragma once

namespace testing_support {

inline constexpr const char* kUnitRoomMembers = R"("materials": {"wall": {"reflectance": [0.5, 0.5, 0.5]}},
    "surfaces": [
      {"name": "bottom", "material": "wall", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
      {"name": "top", "material": "wall", "polygon": [[0,1,0],[1,1,0],[1,1,1],[0,1,1]]},
      {"name": "front", "material": "wall", "polygon": [[0,0,0],[1,0,0],[1,1,0],[0,1,0]]},
      {"name": "back", "material": "wall", "polygon": [[0,0,1],[0,1,1],[1,1,1],[1,0,1]]},
      {"name": "left", "material": "wall", "polygon": [[0,0,0],[0,1,0],[0,1,1],[0,0,1]]},
      {"name": "right", "material": "wall", "polygon": [[1,0,0],[1,0,1],[1,1,1],[1,1,0]]}],)";

}  // namespace testing_support
