// Code written against mmrel's include paths before its folders by concern still compiles: the old
// paths forward to the new ones with a deprecation warning (docs/architecture.md, Migration).
#include <cmath>
#include <cstdio>

#include "mmrel/core/arm_reliability.hpp"
#include "mmrel/core/scenario.hpp"
#include "mmrel/mc/verify.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const mmrel::Scenario scenario = mmrel::loadScenarioFile(argv[1]);
  const mmrel::ArmSpec& arm = scenario.arms.at(0);
  const mmrel::RobotSpec& robot = scenario.robotOf(arm);
  const mmrel::ArmReliability r =
      mmrel::analyzeArmReliability(robot.model(), robot.random, arm.q, scenario.delta);
  std::printf("R1 FOSM beta %.6f\n", r.fosm.beta);
  // The paper's example (Table 2 deviations, 0.5 deg clearance): R1's FOSM beta is -1.0307, not the
  // printed moments' (docs/reproduction.md).
  return std::abs(r.fosm.beta + 1.0307) < 5e-5 ? 0 : 1;
}
