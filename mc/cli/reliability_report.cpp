#include "reliability_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "output.hpp"

namespace mmrel::cli {

using nlohmann::json;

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
          {"linear_exact", estimateJson(r.linear_exact)}};
}

json pairsJson(const SystemAnalysis& a) {
  json pairs = json::array();
  for (const PairFailure& p : a.pairs) {
    pairs.push_back({{"arms",
                      {a.components[static_cast<std::size_t>(p.first)].name,
                       a.components[static_cast<std::size_t>(p.second)].name}},
                     {"rho", p.rho},
                     {"pf", p.pf}});
  }
  return pairs;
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

void printComponents(std::ostream& out, const SystemAnalysis& a) {
  out << "  arm    E[eps] mm   mu_rho    sigma_rho   fosm beta   fosm Pf       linear-exact Pf   (beta)\n";
  for (const ComponentReliability& c : a.components) {
    const ArmReliability& r = c.reliability;
    char line[256];
    std::snprintf(line, sizeof line, "  %-5s  %9.4f  %9.4f  %9.4f  %10.4f   %.4e    %.4e        (%.4f)\n",
                  c.name.c_str(), r.mean_error_mm, r.fosm.mu_rho, r.fosm.sigma_rho, r.fosm.beta, r.fosm.pf,
                  r.linear_exact.pf, r.linear_exact.beta);
    out << line;
  }
  for (const PairFailure& p : a.pairs) {
    out << "  P(E_" << a.components[static_cast<std::size_t>(p.first)].name << " E_"
        << a.components[static_cast<std::size_t>(p.second)].name << ") = " << scientific(p.pf) << "   (rho "
        << fixed(p.rho, 4) << ", Eq. 28)\n";
  }
}

void printSeries(std::ostream& out, const SeriesBounds& s) {
  out << "  wide   (Eq. 15)            " << intervalText(s.wide) << "\n";
  out << "  narrow (Eq. 17, 18)        " << intervalText(s.narrow) << "   given order\n";
  out << "  narrow, decreasing Pf      " << intervalText(s.narrow_decreasing_pf) << "\n";
  out << "  narrow, best ordering      " << intervalText(s.narrow_best_order)
      << (s.best_order_exhaustive ? "   (every ordering tried)" : "   (heuristic search)") << "\n";
  if (!s.note.empty()) out << "  note: " << s.note << "\n";
}

void printParallel(std::ostream& out, const ParallelBounds& b) {
  out << "  wide   (Eq. 26)            " << intervalText(b.wide) << "\n";
  out << "  narrow (Eq. 27)            " << intervalText(b.narrow) << "\n";
  if (b.narrow_upper_is_exact) {
    out << "  two components: P(E) = P_12 = " << scientific(b.exact) << " exactly (the narrow upper bound)\n";
  }
  if (!b.note.empty()) out << "  note: " << b.note << "\n";
}

// "R1 or (R2 and R3)"-style description of a general system.
std::string structureText(const GeneralSystemAnalysis& g) {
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

}  // namespace

json generalSystemJson(const GeneralSystemAnalysis& g) {
  json j = {{"name", g.name},
            {"kind", g.structure.kindName()},
            {"components", g.component_names},
            {"followers", g.followers},
            {"description", structureText(g)}};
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

void printGeneralSystem(std::ostream& out, const GeneralSystemAnalysis& g) {
  out << "\nSystem \"" << g.name << "\" (" << g.structure.kindName() << "): " << structureText(g) << "\n";
  for (const NamedInterval& n : g.methods) {
    char label[64];
    std::snprintf(label, sizeof label, "  %-12s", n.method.c_str());
    out << label << intervalText(n.interval) << "   eta " << fixed(n.eta, 2) << " %"
        << (n.method == "first_order" ? "   (marginals only: the reference of eta)"
            : n.method == "lp"        ? "   (with the pairs)"
                                      : "   (with the triples)")
        << "\n";
  }
}

json intervalJson(const Interval& i) {
  return json::array({i.lower, i.upper});
}

json seriesJson(const SeriesBounds& s) {
  json j = {{"wide", intervalJson(s.wide)},
            {"narrow", intervalJson(s.narrow)},
            {"narrow_best_order", intervalJson(s.narrow_best_order)},
            {"best_order", s.best_order},
            {"best_order_exhaustive", s.best_order_exhaustive},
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

void addReliabilityJson(json& report, const SystemReliability& r) {
  mergeComponents(report["arms"], r.series_system);
  report["correlation"] = {{"source", r.rho_source}};
  report["pairs"] = pairsJson(r.series_system);
  report["series"] = seriesJson(r.series);
  addMethodsJson(report["series"], r.series_methods);
  if (r.parallel_system) {
    mergeComponents(report["followers"], *r.parallel_system);
    report["follower_pairs"] = pairsJson(*r.parallel_system);
    report["parallel"] = parallelJson(*r.parallel);
    addMethodsJson(report["parallel"], r.parallel_methods);
  }
  if (r.general_system) report["system"] = generalSystemJson(*r.general_system);
  if (r.metrics) {
    const ReliabilityMetrics& m = *r.metrics;
    report["metrics"] = {
        {"eta", {{"series", m.eta_series.full}, {"parallel", m.eta_parallel.full}}},
        {"lambda", {{"wide", m.lambda_wide.full}, {"narrow", m.lambda_narrow.full}}},
        {"eta_rounded", {{"series", m.eta_series.rounded}, {"parallel", m.eta_parallel.rounded}}},
        {"lambda_rounded", {{"wide", m.lambda_wide.rounded}, {"narrow", m.lambda_narrow.rounded}}}};
  }
}

void printReliability(std::ostream& out, const SystemReliability& r) {
  out << "\nSeries system: every arm at its desired configuration (correlation: " << r.rho_source << ")\n";
  printComponents(out, r.series_system);
  printSeries(out, r.series);
  if (r.parallel_system) {
    out << "\nParallel system: the followers at their IK configurations (the leader's Pf is 0)\n";
    printComponents(out, *r.parallel_system);
    printParallel(out, *r.parallel);
  }
  if (r.metrics) {
    const ReliabilityMetrics& m = *r.metrics;
    out << "\nMetrics (full precision; Table 5's form from 3-digit lengths in brackets)\n";
    out << "  eta    series " << fixed(m.eta_series.full, 4) << " % (" << fixed(m.eta_series.rounded, 2)
        << ")   parallel " << fixed(m.eta_parallel.full, 4) << " % (" << fixed(m.eta_parallel.rounded, 2)
        << ")\n";
    out << "  lambda wide   " << fixed(m.lambda_wide.full, 4) << " % (" << fixed(m.lambda_wide.rounded, 2)
        << ")   narrow   " << fixed(m.lambda_narrow.full, 4) << " % (" << fixed(m.lambda_narrow.rounded, 2)
        << ")\n";
  }
  if (r.general_system) printGeneralSystem(out, *r.general_system);
}

void addMethodsJson(json& system, const std::vector<NamedInterval>& methods) {
  json eta = json::object();
  for (const NamedInterval& n : methods) {
    system[n.method] = intervalJson(n.interval);
    eta[n.method] = n.eta;
  }
  system["eta"] = eta;
}

void addAllBoundsJson(json& report, const AllBounds& all) {
  for (const auto& [key, list, tightest] : {std::tuple{"series", &all.series, &all.tightestSeries()},
                                            std::tuple{"parallel", &all.parallel, &all.tightestParallel()}}) {
    addMethodsJson(report[key], *list);
    report[key]["tightest"] = tightest->method;
  }
}

void printAllBounds(std::ostream& out, const AllBounds& all) {
  out << "Every method (eta: Eq. 32, the interval length's reduction against the wide bounds)\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-22s %-26s %10s   %-26s %10s\n", "method", "series", "eta %",
                "parallel", "eta %");
  out << line;
  std::vector<std::string> methods;
  for (const NamedInterval& n : all.series) methods.push_back(n.method);
  for (const NamedInterval& n : all.parallel) {
    if (std::find(methods.begin(), methods.end(), n.method) == methods.end()) methods.push_back(n.method);
  }
  // The interval and eta of a method, or "-" where the system has no such method.
  auto cell = [](const std::vector<NamedInterval>& list, const std::string& method) {
    for (const NamedInterval& n : list) {
      if (n.method == method)
        return std::pair<std::string, std::string>(intervalText(n.interval), fixed(n.eta, 4));
    }
    return std::pair<std::string, std::string>(std::string(1, '-'), std::string(1, '-'));
  };
  for (const std::string& m : methods) {
    const auto [si, se] = cell(all.series, m);
    const auto [pi, pe] = cell(all.parallel, m);
    std::snprintf(line, sizeof line, "  %-22s %-26s %10s   %-26s %10s\n", m.c_str(), si.c_str(), se.c_str(),
                  pi.c_str(), pe.c_str());
    out << line;
  }
  out << "  tightest: series " << all.tightestSeries().method << ", parallel "
      << all.tightestParallel().method << "\n";
}

json boundsJson(const ComponentProbabilities& p, const SeriesBounds& s, const ParallelBounds& b,
                const AllBounds* all) {
  json pf = json::array(), pair = json::array();
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    pf.push_back(p.pf[i]);
    json row = json::array();
    for (Eigen::Index j = 0; j < p.pf.size(); ++j) row.push_back(p.pf_pair(i, j));
    pair.push_back(row);
  }
  json report = {{"pf", pf},
                 {"pf_pair", pair},
                 {"series", seriesJson(s)},
                 {"parallel", parallelJson(b)},
                 {"metrics",
                  {{"eta",
                    {{"series", lengthReductionPercent(s.wide, s.narrow)},
                     {"parallel", lengthReductionPercent(b.wide, b.narrow)}}}}}};
  if (all != nullptr) addAllBoundsJson(report, *all);
  return report;
}

void printBounds(std::ostream& out, const ComponentProbabilities& p, const SeriesBounds& s,
                 const ParallelBounds& b, const AllBounds* all) {
  out << "Components: Pf_i = Phi(-beta_i)\n";
  for (Eigen::Index i = 0; i < p.pf.size(); ++i)
    out << "  P_" << i + 1 << " = " << scientific(p.pf[i]) << "\n";
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    for (Eigen::Index j = i + 1; j < p.pf.size(); ++j) {
      out << "  P_" << i + 1 << j + 1 << " = " << scientific(p.pf_pair(i, j)) << "\n";
    }
  }
  out << "Series system\n";
  printSeries(out, s);
  out << "Parallel system\n";
  printParallel(out, b);
  out << "eta: series " << fixed(lengthReductionPercent(s.wide, s.narrow), 4) << " %, parallel "
      << fixed(lengthReductionPercent(b.wide, b.narrow), 4) << " %\n";
  if (all != nullptr) printAllBounds(out, *all);
}

json paperJson(const std::vector<PaperValue>& values) {
  json list = json::array();
  for (const PaperValue& v : values) {
    json e = {{"section", v.section},
              {"quantity", v.quantity},
              {"printed", v.printed},
              {"computed", v.computed},
              {"relative_difference", v.relative_difference},
              {"reproducible", v.reproducible}};
    if (v.reproducible) {
      e["matches"] = v.matches;
      e["tolerance"] = v.tolerance;
    } else {
      e["reason"] = v.reason;
    }
    list.push_back(e);
  }
  return {{"values", list}, {"all_reproducible_match", allReproducibleMatch(values)}};
}

void printPaper(std::ostream& out, const std::vector<PaperValue>& values) {
  out << "Reproducible values (REPRODUCTION.md)\n";
  char line[320];
  std::snprintf(line, sizeof line, "  %-14s %-38s %14s %14s %10s  %-12s %s\n", "section", "quantity",
                "printed", "mmrel", "rel diff", "tolerance", "ok");
  out << line;
  int failures = 0;
  for (const PaperValue& v : values) {
    if (!v.reproducible) continue;
    std::snprintf(line, sizeof line, "  %-14s %-38s %14.6g %14.6g %10.2e  %-12s %s\n", v.section.c_str(),
                  v.quantity.c_str(), v.printed, v.computed, v.relative_difference, v.tolerance.c_str(),
                  v.matches ? "yes" : "NO");
    out << line;
    if (!v.matches) ++failures;
  }
  out << "\nMisprints: the paper's value cannot be reproduced (mmrel's value and the reason)\n";
  for (const PaperValue& v : values) {
    if (v.reproducible) continue;
    std::snprintf(line, sizeof line, "  %-14s %-38s printed %-12.6g mmrel %-12.6g\n", v.section.c_str(),
                  v.quantity.c_str(), v.printed, v.computed);
    out << line << "      " << v.reason << "\n";
  }
  out << "\n";
  if (failures == 0) {
    out << "All reproducible values match.\n";
  } else {
    out << failures << " reproducible value(s) do NOT match.\n";
  }
}

}  // namespace mmrel::cli
