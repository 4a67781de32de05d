// The C++ side of the peer benchmark (bench/peers/run.py): one measurement of one sampler on arm R1 of
// the paper at its desired configuration, failure eps > delta, on the calling thread.
//   bench_peer_cpp describe                 the arm, its random inputs and delta as JSON (for the
//                                           Python peers, so that every peer samples the same event)
//   bench_peer_cpp mmrel SAMPLES SEED       mmrel's production kernel (BatchedKernel, blocks of 2^16)
//   bench_peer_cpp scalar SAMPLES SEED      a plain scalar loop: std::mt19937_64 and
//                                           std::normal_distribution, Eigen 4x4 DH products per joint
// Each measurement prints one JSON line: {"peer", "samples", "failures", "seconds"}.
#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../paper_arm.hpp"
#include "mmrel/mc/engine/detail/kernel.hpp"

namespace {

using namespace mmrel;

// The one arm of the benchmarked system, and what every peer needs of it.
struct Arm {
  const ArmModel& model;
  const RandomModel& random;
  const Eigen::VectorXd& q;
  double delta;
};

Arm armOf(const mc::VerificationSystem& system) {
  return {system.arms[0].model, system.arms[0].random, system.components[0].q, system.delta};
}

void printVector(const char* name, const Eigen::VectorXd& v, const char* end) {
  std::printf("\"%s\": [", name);
  for (Eigen::Index i = 0; i < v.size(); ++i) std::printf("%s%.17g", i ? ", " : "", v[i]);
  std::printf("]%s", end);
}

// Angles in radians, lengths in mm; the tool point in the flange frame.
void describe(const Arm& arm) {
  const int n = arm.model.dof();
  Eigen::VectorXd a(n), d(n), alpha(n), offset(n);
  for (int j = 0; j < n; ++j) {
    a[j] = arm.model.link(j).a;
    d[j] = arm.model.link(j).d;
    alpha[j] = arm.model.link(j).alpha;
    offset[j] = arm.model.link(j).offset;
  }
  std::printf("{");
  for (const auto& [name, v] : {std::pair{"a", a}, {"d", d}, {"alpha", alpha}, {"offset", offset}})
    printVector(name, v, ", ");
  printVector("sigma_a", arm.random.sigma_a, ", ");
  printVector("sigma_d", arm.random.sigma_d, ", ");
  printVector("sigma_clearance", arm.random.sigma_clearance, ", ");
  printVector("q", arm.q, ", ");
  printVector("tool", arm.model.tool().translation(), ", ");
  std::printf("\"delta\": %.17g}\n", arm.delta);
}

std::uint64_t mmrelFailures(const mc::VerificationSystem& system, std::uint64_t samples, std::uint64_t seed) {
  const mc::BatchedKernel kernel(system, seed);
  mc::KernelWorkspace workspace(kernel);
  mc::Tally tally;
  std::uint64_t failures = 0;
  const std::uint64_t block = 1 << 16;
  for (std::uint64_t first = 0; first < samples; first += block) {
    kernel.evaluate(first, std::min(block, samples - first), workspace, tally);
    failures += tally.component_failures[0];
  }
  return failures;
}

// Standard DH: T = Rz(theta) Tz(d) Tx(a) Rx(alpha).
Eigen::Matrix4d dhTransform(double theta, double d, double a, double alpha) {
  const double ct = std::cos(theta), st = std::sin(theta), ca = std::cos(alpha), sa = std::sin(alpha);
  Eigen::Matrix4d t;
  t << ct, -st * ca, st * sa, a * ct, st, ct * ca, -ct * sa, a * st, 0, sa, ca, d, 0, 0, 0, 1;
  return t;
}

// What a user would write first: one sample at a time, every input drawn where its sigma is not 0.
std::uint64_t scalarFailures(const Arm& arm, std::uint64_t samples, std::uint64_t seed) {
  const int n = arm.model.dof();
  std::mt19937_64 engine(seed);
  std::normal_distribution<double> normal;
  const Eigen::Vector4d tool = arm.model.tool().translation().homogeneous();
  auto position = [&](bool perturbed) {
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    for (int j = 0; j < n; ++j) {
      const DhLink& l = arm.model.link(j);
      auto draw = [&](double sigma) { return perturbed && sigma > 0.0 ? sigma * normal(engine) : 0.0; };
      const double a = l.a + draw(arm.random.sigma_a[j]);
      const double d = l.d + draw(arm.random.sigma_d[j]);
      const double theta = arm.q[j] + l.offset + draw(arm.random.sigma_clearance[j]);
      t = t * dhTransform(theta, d, a, l.alpha);
    }
    return Eigen::Vector3d((t * tool).head<3>());
  };
  const Eigen::Vector3d nominal = position(false);
  std::uint64_t failures = 0;
  for (std::uint64_t i = 0; i < samples; ++i) failures += (position(true) - nominal).norm() > arm.delta;
  return failures;
}

}  // namespace

int main(int argc, char** argv) try {
  const mc::VerificationSystem system = bench::paperArmR1();
  const Arm arm = armOf(system);
  const std::string peer = argc > 1 ? argv[1] : "";
  if (peer == "describe" && argc == 2) {
    describe(arm);
    return 0;
  }
  if ((peer != "mmrel" && peer != "scalar") || argc != 4) {
    std::fprintf(stderr, "usage: %s describe | mmrel SAMPLES SEED | scalar SAMPLES SEED\n", argv[0]);
    return 2;
  }
  const std::uint64_t samples = std::stoull(argv[2]), seed = std::stoull(argv[3]);
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t failures =
      peer == "mmrel" ? mmrelFailures(system, samples, seed) : scalarFailures(arm, samples, seed);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("{\"peer\": \"%s\", \"samples\": %llu, \"failures\": %llu, \"seconds\": %.6f}\n", peer.c_str(),
              static_cast<unsigned long long>(samples), static_cast<unsigned long long>(failures), seconds);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_peer_cpp: %s\n", e.what());
  return 1;
}
