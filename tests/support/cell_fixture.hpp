#pragma once
// The cell tests' shared pieces: a parsed cell with its model, the paper's robot without errors, and
// the calibrations replaced by the exact poses the error-free touches reproduce.
#include <nlohmann/json.hpp>

#include "mmrel/core/cell/cell_model.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "scenario_json.hpp"

namespace mmrel::test {

struct CellOf {
  explicit CellOf(const nlohmann::json& j)
      : scenario(scenarioFrom(j)), model(scenario, computeSystemGeometry(scenario)) {}
  Scenario scenario;
  CellModel model;
};

/// The scenario's "six-axis" robot type with every sigma and clearance 0.
inline nlohmann::json quietRobot(const nlohmann::json& j) {
  nlohmann::json quiet = j["robots"]["six-axis"];
  quiet["sigma"] = {{"a", 0}, {"d", 0}};
  quiet["clearance_sigma"] = 0;
  return quiet;
}

/// The calibrations as exact poses: the transforms the error-free touches reproduce.
inline nlohmann::json withExactCalibrations(nlohmann::json j) {
  const SystemGeometry g = computeSystemGeometry(scenarioFrom(j));
  for (std::size_t c = 0; c < g.calibrations.size(); ++c)
    j["calibration"][c] = {{"frames", j["calibration"][c]["frames"]},
                           {"pose", poseFromTransform(g.calibrations[c].transform)}};
  return j;
}

}  // namespace mmrel::test
