// `mmrel sensitivity`: which tolerance drives each figure, and with --target-pf the tolerance scale that
// meets a target.
#include <cstdint>
#include <optional>
#include <string>

#include "commands/command_support.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"
#include "text/output.hpp"
#include "text/reliability_report.hpp"

namespace mmrel::cli {

namespace {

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
  const mc::RunControl run = mc::RunControl::of(o.seed, o.threads);
  mc::SensitivityOptions options;
  if (o.sample) {
    mc::VerifyOptions& v = options.sample.emplace();
    v.estimator = *parseName<mc::Estimator>(o.estimator);  // CLI11 checked the name
    if (o.samples) v.setSamples(*o.samples);
  }
  const mc::SensitivityReport report = mc::analyzeSensitivity(scenario, options, run);
  std::ostream& out = *textStream(o.common);
  printSensitivity(out, report);
  if (!o.target_pf) {
    if (!o.common.json_target.empty()) writeJson(mc::toJson(report, scenario), o.common.json_target);
    return 0;
  }
  mc::DesignOptions d;
  d.target_pf = *o.target_pf;
  d.figure = o.figure;
  d.scope = *parseName<mc::ToleranceScope>(o.tolerances);  // CLI11 checked the name
  d.verify = !o.no_verify;
  if (o.samples) d.verify_options.setSamples(*o.samples);
  const mc::DesignResult design = mc::designToleranceScale(scenario, d, run);
  printDesign(out, design);
  if (!o.common.json_target.empty()) writeJson(mc::toJson(report, scenario, design), o.common.json_target);
  return 0;
}

}  // namespace

void registerSensitivity(CLI::App& app) {
  static SensitivityOptions sensitivity_options;
  CLI::App* sensitivity = app.add_subcommand(
      "sensitivity",
      "Which tolerance drives each arm's failure probability: dPf/dsigma, elasticity, FORM alpha^2; with "
      "--target-pf the largest tolerance scale that meets a target");
  sensitivity->add_option("scenario", sensitivity_options.common.scenario_path, "Scenario JSON file")
      ->check(CLI::ExistingFile);
  addJsonOption(sensitivity, sensitivity_options.common);
  CLI::Option* target_pf =
      sensitivity
          ->add_option(
              "--target-pf", sensitivity_options.target_pf,
              "The design question: the largest common scale s of the tolerances for which the figure's "
              "first-order-model probability is at most this, then verified by sampling at s")
          ->check(CLI::Range(0.0, 1.0));
  sensitivity
      ->add_option("--figure", sensitivity_options.figure,
                   "--target-pf: series, parallel, system, or a component (R1, R2' for follower R2)")
      ->capture_default_str()
      ->needs(target_pf);  // without it the flag would be ignored
  sensitivity
      ->add_option("--tolerances", sensitivity_options.tolerances,
                   "--target-pf: which sigmas s scales: clearance (the joint clearances) or all")
      ->capture_default_str()
      ->check(CLI::IsMember(namesOf<mc::ToleranceScope>()))
      ->needs(target_pf);
  sensitivity->add_flag("--no-verify", sensitivity_options.no_verify, "--target-pf: do not sample at s")
      ->needs(target_pf);
  CLI::Option* sample = sensitivity->add_flag(
      "--sample", sensitivity_options.sample,
      "Also sample (as mmrel run) and show each figure's score-function dPf/dsigma from "
      "those samples beside the analytic ones, with intervals");
  sensitivity
      ->add_option("--estimator", sensitivity_options.estimator,
                   "--sample: crude, is or auto (as run --estimator; subset gives no sensitivities)")
      ->check(CLI::IsMember(namesOf({mc::Estimator::kSubsetSimulation})))
      ->capture_default_str()
      ->needs(sample);
  sensitivity->add_option("--samples", sensitivity_options.samples,
                          "--sample and --target-pf: samples of the runs (as run --samples)");
  sensitivity->add_option("--seed", sensitivity_options.seed, "--sample and --target-pf: seed of the runs")
      ->capture_default_str();
  sensitivity
      ->add_option("--threads", sensitivity_options.threads, "--sample, --target-pf: worker threads (0: all)")
      ->capture_default_str()
      ->check(threadCount());
  runners()["sensitivity"] = [] { return sensitivityCommand(sensitivity_options); };
}

}  // namespace mmrel::cli
