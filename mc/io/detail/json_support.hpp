#pragma once
// JSON conversions shared by the library's report writers (report_json.cpp, analytic_json.cpp).
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/first_order/arm_reliability.hpp"
#include "mmrel/core/form/form.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/core/kinematics/pose.hpp"
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/estimators/rare_event.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"

namespace mmrel::mc::json_detail {

using nlohmann::json;

json intervalJson(const Interval& interval);
/// A number, or null where it is not finite (a p-value of a check that cannot be decided).
json finiteOrNull(double v);
json poseJson(const Transform& t);
json degreesJson(const Eigen::VectorXd& radians);
/// A matrix as an array of its rows.
json matrixJson(const Eigen::MatrixXd& matrix);

json scenarioJson(const Scenario& scenario);
json seriesJson(const SeriesBounds& series);
json parallelJson(const ParallelBounds& parallel);
json calibrationJson(const std::vector<CalibrationOutcome>& calibrations);
/// Adds arms[].name/tool_pose, calibration[], base_frames, leader and followers[] to `report`.
void addGeometryJson(json& report, const Scenario& scenario, const SystemGeometry& geometry);
/// Adds fosm / linear_exact to arms[] and followers[], and pairs, series, parallel, metrics.
void addReliabilityJson(json& report, const Scenario& scenario, const SystemReliability& reliability);
/// Adds arms[].form and followers[].form (single- and multi-point FORM, SORM).
/// A FORM / SORM result as the report's "form" block of a component.
json formJson(const FormResult& form);
void addFormJson(json& report, const VerificationSystem& system,
                 const std::vector<ComponentFormAnalysis>& forms);
/// Adds <method> and eta.<method> for every method.
void addMethodsJson(json& system, const std::vector<NamedInterval>& methods);

/// The document as text. A string that is not UTF-8 (a scenario path on Linux may be any bytes) has its
/// invalid bytes replaced by U+FFFD rather than failing the whole report.
std::string dumpReport(const json& document, int indent);
/// arms[].sensitivity[]: input, sigma and sigma_unit (mm, or deg for a clearance), dpf_dsigma per that
/// unit, elasticity.
json sensitivityJson(const std::vector<InputSensitivity>& sensitivities, int dof);
/// A sampled dPf/dsigma in the scenario's units (per mm, or per degree for a clearance):
/// {dpf_dsigma, standard_error}.
json sampledSensitivityJson(const SampledSensitivity& sampled, int dof);
/// An estimate in brief: pf, ci, estimator, standard_error, failures, samples (is: cov, ess, reliable).
json briefEstimateJson(const Estimate& e);
/// The `mmrel sensitivity` report (sensitivity.hpp) as a JSON document.
json sensitivityDocument(const SensitivityReport& report, const Scenario& scenario);

}  // namespace mmrel::mc::json_detail
