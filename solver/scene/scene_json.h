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
#include <type_traits>
#include <utility>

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

// 'name' for a message, with control characters as \u escapes, so that a NUL or an escape
// sequence in a key or a name never reaches the terminal raw.
inline std::string quoteName(const std::string& s) {
  std::string out = "'";
  for (unsigned char c : s) {
    if (c >= 0x20 && c != 0x7f) {
      out += char(c);
      continue;
    }
    char buffer[8];
    std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
    out += buffer;
  }
  return out + "'";
}

// The byte offset of the first ASCII control character (U+0000..U+001F, U+007F), if any.
inline std::optional<size_t> controlCharacter(const std::string& s) {
  for (size_t i = 0; i < s.size(); ++i)
    if (static_cast<unsigned char>(s[i]) < 0x20 || s[i] == 0x7f) return i;
  return std::nullopt;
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

[[noreturn]] inline void unknownKey(const Node& object, const std::string& key, const std::string& allowed) {
  object[key].fail("unknown key " + quoteName(key) + " (expected one of: " + allowed + ")");
}

// An object with only the allowed keys, of which the required ones are present.
inline void expectKeys(const Node& n, std::initializer_list<const char*> allowed,
                std::initializer_list<const char*> required = {}) {
  expectObject(n);
  for (const auto& [key, value] : n.value.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    unknownKey(n, key, list);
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

// A bound as messages and docs show it: 180, not 180.0; 0.001; 2.5e-07.
inline std::string showBound(double x) {
  if (x == std::floor(x) && std::abs(x) < 1e15) return std::to_string(int64_t(x));
  return show(x);
}

// An interval of reals in a setting's units, open or closed at either end; hi = inf: any
// finite number above lo.
struct Reals {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;
  std::string unit;  // "MiB", "degrees"; "" for counts and ratios

  bool contains(double x) const {
    return std::isfinite(x) && (loOpen ? x > lo : x >= lo) && (hiOpen ? x < hi : x <= hi);
  }
  // "a number in (0, 1)", "a finite number > 0", "a number of MiB in [1, 1099511627776]"
  std::string expected() const {
    std::string what = std::string(std::isinf(hi) ? "a finite number" : "a number") +
                       (unit.empty() ? "" : " of " + unit);
    if (std::isinf(hi) && std::isinf(lo)) return what;
    if (std::isinf(hi)) return what + (loOpen ? " > " : " >= ") + showBound(lo);
    return what + " in " + (loOpen ? "(" : "[") + showBound(lo) + ", " + showBound(hi) + (hiOpen ? ")" : "]");
  }
  // Why x is outside: " (below the minimum 1)", " (not above 0)"; "" for NaN and infinities.
  std::string why(double x) const {
    if (!std::isfinite(x)) return "";
    if (x < lo || (x == lo && loOpen))
      return loOpen ? " (not above " + showBound(lo) + ")" : " (below the minimum " + showBound(lo) + ")";
    return hiOpen ? " (not below " + showBound(hi) + ")" : " (above the maximum " + showBound(hi) + ")";
  }
};

// A number in `range`, checked in the setting's own units before anything converts it.
inline double number(const Node& n, const Reals& range) {
  if (!n.value.is_number()) n.fail("expected " + range.expected() + ", got " + kind(n.value));
  double x = n.value.get<double>();
  // As written (0, not 0.0), except what JSON cannot write (an override's NaN).
  if (!range.contains(x))
    n.fail("expected " + range.expected() + ", got " + (std::isfinite(x) ? n.value.dump() : show(x)) + range.why(x));
  return x;
}

inline void expectArrayOf3(const Node& n) {
  if (!n.value.is_array())
    n.fail("expected an array of 3 numbers, got " + kind(n.value));
  if (n.value.size() != 3)
    n.fail("expected an array of 3 numbers, got an array of " + std::to_string(n.value.size()));
}

inline glm::dvec3 vec3(const Node& n, const std::string& expected = "a finite number",
                Check ok = [](double) { return true; }) {
  expectArrayOf3(n);
  return {number(n[0], expected, ok), number(n[1], expected, ok), number(n[2], expected, ok)};
}

inline glm::dvec3 vec3(const Node& n, const Reals& range) {
  expectArrayOf3(n);
  return {number(n[0], range), number(n[1], range), number(n[2], range)};
}

// An integer bound as messages and docs show it.
template <class T>
std::string showInteger(T x) {
  return std::to_string(x);
}

// JSON integers, or numbers with an integral value (1e3); never 1.5, "3" or true. Checked
// against [lo, hi] before any conversion, so that 2^70 is "above the maximum", not a wrapped
// value or a vague "expected an integer". T is the member's type (int, int64_t, uint64_t).
template <class T>
T integer(const Node& n, T lo, T hi) {
  static_assert(std::is_integral_v<T>);
  const std::string expected = "an integer in [" + showInteger(lo) + ", " + showInteger(hi) + "]";
  auto outside = [&](const std::string& got, bool below) {
    n.fail("expected " + expected + ", got " + got + " (" +
           (below ? "below the minimum " + showInteger(lo) : "above the maximum " + showInteger(hi)) + ")");
  };
  const Json& v = n.value;
  if (!v.is_number()) n.fail("expected " + expected + ", got " + kind(v));
  if (v.is_number_unsigned() || (v.is_number_integer() && v.get<int64_t>() >= 0)) {
    uint64_t u = v.is_number_unsigned() ? v.get<uint64_t>() : uint64_t(v.get<int64_t>());
    if (std::cmp_greater(u, hi)) outside(v.dump(), false);
    if (std::cmp_less(u, lo)) outside(v.dump(), true);
    return T(u);
  }
  if (v.is_number_integer()) {  // negative
    int64_t i = v.get<int64_t>();
    if (std::cmp_less(i, lo)) outside(v.dump(), true);
    return T(i);
  }
  double d = v.get<double>();
  if (d != std::floor(d)) n.fail("expected " + expected + ", got " + show(d));
  // Compared as doubles first: a double beyond 64 bits must not reach a cast. double(hi) may
  // round up (2^63 - 1 -> 2^63), so the integer comparison below decides at the very edge.
  if (d < double(lo) || d < -0x1p63) outside(show(d), true);
  if (d > double(hi) || d >= 0x1p64) outside(show(d), false);
  if (d >= 0) {
    if (std::cmp_greater(uint64_t(d), hi)) outside(show(d), false);
    if (std::cmp_less(uint64_t(d), lo)) outside(show(d), true);
    return T(uint64_t(d));
  }
  if (std::cmp_less(int64_t(d), lo)) outside(show(d), true);
  return T(int64_t(d));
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
