// Changing a scenario's keys before it is parsed: a dotted key ("controller.R",
// "scenario.seed", "actuator.0.limit" for the first [[actuator]]) set to a TOML value in the
// scenario's text. Used by sweeps and the Python bindings; the result is parsed and validated
// by parse_scenario like any file.
#pragma once

#include <toml++/toml.h>

#include <string>

namespace scole {

// The text with `key` set to `value` (tables made on the way; an array index must exist).
// Throws std::invalid_argument naming `where`, the key and what is wrong.
std::string set_scenario_key(const std::string& text, const std::string& key,
                             const toml::node& value, const std::string& where);
// The same with the value written as TOML ("0.05", "\"shuttle\"", "[1.0, 0.0, 0.0]").
std::string set_scenario_key(const std::string& text, const std::string& key,
                             const std::string& value_toml, const std::string& where);
// The value of `key` in the text, as TOML; throws std::invalid_argument when it is absent.
std::string get_scenario_key(const std::string& text, const std::string& key,
                             const std::string& where);

}  // namespace scole
