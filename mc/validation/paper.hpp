#pragma once
// The paper's printed numbers beside mmrel's, following docs/reproduction.md: which reproduce (within
// 1e-4 relative, or the stated tolerance) and which are misprints, with the reason.
#include <string>
#include <vector>

#include "mmrel/core/bounds/bound_methods.hpp"

namespace mmrel {

struct PaperValue {
  std::string section;   ///< where the paper prints it, e.g. "4.1", "Table 6"
  std::string quantity;  ///< e.g. "P_f12"
  double printed = 0.0;
  double computed = 0.0;
  double relative_difference = 0.0;  ///< |computed - printed| / |printed|
  bool reproducible = true;          ///< false: a known misprint, shown with `reason`
  bool matches = false;              ///< reproducible values only: within `tolerance`
  std::string tolerance;             ///< how it is compared, e.g. "1e-4 rel"
  std::string reason;                ///< misprints: why the printed value cannot be reproduced
};

/// Every number of docs/reproduction.md, computed by mmrel's library functions.
std::vector<PaperValue> paperValues();

/// Every bounding method on the paper's example (not in the paper): the series system from the printed
/// beta = [3.0564, 3.1241, 3.0124], the parallel system from beta' = [3.1534, 3.0426], rho = 0.8.
struct PaperBounds {
  AllBounds series_system, parallel_system;
};
PaperBounds paperBoundsByEveryMethod();

/// True if every reproducible value matches.
bool allReproducibleMatch(const std::vector<PaperValue>& values);

}  // namespace mmrel

namespace mmrel::mc {

/// `mmrel paper --json`: every reproducible value beside mmrel's, and the paper's example by every
/// bounding method.
std::string paperReportJson(const std::vector<PaperValue>& values, const PaperBounds& bounds, int indent = 2);

}  // namespace mmrel::mc
