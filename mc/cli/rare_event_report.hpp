#pragma once
// The rare-event part of `mmrel run` (--estimator is|subset, or auto below crude's reach): every figure
// estimated by importance sampling or subset simulation beside the analytic values, with the
// estimator, its CoV and ESS, and verdicts; and every arm's FORM / SORM values.
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/system_reliability.hpp"
#include "mmrel/mc/rare_event.hpp"

namespace mmrel::cli {

/// Adds arms[].form and followers[].form (single- and multi-point FORM, SORM).
void addFormJson(nlohmann::json& report, const mc::VerificationSystem& system,
                 const std::vector<mc::ComponentFormAnalysis>& forms);
void printForm(std::ostream& out, const mc::VerificationSystem& system,
               const std::vector<mc::ComponentFormAnalysis>& forms);

/// Adds .mc and .verdict of every figure (arms[], followers[], pairs[], follower_pairs[], series,
/// parallel, system) and run.
void addRareEventJson(nlohmann::json& report, const SystemReliability& analytic,
                      const mc::VerificationSystem& system,
                      const std::vector<mc::ComponentFormAnalysis>& forms,
                      const std::vector<mc::FigureEstimate>& estimates, const mc::RareEventOptions& options,
                      double seconds);
void printRareEvent(std::ostream& out, const SystemReliability& analytic,
                    const mc::VerificationSystem& system, const std::vector<mc::ComponentFormAnalysis>& forms,
                    const std::vector<mc::FigureEstimate>& estimates, const mc::RareEventOptions& options,
                    double seconds);

}  // namespace mmrel::cli
