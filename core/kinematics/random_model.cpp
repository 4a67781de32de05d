#include "mmrel/core/kinematics/random_model.hpp"

#include <cmath>
#include <string>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {
void checkSigmas(const Eigen::VectorXd& sigma, int dof, const char* name) {
  if (sigma.size() != dof) {
    throw InputError(std::string(name) + ": expected " + std::to_string(dof) + " values, got " +
                     std::to_string(sigma.size()));
  }
  for (int i = 0; i < dof; ++i) {
    if (!std::isfinite(sigma[i]) || sigma[i] < 0.0) {
      throw InputError(std::string(name) + "[" + std::to_string(i) + "]: must be finite and >= 0, got " +
                       formatValue(sigma[i]));
    }
  }
}
}  // namespace

void RandomModel::validate(int dof) const {
  checkSigmas(sigma_a, dof, "sigma.a");
  checkSigmas(sigma_d, dof, "sigma.d");
  checkSigmas(sigma_clearance, dof, "clearance_sigma");
}

Eigen::VectorXd RandomModel::stackedSigma() const {
  Eigen::VectorXd s(sigma_a.size() + sigma_d.size() + sigma_clearance.size());
  s << sigma_a, sigma_d, sigma_clearance;
  return s;
}

}  // namespace mmrel
