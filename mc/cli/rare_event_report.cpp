#include "rare_event_report.hpp"

#include <cmath>
#include <cstdio>

#include "mmrel/mc/estimators.hpp"
#include "output.hpp"
#include "reliability_report.hpp"

namespace mmrel::cli {

using nlohmann::json;

namespace {

// Whether component c is a follower at its IK configuration (one of the parallel system's).
bool isFollower(const mc::VerificationSystem& system, int c) {
  return std::find(system.parallel.begin(), system.parallel.end(), c) != system.parallel.end();
}

// The name of component c's arm: how arms[], followers[] and pairs[] entries are keyed.
const std::string& armName(const mc::VerificationSystem& system, int c) {
  return system.arms[static_cast<std::size_t>(system.components[static_cast<std::size_t>(c)].arm)].name;
}

// The analytic system that holds component c, and c's position in it.
std::pair<const SystemAnalysis*, int> hostOf(const SystemReliability& analytic,
                                             const mc::VerificationSystem& system, int c) {
  const bool follower = isFollower(system, c) && analytic.parallel_system;
  const std::vector<int>& members = follower ? system.parallel : system.series;
  const int position = static_cast<int>(std::find(members.begin(), members.end(), c) - members.begin());
  return {follower ? &*analytic.parallel_system : &analytic.series_system, position};
}

// The analytic values a figure is checked against: (label, interval); a point value has lower = upper.
std::vector<std::pair<std::string, Interval>> analyticValues(
    const mc::FigureEstimate& e, const SystemReliability& analytic, const mc::VerificationSystem& system,
    const std::vector<mc::ComponentFormAnalysis>& forms) {
  std::vector<std::pair<std::string, Interval>> values;
  auto point = [&](const std::string& label, double v) { values.emplace_back(label, Interval{v, v}); };
  const mc::Figure& f = e.figure;
  if (f.kind == "component") {
    const int c = f.components[0];
    const auto [host, k] = hostOf(analytic, system, c);
    point("fosm", host->components[static_cast<std::size_t>(k)].reliability.fosm.pf);
    point("linear_exact", host->components[static_cast<std::size_t>(k)].reliability.linear_exact.pf);
    const FormResult& form = forms[static_cast<std::size_t>(c)].form.form;
    point("form_single", form.pf_single);
    point("form_multi", form.pf_multi);
    point("sorm_breitung", form.sorm_multi_breitung);
    point("sorm_hohenbichler", form.sorm_multi_hohenbichler);
    point("sorm_tvedt", form.sorm_multi_tvedt);
  } else if (f.kind == "pair") {
    const auto [host, a] = hostOf(analytic, system, f.components[0]);
    const int b = hostOf(analytic, system, f.components[1]).second;
    for (const PairFailure& p : host->pairs) {
      if (p.first == a && p.second == b) point("eq28", p.pf);
    }
  } else {
    const std::vector<NamedInterval>* methods = f.kind == "series"     ? &analytic.series_methods
                                                : f.kind == "parallel" ? &analytic.parallel_methods
                                                                       : &analytic.general_system->methods;
    for (const NamedInterval& n : *methods) values.emplace_back(n.method, n.interval);
  }
  point("first_order", e.first_order_pf);
  return values;
}

// The estimate's interval against an analytic one; for a point, inside when the interval contains it.
mc::Verdict verdictOf(const mc::FigureEstimate& e, const Interval& analytic) {
  const Interval ci{e.ci_lower, e.ci_upper};
  if (!e.interval_reliable) return mc::Verdict::kUndecided;
  if (!std::isfinite(analytic.lower) || !std::isfinite(analytic.upper)) return mc::Verdict::kUndecided;
  if (analytic.lower == analytic.upper)
    return ci.contains(analytic.lower) ? mc::Verdict::kInside : mc::Verdict::kOutside;
  return mc::verdictOf(ci, analytic);
}

json estimateJson(const mc::FigureEstimate& e, double confidence) {
  json j = {{"estimator", e.estimator},
            {"pf", e.pf},
            {"p", e.pf},
            {"standard_error", e.standard_error},
            {"cov", e.cov},
            {"ess", e.ess},
            {"ci", json::array({e.ci_lower, e.ci_upper})},
            {"confidence", confidence},
            {"evaluations", e.evaluations},
            {"seconds", e.seconds},
            {"stop_reason", e.stop_reason},
            {"first_order_pf", e.first_order_pf},
            {"interval_reliable", e.interval_reliable}};
  if (e.importance) {
    const mc::ImportanceSummary& s = *e.importance;
    j["samples"] = s.samples;
    j["failures"] = s.failures;
    j["pf_plain"] = s.pf_plain;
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
  if (e.subset) {
    const mc::SubsetSummary& s = *e.subset;
    j["samples_per_level"] = s.options.samples_per_level;
    j["levels"] = s.levels.size();
    j["cov_au_beck"] = s.cov;
    j["cov_upper"] = s.cov_upper;
  }
  return j;
}

json* entryFor(json& report, const mc::FigureEstimate& e, const mc::VerificationSystem& system) {
  const mc::Figure& f = e.figure;
  auto byName = [](json& list, const std::string& name) -> json* {
    if (!list.is_array()) return nullptr;
    for (json& entry : list) {
      if (entry.value("name", "") == name) return &entry;
    }
    return nullptr;
  };
  if (f.kind == "component") {
    const int c = f.components[0];
    return byName(report[isFollower(system, c) ? "followers" : "arms"], armName(system, c));
  }
  if (f.kind == "pair") {
    json& list = report[isFollower(system, f.components[0]) ? "follower_pairs" : "pairs"];
    for (json& entry : list) {
      if (entry["arms"][0] == armName(system, f.components[0]) &&
          entry["arms"][1] == armName(system, f.components[1]))
        return &entry;
    }
    return nullptr;
  }
  return &report[f.kind];
}

}  // namespace

void addFormJson(json& report, const mc::VerificationSystem& system,
                 const std::vector<mc::ComponentFormAnalysis>& forms) {
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const FormResult& form = forms[c].form.form;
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
              {"searches", form.searches}};
    const int component = static_cast<int>(c);
    for (json& entry : report[isFollower(system, component) ? "followers" : "arms"]) {
      if (entry.value("name", "") == armName(system, component)) entry["form"] = j;
    }
  }
}

void printForm(std::ostream& out, const mc::VerificationSystem& system,
               const std::vector<mc::ComponentFormAnalysis>& forms) {
  out << "\nFORM / SORM on the exact limit state (every design point; multi-point = union of their "
         "half-spaces)\n";
  out << "  arm    design points (beta)          FORM 1 point  FORM all     Breitung     "
         "Hohenbichler  Tvedt        linear-exact\n";
  for (std::size_t c = 0; c < system.components.size(); ++c) {
    const FormResult& form = forms[c].form.form;
    std::string betas;
    for (const DesignPoint& p : form.design_points) {
      if (!betas.empty()) betas.append(" ");
      betas.append(fixed(p.beta, 3)).append(p.local_minimum ? "" : "s");
    }
    char line[400];
    std::snprintf(line, sizeof line, "  %-5s  %-28s  %-12s  %-11s  %-11s  %-12s  %-11s  %s\n",
                  system.components[c].name.c_str(), betas.c_str(), scientific(form.pf_single).c_str(),
                  scientific(form.pf_multi).c_str(), scientific(form.sorm_multi_breitung).c_str(),
                  scientific(form.sorm_multi_hohenbichler).c_str(), scientific(form.sorm_multi_tvedt).c_str(),
                  scientific(forms[c].linear_exact_pf).c_str());
    out << line;
  }
  out << "  (s: a saddle point of the distance, kept for inspection, not in the multi-point union)\n";
}

void addRareEventJson(json& report, const SystemReliability& analytic, const mc::VerificationSystem& system,
                      const std::vector<mc::ComponentFormAnalysis>& forms,
                      const std::vector<mc::FigureEstimate>& estimates, const mc::RareEventOptions& options,
                      double seconds) {
  for (const mc::FigureEstimate& e : estimates) {
    json* entry = entryFor(report, e, system);
    if (entry == nullptr) continue;
    (*entry)["mc"] = estimateJson(e, options.confidence);
    json verdicts = json::object();
    for (const auto& [label, interval] : analyticValues(e, analytic, system, forms))
      verdicts[label] = mc::toString(verdictOf(e, interval));
    (*entry)["verdict"] = e.figure.kind == "pair" ? verdicts["eq28"] : verdicts;
  }
  report["run"] = {{"estimator", options.estimator},
                   {"target_cov", options.target_cov},
                   {"max_samples", options.max_samples},
                   {"seed", options.seed},
                   {"threads_given", options.threads},
                   {"confidence", options.confidence},
                   {"control_variate", options.control_variate},
                   {"seconds", seconds}};
  if (!estimates.empty() && estimates.front().importance)
    report["run"]["threads_used"] = estimates.front().importance->threads_used;
  if (!estimates.empty() && estimates.front().subset)
    report["run"]["threads_used"] = estimates.front().subset->threads_used;
}

void printRareEvent(std::ostream& out, const SystemReliability& analytic,
                    const mc::VerificationSystem& system, const std::vector<mc::ComponentFormAnalysis>& forms,
                    const std::vector<mc::FigureEstimate>& estimates, const mc::RareEventOptions& options,
                    double seconds) {
  const std::string name = options.estimator == "is" ? "importance sampling at the design points"
                           : options.estimator == "crude"
                               ? "crude Monte Carlo on the scalar path"
                               : "subset simulation (Au-Beck, conditional-normal moves)";
  out << "\nRare-event verification: " << name << ", target CoV " << options.target_cov << ", seed "
      << options.seed << ", " << fixed(seconds, 2) << " s\n";
  out << "  exact nonlinear forward kinematics; CI: " << fixed(options.confidence * 100, 0)
      << (options.estimator != "subset"
              ? "% normal interval of the estimate"
              : "% interval p (1 +- z cov), cov = Au-Beck's bound with correlated levels")
      << "\n";
  char line[400];
  std::snprintf(line, sizeof line, "  %-16s %-7s %-11s %-24s %-7s %-8s %-9s %-7s  %s\n", "quantity", "estim.",
                "estimate", "CI", "CoV", "ESS", "evals", "s", "verdicts (analytic value: verdict)");
  out << line;
  for (const mc::FigureEstimate& e : estimates) {
    std::string verdicts;
    for (const auto& [label, interval] : analyticValues(e, analytic, system, forms)) {
      verdicts += (verdicts.empty() ? "" : ", ") + label + " " + mc::toString(verdictOf(e, interval));
    }
    std::snprintf(line, sizeof line, "  %-16s %-7s %-11s %-24s %-7s %-8s %-9llu %-7s  %s\n",
                  e.figure.name.c_str(), e.estimator.c_str(), scientific(e.pf, 4).c_str(),
                  intervalText(Interval{e.ci_lower, e.ci_upper}, 3).c_str(),
                  std::isfinite(e.cov) ? fixed(e.cov * 100, 2).append("%").c_str() : "inf",
                  std::isfinite(e.ess) ? fixed(e.ess, 0).c_str() : "-",
                  static_cast<unsigned long long>(e.evaluations), fixed(e.seconds, 3).c_str(),
                  verdicts.c_str());
    out << line;
  }
}

}  // namespace mmrel::cli
