// libFuzzer harness: `mmrel bounds --beta B1,... --rho R --method M` from raw bytes. Byte 0 picks m
// (1 to 10) and the method; then m betas and rho as doubles (any bit pattern: NaN, infinities,
// denormals, huge). Accepted inputs must give bounds that are probabilities.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "contract.hpp"
#include "mmrel/core/base/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return -1;
  const int m = 1 + data[0] % 10;
  // Every method (the LPs) only up to 6 components, where a run stays well under a second.
  const bool all = (data[0] / 10) % 2 == 1 && m <= 6;
  const std::size_t needed = 1 + sizeof(double) * static_cast<std::size_t>(m + 1);
  if (size < needed) return -1;
  Eigen::VectorXd beta(m);
  for (int i = 0; i < m; ++i)
    std::memcpy(&beta[i], data + 1 + sizeof(double) * static_cast<std::size_t>(i), sizeof(double));
  double rho = 0.0;
  std::memcpy(&rho, data + 1 + sizeof(double) * static_cast<std::size_t>(m), sizeof(double));
  try {
    if (!std::isfinite(rho) || rho < -1.0 || rho > 1.0) throw mmrel::InputError("rho");  // the CLI's check
    const mmrel::BoundsReport r =
        mmrel::computeBounds(beta, mmrel::commonCorrelation(m, rho),
                             all ? mmrel::BoundsMethods::kAll : mmrel::BoundsMethods::kClassic);
    mmrel::fuzz::requireProbabilities(r.probabilities);
    mmrel::fuzz::requireSeriesAndParallel(r.series, r.parallel);
    if (r.every_method) {
      mmrel::fuzz::requireMethods("series", r.every_method->series);
      mmrel::fuzz::requireMethods("parallel", r.every_method->parallel);
    }
  } catch (const mmrel::InputError&) {
  }
  return 0;
}
