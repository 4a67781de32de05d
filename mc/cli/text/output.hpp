#pragma once
// Shared helpers of the command line: text formatting, and writing the JSON the library makes.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel::cli {

/// "[x, y, z, a, b, c]" with `decimals` decimals.
std::string poseText(const Transform& t, int decimals = 2);
std::string degreesText(const Eigen::VectorXd& radians, int decimals = 2);
std::string fixed(double v, int decimals);
std::string scientific(double v, int digits = 4);
/// A confidence as a percentage with the decimals it needs ("95 %", "99.8 %", "99.9999 %").
std::string confidenceText(double confidence);
/// "[lower, upper]" in scientific notation.
std::string intervalText(const Interval& interval, int digits = 4);

/// Writes JSON to `target`: "-" for stdout, else a file path. Throws InputError if it cannot.
void writeJson(const std::string& document, const std::string& target);

/// Flushes standard output. Throws Error if what was written did not all reach it: a full disk
/// (> /dev/full) shows only when the buffer is flushed, and must not end in exit 0 with the report lost.
void flushStandardOutput();

}  // namespace mmrel::cli
