#include "mmrel/core/model/system.hpp"

#include <algorithm>
#include <utility>

namespace mmrel {

System System::component(ComponentId id, std::string name) {
  return {SystemKind::kComponent, TaskScope::kAtStep, std::move(name), {id}, SystemStructure::series(1)};
}

System System::pair(ComponentId first, ComponentId second, std::string name) {
  return {
      SystemKind::kPair, TaskScope::kAtStep, std::move(name), {first, second}, SystemStructure::parallel(2)};
}

System System::series(std::vector<ComponentId> components, std::string name) {
  const int n = static_cast<int>(components.size());
  return {SystemKind::kSeries, TaskScope::kAtStep, std::move(name), std::move(components),
          SystemStructure::series(n)};
}

System System::parallel(std::vector<ComponentId> components, std::string name) {
  const int n = static_cast<int>(components.size());
  return {SystemKind::kParallel, TaskScope::kAtStep, std::move(name), std::move(components),
          SystemStructure::parallel(n)};
}

System System::atStep(std::size_t k) const {
  System at = *this;
  for (ComponentId& c : at.components) c.step = k;
  return at;
}

int System::positionOf(const ComponentId& id) const {
  const auto found = std::find(components.begin(), components.end(), id);
  return found == components.end() ? -1 : static_cast<int>(found - components.begin());
}

bool System::allFollowers() const {
  return !components.empty() &&
         std::all_of(components.begin(), components.end(), [](const ComponentId& c) { return c.follower(); });
}

bool System::mixesRoles() const {
  const bool any_follower =
      std::any_of(components.begin(), components.end(), [](const ComponentId& c) { return c.follower(); });
  return any_follower && !allFollowers();
}

}  // namespace mmrel
