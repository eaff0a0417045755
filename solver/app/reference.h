// `radiosity reference` (the path-traced reference image of a scene) and `radiosity compare`
// (an image's per-pixel error against it). Both throw InputError on bad usage (exit 2).
#pragma once
#include <string>
#include <vector>

namespace rad {

extern const char* const kReferenceUsage;
extern const char* const kCompareUsage;

int referenceCommand(const std::vector<std::string>& args);
int compareCommand(const std::vector<std::string>& args);

}  // namespace rad
