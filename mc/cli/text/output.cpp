#include "output.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/input_file.hpp"

namespace mmrel::cli {

std::string fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, v);
  return buffer;
}

std::string scientific(double v, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*e", digits, v);
  return buffer;
}

std::string confidenceText(double confidence) {
  // One significant digit of 1 - c past the leading nines: 0.95 -> 95, 0.99766 -> 99.8.
  const double miss = 1.0 - confidence;
  const int decimals = miss > 0.0 ? std::max(0, static_cast<int>(std::floor(-std::log10(miss))) - 1) : 0;
  return fixed(100.0 * confidence, std::min(decimals, 15)) + " %";
}

std::string intervalText(const Interval& interval, int digits) {
  // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string s = "[";
  s += scientific(interval.lower, digits);
  s += ", ";
  s += scientific(interval.upper, digits);
  s += "]";
  return s;
}

namespace {
std::string listText(const double* values, std::size_t n, int decimals) {
  std::string s = "[";
  for (std::size_t i = 0; i < n; ++i) s += (i ? ", " : "") + fixed(values[i], decimals);
  return s + "]";
}
}  // namespace

std::string poseText(const Transform& t, int decimals) {
  const Pose6 p = poseFromTransform(t);
  return listText(p.data(), p.size(), decimals);
}

std::string degreesText(const Eigen::VectorXd& radians, int decimals) {
  std::vector<double> v(static_cast<std::size_t>(radians.size()));
  for (Eigen::Index i = 0; i < radians.size(); ++i) v[static_cast<std::size_t>(i)] = radToDeg(radians[i]);
  return listText(v.data(), v.size(), decimals);
}

void writeJson(const std::string& document, const std::string& target) {
  const std::string text = document + "\n";
  if (target == "-") {
    std::cout << text << std::flush;
    return;
  }
  checkOutputPath("--json", target);
  std::ofstream out(target, std::ios::binary);
  if (!out) throw InputError("--json: cannot open \"" + target + "\" for writing");
  out << text;
  if (!out) throw InputError("--json: failed to write \"" + target + "\"");
}

void flushStandardOutput() {
  errno = 0;
  std::cout.flush();
  if (std::cout && std::fflush(stdout) == 0 && !std::ferror(stdout)) return;
  const int error = errno;
  throw Error("writing the report to standard output failed" +
              (error != 0 ? std::string(" (") + std::strerror(error) + ")" : std::string()));
}

}  // namespace mmrel::cli
