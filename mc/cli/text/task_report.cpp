#include "task_report.hpp"

#include <array>
#include <cstdio>
#include <string>

#include "output.hpp"

namespace mmrel::cli {

namespace {

void firstPassageRows(std::ostream& out, const mc::FigureVerification& f) {
  const std::string& name = f.figure.name;
  const mc::Estimate& e = f.estimate;
  for (const mc::AnalyticCheck& c : f.checks) {
    char line[400];
    std::snprintf(line, sizeof line, "  %-44s %-26s %-11s %-24s %s\n", (name + ", " + c.label()).c_str(),
                  intervalText(c.value, 3).c_str(), f.sampled ? scientific(e.p, 4).c_str() : "-",
                  f.sampled ? intervalText(e.interval, 3).c_str() : "-",
                  f.sampled ? mc::toString(c.verdict) : "-");
    out << line;
  }
  if (f.crude_first_passage && f.sampled) {
    out << "  " << name << ": importance sampling, " << e.samples << " samples, CoV " << fixed(100 * e.cov, 1)
        << " %; the crude run saw " << f.crude_first_passage->failures << " failures in "
        << f.crude_first_passage->samples << "\n";
  }
  if (!f.outcrossing || !f.outcrossing->applies) return;
  // Rice's estimate: not a bound, so its ratio to the sampled value stands where a verdict would.
  const double rice = f.outcrossing->pf;
  char ratio[32] = "-", line[400];
  if (f.sampled && e.p > 0.0) std::snprintf(ratio, sizeof ratio, "x%.3f", rice / e.p);
  std::snprintf(line, sizeof line, "  %-44s ~ %-24s %-11s %-24s %s\n",
                (name + ", outcrossing (Rice)").c_str(), scientific(rice, 4).c_str(),
                f.sampled ? scientific(e.p, 4).c_str() : "-",
                f.sampled ? intervalText(e.interval, 3).c_str() : "-", ratio);
  out << line;
}

// Per method, in how many steps the system's interval holds its sampled P(t).
void stepVerdictRows(std::ostream& out, const mc::FigureVerification* f) {
  if (f == nullptr || !f->sampled || f->steps.empty() || f->steps.front().checks.empty()) return;
  for (std::size_t m = 0; m < f->steps.front().checks.size(); ++m) {
    std::array<int, 3> counts{};  // inside, undecided, outside
    for (const mc::FigureVerification& step : f->steps) {
      const mc::Verdict v = step.checks[m].verdict;
      ++counts[v == mc::Verdict::kInside ? 0 : v == mc::Verdict::kUndecided ? 1 : 2];
    }
    const mc::AnalyticCheck& c = f->steps.front().checks[m];
    char line[300];
    std::snprintf(
        line, sizeof line, "    %-44s %5d %9d %7d\n",
        (f->figure.name + ", " + (c.basis == mc::CheckBasis::kPaper ? "paper " : "") + c.label()).c_str(),
        counts[0], counts[1], counts[2]);
    out << line;
  }
}

}  // namespace

void printTask(std::ostream& out, const mc::VerificationReport& report) {
  if (!report.task) return;
  const mc::TaskVerification& task = *report.task;
  const TaskReliability& a = task.analytic;
  out << "\nTask: " << a.t.size() << " steps over t = [" << fixed(a.t.front(), 3) << ", "
      << fixed(a.t.back(), 3) << "] s, clearances " << toString(a.time_model.clearance) << " in time\n";
  out << "  worst step of each arm and follower (largest linear-exact Pf):\n";
  for (const TaskComponentReliability& r : a.components) {
    const std::size_t k = r.worst_step;
    out << "    " << report.scenario.componentName(r.component) << ": step " << k
        << " (t = " << fixed(a.t[k], 3) << " s)  fosm " << scientific(r.fosm[k].pf, 4) << "  linear-exact "
        << scientific(r.linear_exact[k].pf, 4);
    const mc::FigureVerification* sampled = task.component(r.component);
    if (sampled != nullptr && sampled->sampled && k < sampled->steps.size())
      out << "  sampled " << scientific(sampled->steps[k].estimate.p, 4) << " "
          << intervalText(sampled->steps[k].estimate.interval, 3);
    out << "\n";
  }
  out << "  first passage (fails at any step):";
  if (task.samples > 0)
    out << " " << task.samples << " samples x " << a.t.size() * a.components.size() << " step evaluations, "
        << fixed(task.seconds, 2) << " s, " << scientific(task.step_evaluations_per_second, 3)
        << " step evaluations/s";
  out << "\n";
  char line[300];
  std::snprintf(line, sizeof line, "  %-44s %-26s %-11s %-24s %s\n", "quantity", "bounds", "sampled",
                (confidenceText(report.multiple_testing.per_check_confidence) + " CI").c_str(), "verdict");
  out << line;
  for (const mc::FigureVerification& f : task.figures) firstPassageRows(out, f);
  const mc::FigureVerification* series = task.find(SystemKind::kSeries);
  if (task.samples == 0 || series == nullptr || series->steps.empty() || series->steps.front().checks.empty())
    return;
  out << "  the system at each step against its sampled P(t), steps by verdict (of " << a.t.size() << "):\n";
  std::snprintf(line, sizeof line, "    %-44s %5s %9s %7s\n", "intervals", "inside", "undecided", "outside");
  out << line;
  stepVerdictRows(out, series);
  stepVerdictRows(out, task.find(SystemKind::kParallel));
  stepVerdictRows(out, task.find(SystemKind::kGeneral));
  if (!a.step_systems_note.empty()) out << "  (" << a.step_systems_note << ")\n";
}

}  // namespace mmrel::cli
