#pragma once
// The task part of `mmrel run` (arms following trajectories), as text: every arm's worst step, and the
// first-passage probabilities of each arm and of the series task against their bounds.
#include <ostream>

#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::cli {

void printTask(std::ostream& out, const mc::VerificationReport& report);

}  // namespace mmrel::cli
