// Errors that reach the user. InputError: the scene, experiment or flags are wrong (exit 2);
// its text already names the file, the JSON path and what was expected. RuntimeError: the
// input was fine but the run failed (device lost, disk full...; exit 1).
#pragma once
#include <stdexcept>
#include <string>

namespace rad {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RuntimeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// "scenes/x.json: /surfaces/3/material: unknown material 'whte'"
inline std::string locate(const std::string& file, const std::string& jsonPath, const std::string& what) {
  return file + ": " + (jsonPath.empty() ? std::string("/") : jsonPath) + ": " + what;
}

}  // namespace rad
