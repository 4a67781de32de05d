#pragma once
// The default scenario with arm 0 on a trajectory: the fixture of the trajectory and task tests.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/io/scenario.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel::test {

using nlohmann::json;

inline json defaultJson() {
  return json::parse(defaultScenarioText());
}

// The paper's example without its leader (a task's followers are not supported yet), arm 0 on `path`.
inline Scenario withTrajectory(const json& path, json extra = json::object()) {
  json j = defaultJson();
  j.erase("leader");
  j.erase("contacts");
  j["arms"][0]["trajectory"] = path;
  for (auto& item : extra.items()) j[item.key()] = item.value();
  return parseScenario(j.dump(), "test");
}

inline json waypoints(const std::vector<std::vector<double>>& w, const char* profile, int steps,
                      double duration) {
  return {{"waypoints", w}, {"profile", profile}, {"steps", steps}, {"duration", duration}};
}

}  // namespace mmrel::test
