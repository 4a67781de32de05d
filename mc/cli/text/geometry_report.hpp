#pragma once
// The kinematic section of the `mmrel run` and `mmrel calibrate` reports, as text.
#include <ostream>
#include <vector>

#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"

namespace mmrel::cli {

void printCalibrations(std::ostream& out, const std::vector<CalibrationOutcome>& calibrations);
void printGeometry(std::ostream& out, const Scenario& scenario, const SystemGeometry& geometry);

}  // namespace mmrel::cli
