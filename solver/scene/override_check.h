// Flags that set scene keys are checked as they are given, before the scene is read.
#pragma once
#include <string>

#include "scene/scene.h"

namespace rad {

// Checks a "solver.*" override's value as the scene file's would be checked, with `source` (the
// flag that gave it: "--hemicube") in the scene file's place, so a bad flag value blames the
// flag. Other keys are checked with the scene. Throws InputError.
void checkSolverOverride(const Override& override, const std::string& source);

}  // namespace rad
