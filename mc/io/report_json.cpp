#include "mmrel/mc/io/report_json.hpp"

#include <cmath>
#include <tuple>

#include "mmrel/mc/io/detail/json_support.hpp"

namespace mmrel::mc {

using json_detail::json;

namespace {

// The estimate of a figure with what its estimator adds: the crude counts and Wilson interval, or
// the rare-event estimator's evaluations, stop reason and summary.
json estimateJson(const FigureVerification& f) {
  const Estimate& e = f.estimate;
  json j = {
      {"estimator", toString(e.estimator)}, {"p", e.p},     {"pf", e.p},
      {"standard_error", e.standard_error}, {"cov", e.cov}, {"ci", json_detail::intervalJson(e.interval)},
      {"confidence", e.confidence}};
  if (!f.rare) {  // the batched crude kernel
    j["ess"] = e.samples;
    j["failures"] = e.failures;
    j["samples"] = e.samples;
    if (e.wilson) j["wilson"] = json_detail::intervalJson(*e.wilson);
    if (f.figure.kind == FigureKind::kComponent) {
      j["mean_g"] = f.mean_g;
      j["sd_g"] = f.sd_g;
    } else if (f.figure.kind == FigureKind::kPair) {
      j["rho_implied"] = f.rho_implied;
      j["g_correlation"] = f.g_correlation;
    }
    return j;
  }
  const FigureEstimate& r = *f.rare;
  j["ess"] = e.ess;
  j["evaluations"] = e.evaluations;
  j["seconds"] = r.seconds;
  j["stop_reason"] = toString(r.stop_reason);
  j["first_order_pf"] = r.first_order_pf;
  j["interval_reliable"] = e.reliable;
  if (r.importance) {
    const ImportanceSummary& s = *r.importance;
    j["samples"] = s.samples;
    j["failures"] = s.failures;
    j["pf_plain"] = s.pf_plain;
    j["clipped_to_unit_interval"] = s.clipped_to_unit_interval;
    j["standard_error_plain"] = s.standard_error_plain;
    if (s.has_control) {
      j["control_variate"] = {{"pf", s.pf_control},
                              {"standard_error", s.standard_error_control},
                              {"coefficient", s.control_coefficient},
                              {"variance_reduction", s.variance_reduction},
                              {"discordant_samples", s.control_discordant},
                              {"used", s.control_used}};
    }
  }
  if (r.subset) {
    const SubsetSummary& s = *r.subset;
    j["samples_per_level"] = s.options.samples_per_level;
    j["levels"] = s.levels.size();
    j["cov_au_beck"] = s.cov;
    j["cov_upper"] = s.cov_upper;
  }
  return j;
}

// The report entry a figure's estimate and verdicts go to: arms[] / followers[] by arm name,
// pairs[] / follower_pairs[] by the pair's arm names, or series / parallel / system.
json* entryFor(json& report, const Figure& f, const VerificationSystem& system) {
  auto byName = [](json& list, const std::string& name) -> json* {
    if (!list.is_array()) return nullptr;
    for (json& entry : list) {
      if (entry.value("name", "") == name) return &entry;
    }
    return nullptr;
  };
  const bool follower = system.isFollower(f.components[0]);
  switch (f.kind) {
    case FigureKind::kComponent:
      return byName(report[follower ? "followers" : "arms"], system.armNameOf(f.components[0]));
    case FigureKind::kPair:
      for (json& entry : report[follower ? "follower_pairs" : "pairs"]) {
        if (entry["arms"][0] == system.armNameOf(f.components[0]) &&
            entry["arms"][1] == system.armNameOf(f.components[1]))
          return &entry;
      }
      return nullptr;
    case FigureKind::kSeries:
      return &report["series"];
    case FigureKind::kParallel:
      return &report["parallel"];
    case FigureKind::kSystem:
      return &report["system"];
  }
  return nullptr;
}

// The run's score-function dPf/dsigma (SampledSensitivity), in the scenario's units: into a component's
// sensitivity[].sampled, or as the figure's own sensitivity[] list.
void addSampledSensitivityJson(json& entry, const FigureVerification& f, const VerificationSystem& system) {
  if (f.sensitivities.empty()) return;
  json list = json::array();
  for (const SampledSensitivity& s : f.sensitivities) {
    const int dof = system.arms[static_cast<std::size_t>(s.arm)].model.dof();
    const std::string name = randomInputName(s.input, dof);
    const json sampled = json_detail::sampledSensitivityJson(s, dof);
    if (f.figure.kind == FigureKind::kComponent && entry.contains("sensitivity")) {
      for (json& k : entry["sensitivity"])
        if (k["input"] == name) k["sampled"] = sampled;
      continue;
    }
    const SampledInUnits value = inScenarioUnits(s, dof);
    list.push_back({{"arm", system.arms[static_cast<std::size_t>(s.arm)].name},
                    {"input", name},
                    {"sigma", value.sigma},
                    {"sigma_unit", value.unit},
                    {"sampled", sampled}});
  }
  if (f.figure.kind != FigureKind::kComponent) entry["sensitivity"] = list;
}

void addFigureJson(json& report, const VerificationReport& r) {
  for (const FigureVerification& f : r.figures) {
    json* entry = entryFor(report, f.figure, r.system);
    if (entry == nullptr) continue;
    (*entry)["mc"] = estimateJson(f);
    addSampledSensitivityJson(*entry, f, r.system);
    json verdicts = json::object(), model = json::object(), estimate = json::object(),
         estimate_bounds = json::object();
    for (const AnalyticCheck& c : f.checks) {
      if (c.basis == CheckBasis::kEstimate) estimate_bounds[c.name()] = json_detail::intervalJson(c.value);
      (c.basis == CheckBasis::kFirstOrderModel ? model
       : c.basis == CheckBasis::kEstimate      ? estimate
                                               : verdicts)[c.name()] = toString(c.verdict);
    }
    if (!estimate.empty()) {
      (*entry)["estimate_bounds"] = estimate_bounds;
      (*entry)["estimate_verdict"] = estimate;
    }
    // A pair has one analytic value of each basis (Eq. 28, the model's P_ij); its verdicts are single words.
    const bool pair = f.figure.kind == FigureKind::kPair;
    (*entry)["verdict"] = pair ? verdicts["eq28"] : verdicts;
    if (!model.empty()) (*entry)["model_verdict"] = pair ? model["pf"] : model;
  }
}

// How the run was spread over processes (ranks 1: one process; the exchange fields are timing).
json spreadJson(const SpreadSummary& s) {
  return {{"exchanges", s.exchanges},
          {"bytes", s.exchanged_bytes},
          {"seconds", s.exchange_seconds},
          {"reduction_seconds", s.reduction_seconds}};
}

json runJson(const VerificationReport& r) {
  if (r.crude) {
    const SamplerSummary& s = *r.crude;
    return {{"samples", s.samples},
            {"ranks", s.spread.ranks},
            {"exchange", spreadJson(s.spread)},
            {"samples_requested", s.options.samples},
            {"seed", s.seed},
            {"threads_given", s.threads_given},
            {"threads_used", s.threads_used},
            {"block_size", s.options.block_size},
            {"blocks", s.blocks},
            {"confidence", s.options.confidence},
            {"stop_reason", toString(s.stop_reason)},
            {"target_quantity", s.target},
            {"target_rel_halfwidth", s.options.target_rel_halfwidth},
            {"seconds", s.seconds},
            {"samples_per_second", s.samples_per_second},
            {"arm_samples_per_second", s.arm_samples_per_second},
            {"estimator", toString(r.estimator)}};
  }
  const RareEventOptions& o = *r.rare_options;
  const double target_cov =
      o.estimator == Estimator::kSubsetSimulation ? o.subset.target_cov : o.importance.target_cov;
  json run = {{"estimator", toString(o.estimator)},
              {"target_cov", target_cov},
              {"max_samples", o.max_samples_per_figure},
              {"seed", r.seed},
              {"threads_given", r.threads},
              {"confidence", o.confidence},
              {"control_variate", o.importance.control_variate},
              {"seconds", r.rare_seconds}};
  if (!r.figures.empty() && r.figures.front().rare) {
    const FigureEstimate& first = *r.figures.front().rare;
    if (first.importance) {
      run["threads_used"] = first.importance->threads_used;
      run["ranks"] = first.importance->spread.ranks;
    }
    if (first.subset) {
      run["threads_used"] = first.subset->threads_used;
      run["ranks"] = first.subset->ranks;
    }
  }
  return run;
}

}  // namespace

namespace json_detail {

json sampledSensitivityJson(const SampledSensitivity& sampled, int dof) {
  const SampledInUnits u = inScenarioUnits(sampled, dof);
  return {{"dpf_dsigma", u.dpf_dsigma}, {"standard_error", u.standard_error}};
}

json briefEstimateJson(const Estimate& e) {
  json mc = {{"pf", e.p},
             {"ci", intervalJson(e.interval)},
             {"estimator", toString(e.estimator)},
             {"standard_error", e.standard_error},
             {"failures", e.failures},
             {"samples", e.samples}};
  if (e.estimator == Estimator::kImportanceSampling) {
    mc["cov"] = std::isfinite(e.cov) ? json(e.cov) : json(nullptr);
    mc["ess"] = e.ess;
    mc["reliable"] = e.reliable;
  }
  return mc;
}

}  // namespace json_detail

// A task figure's first passage: the sampled estimate, the bounds by method and their verdicts.
json firstPassageJson(const TaskFigureVerification& f) {
  json j = {{"bounds", json::object()}, {"verdict", json::object()}};
  const auto estimateJson = json_detail::briefEstimateJson;
  if (f.first_passage) j["mc"] = estimateJson(*f.first_passage);
  if (f.crude_first_passage) j["crude"] = estimateJson(*f.crude_first_passage);
  for (const AnalyticCheck& c : f.checks) {
    j["bounds"][c.name()] = json_detail::intervalJson(c.value);
    if (f.first_passage) j["verdict"][c.name()] = toString(c.verdict);
  }
  const Outcrossing& o = f.outcrossing;
  j["outcrossing"] = {{"applies", o.applies}};
  if (o.applies) {
    j["outcrossing"]["pf"] = o.pf;
    j["outcrossing"]["integrated_rate"] = o.integrated_rate;
  } else {
    j["outcrossing"]["reason"] = o.reason;
  }
  return j;
}

json stepMcJson(const std::vector<Estimate>& steps, std::size_t k) {
  if (k >= steps.size()) return nullptr;
  return {{"pf", steps[k].p}, {"ci", json_detail::intervalJson(steps[k].interval)}};
}

// The series or parallel system of the task: per step its bounds and sampled P, and its first passage.
json systemStepsJson(const std::vector<double>& t, const std::vector<std::vector<NamedInterval>>& bounds,
                     const TaskFigureVerification& f) {
  json steps = json::array();
  for (std::size_t k = 0; k < t.size(); ++k) {
    json step = {{"t", t[k]}, {"bounds", json::object()}};
    for (const NamedInterval& n : bounds[k]) step["bounds"][n.name()] = json_detail::intervalJson(n.interval);
    for (const AnalyticCheck& c :
         k < f.step_checks.size() ? f.step_checks[k] : std::vector<AnalyticCheck>{}) {
      const bool paper = c.basis == CheckBasis::kPaper;
      step[paper ? "paper_bounds" : "model_bounds"][c.name()] = json_detail::intervalJson(c.value);
      if (k < f.steps.size()) step[paper ? "paper_verdict" : "model_verdict"][c.name()] = toString(c.verdict);
    }
    if (json mc = stepMcJson(f.steps, k); !mc.is_null()) step["mc"] = mc;
    steps.push_back(step);
  }
  return {{"steps", steps}, {"first_passage", firstPassageJson(f)}};
}

// The `trajectory` block: the steps, every arm's P(t) and first passage, the series task.
json trajectoryJson(const TaskVerification& task) {
  const TaskReliability& a = task.analytic;
  json j;
  j["time_model"] = {{"clearance", toString(a.time_model.clearance)}};
  if (a.time_model.clearance == ClearanceInTime::kCorrelated)
    j["time_model"]["correlation_time"] = a.time_model.correlation_time;
  j["steps"] = json::array();
  for (double t : a.t) j["steps"].push_back({{"t", t}});
  j["samples"] = task.samples;
  j["threads_used"] = task.threads_used;
  j["seconds"] = task.seconds;
  j["step_evaluations_per_second"] = task.step_evaluations_per_second;
  j["components"] = json::array();
  for (std::size_t c = 0; c < a.components.size(); ++c) {
    const TaskComponentReliability& r = a.components[c];
    json steps = json::array();
    for (std::size_t k = 0; k < a.t.size(); ++k) {
      json step = {{"t", a.t[k]},
                   {"q", json_detail::degreesJson(task.geometry.path(c).q[k])},
                   {"pf_fosm", r.fosm[k].pf},
                   {"pf_linear_exact", r.linear_exact[k].pf},
                   {"new_failures", r.new_failures[k]},
                   {"new_failures_error", r.new_failures_error[k]}};
      if (r.outcrossing.applies) step["outcrossing_rate"] = r.outcrossing.rate[k];
      if (json mc = stepMcJson(task.components[c].steps, k); !mc.is_null()) step["mc"] = mc;
      steps.push_back(step);
    }
    j["components"].push_back({{"name", r.name},
                               {"follower", r.follower},
                               {"worst_step", r.worst_step},
                               {"steps", steps},
                               {"first_passage", firstPassageJson(task.components[c])}});
  }
  if (!a.step_systems_note.empty()) j["step_systems_note"] = a.step_systems_note;
  j["series"] = systemStepsJson(a.t, a.series_steps, task.series);
  if (task.parallel) j["parallel"] = systemStepsJson(a.t, a.parallel_steps, *task.parallel);
  if (task.parallel_each_at_some_step)
    j["parallel_each_at_some_step"] = {{"first_passage", firstPassageJson(*task.parallel_each_at_some_step)}};
  if (task.system) {
    j["system"] = systemStepsJson(a.t, a.system_steps, *task.system);
    j["system"]["name"] = task.system->name;
  }
  return j;
}

const char* mmrelVersion() {
  return MMREL_VERSION;
}

std::string toJson(const VerificationReport& r, int indent) {
  json report;
  report["mmrel_version"] = mmrelVersion();
  report["scenario"] = json_detail::scenarioJson(r.scenario);
  json_detail::addGeometryJson(report, r.scenario, r.geometry);
  json_detail::addReliabilityJson(report, r.analytic);
  json_detail::addFormJson(report, r.system, r.forms);
  if (r.task) report["trajectory"] = trajectoryJson(*r.task);
  if (r.options.analytic_only) return json_detail::dumpReport(report, indent);
  addFigureJson(report, r);
  if (r.crude) {
    report["correlation"]["assumed_by_bounds"] = toString(r.analytic.rho_source);
    report["correlation"]["sampled_input_coupling"] = r.system.input_coupling;
  }
  report["run"] = runJson(r);
  return json_detail::dumpReport(report, indent);
}

std::string toJson(const FormResult& form, int indent) {
  return json_detail::dumpReport(json_detail::formJson(form), indent);
}

std::string toJson(const BoundsReport& r, int indent) {
  const ComponentProbabilities& p = r.probabilities;
  json pf = json::array(), pair = json::array();
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    pf.push_back(p.pf[i]);
    json row = json::array();
    for (Eigen::Index j = 0; j < p.pf.size(); ++j) row.push_back(p.pf_pair(i, j));
    pair.push_back(row);
  }
  json report = {{"pf", pf},
                 {"pf_pair", pair},
                 {"series", json_detail::seriesJson(r.series)},
                 {"parallel", json_detail::parallelJson(r.parallel)},
                 {"metrics",
                  {{"eta",
                    {{"series", lengthReductionPercent(r.series.wide, r.series.narrow)},
                     {"parallel", lengthReductionPercent(r.parallel.wide, r.parallel.narrow)}}}}}};
  if (r.every_method) {
    const AllBounds& all = *r.every_method;
    for (const auto& [key, list, tightest] :
         {std::tuple{"series", &all.series, &all.tightestSeries()},
          std::tuple{"parallel", &all.parallel, &all.tightestParallel()}}) {
      json_detail::addMethodsJson(report[key], *list);
      report[key]["tightest"] = tightest->name();
    }
  }
  return json_detail::dumpReport(report, indent);
}

std::string calibrationReportJson(const Scenario& scenario,
                                  const std::vector<CalibrationOutcome>& calibrations, int indent) {
  const json report = {{"mmrel_version", mmrelVersion()},
                       {"scenario", json_detail::scenarioJson(scenario)},
                       {"calibration", json_detail::calibrationJson(calibrations)}};
  return json_detail::dumpReport(report, indent);
}

std::string structureDescription(const GeneralSystemAnalysis& g) {
  const SystemStructure& s = g.structure;
  auto name = [&](int c) { return g.component_names[static_cast<std::size_t>(c)]; };
  if (s.kind == SystemStructure::Kind::kKOutOfN) {
    std::string list;
    for (const std::string& n : g.component_names) list += (list.empty() ? "" : ", ") + n;
    return "works while " + std::to_string(s.k) + " of {" + list + "} work";
  }
  const bool cuts = s.kind == SystemStructure::Kind::kCutSets;
  std::string text = cuts ? "fails when " : "fails when each link set has a failure: ";
  for (std::size_t i = 0; i < s.sets.size(); ++i) {
    std::string set;
    for (int c : s.sets[i]) set += (set.empty() ? "" : cuts ? " and " : " or ") + name(c);
    text += (i == 0 ? "" : cuts ? " or " : ", ") + ("(" + set + ")");
  }
  return cuts ? text + " fail" : text;
}

}  // namespace mmrel::mc
