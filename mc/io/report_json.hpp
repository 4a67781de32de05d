#pragma once
// The JSON reports of mmrel, written by the library so that every front end (the command line, the
// Python module, research code) writes the same documents. Key reference: docs/json-report.md.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/form/form.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc {

/// The library's version, as the reports' "mmrel_version" gives it.
const char* mmrelVersion();

/// `mmrel run --json`: the scenario, geometry, analytic values, FORM, every figure's estimate and
/// verdicts, and the run. `indent` as nlohmann::json::dump (-1: one line).
std::string toJson(const VerificationReport& report, int indent = 2);

/// One arm's FORM / SORM (analyzeArmForm) as the report's "form" block of a component.
std::string toJson(const FormResult& form, int indent = 2);

/// `mmrel bounds --json`.
std::string toJson(const BoundsReport& report, int indent = 2);

/// `mmrel calibrate --json`.
std::string calibrationReportJson(const Scenario& scenario,
                                  const std::vector<CalibrationOutcome>& calibrations, int indent = 2);

/// "fails when (R1) or (R2 and R3) fail"-style description of a general system, for people.
/// `names` are the system's components' names, in its order.
std::string structureDescription(const System& system, const std::vector<std::string>& names);

}  // namespace mmrel::mc
