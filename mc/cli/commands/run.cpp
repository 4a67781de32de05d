// `mmrel run`: the whole pipeline on a scenario, with checkpoints and MPI ranks.
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <exception>
#include <iostream>
#include <limits>
#include <optional>
#include <span>
#include <string>

#include "commands/command_support.hpp"
#include "mmrel/core/io/input_file.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "mmrel/mc/io/checkpoint.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "mmrel/mc/verify/settings.hpp"
#include "mmrel/mc/verify/verify.hpp"
#include "text/cell_report.hpp"
#include "text/geometry_report.hpp"
#include "text/mc_report.hpp"
#include "text/output.hpp"
#include "text/progress.hpp"
#include "text/reliability_report.hpp"
#include "text/task_report.hpp"

namespace mmrel::cli {

namespace {

struct RunOptions {
  CommonOptions common;
  mc::VerifyOptions verify;
  mc::RunControl control;
  std::uint64_t samples = mc::kDefaultCrudeSamples;  // crude's count and is / subset's limit per figure
  std::optional<double> target_cov;                  // is's and subset's
  std::string estimator = "auto";                    // crude | is | subset | auto
  std::string task_estimator = "crude";              // crude | is | auto
  bool quiet = false;
  std::string checkpoint_path;  // --checkpoint; empty: none
  double checkpoint_every = 60.0;
  std::string resume_path;            // --resume; empty: from the start
  std::vector<std::string> settings;  // --set PATH=VALUE, after the flags
  bool list_settings = false;
  bool per_check_confidence = false;    // --per-check-confidence: multiple_testing none
  std::string sampled_model = "exact";  // --sampled-model exact | linear
};

// --set PATH=VALUE, in order, after the flags they may override.
void applySettings(RunOptions& run) {
  for (const std::string& assignment : run.settings) {
    try {
      mc::applySettingAssignment(run.verify, assignment);
    } catch (const InputError& e) {
      throw InputError(std::string("--set ") + e.what());
    }
  }
}

// verify(), with the option errors it raises itself once it knows the scenario (samples below the
// rare-event estimators' least, a target the system does not have) in the command line's terms.
mc::VerificationReport verifyWithFlagNames(const Scenario& scenario, const RunOptions& run) {
  try {
    return mc::verify(scenario, run.verify, run.control);
  } catch (const InputError& e) {
    const ValidationError* v = e.violation();
    if (v != nullptr && (v->field == "rare.max_samples_per_figure" || v->field == "target_quantity"))
      throw optionError(*v);
    // The sampler names the state it resumes "resume"; here it is the file --resume names.
    if (v != nullptr && v->field == "resume" && !run.resume_path.empty())
      throw InputError("--resume " + run.resume_path + ": " + v->constraint);
    throw;
  }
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
      run.control.resume = file.state;
    }
    if (path_.empty()) return;
    const double every = run.checkpoint_every;
    run.control.checkpoint = [this, every](const mc::SamplerCheckpoint& state) {
      last_ = state;
      if (std::chrono::duration<double>(Clock::now() - written_at_).count() >= every) save();
    };
    run.control.interrupted = [this] {
      if (stop_signal == 0) return false;
      save();
      return true;
    };
    run.control.report_when_interrupted = true;  // the partial report, then status 128 + the signal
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

// A signal stopped the checkpointed run: say where its samples are; the status is 128 + the signal
// (SIGTERM on the ranks that another rank's signal stopped).
// Every rank ends a stopped run (the ranks agreed on the wave), so each asks which signal stopped it:
// the one that the lowest rank that got a signal got, and every rank exits with the same status.
int agreedStopSignal() {
  const std::shared_ptr<const mc::ProcessGroup>& group = processGroup();
  if (!group || group->size() == 1) return stop_signal != 0 ? static_cast<int>(stop_signal) : SIGTERM;
  const std::int32_t mine = stop_signal;
  int agreed = 0;
  for (const std::vector<std::byte>& theirs : group->allGather(std::as_bytes(std::span(&mine, 1)))) {
    std::int32_t value = 0;
    std::memcpy(&value, theirs.data(), sizeof value);
    if (agreed == 0) agreed = value;
  }
  return agreed != 0 ? agreed : SIGTERM;
}

int interruptedStatus(const Checkpointing& checkpointing, const std::string& what) {
  const int signal_number = agreedStopSignal();
  if (renders()) {
    const char* cause = signal_number == SIGTERM ? "SIGTERM" : "SIGINT";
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
  printReliability(out, scenario, report.analytic);
  printForm(out, report);
  for (const std::string& note : report.notes) out << "\nnote: " << note << "\n";
  if (!report.options.analytic_only) {
    if (report.batched()) {
      printMonteCarlo(out, report);
    } else {
      printRareEvent(out, report);
    }
  }
  printTask(out, report);
  printCell(out, report);
  printVerdictSummary(out, report);
  if (!o.json_target.empty()) writeJson(mc::toJson(report), o.json_target);
}

int runCommand(RunOptions& run) {
  const CommonOptions& o = run.common;
  run.verify.estimator = *parseName<mc::Estimator>(run.estimator);  // CLI11 checked the names
  run.verify.task.estimator = *parseName<mc::Estimator>(run.task_estimator);
  if (run.per_check_confidence) run.verify.multiple_testing = mc::MultipleTesting::kNone;
  run.verify.sampled_model = *parseName<mc::SampledModel>(run.sampled_model);
  if (run.target_cov) run.verify.setTargetCov(*run.target_cov);
  applySettings(run);
  if (run.list_settings) {
    printSettings(*textStream(o), mc::verifySettings(run.verify));
    return 0;
  }
  // The set-up, agreed by every rank before any samples: an error that every rank has is printed once,
  // and ranks that read other inputs (another checkpoint) stop here rather than in the block loop.
  std::optional<Scenario> loaded;
  std::optional<Checkpointing> checkpointing;
  std::uint32_t inputs = 0;
  std::exception_ptr setup_error;
  try {
    if (const Validation invalid = run.verify.validationError()) throw optionError(*invalid);
    loaded.emplace(load(o));
    const std::string text = scenarioText(o);
    inputs = mc::inputsDigest(text, run.resume_path);
    if (!run.checkpoint_path.empty()) {  // before the run, not at its first checkpoint
      const std::vector<std::string> scenario_inputs = {o.scenario_path};
      mc::checkCheckpointPath("--checkpoint", run.checkpoint_path, scenario_inputs);
    }
    if (!run.checkpoint_path.empty() || !run.resume_path.empty())
      checkpointing.emplace(run, mc::runIdentityOf(text, mc::crudeSamplerOptions(run.verify),
                                                   run.control.seed, run.verify.sampled_model));
  } catch (...) {
    setup_error = std::current_exception();
  }
  mc::agreeOnSetup(processGroup().get(), inputs, setup_error);
  const Scenario& scenario = *loaded;
  run.control.processes = processGroup();
  // A task's analysis shows its progress too: a long trajectory's takes tens of seconds.
  ProgressBar bar(!run.quiet && (!run.verify.analytic_only || scenario.hasTask()) && renders());
  if (bar.enabled()) run.control.progress = [&bar](const mc::SamplerProgress& p) { bar.update(p); };
  std::optional<mc::VerificationReport> verified;
  try {
    verified = verifyWithFlagNames(scenario, run);
  } catch (const Interrupted& e) {  // is / subset, which end an interrupted run without a report
    bar.finish();
    if (!checkpointing || checkpointing->path().empty()) throw;
    return interruptedStatus(*checkpointing, e.what());
  } catch (const mc::AgreedFailure&) {  // every rank has it already (a rank failed while sampling)
    throw;
  } catch (...) {
    // The analysis before the samples is the same on every rank (they read the same inputs), so its
    // error (an unreachable follower pose) is every rank's: agreed, it is printed once.
    bar.finish();
    mc::agreeOnOutcome(processGroup().get(), std::current_exception());
  }
  if (checkpointing) checkpointing->save();  // also another rank's signal: this state is the one to keep
  bar.finish();
  const mc::VerificationReport& report = *verified;
  // Rank 0 renders; a report it cannot write ends every rank alike (the others have finished).
  std::exception_ptr report_error;
  try {
    if (renders()) {
      renderRunReport(o, scenario, report);
      flushStandardOutput();
    }
  } catch (...) {
    report_error = std::current_exception();
  }
  mc::agreeOnOutcome(processGroup().get(), report_error);
  const mc::SamplerSummary* crude = report.crude ? &*report.crude : nullptr;
  if (checkpointing && crude && crude->stop_reason == mc::StopReason::kInterrupted) {
    return interruptedStatus(*checkpointing, "interrupted after " + std::to_string(crude->samples) + " of " +
                                                 std::to_string(crude->options.samples));
  }
  return 0;
}

}  // namespace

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
      ->check(unsignedInteger(1, std::numeric_limits<std::uint64_t>::max() / 1024));
  run->add_option("--seed", run_options.control.seed, "Seed of the counter-based random stream")
      ->capture_default_str()
      ->check(unsignedInteger());
  run->add_option("--threads", run_options.control.threads, "Worker threads (0: all cores)")
      ->capture_default_str()
      ->check(threadCount());
  run->add_option("--sampled-model", run_options.sampled_model,
                  "exact: the nonlinear kinematics; linear: the first-order error model e = J u, under which "
                  "every value of the first-order model is exact (crude only)")
      ->check(CLI::IsMember(namesOf<mc::SampledModel>()))
      ->capture_default_str();
  run->add_flag("--per-check-confidence", run_options.per_check_confidence,
                "Take --confidence for each check, not for the whole report (no Sidak correction)");
  run->add_option("--confidence", run_options.verify.confidence,
                  "Confidence of the report's verdicts, family-wise (Sidak over its checked intervals), in "
                  "(0, 1)")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) {
            const double v = std::strtod(text.c_str(), nullptr);
            return v > 0.0 && v < 1.0 ? std::string() : "must lie in (0, 1), got " + text;
          },
          "(0, 1)"));
  run->add_option(
         "--target-rel-halfwidth", run_options.verify.crude.target_rel_halfwidth,
         "Stop when the interval half-width of the target quantity, relative to its estimate, is at most X "
         "(checked at block boundaries; 0: off)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_option(
         "--target", run_options.verify.crude.target,
         "The quantity the target applies to: series, parallel, or an arm (R2' for follower R2); default: "
         "parallel if there is one, else series")
      ->type_name("QUANTITY");
  run->add_option(
         "--estimator", run_options.estimator,
         "crude: the batched kernel; is: importance sampling at the design points; subset: subset "
         "simulation; auto: crude unless the smallest first-order probability to verify is below 1e-5, "
         "then is")
      ->check(CLI::IsMember(namesOf<mc::Estimator>()))
      ->capture_default_str();
  run->add_option("--target-cov", run_options.target_cov,
                  "is / subset: stop each figure at this coefficient of variation (default 0.02 for is, 0.05 "
                  "for subset; 0: run to the sample limit)")
      ->type_name("X")
      ->check(CLI::NonNegativeNumber);
  run->add_flag(
      "--control-variate", run_options.verify.rare.importance.control_variate,
      "is: make the control-variate estimate (linearized failure, known mean from linear-exact) the "
      "headline where it is reliable");
  run->add_flag("--analytic-only", run_options.verify.analytic_only, "Skip the Monte Carlo verification");
  run->add_flag("--sampled-sensitivities", run_options.verify.crude.sampled_sensitivities,
                "crude: also every figure's score-function dPf/dsigma from the same samples (is always "
                "gives them); costs up to about 4x the sampling time where most samples fail");
  run->add_option("--task-samples", run_options.verify.task.samples,
                  "A task (arms with trajectories): samples of its first-passage run, each evaluating every "
                  "arm at every step")
      ->capture_default_str()
      ->check(unsignedInteger(1, std::numeric_limits<std::uint64_t>::max() / 1024));
  run->add_option("--task-estimator", run_options.task_estimator,
                  "A task's first passages: crude (the task run's counts), is (importance sampling at the "
                  "design points of the steps), auto (is where the crude run saw fewer than 100 failures)")
      ->check(CLI::IsMember(namesOf({mc::Estimator::kSubsetSimulation})))
      ->capture_default_str();
  run->add_flag("--quiet", run_options.quiet, "No progress bar on stderr");
  run->add_option(
         "--set", run_options.settings,
         "Any setting of the run by its path, after the flags (repeatable): --set "
         "rare.importance.block_size=8192 --set form.max_design_points=4; --list-settings lists them")
      ->type_name("PATH=VALUE");
  run->add_flag("--list-settings", run_options.list_settings,
                "Print every setting's path, type, the value this run would use and what it does, and exit");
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
    if (run->get_option("--samples")->count() > 0) run_options.verify.setSamples(run_options.samples);
    return runCommand(run_options);
  };
}

}  // namespace mmrel::cli
