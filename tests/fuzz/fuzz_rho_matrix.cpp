// libFuzzer harness: the `mmrel bounds --rho-matrix` file. The first byte picks m (1 to 6) and the
// betas; the rest is the file's text. Accepted matrices must give bounds that are probabilities.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "contract.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/input_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > 8192) return -1;
  const std::size_t m = 1 + data[0] % 6;
  const std::string_view text(reinterpret_cast<const char*>(data) + 1, size - 1);
  Eigen::VectorXd beta(static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) beta[static_cast<Eigen::Index>(i)] = 1.0 + 0.5 * static_cast<double>(i);
  try {
    const Eigen::MatrixXd rho = mmrel::parseMatrixJson(text, "fuzz", m);
    const mmrel::BoundsReport r = mmrel::computeBounds(beta, rho, mmrel::BoundsMethods::kAll);
    mmrel::fuzz::requireProbabilities(r.probabilities);
    mmrel::fuzz::requireSeriesAndParallel(r.series, r.parallel);
    mmrel::fuzz::requireMethods("series", r.every_method->series);
    mmrel::fuzz::requireMethods("parallel", r.every_method->parallel);
  } catch (const mmrel::InputError&) {
  }
  return 0;
}
