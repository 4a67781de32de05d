#pragma once
// verify()'s last step (multiple_testing.cpp): every interval of the report at the per-check level that
// makes the report's confidence family-wise, and every check decided again at it.
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::mc::verify_detail {

/// Counts the sampled figures that carry a decidable check (the family), takes every sampled figure's
/// interval to perCheckConfidence and decides its checks again; fills report.multiple_testing.
void applyMultipleTesting(VerificationReport& report);
/// report.multiple_testing.checks and .verdicts: the report's checks as they stand.
void countDecidableChecks(VerificationReport& report);

}  // namespace mmrel::mc::verify_detail
