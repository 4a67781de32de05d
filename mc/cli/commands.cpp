#include "commands.hpp"

#include <charconv>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry_report.hpp"
#include "mc_report.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/io/input_file.hpp"
#include "mmrel/core/io/scenario.hpp"
#include "mmrel/core/kinematics/system_geometry.hpp"
#include "mmrel/mc/io/checkpoint.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"
#include "mmrel/mc/validation/paper.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "output.hpp"
#include "progress.hpp"
#include "reliability_report.hpp"
#include "task_report.hpp"

namespace mmrel::cli {

namespace {

struct CommonOptions {
  std::string scenario_path;  // empty: the embedded default
  std::string json_target;    // empty: no JSON; "-": stdout
};

struct RunOptions {
  CommonOptions common;
  mc::VerifyOptions verify;
  std::uint64_t samples = mc::kDefaultCrudeSamples;
  std::string estimator = "auto";        // crude | is | subset | auto
  std::string task_estimator = "crude";  // crude | is | auto
  bool quiet = false;
  std::string checkpoint_path;  // --checkpoint; empty: none
  double checkpoint_every = 60.0;
  std::string resume_path;  // --resume; empty: from the start
};

Scenario load(const CommonOptions& o) {
  return o.scenario_path.empty() ? defaultScenario() : loadScenarioFile(o.scenario_path);
}

// Text goes to stdout unless the JSON does.
std::ostream* textStream(const CommonOptions& o) {
  static std::ostream null_stream(nullptr);
  return o.json_target == "-" ? &null_stream : &std::cout;
}

// Strict number syntax for options whose CLI11 conversion is lenient: an empty text (--beta "" became
// one beta of 0, --beta 1,,2 two), a sign on an unsigned integer (--seed -1 wrapped to 2^64 - 1) or one
// out of range (--seed 2^64 was clipped) is an error naming the text. Each element of a
// comma-separated list is checked on its own.
std::optional<double> parseFiniteNumber(std::string_view text) {
  if (text.size() > 1 && text[0] == '+') text.remove_prefix(1);  // from_chars takes no '+'
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

std::string numberError(std::string_view text) {
  return text.empty() ? "expected a number, got an empty value"
                      : "expected a finite number, got \"" + std::string(text) + "\"";
}

const CLI::Validator& finiteNumber() {
  static const CLI::Validator validator(
      [](std::string& text) { return parseFiniteNumber(text) ? std::string() : numberError(text); },
      "NUMBER");
  return validator;
}

// "1,2,3" into numbers; an empty element (",", "1,,2", "1,") is an error naming its position.
std::vector<double> parseNumberList(const std::string& flag, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  for (std::size_t element = 1;; ++element) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string_view item(text.data() + start, comma - start);
    const std::optional<double> value = parseFiniteNumber(item);
    if (!value) throw InputError(flag + ": element " + std::to_string(element) + ": " + numberError(item));
    values.push_back(*value);
    if (comma == text.size()) return values;
    start = comma + 1;
  }
}

const CLI::Validator& unsignedInteger() {
  static const CLI::Validator validator(
      [](std::string& text) -> std::string {
        std::uint64_t value = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, value);
        if (ec != std::errc() || ptr != end || text.empty())
          return "expected an integer in [0, 18446744073709551615], got \"" + text + "\"";
        return std::string();
      },
      "UINT");
  return validator;
}

void addJsonOption(CLI::App* sub, CommonOptions& o) {
  sub->add_option("--json", o.json_target, "Also write the report as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
}

// A library option error ("target_cov: ...") in the command line's terms ("--target-cov: ...").
InputError optionError(const std::string& message) {
  std::string text = "--" + message;
  const std::size_t colon = text.find(':');
  for (std::size_t i = 0; i < colon && i < text.size(); ++i) {
    if (text[i] == '_') text[i] = '-';
  }
  return InputError(text);
}

// verify(), with the option errors it raises itself ("samples: ...", the sampler's
// "target_quantity: ...") in the command line's terms.
mc::VerificationReport verifyWithFlagNames(const Scenario& scenario, const mc::VerifyOptions& options) {
  try {
    return mc::verify(scenario, options);
  } catch (const InputError& e) {
    const std::string what = e.what();
    if (what.rfind("samples:", 0) == 0) throw optionError(what);
    if (what.rfind("target_quantity:", 0) == 0) throw InputError("--target:" + what.substr(16));
    throw;
  }
}

std::shared_ptr<const mc::ProcessGroup>& processGroup() {
  static std::shared_ptr<const mc::ProcessGroup> group;
  return group;
}

// Rank 0 of the processes, or this process alone: the one that renders and writes files.
bool renders() {
  return !processGroup() || processGroup()->rank() == 0;
}

// SIGINT or SIGTERM while a checkpointed run samples: stop at the next block boundary.
volatile std::sig_atomic_t stop_signal = 0;
extern "C" void onStopSignal(int signal_number) {
  stop_signal = signal_number;
}

// --checkpoint and --resume: the file of a crude run's state, written every --checkpoint-every seconds
// after a wave, when a signal stops the run, and at its end; --resume continues the run it names.
class Checkpointing {
 public:
  Checkpointing(RunOptions& run, const mc::RunIdentity& identity)
      : path_(run.checkpoint_path), identity_(identity) {
    if (!run.resume_path.empty()) {
      const mc::CheckpointFile file = mc::readCheckpointFile(run.resume_path);
      const std::string difference = file.run.differenceFrom(identity);
      if (!difference.empty())
        throw InputError("--resume " + run.resume_path + ": the checkpoint of another run; " + difference);
      run.verify.resume_from = file.state;
    }
    if (path_.empty()) return;
    const double every = run.checkpoint_every;
    run.verify.checkpoint = [this, every](const mc::SamplerCheckpoint& state) {
      last_ = state;
      if (std::chrono::duration<double>(Clock::now() - written_at_).count() >= every) save();
    };
    run.verify.interrupted = [this] {
      if (stop_signal == 0) return false;
      save();
      return true;
    };
    run.verify.report_when_interrupted = true;  // the partial report, then status 128 + the signal
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
  }
  void save() {
    if (path_.empty() || !last_ || !renders()) return;
    mc::writeCheckpointFile(path_, {identity_, *last_});
    written_at_ = Clock::now();
  }
  const std::string& path() const { return path_; }

 private:
  using Clock = std::chrono::steady_clock;
  std::string path_;
  mc::RunIdentity identity_;
  std::optional<mc::SamplerCheckpoint> last_;
  Clock::time_point written_at_ = Clock::now();
};

std::string scenarioText(const CommonOptions& o) {
  return o.scenario_path.empty() ? std::string(defaultScenarioText()) : readInputFile(o.scenario_path);
}

// A signal stopped the checkpointed run: say where its samples are; the status is 128 + the signal
// (SIGTERM on the ranks that another rank's signal stopped).
int interruptedStatus(const Checkpointing& checkpointing, const std::string& what) {
  const int signal_number = stop_signal != 0 ? static_cast<int>(stop_signal) : SIGTERM;
  if (renders()) {
    const char* cause = stop_signal == 0         ? "a signal to another rank"
                        : stop_signal == SIGTERM ? "SIGTERM"
                                                 : "SIGINT";
    std::cerr << ("\nmmrel: " + what + " (" + cause + "); the checkpoint " + checkpointing.path() +
                  " holds them: continue with --resume " + checkpointing.path() + "\n")
              << std::flush;  // one write (mpirun)
  }
  return 128 + signal_number;
}

// The text report (to stdout or --output) and the JSON (--json) of a verification.
void renderRunReport(const CommonOptions& o, const Scenario& scenario, const mc::VerificationReport& report) {
  std::ostream& out = *textStream(o);
  out << "mmrel " << mc::mmrelVersion() << "  scenario \"" << scenario.name << "\" (" << scenario.source
      << ")  delta " << scenario.delta << " mm, " << scenario.arms.size() << " arms\n\n";
  printGeometry(out, scenario, report.geometry);
  printReliability(out, report.analytic);
  printForm(out, report);
  if (!report.options.analytic_only) {
    for (const std::string& note : report.notes) out << "\nnote: " << note << "\n";
    if (report.batched()) {
      printMonteCarlo(out, report);
    } else {
      printRareEvent(out, report);
    }
  }
  printTask(out, report);
  if (!o.json_target.empty()) writeJson(mc::toJson(report), o.json_target);
}

int runCommand(RunOptions& run) {
  const CommonOptions& o = run.common;
  run.verify.estimator = *mc::parseEstimator(run.estimator);  // CLI11 checked the names
  run.verify.task_estimator = *mc::parseEstimator(run.task_estimator);
  const std::string invalid = run.verify.validationError();
  if (!invalid.empty()) throw optionError(invalid);
  const Scenario scenario = load(o);
  run.verify.processes = processGroup();
  std::optional<Checkpointing> checkpointing;
  if (!run.checkpoint_path.empty() || !run.resume_path.empty())
    checkpointing.emplace(run, mc::runIdentityOf(scenarioText(o), mc::crudeSamplerOptions(run.verify)));
  ProgressBar bar(!run.quiet && !run.verify.analytic_only && renders());
  if (bar.enabled()) run.verify.progress = [&bar](const mc::SamplerProgress& p) { bar.update(p); };
  std::optional<mc::VerificationReport> verified;
  try {
    verified = verifyWithFlagNames(scenario, run.verify);
  } catch (const Interrupted& e) {  // is / subset, which end an interrupted run without a report
    bar.finish();
    if (!checkpointing || checkpointing->path().empty()) throw;
    return interruptedStatus(*checkpointing, e.what());
  }
  if (checkpointing) checkpointing->save();  // also another rank's signal: this state is the one to keep
  bar.finish();
  const mc::VerificationReport& report = *verified;
  if (renders()) renderRunReport(o, scenario, report);
  const mc::SamplerSummary* crude = report.crude ? &*report.crude : nullptr;
  if (checkpointing && crude && crude->stop_reason == mc::StopReason::kInterrupted) {
    return interruptedStatus(*checkpointing, "interrupted after " + std::to_string(crude->samples) + " of " +
                                                 std::to_string(crude->options.samples));
  }
  return 0;
}

int calibrateCommand(const CommonOptions& o) {
  const Scenario scenario = load(o);
  const std::vector<CalibrationOutcome> calibrations = computeCalibrations(scenario);
  printCalibrations(*textStream(o), calibrations);
  if (!o.json_target.empty()) writeJson(mc::calibrationReportJson(scenario, calibrations), o.json_target);
  return 0;
}

struct SensitivityOptions {
  CommonOptions common;
  std::optional<double> target_pf;  // --target-pf: the design question
  std::string figure = "series";
  std::string tolerances = "clearance";
  bool no_verify = false;
  bool sample = false;  // --sample: the sampled sensitivities beside the analytic ones
  std::string estimator = "auto";
  std::optional<std::uint64_t> samples;
  std::uint64_t seed = 1;
  int threads = 0;
};

int sensitivityCommand(const SensitivityOptions& o) {
  const Scenario scenario = load(o.common);
  mc::SensitivityOptions options;
  if (o.sample) {
    mc::VerifyOptions& v = options.sample.emplace();
    v.estimator = *mc::parseEstimator(o.estimator);  // CLI11 checked the name
    v.samples = o.samples;
    v.seed = o.seed;
    v.threads = o.threads;
  }
  const mc::SensitivityReport report = mc::analyzeSensitivity(scenario, options);
  std::ostream& out = *textStream(o.common);
  printSensitivity(out, report);
  if (!o.target_pf) {
    if (!o.common.json_target.empty()) writeJson(mc::toJson(report, scenario), o.common.json_target);
    return 0;
  }
  mc::DesignOptions d;
  d.target_pf = *o.target_pf;
  d.figure = o.figure;
  d.scope = *mc::parseToleranceScope(o.tolerances);  // CLI11 checked the name
  d.verify = !o.no_verify;
  d.verify_options.samples = o.samples;
  d.verify_options.seed = o.seed;
  d.verify_options.threads = o.threads;
  const mc::DesignResult design = mc::designToleranceScale(scenario, d);
  printDesign(out, design);
  if (!o.common.json_target.empty()) writeJson(mc::toJson(report, scenario, design), o.common.json_target);
  return 0;
}

struct BoundsOptions {
  std::string method = "classic";
  std::string beta_text;  // "B1,B2,...", parsed by parseNumberList
  std::optional<double> rho;
  std::string rho_matrix_path;
  std::string json_target;
};

Eigen::MatrixXd readRhoMatrix(const std::string& path, std::size_t m) {
  std::string text;
  try {
    text = readInputFile(path);
  } catch (const InputError& e) {
    throw InputError(std::string("--rho-matrix: ") + e.what());
  }
  return parseMatrixJson(text, "--rho-matrix " + path, m);
}

int boundsCommand(const BoundsOptions& o) {
  const std::vector<double> betas = parseNumberList("--beta", o.beta_text);
  const Eigen::Index m = static_cast<Eigen::Index>(betas.size());
  Eigen::VectorXd beta(m);
  for (Eigen::Index i = 0; i < m; ++i) beta[i] = betas[static_cast<std::size_t>(i)];
  Eigen::MatrixXd rho;
  if (!o.rho_matrix_path.empty()) {
    rho = readRhoMatrix(o.rho_matrix_path, betas.size());
  } else {
    if (!std::isfinite(*o.rho) || *o.rho < -1.0 || *o.rho > 1.0) {
      throw InputError("--rho: a correlation must lie in [-1, 1], got " + formatValue(*o.rho));
    }
    rho = commonCorrelation(static_cast<int>(m), *o.rho);
  }
  const BoundsReport report = computeBounds(beta, rho, *parseBoundsMethods(o.method));
  if (o.json_target != "-") printBounds(std::cout, report);
  if (!o.json_target.empty()) writeJson(mc::toJson(report), o.json_target);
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
  if (!json_target.empty()) writeJson(mc::paperReportJson(values, bounds), json_target);
  return allReproducibleMatch(values) ? 0 : 1;
}

// Options live as long as the app; each subcommand's runner is looked up by name after parsing.
std::map<std::string, std::function<int()>>& runners() {
  static std::map<std::string, std::function<int()>> table;
  return table;
}

void registerRun(CLI::App& app) {
  static RunOptions run_options;
  CLI::App* run = app.add_subcommand(
      "run",
      "Run the whole pipeline on a scenario (default: the paper's example): kinematics, analytic bounds, "
      "Monte Carlo verification");
  run->add_option("scenario", run_options.common.scenario_path,
                  "Scenario JSON file (default: embedded paper-section-4)")
      ->check(CLI::ExistingFile);
  addJsonOption(run, run_options.common);
  run->add_option("--samples", run_options.samples,
                  "Monte Carlo samples (the maximum with a target); for is / subset the maximum per figure "
                  "(default 4e6)")
      ->capture_default_str()
      ->check(unsignedInteger())
      ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max() / 1024));
  run->add_option("--seed", run_options.verify.seed, "Seed of the counter-based random stream")
      ->capture_default_str()
      ->check(unsignedInteger());
  run->add_option("--threads", run_options.verify.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  run->add_option("--confidence", run_options.verify.confidence,
                  "Confidence level of the intervals, in (0, 1)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            const double v = std::strtod(text.c_str(), nullptr);
            return v > 0.0 && v < 1.0 ? std::string() : "must lie in (0, 1), got " + text;
          },
          "(0, 1)"));
  run->add_option(
         "--target-rel-halfwidth", run_options.verify.target_rel_halfwidth,
         "Stop when the interval half-width of the target quantity, relative to its estimate, is at most X "
         "(checked at block boundaries; 0: off)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_option(
         "--target", run_options.verify.target,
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
  run->add_option("--target-cov", run_options.verify.target_cov,
                  "is / subset: stop each figure at this coefficient of variation (default 0.02 for is, 0.05 "
                  "for subset; 0: run to the sample limit)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_flag(
      "--control-variate", run_options.verify.control_variate,
      "is: make the control-variate estimate (linearized failure, known mean from linear-exact) the "
      "headline where it is reliable");
  run->add_flag("--analytic-only", run_options.verify.analytic_only, "Skip the Monte Carlo verification");
  run->add_flag("--sampled-sensitivities", run_options.verify.sampled_sensitivities,
                "crude: also every figure's score-function dPf/dsigma from the same samples (is always "
                "gives them); costs up to about 4x the sampling time where most samples fail");
  run->add_option("--task-samples", run_options.verify.task_samples,
                  "A task (arms with trajectories): samples of its first-passage run, each evaluating every "
                  "arm at every step")
      ->capture_default_str()
      ->check(unsignedInteger())
      ->check(CLI::Range(std::uint64_t{1}, std::numeric_limits<std::uint64_t>::max() / 1024));
  run->add_option("--task-estimator", run_options.task_estimator,
                  "A task's first passages: crude (the task run's counts), is (importance sampling at the "
                  "design points of the steps), auto (is where the crude run saw fewer than 100 failures)")
      ->check(CLI::IsMember({"crude", "is", "auto"}))
      ->capture_default_str();
  run->add_flag("--quiet", run_options.quiet, "No progress bar on stderr");
  run->add_option("--checkpoint", run_options.checkpoint_path,
                  "crude: keep the run's state in FILE (written atomically after a wave every "
                  "--checkpoint-every seconds, on SIGINT / SIGTERM, which stop the run at a block boundary "
                  "with status 130 / 143, and at the end)")
      ->type_name("FILE");
  run->add_option("--checkpoint-every", run_options.checkpoint_every,
                  "Seconds between checkpoint writes (0: after every wave)")
      ->type_name("SECONDS")
      ->capture_default_str()
      ->check(finiteNumber())
      ->check(CLI::NonNegativeNumber);
  run->add_option("--resume", run_options.resume_path,
                  "crude: continue the run whose checkpoint is FILE (the same scenario, seed, samples and "
                  "target; any thread count); the report equals the uninterrupted run's")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
  runners()["run"] = [run] {
    if (run->get_option("--samples")->count() > 0) run_options.verify.samples = run_options.samples;
    return runCommand(run_options);
  };
}

void registerCalibrate(CLI::App& app) {
  static CommonOptions calibrate_options;
  CLI::App* calibrate = app.add_subcommand("calibrate", "Only the base-frame calibration of a scenario");
  calibrate->add_option("scenario", calibrate_options.scenario_path, "Scenario JSON file")
      ->required()
      ->check(CLI::ExistingFile);
  addJsonOption(calibrate, calibrate_options);
  runners()["calibrate"] = [] { return calibrateCommand(calibrate_options); };
}

void registerSensitivity(CLI::App& app) {
  static SensitivityOptions sensitivity_options;
  CLI::App* sensitivity = app.add_subcommand(
      "sensitivity",
      "Which tolerance drives each arm's failure probability: dPf/dsigma, elasticity, FORM alpha^2; with "
      "--target-pf the largest tolerance scale that meets a target");
  sensitivity->add_option("scenario", sensitivity_options.common.scenario_path, "Scenario JSON file")
      ->check(CLI::ExistingFile);
  addJsonOption(sensitivity, sensitivity_options.common);
  sensitivity
      ->add_option("--target-pf", sensitivity_options.target_pf,
                   "The design question: the largest common scale s of the tolerances for which the figure's "
                   "first-order-model probability is at most this, then verified by sampling at s")
      ->check(CLI::Range(0.0, 1.0));
  sensitivity
      ->add_option("--figure", sensitivity_options.figure,
                   "--target-pf: series, parallel, system, or a component (R1, R2' for follower R2)")
      ->capture_default_str();
  sensitivity
      ->add_option("--tolerances", sensitivity_options.tolerances,
                   "--target-pf: which sigmas s scales: clearance (the joint clearances) or all")
      ->capture_default_str()
      ->check(CLI::IsMember({"clearance", "all"}));
  sensitivity->add_flag("--no-verify", sensitivity_options.no_verify, "--target-pf: do not sample at s");
  sensitivity->add_flag("--sample", sensitivity_options.sample,
                        "Also sample (as mmrel run) and show each figure's score-function dPf/dsigma from "
                        "those samples beside the analytic ones, with intervals");
  sensitivity
      ->add_option("--estimator", sensitivity_options.estimator,
                   "--sample: crude, is or auto (as run --estimator; subset gives no sensitivities)")
      ->check(CLI::IsMember({"crude", "is", "auto"}))
      ->capture_default_str();
  sensitivity->add_option("--samples", sensitivity_options.samples,
                          "--sample and --target-pf: samples of the runs (as run --samples)");
  sensitivity->add_option("--seed", sensitivity_options.seed, "--sample and --target-pf: seed of the runs")
      ->capture_default_str();
  sensitivity
      ->add_option("--threads", sensitivity_options.threads, "--sample, --target-pf: worker threads (0: all)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  runners()["sensitivity"] = [] { return sensitivityCommand(sensitivity_options); };
}

void registerPaper(CLI::App& app) {
  static std::string paper_json;
  CLI::App* paper = app.add_subcommand(
      "paper", "Every reproducible number of the paper beside mmrel's; exit 0 only if all match");
  paper->add_option("--json", paper_json, "Write the table as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
  runners()["paper"] = [] { return paperCommand(paper_json); };
}

void registerBounds(CLI::App& app) {
  static BoundsOptions bounds_options;
  CLI::App* bounds = app.add_subcommand(
      "bounds", "Series and parallel bounds for given reliability indices and correlation");
  bounds->add_option("--beta", bounds_options.beta_text, "Reliability indices, comma separated")
      ->required()
      ->type_name("B1,B2,...");
  auto* rho = bounds->add_option("--rho", bounds_options.rho, "Common correlation of every pair")
                  ->check(finiteNumber())
                  ->type_name("R");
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
}

}  // namespace

void registerCommands(CLI::App& app) {
  registerRun(app);
  registerCalibrate(app);
  registerSensitivity(app);
  registerBounds(app);
  registerPaper(app);
}

void setProcessGroup(std::shared_ptr<const mc::ProcessGroup> group) {
  processGroup() = std::move(group);
}

int runSelected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    // Only `run` is spread over processes; the other subcommands run on rank 0 alone.
    if (!renders() && sub->get_name() != "run") return 0;
    const auto it = runners().find(sub->get_name());
    if (it != runners().end()) return it->second();
  }
  return 2;
}

}  // namespace mmrel::cli
