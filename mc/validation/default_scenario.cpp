#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel {

extern const std::string_view kDefaultScenarioJson;  // generated from examples/paper-section-4.json

std::string_view defaultScenarioText() {
  return kDefaultScenarioJson;
}

Scenario defaultScenario() {
  Scenario scenario = parseScenario(kDefaultScenarioJson, "embedded paper-section-4");
  scenario.source = "embedded:paper-section-4";  // how reports name it
  return scenario;
}

}  // namespace mmrel
