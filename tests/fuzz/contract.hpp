#pragma once
// The contract every fuzz harness checks on an accepted input, beyond "no crash": each probability is
// finite and in [0, 1], each interval ordered. A violation aborts with what and where, which libFuzzer
// reports as a finding with its input.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"

namespace mmrel::fuzz {

[[noreturn]] inline void violation(const std::string& what, double value) {
  std::fprintf(stderr, "contract violated: %s = %.17g\n", what.c_str(), value);
  std::abort();
}

inline void requireProbability(const std::string& what, double p) {
  if (!(std::isfinite(p) && p >= 0.0 && p <= 1.0)) violation(what, p);
}

// An interval of probabilities: both ends probabilities, lower <= upper up to round-off.
inline void requireInterval(const std::string& what, const Interval& i) {
  requireProbability(what + ".lower", i.lower);
  requireProbability(what + ".upper", i.upper);
  if (i.lower > i.upper + 1e-9) violation(what + " lower - upper", i.lower - i.upper);
}

inline void requireMethods(const std::string& system, const std::vector<NamedInterval>& methods) {
  for (const NamedInterval& n : methods) requireInterval(system + "." + n.name(), n.interval);
}

inline void requireProbabilities(const ComponentProbabilities& p) {
  for (Eigen::Index i = 0; i < p.pf.size(); ++i) {
    requireProbability("pf[" + std::to_string(i) + "]", p.pf[i]);
    for (Eigen::Index j = 0; j < p.pf.size(); ++j)
      requireProbability("pf_pair(" + std::to_string(i) + ", " + std::to_string(j) + ")", p.pf_pair(i, j));
  }
}

inline void requireSeriesAndParallel(const SeriesBounds& s, const ParallelBounds& p) {
  requireInterval("series.wide", s.wide);
  requireInterval("series.narrow", s.narrow);
  requireInterval("series.narrow_best_order", s.narrow_best_order);
  requireInterval("series.narrow_decreasing_pf", s.narrow_decreasing_pf);
  requireInterval("parallel.wide", p.wide);
  requireInterval("parallel.narrow", p.narrow);
}

}  // namespace mmrel::fuzz
