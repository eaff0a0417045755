// Internal to solver/: the helpers the scene loader checks JSON with. A Node is a value and its
// JSON pointer, so that every message names the file, the path, what was expected and what
// was found. Not part of the library's interface.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "base/error.h"

namespace rad::scene_json {

// Ordered, so that materials keep the file's order and the first error reported is the first
// one in the file.
using Json = nlohmann::ordered_json;

inline std::string escapeKey(const std::string& key) {  // RFC 6901: '~' -> "~0", '/' -> "~1"
  std::string out;
  for (char c : key) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
  return out;
}

// "a string", "an object", "null"...: what a value of the wrong type turned out to be.
inline std::string kind(const Json& j) {
  std::string name = j.type_name();
  if (j.is_null()) return name;
  return (name[0] == 'a' || name[0] == 'o' ? "an " : "a ") + name;
}

inline std::string show(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  return Json(x).dump();  // the shortest text that reads back as x
}

inline std::string approx(double x) {  // for measured quantities, where all digits would be noise
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", x);
  return buffer;
}

inline std::string show(const glm::dvec3& v) {
  return "[" + show(v.x) + ", " + show(v.y) + ", " + show(v.z) + "]";
}

// ---- Validation helpers: a value and where it is -------------------------------------------

struct Node {
  const Json& value;
  std::string path;  // JSON pointer
  const std::string& file;

  Node operator[](const std::string& key) const {
    return {value.at(key), path + "/" + escapeKey(key), file};
  }
  Node operator[](size_t i) const { return {value.at(i), path + "/" + std::to_string(i), file}; }
  std::optional<Node> find(const std::string& key) const {
    if (!value.contains(key)) return std::nullopt;
    return (*this)[key];
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(locate(file, path, what));
  }
};

inline void expectObject(const Node& n) {
  if (!n.value.is_object()) n.fail("expected an object, got " + kind(n.value));
}

// An object with only the allowed keys, of which the required ones are present.
inline void expectKeys(const Node& n, std::initializer_list<const char*> allowed,
                std::initializer_list<const char*> required = {}) {
  expectObject(n);
  for (const auto& [key, value] : n.value.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    n[key].fail("unknown key '" + key + "' (expected one of: " + list + ")");
  }
  for (const char* key : required)
    if (!n.value.contains(key)) n.fail(std::string("missing required key '") + key + "'");
}

using Check = bool (*)(double);

inline double number(const Node& n, const std::string& expected = "a finite number",
              Check ok = [](double) { return true; }) {
  if (!n.value.is_number()) n.fail("expected " + expected + ", got " + kind(n.value));
  double x = n.value.get<double>();
  if (!std::isfinite(x) || !ok(x)) n.fail("expected " + expected + ", got " + show(x));
  return x;
}

inline glm::dvec3 vec3(const Node& n, const std::string& expected = "a finite number",
                Check ok = [](double) { return true; }) {
  if (!n.value.is_array())
    n.fail("expected an array of 3 numbers, got " + kind(n.value));
  if (n.value.size() != 3)
    n.fail("expected an array of 3 numbers, got an array of " + std::to_string(n.value.size()));
  return {number(n[0], expected, ok), number(n[1], expected, ok), number(n[2], expected, ok)};
}

// JSON integers, or numbers with an integral value (1e3); never 1.5, "3" or true.
inline int64_t integer(const Node& n, int64_t lo, int64_t hi = std::numeric_limits<int64_t>::max()) {
  std::string expected = "an integer " + (hi == std::numeric_limits<int64_t>::max()
                                              ? ">= " + std::to_string(lo)
                                              : "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  const Json& v = n.value;
  if (!v.is_number()) n.fail("expected " + expected + ", got " + kind(v));
  int64_t x = 0;
  if (v.is_number_unsigned()) {
    if (v.get<uint64_t>() > static_cast<uint64_t>(hi)) n.fail("expected " + expected + ", got " + v.dump());
    x = v.get<int64_t>();
  } else if (v.is_number_integer()) {
    x = v.get<int64_t>();
  } else {
    double d = v.get<double>();
    if (d != std::floor(d) || !(std::abs(d) < 9.2e18)) n.fail("expected " + expected + ", got " + show(d));
    x = static_cast<int64_t>(d);
  }
  if (x < lo || x > hi) n.fail("expected " + expected + ", got " + std::to_string(x));
  return x;
}

inline std::string string(const Node& n, bool nonEmpty = true) {
  if (!n.value.is_string()) n.fail("expected a string, got " + kind(n.value));
  std::string s = n.value.get<std::string>();
  if (nonEmpty && s.empty()) n.fail("expected a non-empty string, got \"\"");
  return s;
}

inline std::string oneOf(const Node& v, std::span<const std::string_view> allowed) {
  std::string got = string(v, false);
  if (std::find(allowed.begin(), allowed.end(), got) == allowed.end()) {
    std::string list;
    for (std::string_view m : allowed) list += (list.empty() ? "'" : ", '") + std::string(m) + "'";
    v.fail("expected one of " + list + ", got '" + got + "'");
  }
  return got;
}

}  // namespace rad::scene_json
