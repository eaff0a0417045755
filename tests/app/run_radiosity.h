// Shared by the app tests: running the radiosity binary (RADIOSITY_BINARY) and scratch folders.
#pragma once
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

namespace apptest {

// A small scene that bakes in about a second: a lit floor under a ceiling lamp, with a back and
// a left wall, and a camera (JSON text; the fault and reliability tests shrink it further).
inline constexpr const char* kSmallLitBox = R"({
    "materials": {"white": {"reflectance": [0.5, 0.5, 0.5]},
                  "light": {"reflectance": [0, 0, 0], "emission": [5, 5, 5]}},
    "surfaces": [
      {"name": "floor", "material": "white", "polygon": [[0,0,0],[0,0,1],[1,0,1],[1,0,0]]},
      {"name": "back", "material": "white", "polygon": [[0,0,1],[0,1,1],[1,1,1],[1,0,1]]},
      {"name": "left", "material": "white", "polygon": [[0,0,0],[0,1,0],[0,1,1],[0,0,1]]},
      {"name": "lamp", "material": "light", "polygon": [[0.25,0.9,0.25],[0.75,0.9,0.25],[0.75,0.9,0.75],[0.25,0.9,0.75]]}],
    "camera": {"position": [0.5, 0.5, -1.5], "look_at": [0.5, 0.4, 1], "width": 48, "height": 48},
    "solver": {"hemicube_resolution": 32, "patch_size": 0.25, "element_size": 0.125}})";

// A closed room (an inward box: a primitive) with a light under its ceiling and a sphere of
// `segments` x segments / 2 facets on its floor; coarse, so that it bakes in about a second
// (JSON text).
inline std::string roomWithBall(int segments) {
  return R"({
    "materials": { "white": { "reflectance": [0.7, 0.7, 0.7] },
                   "light": { "reflectance": [0.5, 0.5, 0.5], "emission": [100.4, 96.8, 90.0] } },
    "surfaces": [
      { "name": "room", "material": "white", "box": { "size": [2, 2, 2], "inward": true },
        "transform": { "translate": [0, 1, 0] } },
      { "name": "light", "material": "light",
        "polygon": [[-0.3, 1.99, 0.3], [-0.3, 1.99, -0.3], [0.3, 1.99, -0.3], [0.3, 1.99, 0.3]] },
      { "name": "ball", "material": "white", "sphere": { "radius": 0.4, "segments": [)" +
         std::to_string(segments) + ", " + std::to_string(segments / 2) + R"(] },
        "transform": { "translate": [0, 0.4, 0] } } ],
    "camera": { "position": [0, 1.2, 0.95], "look_at": [0, 0.5, 0], "width": 64, "height": 64 },
    "solver": { "hemicube_resolution": 64, "patch_size": 0.5, "element_size": 0.25, "tolerance": 0.01 } })";
}

namespace fs = std::filesystem;

inline std::string readFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Runs a shell command line with stdout and stderr captured into *out; returns its exit code,
// or -1 when a signal ended it.
inline int runCommand(const std::string& cmd, std::string* out = nullptr) {
  static std::atomic<int> counter{0};
  fs::path log = fs::temp_directory_path() /
                 ("radiosity_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".log");
  int status = std::system((cmd + " >" + log.string() + " 2>&1").c_str());
  if (out) *out = readFile(log);
  fs::remove(log);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The radiosity binary with `args`; `env` ("VAR=x ") goes in front of it.
inline int runRadiosity(const std::string& args, std::string* out = nullptr, const std::string& env = "") {
  return runCommand(env + std::string(RADIOSITY_BINARY) + " " + args, out);
}

// Rows of a CSV file whose cells hold no commas or quotes.
inline std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  while (std::getline(f, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// A scratch folder unique to this process, emptied; created when `create`.
inline fs::path freshDir(const std::string& name, bool create = false) {
  fs::path d = fs::temp_directory_path() / ("radiosity_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  if (create) fs::create_directories(d);
  return d;
}

// freshDir, created, and removed with everything in it when the test ends.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) : path(freshDir(name, true)) {}
  ~TempDir() { fs::remove_all(path); }
};

}  // namespace apptest
