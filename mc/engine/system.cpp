#include "mmrel/mc/engine/system.hpp"

#include <algorithm>
#include <cmath>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel::mc {

namespace {
// The kernel's argument reduction is exact for |theta| < 2^20 pi/2; far inside it.
constexpr double kMaxClearanceSigmaRad = kPi / 2.0;
}  // namespace

void VerificationSystem::validate() const {
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
  if (!std::isfinite(input_coupling) || input_coupling < 0.0 || input_coupling >= 1.0) {
    throw InputError("correlation.input_coupling: must lie in [0, 1), got " + formatValue(input_coupling));
  }
  if (components.empty() || membersOf(FigureKind::kSeries).empty())
    throw InputError("system: no component to sample");
  for (const SampledArm& arm : arms) {
    arm.random.validate(arm.model.dof());
    for (int j = 0; j < arm.model.dof(); ++j) {
      if (arm.random.sigma_clearance[j] > kMaxClearanceSigmaRad) {
        throw InputError("arm \"" + arm.name + "\" clearance_sigma[" + std::to_string(j) +
                         "]: " + formatValue(radToDeg(arm.random.sigma_clearance[j])) +
                         " deg is beyond the sampler's range (<= 90 deg)");
      }
    }
  }
  for (const Component& c : components) {
    if (c.clearance_step < 0 ||
        (c.clearance_step > 0 && static_cast<std::size_t>(c.clearance_step) >= clearance_carry.size()))
      throw InputError("component \"" + c.name + "\": clearance step " + std::to_string(c.clearance_step) +
                       " has no clearance_carry");
    if (c.clearance_step > 0 && input_coupling > 0.0)
      throw InputError(
          "time_model.clearance: clearances that change in time are not sampled with an input_coupling "
          "(got " +
          formatValue(input_coupling) + ")");
    if (c.arm < 0 || c.arm >= static_cast<int>(arms.size()))
      throw InputError("component \"" + c.name + "\": bad arm");
    if (c.q.size() != arms[static_cast<std::size_t>(c.arm)].model.dof()) {
      throw InputError("component \"" + c.name + "\": q has the wrong length");
    }
    for (Eigen::Index i = 0; i < c.q.size(); ++i) {
      if (!std::isfinite(c.q[i])) throw InputError("component \"" + c.name + "\": q is not finite");
    }
  }
  for (std::size_t k = 1; k < clearance_carry.size(); ++k)
    if (!(clearance_carry[k] >= 0.0 && clearance_carry[k] <= 1.0))
      throw InputError("clearance_carry[" + std::to_string(k) + "]: must lie in [0, 1], got " +
                       formatValue(clearance_carry[k]));
  for (const SampledSystem& s : systems) {
    s.structure.validate();
    // Cut and link sets beyond the table's size are counted by their sets (a task's parallel systems).
    const bool tabled = !s.structure.isSeries() && !s.structure.isParallel() &&
                        s.structure.kind == SystemStructure::Kind::kKOutOfN;
    if (s.structure.components != static_cast<int>(s.components.size()) ||
        (tabled && s.components.size() > kMaxGeneralComponents)) {
      throw InputError("system \"" + s.name + "\": must have 1 to " + std::to_string(kMaxGeneralComponents) +
                       " components, got " + std::to_string(s.components.size()));
    }
    for (int c : s.components) {
      if (c < 0 || c >= static_cast<int>(components.size()))
        throw InputError("system \"" + s.name + "\": component index " + std::to_string(c) + " out of range");
    }
  }
}

SampledSystem SampledSystem::series(std::vector<int> components) {
  const int n = static_cast<int>(components.size());
  return {"series", FigureKind::kSeries, std::move(components), SystemStructure::series(n)};
}

SampledSystem SampledSystem::parallel(std::vector<int> components) {
  const int n = static_cast<int>(components.size());
  return {"parallel", FigureKind::kParallel, std::move(components), SystemStructure::parallel(n)};
}

const SampledSystem* VerificationSystem::find(FigureKind kind) const {
  for (const SampledSystem& s : systems) {
    if (s.kind == kind) return &s;
  }
  return nullptr;
}

const std::vector<int>& VerificationSystem::membersOf(FigureKind kind) const {
  static const std::vector<int> none;
  const SampledSystem* s = find(kind);
  return s != nullptr ? s->components : none;
}

bool VerificationSystem::isFollower(int component) const {
  const std::vector<int>& parallel = membersOf(FigureKind::kParallel);
  return std::find(parallel.begin(), parallel.end(), component) != parallel.end();
}

int VerificationSystem::componentIndex(std::string_view name) const {
  for (std::size_t c = 0; c < components.size(); ++c) {
    if (components[c].name == name) return static_cast<int>(c);
  }
  return -1;
}

const std::string& VerificationSystem::armNameOf(int component) const {
  return arms[static_cast<std::size_t>(components[static_cast<std::size_t>(component)].arm)].name;
}

VerificationSystem armsOf(const Scenario& scenario) {
  VerificationSystem s;
  s.delta = scenario.delta;
  s.input_coupling = scenario.correlation.input_coupling;
  for (const ArmSpec& arm : scenario.arms) {
    const RobotSpec& robot = scenario.robotOf(arm);
    s.arms.push_back({arm.name, robot.model(), robot.random});
  }
  return s;
}

VerificationSystem makeVerificationSystem(const Scenario& scenario, const SystemGeometry& geometry) {
  VerificationSystem s = armsOf(scenario);
  std::vector<int> series, parallel;
  for (std::size_t i = 0; i < scenario.arms.size(); ++i) {
    series.push_back(static_cast<int>(s.components.size()));
    s.components.push_back(
        {scenario.componentName({static_cast<int>(i), false}), static_cast<int>(i), scenario.arms[i].q});
  }
  for (const FollowerSolution& f : geometry.followers) {
    const int arm = scenario.armIndex(f.name);
    parallel.push_back(static_cast<int>(s.components.size()));
    s.components.push_back({scenario.componentName({arm, true}), arm, f.ik.best().q});
  }
  for (const std::vector<int>* group : {&series, &parallel}) {
    for (std::size_t a = 0; a < group->size(); ++a) {
      for (std::size_t b = a + 1; b < group->size(); ++b) s.pairs.emplace_back((*group)[a], (*group)[b]);
    }
  }
  s.systems.push_back(SampledSystem::series(series));
  if (!parallel.empty()) s.systems.push_back(SampledSystem::parallel(parallel));
  if (scenario.system) {
    SampledSystem general{scenario.system->name, FigureKind::kSystem, {}, scenario.system->structure};
    for (const ComponentRef& ref : scenario.system->components) {
      // An arm at its desired configuration is series component `arm`; a follower is the parallel
      // component of that arm.
      for (int c : ref.follower ? parallel : series) {
        if (s.components[static_cast<std::size_t>(c)].arm == ref.arm) general.components.push_back(c);
      }
    }
    s.systems.push_back(std::move(general));
  }
  s.validate();
  return s;
}

}  // namespace mmrel::mc
