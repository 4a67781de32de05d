#include "cell_report.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "output.hpp"

namespace mmrel::cli {

namespace {

// One figure: the model's value (and FOSM for a follower), the sampled estimate and the verdict of its
// first check (the model's value).
void cellRow(std::ostream& out, const std::string& name, const std::string& fosm,
             const mc::FigureVerification& f) {
  const mc::AnalyticCheck& value = f.checks.front();
  char line[400];
  std::snprintf(
      line, sizeof line, "  %-14s %-13s %-13s %-11s %-24s %s\n", name.c_str(),
      (std::isfinite(value.value.lower) ? scientific(value.value.lower, 4) : std::string("n/a")).c_str(),
      fosm.c_str(), f.sampled ? scientific(f.estimate.p, 4).c_str() : "-",
      f.sampled ? intervalText(f.estimate.interval, 3).c_str() : "-",
      f.sampled ? mc::toString(value.verdict) : "-");
  out << line;
}

std::string valueText(double p) {
  return std::isfinite(p) ? scientific(p, 4) : std::string("n/a");
}

// A share in percent: one decimal, or two significant digits below 0.1 % (the probe's noise).
std::string percentText(double share) {
  const double percent = 100.0 * share;
  return (percent >= 0.1 ? fixed(percent, 1) : scientific(percent, 1)) + " %";
}

void printShares(std::ostream& out, const std::string& name, const CellVarianceShare& s) {
  out << "  " << name << "  leader " << percentText(s.leader) << ", itself " << percentText(s.follower);
  if (s.other_followers > 0.0) out << ", other followers " << percentText(s.other_followers);
  for (const auto& [frames, share] : s.touches)
    if (share > 0.0) out << ", touches " << frames << " " << percentText(share);
  if (s.noise > 0.0) out << ", probe noise " << percentText(s.noise);
  if (s.sensor > 0.0) out << ", sensor " << percentText(s.sensor);
  if (s.pose > 0.0) out << ", poses " << percentText(s.pose);
  out << "\n";
}

}  // namespace

void printCell(std::ostream& out, const mc::VerificationReport& report) {
  if (!report.cell) return;
  const mc::CellVerification& cell = *report.cell;
  const CellFirstOrderModel& m = cell.model;
  const mc::CellSampleSummary* sampled = cell.sampled ? &*cell.sampled : nullptr;
  out << "\nCell as built: calibrations recorded by the arms' touches, followers aiming at the leader's "
      << (report.scenario.cell->leader == LeaderPoseSource::kReported ? "reported" : "sensed") << " pose\n";
  char line[400];
  std::snprintf(line, sizeof line, "  %-14s %-13s %-13s %-11s %-24s %s\n", "figure", "model (lin.)",
                "model (fosm)", "sampled",
                sampled ? (confidenceText(report.multiple_testing.per_check_confidence) + " CI").c_str() : "",
                "verdict");
  out << line;
  std::vector<std::string> names;
  for (std::size_t i = 0; i < m.followers.size(); ++i) {
    names.push_back(report.scenario.componentName(m.components[i]));
    cellRow(out, names.back(), valueText(m.followers[i].fosm.pf), cell.follower(i));
  }
  std::size_t figure = m.followers.size();
  for (std::size_t a = 0; a < names.size(); ++a)
    for (std::size_t b = a + 1; b < names.size(); ++b)
      cellRow(out, "P(" + names[a] + " " + names[b] + ")", "", cell.figures[figure++]);
  cellRow(out, "parallel", "", cell.parallel());
  if (const SystemAnalysis* paper = report.analytic.find(SystemKind::kParallel))
    if (paper->parallel)
      out << "  the paper's parallel interval (idealized cell, Eq. 27): "
          << intervalText(paper->parallel->narrow) << "\n";
  const mc::AnalyticCheck* narrowest = nullptr;
  for (const mc::AnalyticCheck& c : cell.parallel().checks)
    if (c.method == mc::CheckMethod::kBound && (!narrowest || c.value.length() < narrowest->value.length()))
      narrowest = &c;
  if (narrowest) {
    out << "  the model's parallel interval (the cell's own marginals and pairs, " << narrowest->name()
        << "): " << intervalText(narrowest->value);
    if (cell.parallel().sampled) out << ", " << mc::toString(narrowest->verdict);
    out << "\n";
  }
  out << "  what drives each follower's mismatch (shares of tr Cov(m_i)):\n";
  for (std::size_t i = 0; i < m.followers.size(); ++i) printShares(out, names[i], m.shares[i]);
  if (sampled)
    out << "  " << sampled->samples << " cell samples in " << fixed(sampled->seconds, 2)
        << " s; the followers' IK took " << sampled->newton_steps << " Newton steps, " << sampled->closed_form
        << " solves left to the closed form\n";
}

}  // namespace mmrel::cli
