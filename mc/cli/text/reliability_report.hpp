#pragma once
// The analytic reliability section of `mmrel run`, and the `mmrel bounds` / `mmrel paper` reports, as
// text (the JSON is the library's: mmrel/mc/report_json.hpp).
#include <ostream>
#include <vector>

#include "mmrel/core/analysis/system_reliability.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/bounds/system_bounds.hpp"
#include "mmrel/mc/validation/paper.hpp"
#include "mmrel/mc/verify/design.hpp"
#include "mmrel/mc/verify/sensitivity.hpp"

namespace mmrel::cli {

/// The scenario's general system: its structure and the LP family's intervals.
void printGeneralSystem(std::ostream& out, const Scenario& scenario, const SystemAnalysis& system);
void printReliability(std::ostream& out, const Scenario& scenario, const SystemReliability& reliability);
void printBounds(std::ostream& out, const BoundsReport& report);
/// A table of every method's interval and eta, series and parallel side by side.
void printAllBounds(std::ostream& out, const AllBounds& all);
void printPaper(std::ostream& out, const std::vector<PaperValue>& values);
/// `mmrel sensitivity`: per component, its inputs ranked by the elasticity of the linear-exact Pf.
void printSensitivity(std::ostream& out, const mc::SensitivityReport& report);
/// The design question: the scale, the model's probability there, and the sampled check.
void printDesign(std::ostream& out, const mc::DesignResult& design);

}  // namespace mmrel::cli
