#pragma once
// The cell as built in `mmrel run`'s text report: each follower's physical failure probability by the
// cell's first-order model and by sampling, the pairs, the parallel figure beside the paper's
// (idealized) interval, and what drives each follower's mismatch.
#include <ostream>

#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::cli {

void printCell(std::ostream& out, const mc::VerificationReport& report);

}  // namespace mmrel::cli
