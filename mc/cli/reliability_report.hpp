#pragma once
// The analytic reliability section of `mmrel run`, and the `mmrel bounds` / `mmrel paper` reports.
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/paper.hpp"
#include "mmrel/core/system_bounds.hpp"
#include "mmrel/core/system_reliability.hpp"

namespace mmrel::cli {

nlohmann::json intervalJson(const Interval& interval);
nlohmann::json seriesJson(const SeriesBounds& series);
nlohmann::json parallelJson(const ParallelBounds& parallel);

/// Adds fosm / linear_exact to arms[] and followers[], and pairs, series, parallel, metrics.
void addReliabilityJson(nlohmann::json& report, const SystemReliability& reliability);
void printReliability(std::ostream& out, const SystemReliability& reliability);

/// `mmrel bounds`: pf, pf_pair, series.*, parallel.*.
nlohmann::json boundsJson(const ComponentProbabilities& p, const SeriesBounds& s, const ParallelBounds& b);
void printBounds(std::ostream& out, const ComponentProbabilities& p, const SeriesBounds& s,
                 const ParallelBounds& b);

nlohmann::json paperJson(const std::vector<PaperValue>& values);
void printPaper(std::ostream& out, const std::vector<PaperValue>& values);

}  // namespace mmrel::cli
