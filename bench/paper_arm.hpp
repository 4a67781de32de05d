#pragma once
// Arm R1 of the paper at its desired configuration, as a one-component system: the arm every sampler
// benchmark measures (bench_sampler, bench_kernel_isa, the peers in bench/peers).
#include "mmrel/core/model/scenario.hpp"
#include "mmrel/mc/engine/system.hpp"
#include "mmrel/mc/validation/default_scenario.hpp"

namespace mmrel::bench {

inline mc::VerificationSystem paperArmR1() {
  const Scenario s = defaultScenario();
  mc::VerificationSystem system;
  system.delta = s.delta;
  const RobotSpec& robot = s.robotOf(s.arms[0]);
  system.arms.push_back({"R1", robot.model(), robot.random});
  system.components.push_back({ComponentId{0}, s.arms[0].q});
  system.systems = {System::series({ComponentId{0}})};
  return system;
}

}  // namespace mmrel::bench
