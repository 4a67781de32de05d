#include "mmrel/mc/io/report_json.hpp"

#include <array>
#include <cmath>
#include <tuple>

#include "mmrel/mc/io/detail/json_support.hpp"

namespace mmrel::mc {

using json_detail::json;

namespace {

// The estimate of a figure with what its estimator adds: the crude counts and Wilson interval, or
// the rare-event estimator's evaluations, stop reason and detail.
json estimateJson(const FigureVerification& f) {
  const Estimate& e = f.estimate;
  json j = {
      {"estimator", toString(e.estimator)}, {"p", e.p},     {"pf", e.p},
      {"standard_error", e.standard_error}, {"cov", e.cov}, {"ci", json_detail::intervalJson(e.interval)},
      {"confidence", e.confidence}};
  if (const CrudeDetail* crude = e.crude()) {  // the batched crude kernel
    j["ess"] = e.samples;
    j["failures"] = e.failures;
    j["samples"] = e.samples;
    j["wilson"] = json_detail::intervalJson(crude->wilson);
    if (f.figure.kind == SystemKind::kComponent) {
      j["mean_g"] = crude->mean_g;
      j["sd_g"] = crude->sd_g;
    } else if (f.figure.kind == SystemKind::kPair) {
      j["rho_implied"] = crude->rho_implied;
      j["g_correlation"] = crude->g_correlation;
    }
    return j;
  }
  j["ess"] = e.ess;
  j["evaluations"] = e.evaluations;
  j["seconds"] = e.seconds;
  j["stop_reason"] = toString(e.stop_reason);
  if (const AnalyticCheck* first_order = f.check(CheckMethod::kFirstOrderEstimate))
    j["first_order_pf"] = first_order->value.lower;
  j["interval_reliable"] = e.reliable;
  if (const ImportanceDetail* s = e.importance()) {
    j["samples"] = e.samples;
    j["failures"] = e.failures;
    j["pf_plain"] = s->pf_plain;
    j["clipped_to_unit_interval"] = s->clipped_to_unit_interval;
    j["standard_error_plain"] = s->standard_error_plain;
    if (s->has_control) {
      j["control_variate"] = {{"pf", s->pf_control},
                              {"standard_error", s->standard_error_control},
                              {"coefficient", s->control_coefficient},
                              {"variance_reduction", s->variance_reduction},
                              {"discordant_samples", s->control_discordant},
                              {"used", s->control_used}};
    }
  }
  if (const SubsetDetail* s = e.subset()) {
    j["samples_per_level"] = s->samples_per_level;
    j["levels"] = s->levels.size();
    j["cov_au_beck"] = s->cov_au_beck;
    j["cov_upper"] = s->cov_upper;
  }
  return j;
}

// The report entry a figure's estimate and verdicts go to: arms[] / followers[] by arm name,
// pairs[] / follower_pairs[] by the pair's arm names, or series / parallel / system.
json* entryFor(json& report, const System& f, const Scenario& scenario) {
  auto byName = [](json& list, const std::string& name) -> json* {
    if (!list.is_array()) return nullptr;
    for (json& entry : list) {
      if (entry.value("name", "") == name) return &entry;
    }
    return nullptr;
  };
  const bool follower = f.components[0].follower();
  switch (f.kind) {
    case SystemKind::kComponent:
      return byName(report[follower ? "followers" : "arms"], scenario.armName(f.components[0]));
    case SystemKind::kPair:
      for (json& entry : report[follower ? "follower_pairs" : "pairs"]) {
        if (entry["arms"][0] == scenario.armName(f.components[0]) &&
            entry["arms"][1] == scenario.armName(f.components[1]))
          return &entry;
      }
      return nullptr;
    case SystemKind::kSeries:
      return &report["series"];
    case SystemKind::kParallel:
      return &report["parallel"];
    case SystemKind::kGeneral:
      return &report["system"];
  }
  return nullptr;
}

// The run's score-function dPf/dsigma (SampledSensitivity), in the scenario's units: into a component's
// sensitivity[].sampled, or as the figure's own sensitivity[] list.
void addSampledSensitivityJson(json& entry, const FigureVerification& f, const VerificationSystem& system) {
  const std::vector<SampledSensitivity>& sensitivities = f.estimate.sensitivities;
  if (sensitivities.empty()) return;
  json list = json::array();
  for (const SampledSensitivity& s : sensitivities) {
    const int dof = system.arms[static_cast<std::size_t>(s.arm)].model.dof();
    const std::string name = randomInputName(s.input, dof);
    const json sampled = json_detail::sampledSensitivityJson(s, dof);
    if (f.figure.kind == SystemKind::kComponent && entry.contains("sensitivity")) {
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
  if (f.figure.kind != SystemKind::kComponent) entry["sensitivity"] = list;
}

void addFigureJson(json& report, const VerificationReport& r) {
  for (const FigureVerification& f : r.figures) {
    json* entry = entryFor(report, f.figure, r.scenario);
    if (entry == nullptr) continue;
    (*entry)["mc"] = estimateJson(f);
    addSampledSensitivityJson(*entry, f, r.system);
    // Per basis (the paper's, the model's, the estimate's): the verdicts and p-values by method.
    std::array<json, 3> verdicts, p_values;
    json estimate_bounds = json::object();
    for (const AnalyticCheck& c : f.checks) {
      if (c.basis == CheckBasis::kEstimate) estimate_bounds[c.name()] = json_detail::intervalJson(c.value);
      const auto basis = static_cast<std::size_t>(c.basis);
      verdicts[basis][c.name()] = toString(c.verdict);
      p_values[basis][c.name()] = json_detail::finiteOrNull(c.p_value);
    }
    const auto paper = static_cast<std::size_t>(CheckBasis::kPaper),
               model = static_cast<std::size_t>(CheckBasis::kFirstOrderModel),
               estimate = static_cast<std::size_t>(CheckBasis::kEstimate);
    if (!verdicts[estimate].is_null()) {
      (*entry)["estimate_bounds"] = estimate_bounds;
      (*entry)["estimate_verdict"] = verdicts[estimate];
      (*entry)["estimate_p_value"] = p_values[estimate];
    }
    // A pair has one analytic value of each basis (Eq. 28, the model's P_ij); its verdicts are single words
    // and its p-values single numbers.
    const bool pair = f.figure.kind == SystemKind::kPair;
    (*entry)["verdict"] = pair                        ? verdicts[paper]["eq28"]
                          : verdicts[paper].is_null() ? json::object()
                                                      : verdicts[paper];
    (*entry)["p_value"] = pair                        ? p_values[paper]["eq28"]
                          : p_values[paper].is_null() ? json::object()
                                                      : p_values[paper];
    if (!verdicts[model].is_null()) {
      (*entry)["model_verdict"] = pair ? verdicts[model]["pf"] : verdicts[model];
      (*entry)["model_p_value"] = pair ? p_values[model]["pf"] : p_values[model];
    }
  }
}

// How the run was spread over processes (ranks 1: one process; the exchange fields are timing).
json spreadJson(const SpreadSummary& s) {
  return {{"exchanges", s.exchanges},
          {"bytes", s.exchanged_bytes},
          {"seconds", s.exchange_seconds},
          {"reduction_seconds", s.reduction_seconds}};
}

// How the confidence holds over the report's checks, and how many checks of each basis read what.
json multipleTestingJson(const MultipleTestingSummary& s) {
  json verdicts = json::object();
  for (const Named<CheckBasis>& basis : nameTable(CheckBasis{})) {
    json counts = json::object();
    for (const Named<Verdict>& verdict : nameTable(Verdict{}))
      counts[verdict.name] = s.count(basis.value, verdict.value);
    verdicts[basis.name] = counts;
  }
  return {{"method", toString(s.method)},
          {"per_check_confidence", s.per_check_confidence},
          {"intervals", s.intervals},
          {"checks", s.checks},
          {"verdicts", verdicts}};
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
  if (!r.figures.empty()) {
    const Estimate& first = r.figures.front().estimate;
    if (const ImportanceDetail* is = first.importance()) {
      run["threads_used"] = is->threads_used;
      run["ranks"] = is->spread.ranks;
    }
    if (const SubsetDetail* subset = first.subset()) {
      run["threads_used"] = subset->threads_used;
      run["ranks"] = subset->ranks;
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
    mc["cov"] = json_detail::finiteOrNull(e.cov);
    mc["ess"] = e.ess;
    mc["reliable"] = e.reliable;
  }
  return mc;
}

}  // namespace json_detail

// A task figure's first passage: the sampled estimate, the bounds by method and their verdicts.
json firstPassageJson(const FigureVerification& f) {
  json j = {{"bounds", json::object()}, {"verdict", json::object()}};
  const auto estimateJson = json_detail::briefEstimateJson;
  if (f.sampled) j["mc"] = estimateJson(f.estimate);
  if (f.crude_first_passage) j["crude"] = estimateJson(*f.crude_first_passage);
  for (const AnalyticCheck& c : f.checks) {
    j["bounds"][c.name()] = json_detail::intervalJson(c.value);
    if (!f.sampled) continue;
    j["verdict"][c.name()] = toString(c.verdict);
    j["p_value"][c.name()] = json_detail::finiteOrNull(c.p_value);
  }
  const Outcrossing& o = *f.outcrossing;
  j["outcrossing"] = {{"applies", o.applies}};
  if (o.applies) {
    j["outcrossing"]["pf"] = o.pf;
    j["outcrossing"]["integrated_rate"] = o.integrated_rate;
  } else {
    j["outcrossing"]["reason"] = o.reason;
  }
  return j;
}

json stepMcJson(const FigureVerification& step) {
  return {{"pf", step.estimate.p}, {"ci", json_detail::intervalJson(step.estimate.interval)}};
}

// A system of the task: per step its bounds (first_order, from the marginals), the paper's and the
// model's intervals with their verdicts, and its sampled P; and its first passage.
json systemStepsJson(const std::vector<double>& t, const TaskSystemReliability& analytic,
                     const FigureVerification& f) {
  json steps = json::array();
  for (std::size_t k = 0; k < t.size(); ++k) {
    json step = {{"t", t[k]}, {"bounds", json::object()}};
    for (const NamedInterval& n : analytic.steps[k])
      step["bounds"][n.name()] = json_detail::intervalJson(n.interval);
    const FigureVerification& at = f.steps[k];
    for (const AnalyticCheck& c : at.checks) {
      const bool paper = c.basis == CheckBasis::kPaper;
      step[paper ? "paper_bounds" : "model_bounds"][c.name()] = json_detail::intervalJson(c.value);
      if (!at.sampled) continue;
      step[paper ? "paper_verdict" : "model_verdict"][c.name()] = toString(c.verdict);
      step[paper ? "paper_p_value" : "model_p_value"][c.name()] = json_detail::finiteOrNull(c.p_value);
    }
    if (at.sampled) step["mc"] = stepMcJson(at);
    steps.push_back(step);
  }
  return {{"steps", steps}, {"first_passage", firstPassageJson(f)}};
}

// The `trajectory` block: the steps, every arm's P(t) and first passage, the series task.
json trajectoryJson(const TaskVerification& task, const Scenario& scenario) {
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
    const FigureVerification& f = *task.component(r.component);
    json steps = json::array();
    for (std::size_t k = 0; k < a.t.size(); ++k) {
      json step = {{"t", a.t[k]},
                   {"q", json_detail::degreesJson(task.geometry.path(c)[k].q)},
                   {"pf_fosm", r.fosm[k].pf},
                   {"pf_linear_exact", r.linear_exact[k].pf},
                   {"new_failures", r.new_failures[k]},
                   {"new_failures_error", r.new_failures_error[k]}};
      if (r.outcrossing.applies) step["outcrossing_rate"] = r.outcrossing.rate[k];
      if (f.steps[k].sampled) step["mc"] = stepMcJson(f.steps[k]);
      steps.push_back(step);
    }
    j["components"].push_back({{"name", scenario.componentName(r.component)},
                               {"follower", r.component.follower()},
                               {"worst_step", r.worst_step},
                               {"steps", steps},
                               {"first_passage", firstPassageJson(f)}});
  }
  if (!a.step_systems_note.empty()) j["step_systems_note"] = a.step_systems_note;
  j["series"] = systemStepsJson(a.t, *a.find(SystemKind::kSeries), *task.find(SystemKind::kSeries));
  if (const FigureVerification* parallel = task.find(SystemKind::kParallel))
    j["parallel"] = systemStepsJson(a.t, *a.find(SystemKind::kParallel), *parallel);
  if (const FigureVerification* each = task.find(SystemKind::kParallel, TaskScope::kEachAtSomeStep))
    j["parallel_each_at_some_step"] = {{"first_passage", firstPassageJson(*each)}};
  if (const FigureVerification* general = task.find(SystemKind::kGeneral)) {
    j["system"] = systemStepsJson(a.t, *a.find(SystemKind::kGeneral), *general);
    j["system"]["name"] = general->figure.name;
  }
  return j;
}

const char* mmrelVersion() {
  return MMREL_VERSION;
}

namespace {

json cellShareJson(const CellVarianceShare& s) {
  json touches = json::object();
  for (const auto& [frames, share] : s.touches) touches[frames] = share;
  return {{"leader", s.leader}, {"follower", s.follower}, {"other_followers", s.other_followers},
          {"touches", touches}, {"noise", s.noise},       {"sensor", s.sensor},
          {"pose", s.pose}};
}

// The cell's settings and calibrations as the report states them.
json cellSetupJson(const Scenario& s, const SystemGeometry& g) {
  const CellSpec& cell = *s.cell;
  json j;
  j["touch"] = {{"noise_sigma", cell.touch_noise_sigma}, {"clearance", toString(cell.touch_clearance)}};
  j["leader"] = cell.leader == LeaderPoseSource::kReported ? json("reported")
                                                           : json{{"sensed", {{"sigma", cell.sensor_sigma}}}};
  j["calibrations"] = json::array();
  for (std::size_t c = 0; c < s.calibration.size(); ++c) {
    const CalibrationSpec& spec = s.calibration[c];
    j["calibrations"].push_back({{"frames", {spec.first, spec.second}},
                                 {"method", toString(g.calibrations[c].method)},
                                 {"exact", spec.pose.has_value() && !spec.pose_sigma},
                                 {"touches", spec.touch_q_first.size()},
                                 {"transform", poseFromTransform(g.calibrations[c].transform)}});
  }
  return j;
}

// The cell as built: its setup, each follower's model and sampled values, the pairs, the parallel
// figure beside the paper's (idealized) intervals, and the mismatches' correlation.
// A sampled cell figure's estimate, verdicts and p-values: a follower's `verdicts` / `p_values` by
// method, a pair's or the parallel figure's `model_verdict` / `model_p_value` words and numbers, and the
// parallel figure's `model_bound_verdicts` / `model_bound_p_values` by bound.
void addCellFigureJson(json& entry, const FigureVerification& f) {
  if (!f.sampled) return;
  entry["mc"] = json_detail::briefEstimateJson(f.estimate);
  for (const AnalyticCheck& c : f.checks) {
    const json verdict = toString(c.verdict), p_value = json_detail::finiteOrNull(c.p_value);
    if (c.method == CheckMethod::kBound) {
      entry["model_bound_verdicts"][c.name()] = verdict;
      entry["model_bound_p_values"][c.name()] = p_value;
    } else if (f.figure.kind == SystemKind::kComponent) {
      entry["verdicts"][c.name()] = verdict;
      entry["p_values"][c.name()] = p_value;
    } else {
      entry["model_verdict"] = verdict;
      entry["model_p_value"] = p_value;
    }
  }
}

json cellJson(const VerificationReport& r) {
  const CellVerification& cell = *r.cell;
  const CellFirstOrderModel& m = cell.model;
  json j = cellSetupJson(r.scenario, r.geometry);
  for (std::size_t c = 0; c < m.transform_covariance.size(); ++c)
    j["calibrations"][c]["transform_covariance"] = json_detail::matrixJson(m.transform_covariance[c]);
  j["followers"] = json::array();
  for (std::size_t i = 0; i < m.followers.size(); ++i) {
    json f = {{"name", r.scenario.componentName(m.components[i])},
              {"pf_fosm", m.followers[i].fosm.pf},
              {"pf_linear_exact", m.followers[i].linear_exact.pf},
              {"mean_mismatch_mm", m.followers[i].mean_error_mm},
              {"variance_share", cellShareJson(m.shares[i])}};
    addCellFigureJson(f, cell.follower(i));
    j["followers"].push_back(f);
  }
  j["pairs"] = json::array();
  std::size_t pair = 0;
  for (Eigen::Index a = 0; a < m.pair_pf.rows(); ++a)
    for (Eigen::Index b = a + 1; b < m.pair_pf.rows(); ++b, ++pair) {
      json p = {{"components", {j["followers"][a]["name"], j["followers"][b]["name"]}},
                {"model_pf", json_detail::finiteOrNull(m.pair_pf(a, b))},
                {"indicator_correlation", json_detail::finiteOrNull(m.indicator_correlation(a, b))}};
      addCellFigureJson(p, cell.figures[m.components.size() + pair]);
      j["pairs"].push_back(p);
    }
  json parallel;
  parallel["paper_bounds"] = json::object();
  if (const SystemAnalysis* paper = r.analytic.find(SystemKind::kParallel))
    for (const NamedInterval& n : paper->methods)
      parallel["paper_bounds"][n.name()] = json_detail::intervalJson(n.interval);
  parallel["model_pf"] = m.parallel_pf ? json_detail::finiteOrNull(*m.parallel_pf) : json(nullptr);
  parallel["model_bounds"] = json::object();
  for (const NamedInterval& n : m.parallel_bounds)
    parallel["model_bounds"][n.name()] = json_detail::intervalJson(n.interval);
  parallel["model_relative_error"] = m.relative_error;
  addCellFigureJson(parallel, cell.parallel());
  if (cell.sampled) {
    j["run"] = {{"samples", cell.sampled->samples},
                {"newton_steps", cell.sampled->newton_steps},
                {"closed_form", cell.sampled->closed_form},
                {"seconds", cell.sampled->seconds}};
  }
  j["parallel"] = parallel;
  j["correlation"] = {{"mismatch", json_detail::matrixJson(m.correlation)}};
  if (!m.note.empty()) j["note"] = m.note;
  return j;
}

}  // namespace

std::string toJson(const VerificationReport& r, int indent) {
  json report;
  report["mmrel_version"] = mmrelVersion();
  report["scenario"] = json_detail::scenarioJson(r.scenario);
  json_detail::addGeometryJson(report, r.scenario, r.geometry);
  json_detail::addReliabilityJson(report, r.scenario, r.analytic);
  json_detail::addFormJson(report, r.system, r.forms);
  if (r.task) report["trajectory"] = trajectoryJson(*r.task, r.scenario);
  if (r.cell) report["cell"] = cellJson(r);
  if (r.options.analytic_only) return json_detail::dumpReport(report, indent);
  addFigureJson(report, r);
  if (r.crude) {
    report["correlation"]["assumed_by_bounds"] = toString(r.analytic.rho_source);
    report["correlation"]["sampled_input_coupling"] = r.system.input_coupling;
  }
  report["run"] = runJson(r);
  report["run"]["multiple_testing"] = multipleTestingJson(r.multiple_testing);
  report["run"]["sampled_model"] = toString(r.system.sampled_model);
  return json_detail::dumpReport(report, indent);
}

std::string toJson(const FormResult& form, int indent) {
  return json_detail::dumpReport(json_detail::formJson(form), indent);
}

std::string toJson(const BoundsReport& r, int indent) {
  const ComponentProbabilities& p = r.probabilities;
  json pf = json::array();
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) pf.push_back(p.pf[i]);
  json report = {{"pf", pf},
                 {"pf_pair", json_detail::matrixJson(p.pf_pair)},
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

std::string structureDescription(const System& system, const std::vector<std::string>& names) {
  const SystemStructure& s = system.structure;
  auto name = [&](int c) { return names[static_cast<std::size_t>(c)]; };
  if (s.kind == SystemStructure::Kind::kKOutOfN) {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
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
