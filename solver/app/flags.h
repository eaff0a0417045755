// What the commands' flag parsers share.
#pragma once
#include <cctype>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "base/error.h"

namespace rad {

// The JSON value of a flag's text ("--set KEY=JSON"); a bare word is a string
// ("--set solver.form_factors=hemicube"). nullopt when it is neither (the caller names the flag).
inline std::optional<nlohmann::json> parseFlagValue(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error&) {
    if (!text.empty() && text.find_first_of("[]{}\",") == std::string::npos &&
        !(std::isdigit((unsigned char)text[0]) || text[0] == '-' || text[0] == '.'))
      return nlohmann::json(text);
    return std::nullopt;
  }
}

// The value of flag args[i]: args[i + 1], with i moved onto it; InputError (exit 2) naming the
// flag when there is none.
inline const std::string& takeFlagValue(const std::vector<std::string>& args, size_t& i) {
  if (i + 1 >= args.size()) throw InputError(args[i] + ": expected a value");
  return args[++i];
}

// "--flag=value" as "--flag" "value", so every command takes both spellings; the first '='
// splits ("--set=solver.seed=2" is "--set" "solver.seed=2"). Words that are not flags stay.
inline std::vector<std::string> splitFlagValues(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const std::string& a : args) {
    const size_t eq = a.find('=');
    if (a.starts_with("--") && eq != std::string::npos && eq > 2) {
      out.push_back(a.substr(0, eq));
      out.push_back(a.substr(eq + 1));
    } else {
      out.push_back(a);
    }
  }
  return out;
}

}  // namespace rad
