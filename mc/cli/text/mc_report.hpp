#pragma once
// The Monte Carlo part of `mmrel run`, as text: each analytic value beside the sampled estimate and
// its verdict (the batched crude kernel), or every figure's rare-event estimate with its verdicts.
#include <ostream>

#include <vector>

#include "mmrel/mc/verify/settings.hpp"
#include "mmrel/mc/verify/verify.hpp"

namespace mmrel::cli {

void printMonteCarlo(std::ostream& out, const mc::VerificationReport& report);
void printRareEvent(std::ostream& out, const mc::VerificationReport& report);
/// The report's last line: how many checks of each basis read inside, outside and undecided, at the
/// report's (family-wise) confidence.
void printVerdictSummary(std::ostream& out, const mc::VerificationReport& report);
/// Every component's FORM / SORM values.
void printForm(std::ostream& out, const mc::VerificationReport& report);
/// `mmrel run --list-settings`: every setting's path, type, value and description.
void printSettings(std::ostream& out, const std::vector<mc::SettingInfo>& settings);

}  // namespace mmrel::cli
