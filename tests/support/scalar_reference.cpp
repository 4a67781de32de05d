#include "scalar_reference.hpp"

#include <boost/random/mersenne_twister.hpp>
#include <boost/random/normal_distribution.hpp>

namespace mmrel::mc {

ScalarReferenceCount scalarReferenceFailures(const ArmModel& model, const RandomModel& random,
                                             const Eigen::VectorXd& q, double delta, std::uint64_t samples,
                                             std::uint64_t seed) {
  random.validate(model.dof());
  const int n = model.dof();
  ArmData data(model);
  forwardKinematics(model, data, q);
  const Eigen::Vector3d nominal = data.tool_pose.translation();
  boost::random::mt19937_64 engine(seed);
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  ArmDeviation deviation{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  ScalarReferenceCount count;
  for (std::uint64_t s = 0; s < samples; ++s) {
    for (int j = 0; j < n; ++j) {
      deviation.delta_a[j] = random.sigma_a[j] * normal(engine);
      deviation.delta_d[j] = random.sigma_d[j] * normal(engine);
      deviation.clearance[j] = random.sigma_clearance[j] * normal(engine);
    }
    forwardKinematics(model, data, q, &deviation);
    if ((data.tool_pose.translation() - nominal).norm() > delta) ++count.failures;
  }
  count.samples = samples;
  return count;
}

}  // namespace mmrel::mc
