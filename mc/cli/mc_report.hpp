#pragma once
// The Monte Carlo part of `mmrel run`: each analytic figure beside its sampled value and verdict.
#include <ostream>

#include <nlohmann/json.hpp>

#include "mmrel/core/system_reliability.hpp"
#include "mmrel/mc/sampler.hpp"

namespace mmrel::cli {

/// Adds arms[].mc, followers[].mc, pairs[].mc, series.mc / verdict, parallel.mc / verdict and run.
void addMonteCarloJson(nlohmann::json& report, const SystemReliability& analytic,
                       const mc::VerificationSystem& system, const mc::SamplerSummary& summary);
void printMonteCarlo(std::ostream& out, const SystemReliability& analytic,
                     const mc::VerificationSystem& system, const mc::SamplerSummary& summary);

}  // namespace mmrel::cli
