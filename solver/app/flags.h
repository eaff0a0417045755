// What the commands' flag parsers share.
#pragma once
#include <cctype>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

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

}  // namespace rad
