#include "commands.hpp"

#include <chrono>

#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <fstream>
#include <optional>
#include <vector>

#include "geometry_report.hpp"
#include "mc_report.hpp"
#include "mmrel/core/bound_methods.hpp"
#include "mmrel/core/error.hpp"
#include "mmrel/core/paper.hpp"
#include "mmrel/core/scenario.hpp"
#include "mmrel/core/system_bounds.hpp"
#include "mmrel/core/system_geometry.hpp"
#include "mmrel/core/system_reliability.hpp"
#include "mmrel/mc/rare_event.hpp"
#include "mmrel/mc/sampler.hpp"
#include "mmrel/mc/system.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "rare_event_report.hpp"
#include "reliability_report.hpp"

namespace mmrel::cli {

namespace {

using nlohmann::json;

struct CommonOptions {
  std::string scenario_path;  // empty: the embedded default
  std::string json_target;    // empty: no JSON; "-": stdout
};

struct RunOptions {
  CommonOptions common;
  mc::SamplerOptions sampler;
  bool analytic_only = false;
  bool quiet = false;
  std::string estimator = "auto";  // crude | is | subset | auto
  std::optional<double> target_cov;
  bool control_variate = false;
  bool samples_given = false;
};

// `auto`: crude Monte Carlo if its samples reach the smallest first-order probability of every figure
// with a small CoV, else importance sampling.
std::string chooseEstimator(const RunOptions& run, const mc::VerificationSystem& system,
                            const std::vector<mc::ComponentFormAnalysis>& forms, double& smallest) {
  smallest = 1.0;
  for (const mc::Figure& f : mc::figuresOf(system))
    smallest = std::min(smallest, mc::firstOrderEstimate(f, forms));
  if (run.estimator != "auto") return run.estimator;
  return smallest >= mc::kCrudeFloorProbability ? "crude" : "is";
}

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

int runCommand(const RunOptions& run) {
  const CommonOptions& o = run.common;
  const std::string invalid = run.sampler.validationError();
  if (!invalid.empty()) throw InputError("--" + invalid);
  const LoadedScenario loaded = load(o);
  const SystemGeometry geometry = computeSystemGeometry(loaded.scenario);
  const SystemReliability reliability = analyzeSystemReliability(loaded.scenario, geometry);
  std::ostream& out = *textStream(o);
  out << "mmrel " << MMREL_VERSION << "  scenario \"" << loaded.scenario.name << "\" (" << loaded.source
      << ")  delta " << loaded.scenario.delta << " mm, " << loaded.scenario.arms.size() << " arms\n\n";
  printGeometry(out, loaded.scenario, geometry);
  printReliability(out, reliability);
  std::optional<mc::SamplerSummary> summary;
  const mc::VerificationSystem system = mc::makeVerificationSystem(loaded.scenario, geometry);
  const std::vector<mc::ComponentFormAnalysis> forms = mc::analyzeComponentForms(system);
  printForm(out, system, forms);
  double smallest = 1.0;
  const std::string estimator = chooseEstimator(run, system, forms, smallest);
  std::vector<mc::FigureEstimate> estimates;
  mc::RareEventOptions rare;
  double rare_seconds = 0.0;
  // Crude with the control variate runs on the scalar path, which evaluates the linearized failure too.
  const bool rare_path = estimator != "crude" || run.control_variate;
  if (!run.analytic_only && rare_path) {
    rare.estimator = estimator;
    rare.seed = run.sampler.seed;
    rare.threads = run.sampler.threads;
    rare.confidence = run.sampler.confidence;
    rare.control_variate = run.control_variate;
    rare.target_cov = run.target_cov.value_or(estimator == "subset" ? 0.05 : 0.02);
    if (run.samples_given) rare.max_samples = run.sampler.samples;
    if (rare.max_samples < 100) {
      throw InputError("--samples: must be >= 100 with --estimator " + estimator + ", got " +
                       std::to_string(rare.max_samples));
    }
    const std::string rare_invalid = rare.validationError();  // the rest map to CLI names one to one
    if (!rare_invalid.empty()) {
      std::string message = "--" + rare_invalid;
      const auto underscore = message.find('_');
      if (underscore != std::string::npos && underscore < message.find(':')) message[underscore] = '-';
      throw InputError(message);
    }
    if (run.estimator == "auto" && estimator != "crude") {
      out << "\nestimator auto: the smallest first-order probability to verify is " << scientific(smallest)
          << " < " << scientific(mc::kCrudeFloorProbability) << ", so " << estimator << "\n";
    }
    if (run.sampler.target_rel_halfwidth > 0.0 || !run.sampler.target_quantity.empty())
      out << "note: --target-rel-halfwidth and --target apply to the batched crude sampler only; here "
             "--target-cov stops each figure\n";
    if (run.control_variate && estimator == "subset")
      out << "note: --control-variate does not apply to subset\n";
    const auto started = std::chrono::steady_clock::now();
    for (const mc::Figure& f : mc::figuresOf(system))
      estimates.push_back(mc::estimateFigure(system, f, forms, rare));
    rare_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    printRareEvent(out, reliability, system, forms, estimates, rare, rare_seconds);
  }
  if (!run.analytic_only && !rare_path) {
    mc::SamplerOptions options = run.sampler;
    ProgressBar bar(!run.quiet);
    if (bar.enabled()) options.progress = [&bar](const mc::SamplerProgress& p) { bar.update(p); };
    summary = mc::runSampler(system, options);
    bar.finish();
    printMonteCarlo(out, reliability, system, *summary);
  }
  if (!o.json_target.empty()) {
    json report;
    report["mmrel_version"] = MMREL_VERSION;
    report["scenario"] = scenarioJson(loaded);
    addGeometryJson(report, loaded.scenario, geometry);
    addReliabilityJson(report, reliability);
    addFormJson(report, system, forms);
    if (summary) addMonteCarloJson(report, reliability, system, *summary);
    if (!estimates.empty())
      addRareEventJson(report, reliability, system, forms, estimates, rare, rare_seconds);
    if (!run.analytic_only) report["run"]["estimator"] = estimator;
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

struct BoundsOptions {
  std::string method = "classic";
  std::vector<double> beta;
  std::optional<double> rho;
  std::string rho_matrix_path;
  std::string json_target;
};

Eigen::MatrixXd readRhoMatrix(const std::string& path, std::size_t m) {
  std::ifstream in(path);
  if (!in) throw InputError("--rho-matrix: cannot open \"" + path + "\"");
  json j;
  try {
    j = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError("--rho-matrix " + path + ": malformed JSON: " + e.what());
  }
  if (!j.is_array() || j.size() != m) {
    throw InputError("--rho-matrix " + path + ": expected an array of " + std::to_string(m) + " rows, got " +
                     j.dump().substr(0, 60));
  }
  Eigen::MatrixXd r(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) {
    if (!j[i].is_array() || j[i].size() != m) {
      throw InputError("--rho-matrix " + path + ": row " + std::to_string(i) + " must have " +
                       std::to_string(m) + " numbers, got " + j[i].dump().substr(0, 60));
    }
    for (std::size_t k = 0; k < m; ++k) {
      if (!j[i][k].is_number()) {
        throw InputError("--rho-matrix " + path + ": entry [" + std::to_string(i) + "][" + std::to_string(k) +
                         "] must be a number, got " + j[i][k].dump());
      }
      r(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = j[i][k].get<double>();
    }
  }
  return r;
}

int boundsCommand(const BoundsOptions& o) {
  const Eigen::Index m = static_cast<Eigen::Index>(o.beta.size());
  Eigen::VectorXd beta(m);
  for (Eigen::Index i = 0; i < m; ++i) beta[i] = o.beta[static_cast<std::size_t>(i)];
  Eigen::MatrixXd rho;
  if (!o.rho_matrix_path.empty()) {
    rho = readRhoMatrix(o.rho_matrix_path, o.beta.size());
  } else {
    if (!std::isfinite(*o.rho) || *o.rho < -1.0 || *o.rho > 1.0) {
      throw InputError("--rho: a correlation must lie in [-1, 1], got " + formatValue(*o.rho));
    }
    rho = commonCorrelation(static_cast<int>(m), *o.rho);
  }
  const ComponentProbabilities p = normalComponentProbabilities(beta, rho);
  const SeriesBounds s = seriesBounds(p);
  const ParallelBounds b = parallelBounds(p);
  std::optional<AllBounds> all;
  if (o.method == "all") {
    const TripleProbabilities triples = normalTripleProbabilities(beta, rho);
    all = allBounds(p, m >= 3 && m <= kMaxLp3ReportComponents ? &triples : nullptr);
  }
  if (o.json_target != "-") printBounds(std::cout, p, s, b, all ? &*all : nullptr);
  if (!o.json_target.empty()) writeJson(boundsJson(p, s, b, all ? &*all : nullptr), o.json_target);
  return 0;
}

int paperCommand(const std::string& json_target) {
  const std::vector<PaperValue> values = paperValues();
  const PaperBounds bounds = paperBoundsByEveryMethod();
  if (json_target != "-") {
    printPaper(std::cout, values);
    std::cout
        << "\nThe paper's example by every method (mmrel, not in the paper): series from the printed beta,\n"
           "parallel from the printed beta', rho = 0.8\n";
    AllBounds table;
    table.series = bounds.series_system.series;
    table.parallel = bounds.parallel_system.parallel;
    printAllBounds(std::cout, table);
  }
  if (!json_target.empty()) {
    json report = paperJson(values);
    report["every_method"] = json::object();
    addMethodsJson(report["every_method"]["series"], bounds.series_system.series);
    addMethodsJson(report["every_method"]["parallel"], bounds.parallel_system.parallel);
    writeJson(report, json_target);
  }
  return allReproducibleMatch(values) ? 0 : 1;
}

// Options live as long as the app; each subcommand's runner is looked up by name after parsing.
std::map<std::string, std::function<int()>>& runners() {
  static std::map<std::string, std::function<int()>> table;
  return table;
}

}  // namespace

void registerCommands(CLI::App& app) {
  static CommonOptions calibrate_options;
  static RunOptions run_options;

  CLI::App* run = app.add_subcommand(
      "run",
      "Run the whole pipeline on a scenario (default: the paper's example): kinematics, analytic bounds, "
      "Monte Carlo verification");
  run->add_option("scenario", run_options.common.scenario_path,
                  "Scenario JSON file (default: embedded paper-section-4)")
      ->check(CLI::ExistingFile);
  addJsonOption(run, run_options.common);
  run->add_option("--samples", run_options.sampler.samples,
                  "Monte Carlo samples (the maximum with a target); for is / subset the maximum per figure "
                  "(default 4e6)")
      ->capture_default_str()
      ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max() / 1024));
  run->add_option("--seed", run_options.sampler.seed, "Seed of the counter-based random stream")
      ->capture_default_str();
  run->add_option("--threads", run_options.sampler.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  run->add_option("--confidence", run_options.sampler.confidence,
                  "Confidence level of the intervals, in (0, 1)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            const double v = std::strtod(text.c_str(), nullptr);
            return v > 0.0 && v < 1.0 ? std::string() : "must lie in (0, 1), got " + text;
          },
          "(0, 1)"));
  run->add_option(
         "--target-rel-halfwidth", run_options.sampler.target_rel_halfwidth,
         "Stop when the interval half-width of the target quantity, relative to its estimate, is at most X "
         "(checked at block boundaries; 0: off)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_option(
         "--target", run_options.sampler.target_quantity,
         "The quantity the target applies to: series, parallel, or an arm (R2' for follower R2); default: "
         "parallel if there is one, else series")
      ->type_name("QUANTITY");
  run->add_option(
         "--estimator", run_options.estimator,
         "crude: the batched kernel; is: importance sampling at the design points; subset: subset "
         "simulation; auto: crude unless the smallest first-order probability to verify is below 1e-5, "
         "then is")
      ->check(CLI::IsMember({"crude", "is", "subset", "auto"}))
      ->capture_default_str();
  run->add_option("--target-cov", run_options.target_cov,
                  "is / subset: stop each figure at this coefficient of variation (default 0.02 for is, 0.05 "
                  "for subset; 0: run to the sample limit)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_flag(
      "--control-variate", run_options.control_variate,
      "is: make the control-variate estimate (linearized failure, known mean from linear-exact) the "
      "headline where it is reliable");
  run->add_flag("--analytic-only", run_options.analytic_only, "Skip the Monte Carlo verification");
  run->add_flag("--quiet", run_options.quiet, "No progress bar on stderr");
  runners()["run"] = [run] {
    run_options.samples_given = run->get_option("--samples")->count() > 0;
    return runCommand(run_options);
  };

  CLI::App* calibrate = app.add_subcommand("calibrate", "Only the base-frame calibration of a scenario");
  calibrate->add_option("scenario", calibrate_options.scenario_path, "Scenario JSON file")
      ->required()
      ->check(CLI::ExistingFile);
  addJsonOption(calibrate, calibrate_options);
  runners()["calibrate"] = [] { return calibrateCommand(calibrate_options); };

  static BoundsOptions bounds_options;
  CLI::App* bounds = app.add_subcommand(
      "bounds", "Series and parallel bounds for given reliability indices and correlation");
  bounds->add_option("--beta", bounds_options.beta, "Reliability indices, comma separated")
      ->required()
      ->delimiter(',')
      ->type_name("B1,B2,...");
  auto* rho =
      bounds->add_option("--rho", bounds_options.rho, "Common correlation of every pair")->type_name("R");
  auto* matrix = bounds
                     ->add_option("--rho-matrix", bounds_options.rho_matrix_path,
                                  "JSON file with the correlation matrix, an array of rows")
                     ->check(CLI::ExistingFile)
                     ->type_name("FILE");
  rho->excludes(matrix);
  bounds->callback([rho, matrix] {
    if (rho->count() == 0 && matrix->count() == 0) throw CLI::RequiredError("--rho or --rho-matrix");
  });
  bounds
      ->add_option("--json", bounds_options.json_target,
                   "Write the result as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
  bounds
      ->add_option(
          "--method", bounds_options.method,
          "classic: the paper's wide and narrow bounds (with Ditlevsen over orderings); all: also Kounias, "
          "Hunter and the LP bounds, with eta of each")
      ->check(CLI::IsMember({"classic", "all"}))
      ->capture_default_str();
  runners()["bounds"] = [] { return boundsCommand(bounds_options); };

  static std::string paper_json;
  CLI::App* paper = app.add_subcommand(
      "paper", "Every reproducible number of the paper beside mmrel's; exit 0 only if all match");
  paper->add_option("--json", paper_json, "Write the table as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
  runners()["paper"] = [] { return paperCommand(paper_json); };
}

int runSelected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    const auto it = runners().find(sub->get_name());
    if (it != runners().end()) return it->second();
  }
  return 2;
}

}  // namespace mmrel::cli
