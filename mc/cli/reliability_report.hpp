#pragma once
// The analytic reliability section of `mmrel run`, and the `mmrel bounds` / `mmrel paper` reports.
#include <ostream>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmrel/core/bound_methods.hpp"
#include "mmrel/core/paper.hpp"
#include "mmrel/core/system_bounds.hpp"
#include "mmrel/core/system_reliability.hpp"

namespace mmrel::cli {

nlohmann::json intervalJson(const Interval& interval);
nlohmann::json seriesJson(const SeriesBounds& series);
nlohmann::json parallelJson(const ParallelBounds& parallel);
nlohmann::json generalSystemJson(const GeneralSystemAnalysis& system);
void printGeneralSystem(std::ostream& out, const GeneralSystemAnalysis& system);

/// Adds fosm / linear_exact to arms[] and followers[], and pairs, series, parallel, metrics.
void addReliabilityJson(nlohmann::json& report, const SystemReliability& reliability);
void printReliability(std::ostream& out, const SystemReliability& reliability);

/// `mmrel bounds`: pf, pf_pair, series.*, parallel.*.
/// With `all`, every method under series.<method> / parallel.<method> and eta per method.
nlohmann::json boundsJson(const ComponentProbabilities& p, const SeriesBounds& s, const ParallelBounds& b,
                          const AllBounds* all = nullptr);
/// Adds system.<method> and system.eta.<method> for every method.
void addMethodsJson(nlohmann::json& system, const std::vector<NamedInterval>& methods);
/// Adds series.<method>, parallel.<method>, series.eta / parallel.eta and the tightest method.
void addAllBoundsJson(nlohmann::json& report, const AllBounds& all);
void printBounds(std::ostream& out, const ComponentProbabilities& p, const SeriesBounds& s,
                 const ParallelBounds& b, const AllBounds* all = nullptr);
/// A table of every method's interval and eta, series and parallel side by side.
void printAllBounds(std::ostream& out, const AllBounds& all);

nlohmann::json paperJson(const std::vector<PaperValue>& values);
void printPaper(std::ostream& out, const std::vector<PaperValue>& values);

}  // namespace mmrel::cli
