#pragma once
// Reading a scenario file (JSON; format in docs/scenario.md), validated on load: every error names the
// JSON path of the field and its value.
#include <string>
#include <string_view>

#include "mmrel/core/model/scenario.hpp"

namespace mmrel {

/// Parses and validates scenario JSON text. `source` names the text in error messages.
/// Throws InputError("<source>: <json path>: <what is wrong>, got <value>").
Scenario parseScenario(std::string_view json_text, const std::string& source = "scenario");
/// Reads and parses a scenario file.
Scenario loadScenarioFile(const std::string& path);

}  // namespace mmrel
