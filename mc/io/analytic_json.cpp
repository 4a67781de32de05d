// The analytic parts of the JSON reports: geometry, calibration, reliability and bounds, FORM.
#include <string>
#include <vector>

#include "mmrel/mc/io/detail/json_support.hpp"
#include "mmrel/mc/io/report_json.hpp"

namespace mmrel::mc::json_detail {

namespace {

json estimateJson(const ReliabilityEstimate& e) {
  return {{"mu_rho", e.mu_rho}, {"sigma_rho", e.sigma_rho}, {"beta", e.beta}, {"pf", e.pf}};
}

json componentJson(const ComponentReliability& c) {
  const ArmReliability& r = c.reliability;
  return {{"name", c.name},
          {"q", degreesJson(c.q)},
          {"mean_error_mm", r.mean_error_mm},
          {"error_covariance_eigenvalues_mm2",
           {r.error.eigenvalues[0], r.error.eigenvalues[1], r.error.eigenvalues[2]}},
          {"fosm", estimateJson(r.fosm)},
          {"linear_exact", estimateJson(r.linear_exact)},
          {"sensitivity", sensitivityJson(c.sensitivities, static_cast<int>(c.q.size()))}};
}

json pairsJson(const SystemAnalysis& a) {
  json pairs = json::array();
  for (const PairFailure& p : a.pairs) {
    pairs.push_back({{"arms",
                      {a.components[static_cast<std::size_t>(p.first)].name,
                       a.components[static_cast<std::size_t>(p.second)].name}},
                     {"rho", p.rho},
                     {"pf", p.pf},
                     {"model_pf", a.model.probabilities.pf_pair(p.first, p.second)},
                     {"model_pf_relative_error", a.model.pair_relative_error(p.first, p.second)},
                     {"model_rho", a.model.implied_rho(p.first, p.second)}});
  }
  return pairs;
}

// model_bounds.<method> of a figure, and the model's note.
void addModelBoundsJson(json& figure, const std::vector<NamedInterval>& methods,
                        const FirstOrderModel& model) {
  json bounds = json::object();
  for (const NamedInterval& n : methods) bounds[n.name()] = intervalJson(n.interval);
  figure["model_bounds"] = bounds;
  if (!model.note.empty()) figure["model_note"] = model.note;
  if (model.triples) figure["model_triple_relative_error"] = model.triple_relative_error;
  figure["model_bounds_error"] = model.absolute_error;
}

// Merges per-component reliability into the existing arms[] / followers[] entries by name.
void mergeComponents(json& list, const SystemAnalysis& a) {
  if (!list.is_array()) list = json::array();
  for (const ComponentReliability& c : a.components) {
    json entry = componentJson(c);
    bool merged = false;
    for (json& existing : list) {
      if (existing.value("name", "") == c.name) {
        for (auto& item : entry.items()) {
          if (item.key() != "q" || !existing.contains("q")) existing[item.key()] = item.value();
        }
        existing["q_analysed"] = entry["q"];
        merged = true;
      }
    }
    if (!merged) list.push_back(entry);
  }
}

json generalSystemJson(const GeneralSystemAnalysis& g) {
  json j = {{"name", g.name},
            {"kind", g.structure.kindName()},
            {"components", g.component_names},
            {"followers", g.followers},
            {"description", structureDescription(g)}};
  if (g.own) j["mixed"] = true;  // only then, so that the reports of one-kind systems stay as they were
  if (g.structure.kind == SystemStructure::Kind::kKOutOfN) {
    j["k"] = g.structure.k;
  } else {
    json sets = json::array();
    for (const auto& set : g.structure.sets) {
      json names = json::array();
      for (int c : set) names.push_back(g.component_names[static_cast<std::size_t>(c)]);
      sets.push_back(names);
    }
    j[g.structure.kindName()] = sets;
  }
  addMethodsJson(j, g.methods);
  return j;
}

}  // namespace

json seriesJson(const SeriesBounds& s) {
  json j = {{"wide", intervalJson(s.wide)},
            {"narrow", intervalJson(s.narrow)},
            {"narrow_best_order", intervalJson(s.narrow_best_order)},
            {"best_order", s.best_order},
            {"best_order_exhaustive", s.best_order_exhaustive},
            {"best_order_stopped_at_budget", s.best_order_stopped_at_budget},
            {"narrow_decreasing_pf", intervalJson(s.narrow_decreasing_pf)},
            {"decreasing_order", s.decreasing_order},
            {"wide_uses_product", s.wide_uses_product}};
  if (!s.note.empty()) j["note"] = s.note;
  return j;
}

json parallelJson(const ParallelBounds& b) {
  json j = {{"wide", intervalJson(b.wide)},
            {"narrow", intervalJson(b.narrow)},
            {"lower_uses_product", b.lower_uses_product},
            {"narrow_upper_is_exact", b.narrow_upper_is_exact}};
  if (b.narrow_upper_is_exact) j["exact"] = b.exact;
  if (!b.note.empty()) j["note"] = b.note;
  return j;
}

json scenarioJson(const Scenario& s) {
  return {{"name", s.name}, {"source", s.source}, {"delta", s.delta}, {"arm_count", s.arms.size()}};
}

json intervalJson(const Interval& i) {
  return json::array({i.lower, i.upper});
}

json poseJson(const Transform& t) {
  const Pose6 p = poseFromTransform(t);
  return json(std::vector<double>(p.begin(), p.end()));
}

json degreesJson(const Eigen::VectorXd& radians) {
  std::vector<double> v(static_cast<std::size_t>(radians.size()));
  for (Eigen::Index i = 0; i < radians.size(); ++i) v[static_cast<std::size_t>(i)] = radToDeg(radians[i]);
  return v;
}

json calibrationJson(const std::vector<CalibrationOutcome>& calibrations) {
  json list = json::array();
  for (const CalibrationOutcome& c : calibrations) {
    json entry = {{"frames", {c.first, c.second}},
                  {"method", toString(c.method)},
                  {"pose", poseJson(c.transform)},
                  {"residual_rms_mm", c.residual_rms_mm}};
    if (c.two_point) {
      const TwoPointCalibration& t = *c.two_point;
      entry["table6"] = {{"AO1", t.AO1},
                         {"BO1", t.BO1},
                         {"angle1_deg", t.angle1},
                         {"angle2_deg", t.angle2},
                         {"angle_BO1A_deg", t.angle_BO1A},
                         {"AB", t.AB},
                         {"angle3_deg", t.angle3},
                         {"AO2", t.AO2},
                         {"BO2", t.BO2},
                         {"angle4_deg", t.angle4},
                         {"angle_O1BO2_deg", t.angle_O1BO2},
                         {"O1O2", t.O1O2},
                         {"angle5_deg", t.angle5},
                         {"angle_BCO2_deg", t.angle_BCO2},
                         {"angle_BCO1_deg", t.angle_BCO1},
                         {"theta_deg", t.theta},
                         {"angle_BO1O2_deg", t.angle_BO1O2},
                         {"angle_CO1O2_deg", t.angle_CO1O2},
                         {"dx", t.dx},
                         {"dy", t.dy},
                         {"dz", t.dz},
                         {"length_mismatch_mm", t.length_mismatch_mm},
                         {"dz_mismatch_mm", t.dz_mismatch_mm}};
    }
    list.push_back(entry);
  }
  return list;
}

void addGeometryJson(json& report, const Scenario& scenario, const SystemGeometry& g) {
  json arms = json::array();
  for (std::size_t i = 0; i < g.arms.size(); ++i) {
    arms.push_back({{"name", g.arms[i].name},
                    {"robot", scenario.arms[i].robot},
                    {"q", degreesJson(scenario.arms[i].q)},
                    {"tool_pose", poseJson(g.arms[i].tool_pose)}});
  }
  report["arms"] = arms;
  report["calibration"] = calibrationJson(g.calibrations);
  if (g.leader) {
    json bases = json::object();
    for (const ArmSpec& arm : scenario.arms) {
      if (g.tree.connected(g.leader->arm, arm.name))
        bases[arm.name] = poseJson(g.tree.transform(g.leader->arm, arm.name));
    }
    report["base_frames"] = {{"relative_to", g.leader->arm}, {"poses", bases}};
    report["leader"] = {{"arm", g.leader->arm},
                        {"q_actual", degreesJson(g.leader->q_actual)},
                        {"pose", poseJson(g.leader->tool_pose)}};
    json followers = json::array();
    for (const FollowerSolution& f : g.followers) {
      const ArmSpec& arm = scenario.arms[static_cast<std::size_t>(scenario.armIndex(f.name))];
      json solutions = json::array();
      for (const IkSolution& s : f.ik.solutions) solutions.push_back(degreesJson(s.q));
      followers.push_back({{"name", f.name},
                           {"target_pose", poseJson(f.target_pose)},
                           {"q", degreesJson(f.ik.best().q)},
                           {"q_desired", degreesJson(arm.q)},
                           {"distance_from_desired_deg", radToDeg(jointDistance(f.ik.best().q, arm.q))},
                           {"ik_method", toString(f.ik.method)},
                           {"ik_residual_mm", f.ik.best().residual.position_mm},
                           {"ik_solutions", solutions}});
    }
    report["followers"] = followers;
  }
}

void addReliabilityJson(json& report, const SystemReliability& r) {
  mergeComponents(report["arms"], r.series_system);
  report["correlation"] = {{"source", toString(r.rho_source)}};
  report["pairs"] = pairsJson(r.series_system);
  report["series"] = seriesJson(r.series);
  addMethodsJson(report["series"], r.series_methods);
  addModelBoundsJson(report["series"], r.series_system.model.methods, r.series_system.model);
  if (r.parallel_system) {
    mergeComponents(report["followers"], *r.parallel_system);
    report["follower_pairs"] = pairsJson(*r.parallel_system);
    report["parallel"] = parallelJson(*r.parallel);
    addMethodsJson(report["parallel"], r.parallel_methods);
    addModelBoundsJson(report["parallel"], r.parallel_system->model.methods, r.parallel_system->model);
  }
  if (r.general_system) {
    report["system"] = generalSystemJson(*r.general_system);
    addModelBoundsJson(report["system"], r.general_system->model_methods, r.generalSystemModel());
  }
  if (r.metrics) {
    const ReliabilityMetrics& m = *r.metrics;
    report["metrics"] = {
        {"eta", {{"series", m.eta_series.full}, {"parallel", m.eta_parallel.full}}},
        {"lambda", {{"wide", m.lambda_wide.full}, {"narrow", m.lambda_narrow.full}}},
        {"eta_rounded", {{"series", m.eta_series.rounded}, {"parallel", m.eta_parallel.rounded}}},
        {"lambda_rounded", {{"wide", m.lambda_wide.rounded}, {"narrow", m.lambda_narrow.rounded}}}};
  }
}

json sensitivityJson(const std::vector<InputSensitivity>& sensitivities, int dof) {
  json list = json::array();
  for (const InputSensitivity& k : sensitivities) {
    const SensitivityInUnits u = inScenarioUnits(k, dof);
    list.push_back({{"input", k.name},
                    {"sigma", u.sigma},
                    {"sigma_unit", u.unit},
                    {"dpf_dsigma", u.dpf_dsigma},
                    {"elasticity", k.elasticity}});
  }
  return list;
}

void addMethodsJson(json& system, const std::vector<NamedInterval>& methods) {
  json eta = json::object();
  for (const NamedInterval& n : methods) {
    system[n.name()] = intervalJson(n.interval);
    eta[n.name()] = n.eta;
  }
  system["eta"] = eta;
}

std::string dumpReport(const json& document, int indent) {
  return document.dump(indent, ' ', false, json::error_handler_t::replace);
}

json formJson(const FormResult& form) {
  json points = json::array();
  for (const DesignPoint& p : form.design_points) {
    std::vector<double> alpha(p.alpha.data(), p.alpha.data() + p.alpha.size());
    points.push_back({{"beta", p.beta},
                      {"alpha", alpha},
                      {"local_minimum", p.local_minimum},
                      {"pf_form", p.pf_form},
                      {"sorm_breitung", p.sorm.breitung},
                      {"sorm_tvedt", p.sorm.tvedt}});
  }
  json j = {{"design_points", points},
            {"pf_single", form.pf_single},
            {"pf_multi", form.pf_multi},
            {"multi_is_upper_bound", form.multi_is_upper_bound},
            {"sorm_breitung", form.sorm_multi_breitung},
            {"sorm_hohenbichler", form.sorm_multi_hohenbichler},
            {"sorm_tvedt", form.sorm_multi_tvedt},
            {"sorm_outside_unit_interval", form.sormOutsideUnitInterval()},
            {"searches", form.searches}};
  if (!form.note.empty()) j["note"] = form.note;
  return j;
}

void addFormJson(json& report, const VerificationSystem& system,
                 const std::vector<ComponentFormAnalysis>& forms) {
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const json j = formJson(forms[c].form.form);
    const int component = static_cast<int>(c);
    const std::vector<double> importance = forms[c].form.form.importanceFactors();
    for (json& entry : report[system.isFollower(component) ? "followers" : "arms"]) {
      if (entry.value("name", "") != system.armNameOf(component)) continue;
      entry["form"] = j;
      // FORM's standard space holds the same inputs (sigma > 0) in the same stacked order.
      json& sensitivity = entry["sensitivity"];
      if (!sensitivity.is_array() || sensitivity.size() != importance.size()) continue;
      for (std::size_t k = 0; k < importance.size(); ++k) sensitivity[k]["form_importance"] = importance[k];
    }
  }
}

}  // namespace mmrel::mc::json_detail
