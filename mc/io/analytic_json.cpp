// The analytic parts of the JSON reports: geometry, calibration, reliability and bounds, FORM.
#include <string>
#include <vector>

#include "mmrel/mc/io/detail/json_support.hpp"
#include "mmrel/mc/io/report_json.hpp"

namespace mmrel::mc::json_detail {

namespace {

json indexJson(const ReliabilityIndex& e) {
  return {{"mu_rho", e.mu_rho}, {"sigma_rho", e.sigma_rho}, {"beta", e.beta}, {"pf", e.pf}};
}

json componentJson(const Scenario& s, const ComponentReliability& c) {
  const ArmReliability& r = c.reliability;
  return {{"name", s.armName(c.component.id)},
          {"q", degreesJson(c.component.q)},
          {"mean_error_mm", r.mean_error_mm},
          {"error_covariance_eigenvalues_mm2",
           {r.error.eigenvalues[0], r.error.eigenvalues[1], r.error.eigenvalues[2]}},
          {"fosm", indexJson(r.fosm)},
          {"linear_exact", indexJson(r.linear_exact)},
          {"sensitivity", sensitivityJson(c.sensitivities, static_cast<int>(c.component.q.size()))}};
}

json pairsJson(const Scenario& s, const SystemAnalysis& a) {
  json pairs = json::array();
  for (const PairFailure& p : a.pairs) {
    const int i = a.system.positionOf(p.first), j = a.system.positionOf(p.second);
    pairs.push_back({{"arms", {s.armName(p.first), s.armName(p.second)}},
                     {"rho", p.rho},
                     {"pf", p.pf},
                     {"model_pf", a.model.probabilities.pf_pair(i, j)},
                     {"model_pf_relative_error", a.model.pair_relative_error(i, j)},
                     {"model_rho", a.model.implied_rho(i, j)}});
  }
  return pairs;
}

// model_bounds.<method> of a figure, and the model's note.
void addModelBoundsJson(json& figure, const FirstOrderModel& model) {
  json bounds = json::object();
  for (const NamedInterval& n : model.methods) bounds[n.name()] = intervalJson(n.interval);
  figure["model_bounds"] = bounds;
  if (!model.note.empty()) figure["model_note"] = model.note;
  if (model.triples) figure["model_triple_relative_error"] = model.triple_relative_error;
  figure["model_bounds_error"] = model.absolute_error;
}

// Merges per-component reliability into the existing arms[] / followers[] entries by name.
void mergeComponents(json& list, const Scenario& s, const SystemAnalysis& a) {
  if (!list.is_array()) list = json::array();
  for (const ComponentReliability& c : a.components) {
    json entry = componentJson(s, c);
    bool merged = false;
    for (json& existing : list) {
      if (existing.value("name", "") == s.armName(c.component.id)) {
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

json generalSystemJson(const Scenario& s, const SystemAnalysis& g) {
  const System& system = g.system;
  std::vector<std::string> names;
  for (const ComponentId& id : system.components) names.push_back(s.componentName(id));
  json j = {{"name", system.name},
            {"kind", system.structure.kindName()},
            {"components", names},
            {"followers", system.allFollowers()},
            {"description", structureDescription(system, names)}};
  if (system.mixesRoles())
    j["mixed"] = true;  // only then, so that the reports of one-kind systems stay as they were
  if (system.structure.kind == SystemStructure::Kind::kKOutOfN) {
    j["k"] = system.structure.k;
  } else {
    json sets = json::array();
    for (const auto& set : system.structure.sets) {
      json members = json::array();
      for (int c : set) members.push_back(names[static_cast<std::size_t>(c)]);
      sets.push_back(members);
    }
    j[system.structure.kindName()] = sets;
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

json finiteOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json matrixJson(const Eigen::MatrixXd& matrix) {
  json rows = json::array();
  for (Eigen::Index a = 0; a < matrix.rows(); ++a) {
    json row = json::array();
    for (Eigen::Index b = 0; b < matrix.cols(); ++b) row.push_back(matrix(a, b));
    rows.push_back(row);
  }
  return rows;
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

void addReliabilityJson(json& report, const Scenario& s, const SystemReliability& r) {
  const SystemAnalysis& series = *r.find(SystemKind::kSeries);
  mergeComponents(report["arms"], s, series);
  report["correlation"] = {{"source", toString(r.rho_source)}};
  report["pairs"] = pairsJson(s, series);
  report["series"] = seriesJson(*series.series);
  addMethodsJson(report["series"], series.methods);
  addModelBoundsJson(report["series"], series.model);
  if (const SystemAnalysis* parallel = r.find(SystemKind::kParallel)) {
    mergeComponents(report["followers"], s, *parallel);
    report["follower_pairs"] = pairsJson(s, *parallel);
    report["parallel"] = parallelJson(*parallel->parallel);
    addMethodsJson(report["parallel"], parallel->methods);
    addModelBoundsJson(report["parallel"], parallel->model);
  }
  if (const SystemAnalysis* general = r.find(SystemKind::kGeneral)) {
    report["system"] = generalSystemJson(s, *general);
    addModelBoundsJson(report["system"], general->model);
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
    const ComponentId& id = system.components[c].id;
    const std::vector<double> importance = forms[c].form.form.importanceFactors();
    for (json& entry : report[id.follower() ? "followers" : "arms"]) {
      if (entry.value("name", "") != system.arms[static_cast<std::size_t>(id.arm)].name) continue;
      entry["form"] = j;
      // FORM's standard space holds the same inputs (sigma > 0) in the same stacked order.
      json& sensitivity = entry["sensitivity"];
      if (!sensitivity.is_array() || sensitivity.size() != importance.size()) continue;
      for (std::size_t k = 0; k < importance.size(); ++k) sensitivity[k]["form_importance"] = importance[k];
    }
  }
}

}  // namespace mmrel::mc::json_detail
