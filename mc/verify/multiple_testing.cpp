// Family-wise confidence over a report's checks (docs/monte-carlo.md, "What a verdict means").
//
// A check of a correct analytic value (the true probability, or an interval holding it) reads `outside`
// only if its estimate's interval misses the true probability. So the chance of any false `outside` in
// the report is at most the chance that some interval of the family misses its truth, whatever the
// number of checks on each: the family is the intervals, not the checks. Sidak's level c^(1/m) for each
// of m intervals makes that chance 1 - c for independent intervals, and at most about that (Sidak 1967:
// exactly at most, for two-sided intervals of jointly normal estimates of any correlation) for the
// report's correlated ones.
#include <algorithm>
#include <cmath>
#include <functional>

#include "mmrel/mc/verify/detail/multiple_testing.hpp"

namespace mmrel::mc {

double perCheckConfidence(MultipleTesting method, double confidence, std::size_t intervals) {
  if (method == MultipleTesting::kNone || intervals <= 1) return confidence;
  // 1 - (1 - alpha)^(1/m), accurate where alpha / m is far below the spacing of doubles near 1.
  const double alpha = -std::expm1(std::log1p(-(1.0 - confidence)) / static_cast<double>(intervals));
  return 1.0 - alpha;
}

namespace verify_detail {

namespace {

// Every figure of the report: its figures, the task's first passages and their steps, the cell's.
void forEachFigure(VerificationReport& report, const std::function<void(FigureVerification&)>& visit) {
  for (FigureVerification& f : report.figures) visit(f);
  if (report.task)
    for (FigureVerification& f : report.task->figures) {
      visit(f);
      for (FigureVerification& step : f.steps) visit(step);
    }
  if (report.cell)
    for (FigureVerification& f : report.cell->figures) visit(f);
}

std::size_t decidableChecks(const FigureVerification& f) {
  if (!f.sampled) return 0;
  return static_cast<std::size_t>(std::count_if(
      f.checks.begin(), f.checks.end(), [](const AnalyticCheck& c) { return std::isfinite(c.p_value); }));
}

}  // namespace

void applyMultipleTesting(VerificationReport& report) {
  MultipleTestingSummary& s = report.multiple_testing;
  s = {report.options.multiple_testing, report.options.confidence, report.options.confidence, 0, 0};
  forEachFigure(report, [&](FigureVerification& f) {
    if (decidableChecks(f) > 0) ++s.intervals;
  });
  s.per_check_confidence = perCheckConfidence(s.method, s.confidence, s.intervals);
  if (!(s.per_check_confidence < 1.0)) {
    // 1 - alpha / m rounds to 1 below alpha / m of about 1.1e-16: the nearest level an interval can have.
    s.per_check_confidence = std::nextafter(1.0, 0.0);
    report.notes.push_back(
        "the per-check confidence is capped at 1 - 1.1e-16, the largest below 1: the "
        "report's family-wise level is then below the confidence asked");
  }
  forEachFigure(report, [&](FigureVerification& f) {
    if (!f.sampled) return;
    setConfidence(f.estimate, s.per_check_confidence);
    // A first passage's crude estimate kept beside its importance-sampled one: no check, the same level.
    if (f.crude_first_passage) setConfidence(*f.crude_first_passage, s.per_check_confidence);
    f.decide();
  });
  countDecidableChecks(report);
}

void countDecidableChecks(VerificationReport& report) {
  MultipleTestingSummary& s = report.multiple_testing;
  s.checks = 0;
  s.verdicts = {};
  forEachFigure(report, [&](FigureVerification& f) {
    s.checks += decidableChecks(f);
    if (!f.sampled) return;
    for (const AnalyticCheck& c : f.checks)
      ++s.verdicts[static_cast<std::size_t>(c.basis)][static_cast<std::size_t>(c.verdict)];
  });
}

}  // namespace verify_detail
}  // namespace mmrel::mc
