#include "rare_event_report.hpp"

#include <cmath>
#include <cstdio>

#include "mmrel/mc/estimators.hpp"
#include "output.hpp"
#include "reliability_report.hpp"

namespace mmrel::cli {

using nlohmann::json;

namespace {

// The analytic values a figure is checked against: (label, interval); a point value has lower = upper.
std::vector<std::pair<std::string, Interval>> analyticValues(
    const mc::FigureEstimate& e, const SystemReliability& analytic, const mc::VerificationSystem& system,
    const std::vector<mc::ComponentFormAnalysis>& forms) {
  std::vector<std::pair<std::string, Interval>> values;
  auto point = [&](const std::string& label, double v) { values.emplace_back(label, Interval{v, v}); };
  const mc::Figure& f = e.figure;
  if (f.kind == "component") {
    const int c = f.components[0];
    const bool follower =
        std::find(system.parallel.begin(), system.parallel.end(), c) != system.parallel.end();
    const SystemAnalysis& host = follower ? *analytic.parallel_system : analytic.series_system;
    const std::vector<int>& members = follower ? system.parallel : system.series;
    const auto k = static_cast<std::size_t>(std::find(members.begin(), members.end(), c) - members.begin());
    point("fosm", host.components[k].reliability.fosm.pf);
    point("linear_exact", host.components[k].reliability.linear_exact.pf);
    const FormResult& form = forms[static_cast<std::size_t>(c)].form.form;
    point("form_single", form.pf_single);
    point("form_multi", form.pf_multi);
    point("sorm_breitung", form.sorm_multi_breitung);
    point("sorm_hohenbichler", form.sorm_multi_hohenbichler);
    point("sorm_tvedt", form.sorm_multi_tvedt);
  } else if (f.kind == "pair") {
    const bool follower = !analytic.parallel_system
                              ? false
                              : std::find(system.parallel.begin(), system.parallel.end(), f.components[0]) !=
                                    system.parallel.end();
    const SystemAnalysis& host = follower ? *analytic.parallel_system : analytic.series_system;
    const std::vector<int>& members = follower ? system.parallel : system.series;
    const int a =
        static_cast<int>(std::find(members.begin(), members.end(), f.components[0]) - members.begin());
    const int b =
        static_cast<int>(std::find(members.begin(), members.end(), f.components[1]) - members.begin());
    for (const PairFailure& p : host.pairs) {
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

json finiteOrNull(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

json estimateJson(const mc::FigureEstimate& e, double confidence) {
  json j = {{"estimator", e.estimator},
            {"pf", e.pf},
            {"p", e.pf},
            {"standard_error", e.standard_error},
            {"cov", finiteOrNull(e.cov)},
            {"ess", finiteOrNull(e.ess)},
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
    j["cov_au_beck"] = finiteOrNull(s.cov);
    j["cov_upper"] = finiteOrNull(s.cov_upper);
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
    const std::string& name = system.components[static_cast<std::size_t>(f.components[0])].name;
    json* entry = byName(report["arms"], name);
    if (entry == nullptr && !name.empty() && name.back() == '\'')
      entry = byName(report["followers"], name.substr(0, name.size() - 1));
    return entry;
  }
  if (f.kind == "pair") {
    const std::string a = system.components[static_cast<std::size_t>(f.components[0])].name;
    const std::string b = system.components[static_cast<std::size_t>(f.components[1])].name;
    const bool followers = a.back() == '\'';
    json& list = report[followers ? "follower_pairs" : "pairs"];
    const std::string plain_a = followers ? a.substr(0, a.size() - 1) : a;
    const std::string plain_b = followers ? b.substr(0, b.size() - 1) : b;
    for (json& entry : list) {
      if (entry["arms"][0] == plain_a && entry["arms"][1] == plain_b) return &entry;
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
                        {"sorm_breitung", finiteOrNull(p.sorm.breitung)},
                        {"sorm_tvedt", finiteOrNull(p.sorm.tvedt)}});
    }
    json j = {{"design_points", points},
              {"pf_single", finiteOrNull(form.pf_single)},
              {"pf_multi", finiteOrNull(form.pf_multi)},
              {"multi_is_upper_bound", form.multi_is_upper_bound},
              {"sorm_breitung", finiteOrNull(form.sorm_multi_breitung)},
              {"sorm_hohenbichler", finiteOrNull(form.sorm_multi_hohenbichler)},
              {"sorm_tvedt", finiteOrNull(form.sorm_multi_tvedt)},
              {"searches", form.searches}};
    const std::string& name = system.components[c].name;
    const bool follower = !name.empty() && name.back() == '\'';
    json& list = report[follower ? "followers" : "arms"];
    const std::string plain = follower ? name.substr(0, name.size() - 1) : name;
    for (json& entry : list) {
      if (entry.value("name", "") == plain) entry["form"] = j;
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
