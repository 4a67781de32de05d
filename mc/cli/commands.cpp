#include "commands.hpp"

#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "geometry_report.hpp"
#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_geometry.hpp"
#include "output.hpp"

namespace mmrel::cli {

namespace {

using nlohmann::json;

struct CommonOptions {
  std::string scenario_path;  // empty: the embedded default
  std::string json_target;    // empty: no JSON; "-": stdout
};

struct LoadedScenario {
  Scenario scenario;
  std::string source;
};

LoadedScenario load(const CommonOptions& o) {
  if (o.scenario_path.empty()) return {defaultScenario(), "embedded:paper-section-4"};
  return {loadScenarioFile(o.scenario_path), o.scenario_path};
}

json scenarioJson(const LoadedScenario& s) {
  return {{"name", s.scenario.name},
          {"source", s.source},
          {"delta", s.scenario.delta},
          {"arm_count", s.scenario.arms.size()}};
}

// Text goes to stdout unless the JSON does.
std::ostream* textStream(const CommonOptions& o) {
  static std::ostream null_stream(nullptr);
  return o.json_target == "-" ? &null_stream : &std::cout;
}

void addJsonOption(CLI::App* sub, CommonOptions& o) {
  sub->add_option("--json", o.json_target, "Also write the report as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
}

int runCommand(const CommonOptions& o) {
  const LoadedScenario loaded = load(o);
  const SystemGeometry geometry = computeSystemGeometry(loaded.scenario);
  std::ostream& out = *textStream(o);
  out << "mmrel " << MMREL_VERSION << "  scenario \"" << loaded.scenario.name << "\" (" << loaded.source
      << ")  delta " << loaded.scenario.delta << " mm, " << loaded.scenario.arms.size() << " arms\n\n";
  printGeometry(out, loaded.scenario, geometry);
  if (!o.json_target.empty()) {
    json report;
    report["mmrel_version"] = MMREL_VERSION;
    report["scenario"] = scenarioJson(loaded);
    addGeometryJson(report, loaded.scenario, geometry);
    writeJson(report, o.json_target);
  }
  return 0;
}

int calibrateCommand(const CommonOptions& o) {
  const LoadedScenario loaded = load(o);
  const std::vector<CalibrationOutcome> calibrations = computeCalibrations(loaded.scenario);
  printCalibrations(*textStream(o), calibrations);
  if (!o.json_target.empty()) {
    json report = {{"mmrel_version", MMREL_VERSION},
                   {"scenario", scenarioJson(loaded)},
                   {"calibration", calibrationJson(calibrations)}};
    writeJson(report, o.json_target);
  }
  return 0;
}

// Options live as long as the app; each subcommand's runner is looked up by name after parsing.
std::map<std::string, std::function<int()>>& runners() {
  static std::map<std::string, std::function<int()>> table;
  return table;
}

}  // namespace

void registerCommands(CLI::App& app) {
  static CommonOptions run_options, calibrate_options;

  CLI::App* run =
      app.add_subcommand("run", "Run the whole pipeline on a scenario (default: the paper's example)");
  run->add_option("scenario", run_options.scenario_path,
                  "Scenario JSON file (default: embedded paper-section-4)")
      ->check(CLI::ExistingFile);
  addJsonOption(run, run_options);
  runners()["run"] = [] { return runCommand(run_options); };

  CLI::App* calibrate = app.add_subcommand("calibrate", "Only the base-frame calibration of a scenario");
  calibrate->add_option("scenario", calibrate_options.scenario_path, "Scenario JSON file")
      ->required()
      ->check(CLI::ExistingFile);
  addJsonOption(calibrate, calibrate_options);
  runners()["calibrate"] = [] { return calibrateCommand(calibrate_options); };
}

int runSelected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    const auto it = runners().find(sub->get_name());
    if (it != runners().end()) return it->second();
  }
  return 2;
}

}  // namespace mmrel::cli
