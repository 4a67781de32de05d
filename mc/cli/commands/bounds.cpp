// `mmrel bounds`: series and parallel bounds from reliability indices and a correlation.
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "commands/command_support.hpp"
#include "mmrel/core/bounds/bound_methods.hpp"
#include "mmrel/core/first_order/correlation.hpp"
#include "mmrel/core/io/input_file.hpp"
#include "mmrel/mc/io/report_json.hpp"
#include "text/output.hpp"
#include "text/reliability_report.hpp"

namespace mmrel::cli {

namespace {

struct BoundsOptions {
  std::string method = "classic";
  std::string beta_text;  // "B1,B2,...", parsed by parseNumberList
  std::optional<double> rho;
  std::string rho_matrix_path;
  std::string json_target;
};

Eigen::MatrixXd readRhoMatrix(const std::string& path, std::size_t m) {
  std::string text;
  try {
    text = readInputFile(path);
  } catch (const InputError& e) {
    throw InputError(std::string("--rho-matrix: ") + e.what());
  }
  return parseMatrixJson(text, "--rho-matrix " + path, m);
}

int boundsCommand(const BoundsOptions& o) {
  checkJsonTarget(o.json_target, {o.rho_matrix_path});
  const std::vector<double> betas = parseNumberList("--beta", o.beta_text);
  const Eigen::Index m = static_cast<Eigen::Index>(betas.size());
  Eigen::VectorXd beta(m);
  for (Eigen::Index i = 0; i < m; ++i) beta[i] = betas[static_cast<std::size_t>(i)];
  Eigen::MatrixXd rho;
  if (!o.rho_matrix_path.empty()) {
    rho = readRhoMatrix(o.rho_matrix_path, betas.size());
  } else {
    if (!std::isfinite(*o.rho) || *o.rho < -1.0 || *o.rho > 1.0) {
      throw InputError("--rho: a correlation must lie in [-1, 1], got " + formatValue(*o.rho));
    }
    rho = commonCorrelation(static_cast<int>(m), *o.rho);
  }
  const BoundsReport report = computeBounds(beta, rho, *parseName<BoundsMethods>(o.method));
  if (o.json_target != "-") printBounds(std::cout, report);
  if (!o.json_target.empty()) writeJson(mc::toJson(report), o.json_target);
  return 0;
}

}  // namespace

void registerBounds(CLI::App& app) {
  static BoundsOptions bounds_options;
  CLI::App* bounds = app.add_subcommand(
      "bounds", "Series and parallel bounds for given reliability indices and correlation");
  bounds->add_option("--beta", bounds_options.beta_text, "Reliability indices, comma separated")
      ->required()
      ->type_name("B1,B2,...");
  auto* rho = bounds->add_option("--rho", bounds_options.rho, "Common correlation of every pair")
                  ->check(finiteNumber())
                  ->type_name("R");
  auto* matrix = bounds
                     ->add_option("--rho-matrix", bounds_options.rho_matrix_path,
                                  "JSON file with the correlation matrix, an array of rows")
                     ->check(CLI::ExistingFile)
                     ->type_name("FILE");
  rho->excludes(matrix);
  bounds->callback([rho, matrix] {
    if (rho->count() == 0 && matrix->count() == 0) throw CLI::RequiredError("--rho or --rho-matrix");
  });
  bounds
      ->add_option("--json", bounds_options.json_target,
                   "Write the result as JSON to FILE, or to stdout with '-'")
      ->type_name("FILE|-");
  bounds
      ->add_option(
          "--method", bounds_options.method,
          "classic: the paper's wide and narrow bounds (with Ditlevsen over orderings); all: also Kounias, "
          "Hunter and the LP bounds, with eta of each")
      ->check(CLI::IsMember(namesOf<BoundsMethods>()))
      ->capture_default_str();
  runners()["bounds"] = [] { return boundsCommand(bounds_options); };
}

}  // namespace mmrel::cli
