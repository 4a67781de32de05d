#include "mmrel/mc/engine/system.hpp"

#include <algorithm>
#include <cmath>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/kinematics/pose.hpp"

namespace mmrel::mc {

namespace {
// The kernel's argument reduction is exact for |theta| < 2^20 pi/2; far inside it.
constexpr double kMaxClearanceSigmaRad = kPi / 2.0;

void validateArms(const VerificationSystem& s) {
  for (const SampledArm& arm : s.arms) {
    arm.random.validate(arm.model.dof());
    for (int j = 0; j < arm.model.dof(); ++j) {
      if (arm.random.sigma_clearance[j] > kMaxClearanceSigmaRad) {
        throw InputError("arm \"" + arm.name + "\" clearance_sigma[" + std::to_string(j) +
                         "]: " + formatValue(radToDeg(arm.random.sigma_clearance[j])) +
                         " deg is beyond the sampler's range (<= 90 deg)");
      }
    }
  }
}

void validateComponents(const VerificationSystem& s) {
  for (std::size_t i = 0; i < s.components.size(); ++i) {
    const Component& c = s.components[i];
    const std::string name = s.nameOf(c.id);
    if (c.id.arm < 0 || c.id.arm >= static_cast<int>(s.arms.size()))
      throw InputError("component " + std::to_string(i) + ": bad arm index " + std::to_string(c.id.arm) +
                       " (the system has " + std::to_string(s.arms.size()) + " arms)");
    const std::size_t clearance_step = s.clearanceStepOf(static_cast<int>(i));
    if (clearance_step > 0 && clearance_step >= s.clearance_carry.size())
      throw InputError("component \"" + name + "\": clearance step " + std::to_string(clearance_step) +
                       " has no clearance_carry");
    if (clearance_step > 0 && s.input_coupling > 0.0)
      throw InputError(
          "time_model.clearance: clearances that change in time are not sampled with an input_coupling "
          "(got " +
          formatValue(s.input_coupling) + ")");
    if (c.q.size() != s.arms[static_cast<std::size_t>(c.id.arm)].model.dof())
      throw InputError("component \"" + name + "\": q has the wrong length");
    for (Eigen::Index k = 0; k < c.q.size(); ++k)
      if (!std::isfinite(c.q[k])) throw InputError("component \"" + name + "\": q is not finite");
  }
}

}  // namespace

void VerificationSystem::validate() const {
  if (!std::isfinite(delta) || !(delta > 0.0))
    throw InputError("delta: must be finite and > 0, got " + formatValue(delta));
  if (!std::isfinite(input_coupling) || input_coupling < 0.0 || input_coupling >= 1.0) {
    throw InputError("correlation.input_coupling: must lie in [0, 1), got " + formatValue(input_coupling));
  }
  const System* series = find(SystemKind::kSeries);
  if (components.empty() || series == nullptr || series->components.empty())
    throw InputError("system: no component to sample");
  validateArms(*this);
  validateComponents(*this);
  for (std::size_t k = 1; k < clearance_carry.size(); ++k)
    if (!(clearance_carry[k] >= 0.0 && clearance_carry[k] <= 1.0))
      throw InputError("clearance_carry[" + std::to_string(k) + "]: must lie in [0, 1], got " +
                       formatValue(clearance_carry[k]));
  for (const auto& [a, b] : pairs)
    if (a < 0 || b < 0 || a >= static_cast<int>(components.size()) ||
        b >= static_cast<int>(components.size()))
      throw InputError("pair (" + std::to_string(a) + ", " + std::to_string(b) + "): component out of range");
  for (const System& s : systems) {
    s.structure.validate();
    // Cut and link sets beyond the table's size are counted by their sets (a task's parallel systems).
    const bool tabled = !s.structure.isSeries() && !s.structure.isParallel() &&
                        s.structure.kind == SystemStructure::Kind::kKOutOfN;
    if (s.structure.components != static_cast<int>(s.components.size()) ||
        (tabled && s.components.size() > kMaxGeneralComponents)) {
      throw InputError("system \"" + s.name + "\": must have 1 to " + std::to_string(kMaxGeneralComponents) +
                       " components, got " + std::to_string(s.components.size()));
    }
  }
  systemIndices();  // every system's components are sampled
}

const System* VerificationSystem::find(SystemKind kind, TaskScope scope) const {
  for (const System& s : systems)
    if (s.kind == kind && s.scope == scope) return &s;
  return nullptr;
}

int VerificationSystem::indexOf(const ComponentId& id) const {
  for (std::size_t c = 0; c < components.size(); ++c)
    if (components[c].id == id) return static_cast<int>(c);
  return -1;
}

namespace {

// The components' indices by identity, sorted: a task system has thousands of components and systems.
using IdIndex = std::vector<std::pair<ComponentId, int>>;

IdIndex idIndex(const std::vector<Component>& components) {
  IdIndex index;
  index.reserve(components.size());
  for (std::size_t c = 0; c < components.size(); ++c)
    index.emplace_back(components[c].id, static_cast<int>(c));
  std::sort(index.begin(), index.end());
  return index;
}

std::vector<int> resolve(const VerificationSystem& s, const IdIndex& index, const System& system) {
  std::vector<int> indices;
  indices.reserve(system.components.size());
  for (const ComponentId& id : system.components) {
    const auto it = std::lower_bound(
        index.begin(), index.end(), id,
        [](const std::pair<ComponentId, int>& e, const ComponentId& x) { return e.first < x; });
    if (it == index.end() || it->first != id)
      throw InputError("system \"" + system.name + "\": component " + s.nameOf(id) + " is not sampled");
    indices.push_back(it->second);
  }
  return indices;
}

}  // namespace

std::vector<int> VerificationSystem::indicesOf(const System& system) const {
  return resolve(*this, idIndex(components), system);
}

std::vector<std::vector<int>> VerificationSystem::systemIndices() const {
  const IdIndex index = idIndex(components);
  std::vector<std::vector<int>> all;
  for (const System& s : systems) all.push_back(resolve(*this, index, s));
  return all;
}

std::size_t VerificationSystem::clearanceStepOf(int component) const {
  return clearance_carry.empty() ? 0 : components[static_cast<std::size_t>(component)].id.step;
}

std::string VerificationSystem::nameOf(const ComponentId& id) const {
  const bool known = id.arm >= 0 && id.arm < static_cast<int>(arms.size());
  std::string name =
      (known ? arms[static_cast<std::size_t>(id.arm)].name : "arm #" + std::to_string(id.arm)) +
      (id.follower() ? "'" : "");
  return id.step > 0 ? name + "@" + std::to_string(id.step) : name;
}

int VerificationSystem::componentIndex(std::string_view name) const {
  for (std::size_t c = 0; c < components.size(); ++c)
    if (nameOf(components[c].id) == name) return static_cast<int>(c);
  return -1;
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
  std::vector<ComponentId> series, parallel;
  for (std::size_t i = 0; i < scenario.arms.size(); ++i) {
    s.components.push_back({{static_cast<int>(i)}, scenario.arms[i].q});
    series.push_back(s.components.back().id);
  }
  for (const FollowerSolution& f : geometry.followers) {
    s.components.push_back({{scenario.armIndex(f.name), ComponentRole::kFollower}, f.ik.best().q});
    parallel.push_back(s.components.back().id);
  }
  for (const std::vector<ComponentId>* group : {&series, &parallel}) {
    for (std::size_t a = 0; a < group->size(); ++a)
      for (std::size_t b = a + 1; b < group->size(); ++b)
        s.pairs.emplace_back(s.indexOf((*group)[a]), s.indexOf((*group)[b]));
  }
  s.systems.push_back(System::series(series));
  if (!parallel.empty()) s.systems.push_back(System::parallel(parallel));
  if (scenario.system) s.systems.push_back(*scenario.system);
  s.validate();
  return s;
}

std::optional<System> figureNamed(const VerificationSystem& system, std::string_view name) {
  const std::optional<SystemKind> kind = parseName<SystemKind>(name);
  if (kind && *kind != SystemKind::kComponent && *kind != SystemKind::kPair) {
    const System* found = system.find(*kind);
    return found == nullptr ? std::nullopt : std::optional<System>(*found);
  }
  const int c = system.componentIndex(name);
  if (c < 0) return std::nullopt;
  return System::component(system.components[static_cast<std::size_t>(c)].id, std::string(name));
}

std::vector<System> figuresOf(const VerificationSystem& system) {
  std::vector<System> figures;
  for (const Component& c : system.components)
    figures.push_back(System::component(c.id, system.nameOf(c.id)));
  for (const auto& [a, b] : system.pairs) {
    const ComponentId& first = system.components[static_cast<std::size_t>(a)].id;
    const ComponentId& second = system.components[static_cast<std::size_t>(b)].id;
    figures.push_back(
        System::pair(first, second, "P(" + system.nameOf(first) + " " + system.nameOf(second) + ")"));
  }
  figures.insert(figures.end(), system.systems.begin(), system.systems.end());
  return figures;
}

}  // namespace mmrel::mc
