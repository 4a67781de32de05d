#pragma once
// The paper's example scenario as JSON, for tests that edit a field and parse it again.
#include <fstream>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/scenario.hpp"

namespace mmrel::test {

/// examples/paper-section-4.json, parsed.
inline nlohmann::json paperScenarioJson() {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/paper-section-4.json");
  return nlohmann::json::parse(in);
}

/// examples/<name>.json, parsed; by default cell-paper, the paper's example as the cell as built
/// (cell-far-touches and cell-sensed-leader are its variants).
inline nlohmann::json cellScenarioJson(const std::string& name = "cell-paper") {
  std::ifstream in(std::string(MMREL_SOURCE_DIR) + "/examples/" + name + ".json");
  return nlohmann::json::parse(in);
}

inline Scenario scenarioFrom(const nlohmann::json& j) {
  return parseScenario(j.dump(), "test");
}

/// The message of the InputError `f` throws, or "" if it throws none.
inline std::string inputErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace mmrel::test
