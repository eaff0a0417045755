// Internal to solver/scene/: a format's settings as one table, a row per key {dotted key, where
// the value lives, how it is checked (type, range, units), default, doc}. The table drives
// parsing, the unknown-key check, the JSON written back (run.json's "settings"), the docs table
// and the fuzz dictionary (tests/solver/scene_format_test.cpp checks both), so that none of
// them can drift from the others. scene.cpp holds the solver's table, shapes.cpp the shapes'.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"
#include "scene/scene_json.h"

namespace rad::scene_json {

template <class Owner>
struct Setting {
  std::string key;   // below the table's object, dotted: "raycast.shadow_rays", "box.size"
  std::string type;  // for the docs: "integer", "3 numbers"
  std::string unit;
  std::string range;       // for the docs: "even, in [2, 8192]"
  std::string defaultDoc;  // "": the default is Owner{}'s value, as JSON
  std::string doc;
  std::vector<std::string> values;  // a string setting's choices
  std::function<void(const Node&, Owner&)> parse;
  std::function<nlohmann::json(const Owner&)> write;
};

// Where a setting lives: a member, or a member of a member (solver.raycast.shadow_rays).
template <class Owner, class T>
auto member(T Owner::*m) {
  return [m](auto& o) -> auto& { return o.*m; };
}
template <class Owner, class Mid, class T>
auto member(Mid Owner::*outer, T Mid::*inner) {
  return [outer, inner](auto& o) -> auto& { return (o.*outer).*inner; };
}

// A large bound the way a reader checks it: 2^53, 2^64 − 1.
template <class T>
std::string docBound(T x) {
  if constexpr (std::is_signed_v<T>)
    if (x < 0) return std::to_string(x);
  for (int k = 20; k < 64; ++k) {
    if (uint64_t(x) == uint64_t(1) << k) return "2^" + std::to_string(k);
    if (uint64_t(x) == (uint64_t(1) << k) - 1) return "2^" + std::to_string(k) + " − 1";
  }
  if (uint64_t(x) == ~uint64_t(0)) return "2^64 − 1";
  return std::to_string(x);
}

inline std::string docBound(double x) {
  if (x >= 0x1p20 && x < 0x1p64 && x == std::floor(x)) return docBound(uint64_t(x));
  return showBound(x);
}

// "in [2, 8192]", "finite, ≥ 0", "in (0, 1)": a range as the docs' tables show it.
inline std::string docRange(const Reals& r) {
  if (std::isinf(r.hi) && std::isinf(r.lo)) return "finite";
  if (std::isinf(r.hi)) return std::string("finite, ") + (r.loOpen ? "> " : "≥ ") + docBound(r.lo);
  return std::string("in ") + (r.loOpen ? "(" : "[") + docBound(r.lo) + ", " + docBound(r.hi) +
         (r.hiOpen ? ")" : "]");
}

template <class T>
struct Integers {
  T lo, hi;
  std::string unit;
  const char* evenBecause = nullptr;  // set: only even values, for this reason
};

// Factories for the rows of a table of Owner's settings.
template <class Owner>
struct Rows {
  using Row = Setting<Owner>;

  template <class At>
  static std::function<nlohmann::json(const Owner&)> asJson(At at) {
    return [at](const Owner& o) { return nlohmann::json(at(o)); };
  }

  template <class At, class T>
  static Row integer(std::string key, At at, Integers<T> r, std::string doc, std::string defaultDoc = {}) {
    Row row{std::move(key), "integer", r.unit,
            std::string(r.evenBecause ? "even, " : "") + "in [" + docBound(r.lo) + ", " + docBound(r.hi) + "]",
            std::move(defaultDoc), std::move(doc), {}, {}, {}};
    row.parse = [at, r](const Node& n, Owner& o) {
      T x = scene_json::integer<T>(n, r.lo, r.hi);
      if (r.evenBecause && x % 2 != 0)
        n.fail(std::string("expected an even integer (") + r.evenBecause + "), got " + std::to_string(x));
      at(o) = x;
    };
    row.write = asJson(at);
    return row;
  }

  template <class At>
  static Row real(std::string key, At at, Reals r, std::string doc, std::string defaultDoc = {},
                  std::string rangeNote = {}) {
    Row row{std::move(key), "number", r.unit, docRange(r) + rangeNote, std::move(defaultDoc), std::move(doc),
            {}, {}, {}};
    row.parse = [at, r](const Node& n, Owner& o) { at(o) = number(n, r); };
    row.write = asJson(at);
    return row;
  }

  template <class At>
  static Row reals3(std::string key, At at, Reals r, std::string doc, std::string defaultDoc = {},
                    std::string rangeNote = {}) {
    std::string range = docRange(r);  // "finite, > 0" -> "each > 0"
    if (range.starts_with("finite, ")) range = "each " + range.substr(8);
    Row row{std::move(key), "3 numbers", r.unit, range + rangeNote, std::move(defaultDoc), std::move(doc),
            {}, {}, {}};
    row.parse = [at, r](const Node& n, Owner& o) { at(o) = vec3(n, r); };
    row.write = [at](const Owner& o) { return nlohmann::json::array({at(o).x, at(o).y, at(o).z}); };
    return row;
  }

  template <class At>
  static Row boolean(std::string key, At at, std::string doc) {
    Row row{std::move(key), "boolean", "", "`true`, `false`", {}, std::move(doc), {}, {}, {}};
    row.parse = [at](const Node& n, Owner& o) {
      if (!n.value.is_boolean()) n.fail("expected true or false, got " + kind(n.value));
      at(o) = n.value.get<bool>();
    };
    row.write = asJson(at);
    return row;
  }

  // A string naming one of `choices`, stored as its value (an enumerator, or the string).
  template <class At, class T>
  static Row choice(std::string key, At at, std::vector<std::pair<std::string, T>> choices, std::string doc) {
    Row row{std::move(key), "string", "", "", {}, std::move(doc), {}, {}, {}};
    for (const auto& [name, value] : choices) {
      row.range += (row.range.empty() ? "`\"" : ", `\"") + name + "\"`";
      row.values.push_back(name);
    }
    row.parse = [at, choices](const Node& n, Owner& o) {
      std::vector<std::string_view> names;
      for (const auto& c : choices) names.push_back(c.first);
      std::string got = oneOf(n, names);
      for (const auto& [name, value] : choices)
        if (name == got) at(o) = value;
    };
    row.write = [at, choices](const Owner& o) {
      for (const auto& [name, value] : choices)
        if (at(o) == value) return nlohmann::json(name);
      return nlohmann::json(nullptr);  // unreachable: the value came from the table
    };
    return row;
  }

  // A row whose check is its own (two integers with a product limit...).
  static Row custom(std::string key, std::string type, std::string range,
                    std::function<void(const Node&, Owner&)> parse, std::function<nlohmann::json(const Owner&)> write,
                    std::string doc, std::string defaultDoc) {
    return {std::move(key), std::move(type), "", std::move(range), std::move(defaultDoc), std::move(doc),
            {}, std::move(parse), std::move(write)};
  }
};

// The keys directly below `prefix`, in the table's order: "form_factors, ..., raycast, ...".
template <class Owner>
std::string keysBelow(std::span<const Setting<Owner>> table, const std::string& prefix) {
  std::vector<std::string> keys;
  for (const auto& row : table) {
    if (!row.key.starts_with(prefix)) continue;
    std::string key = row.key.substr(prefix.size(), row.key.find('.', prefix.size()) - prefix.size());
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
  }
  std::string list;
  for (const std::string& k : keys) list += (list.empty() ? "" : ", ") + k;
  return list;
}

// Parses the object `n`, the table's keys below `prefix` ("", "raycast.", "box."), in the
// file's order, so that the first error reported is the first in the file. Each key is a row,
// an object of rows (raycast), or unknown.
template <class Owner>
void parseSettings(const Node& n, std::span<const Setting<Owner>> table, Owner& out, const std::string& prefix = "") {
  expectObject(n);
  for (const auto& item : n.value.items()) {
    const std::string dotted = prefix + item.key();
    bool object = false;
    const Setting<Owner>* row = nullptr;
    // A key holding a dot ("raycast.shadow_rays" written flat) names no row: dots are ours.
    for (const auto& r : table) {
      if (item.key().find('.') != std::string::npos) break;
      if (r.key == dotted) row = &r;
      object = object || r.key.starts_with(dotted + ".");
    }
    if (row) {
      row->parse(n[item.key()], out);
    } else if (object) {
      parseSettings(n[item.key()], table, out, dotted + ".");
    } else {
      unknownKey(n, item.key(), keysBelow(table, prefix));
    }
  }
}

// The settings as JSON, nested by their dotted keys: what run.json records.
template <class Owner>
nlohmann::json writeSettings(std::span<const Setting<Owner>> table, const Owner& o) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& row : table) {
    std::string pointer = "/" + row.key;
    std::replace(pointer.begin(), pointer.end(), '.', '/');
    out[nlohmann::json::json_pointer(pointer)] = row.write(o);
  }
  return out;
}

// A JSON value as a reader of the docs expects it: 30, not 30.0; [1, 1, 1].
inline std::string docValue(const nlohmann::json& j) {
  if (j.is_number_float()) return showBound(j.get<double>());
  if (!j.is_array()) return j.dump();
  std::string s;
  for (const auto& e : j) s += (s.empty() ? "" : ", ") + docValue(e);
  return "[" + s + "]";
}

template <class Owner>
std::vector<SettingDoc> describeSettings(std::span<const Setting<Owner>> table) {
  std::vector<SettingDoc> docs;
  for (const auto& row : table)
    docs.push_back({row.key, row.type, row.unit, row.range,
                    row.defaultDoc.empty() ? "`" + docValue(row.write(Owner{})) + "`" : row.defaultDoc, row.doc,
                    row.values});
  return docs;
}

}  // namespace rad::scene_json
