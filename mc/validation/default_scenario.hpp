#pragma once
// The paper's Section 4 example (examples/paper-section-4.json) embedded in the program: the default
// scenario of the command line, the Python module and the tests. Validation code, not installed: a
// library user reads a scenario file (loadScenarioFile).
#include <string_view>

#include "mmrel/core/io/scenario.hpp"

namespace mmrel {

std::string_view defaultScenarioText();
/// The embedded scenario, parsed; its source is "embedded:paper-section-4".
Scenario defaultScenario();

}  // namespace mmrel
