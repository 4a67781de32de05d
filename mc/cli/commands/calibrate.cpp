// `mmrel calibrate`: only the base-frame calibration of a scenario.
#include <string>
#include <vector>

#include "commands/command_support.hpp"
#include "mmrel/core/geometry/system_geometry.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "text/geometry_report.hpp"
#include "text/output.hpp"

namespace mmrel::cli {

namespace {

int calibrateCommand(const CommonOptions& o) {
  const Scenario scenario = load(o);
  const std::vector<CalibrationOutcome> calibrations = computeCalibrations(scenario);
  printCalibrations(*textStream(o), calibrations);
  if (!o.json_target.empty()) writeJson(mc::calibrationReportJson(scenario, calibrations), o.json_target);
  return 0;
}

}  // namespace

void registerCalibrate(CLI::App& app) {
  static CommonOptions calibrate_options;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Only the base-frame calibration of a scenario");
  calibrate->add_option("scenario", calibrate_options.scenario_path, "Scenario JSON file")
      ->required()
      ->check(CLI::ExistingFile);
  addJsonOption(calibrate, calibrate_options);
  runners()["calibrate"] = [] { return calibrateCommand(calibrate_options); };
}

}  // namespace mmrel::cli
