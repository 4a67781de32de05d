// `mmrel paper`: every reproducible number of the paper beside mmrel's.
#include <iostream>
#include <string>
#include <vector>

#include "commands/command_support.hpp"
#include "mmrel/mc/validation/paper.hpp"
#include "text/output.hpp"
#include "text/reliability_report.hpp"

namespace mmrel::cli {

namespace {

int paperCommand(const std::string& json_target) {
  const std::vector<PaperValue> values = paperValues();
  const PaperBounds bounds = paperBoundsByEveryMethod();
  if (json_target != "-") {
    printPaper(std::cout, values);
    std::cout
        << "\nThe paper's example by every method (mmrel, not in the paper): series from the printed beta,\n"
           "parallel from the printed beta', rho = 0.8\n";
    AllBounds table;
    table.series = bounds.series_system.series;
    table.parallel = bounds.parallel_system.parallel;
    printAllBounds(std::cout, table);
  }
  if (!json_target.empty()) writeJson(mc::paperReportJson(values, bounds), json_target);
  return allReproducibleMatch(values) ? 0 : 1;
}

}  // namespace

void registerPaper(CLI::App& app) {
  static std::string paper_json;
  CLI::App* paper = app.add_subcommand(
      "paper", "Every reproducible number of the paper beside mmrel's; exit 0 only if all match");
  paper->add_option("--json", paper_json, "Write the table as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
  runners()["paper"] = [] { return paperCommand(paper_json); };
}

}  // namespace mmrel::cli
