#pragma once
// The kinematic section of the `mmrel run` and `mmrel calibrate` reports, as text and as JSON.
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_geometry.hpp"

namespace mmrel::cli {

nlohmann::json calibrationJson(const std::vector<CalibrationOutcome>& calibrations);
void printCalibrations(std::ostream& out, const std::vector<CalibrationOutcome>& calibrations);

/// Adds arms[].name/tool_pose, calibration[], base_frames, leader and followers[] to `report`.
void addGeometryJson(nlohmann::json& report, const Scenario& scenario, const SystemGeometry& geometry);
void printGeometry(std::ostream& out, const Scenario& scenario, const SystemGeometry& geometry);

}  // namespace mmrel::cli
