// The form-factor methods a scene may name in solver.form_factors: one table, so a new method
// is one row here and one factory row in solver/app/ (makeFormFactorSource), never a string
// compared in several places.
#pragma once
#include <optional>
#include <span>
#include <string_view>

namespace rad {

enum class FormFactorMethod { Hemicube, Raycast, Hybrid };

struct FormFactorMethodInfo {
  FormFactorMethod method;
  std::string_view name;     // as in the scene file and run.json
  bool needsDevice;          // its rows come from the Vulkan device (bench warms those up)
  std::string_view rowName;  // what one row is called in messages: "hemicubes", "ray-cast rows"
  std::string_view doc;      // one line for --help and docs
};

inline constexpr FormFactorMethodInfo kFormFactorMethods[] = {
    {FormFactorMethod::Hemicube, "hemicube", true, "hemicubes",
     "hemicube item buffers rasterized on the device (the default)"},
    {FormFactorMethod::Raycast, "raycast", false, "ray-cast rows",
     "Embree on the CPU: exact point-to-polygon factors times shadow-ray visibility"},
    {FormFactorMethod::Hybrid, "hybrid", true, "hemicubes",
     "hemicube rows whose near-field entries take the ray-cast value"},
};

inline const FormFactorMethodInfo& methodInfo(FormFactorMethod m) {
  for (const auto& info : kFormFactorMethods)
    if (info.method == m) return info;
  return kFormFactorMethods[0];  // unreachable: every enumerator has a row
}

inline std::optional<FormFactorMethod> parseFormFactorMethod(std::string_view name) {
  for (const auto& info : kFormFactorMethods)
    if (info.name == name) return info.method;
  return std::nullopt;
}

}  // namespace rad
