#include "mmrel/core/bounds/system_structure.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <limits>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

void SystemStructure::validate() const {
  const int most = kind == Kind::kKOutOfN ? kMaxMaskComponents : kMaxSetComponents;
  if (components < 1 || components > most)
    throw InputError("system: must have 1 to " + std::to_string(most) + " components, got " +
                     std::to_string(components));
  if (kind == Kind::kKOutOfN) {
    if (k < 1 || k > components) {
      throw InputError("system k_out_of_n k: must lie in [1, " + std::to_string(components) + "], got " +
                       std::to_string(k));
    }
    return;
  }
  const std::string what = kind == Kind::kCutSets ? "cut_sets" : "link_sets";
  if (sets.empty()) throw InputError("system " + what + ": expected at least one set");
  for (std::size_t s = 0; s < sets.size(); ++s) {
    if (sets[s].empty()) throw InputError("system " + what + "[" + std::to_string(s) + "]: is empty");
    for (int c : sets[s]) {
      if (c < 0 || c >= components) {
        throw InputError("system " + what + "[" + std::to_string(s) + "]: component index " +
                         std::to_string(c) + " outside [0, " + std::to_string(components) + ")");
      }
    }
  }
}

bool SystemStructure::failsWhen(std::uint32_t failed) const {
  switch (kind) {
    case Kind::kKOutOfN:
      return components - std::popcount(failed) < k;
    case Kind::kCutSets:
      for (const auto& set : sets) {
        if (std::all_of(set.begin(), set.end(), [&](int c) { return (failed >> c) & 1u; })) return true;
      }
      return false;
    case Kind::kLinkSets:
      for (const auto& set : sets) {
        if (std::none_of(set.begin(), set.end(), [&](int c) { return (failed >> c) & 1u; })) return false;
      }
      return true;
  }
  return false;
}

SystemStructure SystemStructure::series(int n) {
  std::vector<std::vector<int>> sets;
  for (int i = 0; i < n; ++i) sets.push_back({i});
  return cutSets(n, std::move(sets));
}

SystemStructure SystemStructure::parallel(int n) {
  std::vector<int> all(static_cast<std::size_t>(std::max(n, 0)));
  for (int i = 0; i < n; ++i) all[static_cast<std::size_t>(i)] = i;
  return cutSets(n, {all});
}

SystemStructure SystemStructure::cutSets(int n, std::vector<std::vector<int>> sets) {
  return {Kind::kCutSets, n, std::move(sets), 0};
}

SystemStructure SystemStructure::linkSets(int n, std::vector<std::vector<int>> sets) {
  return {Kind::kLinkSets, n, std::move(sets), 0};
}

SystemStructure SystemStructure::kOutOfN(int k, int n) {
  return {Kind::kKOutOfN, n, {}, k};
}

namespace {
// The failure mask of all n components.
std::uint32_t allFailed(int n) {
  return n >= 32 ? ~0u : (1u << n) - 1u;
}

// Whether every component has a set of its own, and whether every set holds every component (the
// structural forms of series and parallel, for more components than a failure mask holds).
bool everyComponentAlone(const SystemStructure& s) {
  std::vector<bool> alone(static_cast<std::size_t>(s.components), false);
  for (const auto& set : s.sets)
    if (set.size() == 1) alone[static_cast<std::size_t>(set[0])] = true;
  return std::all_of(alone.begin(), alone.end(), [](bool a) { return a; });
}

bool everySetHoldsAll(const SystemStructure& s) {
  for (const auto& set : s.sets) {
    std::vector<bool> in(static_cast<std::size_t>(s.components), false);
    for (int c : set) in[static_cast<std::size_t>(c)] = true;
    if (!std::all_of(in.begin(), in.end(), [](bool a) { return a; })) return false;
  }
  return true;
}
}  // namespace

bool SystemStructure::isSeries() const {
  if (components > kMaxMaskComponents)
    return kind == Kind::kCutSets ? everyComponentAlone(*this) : everySetHoldsAll(*this);
  const std::uint32_t all = allFailed(components);
  for (int i = 0; i < components; ++i) {
    if (!failsWhen(1u << i)) return false;
  }
  return !failsWhen(0) && failsWhen(all);
}

bool SystemStructure::isParallel() const {
  if (components > kMaxMaskComponents)
    return kind == Kind::kCutSets ? everySetHoldsAll(*this) : everyComponentAlone(*this);
  const std::uint32_t all = allFailed(components);
  for (int i = 0; i < components; ++i) {
    if (failsWhen(all & ~(1u << i))) return false;
  }
  return failsWhen(all);
}

double SystemStructure::performance(std::span<const double> g) const {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  switch (kind) {
    case Kind::kKOutOfN: {
      // It fails when more than n - k fail: when the (n - k + 1)-th smallest g is <= 0.
      std::array<double, 32> sorted{};
      std::copy(g.begin(), g.begin() + components, sorted.begin());
      const auto nth = sorted.begin() + (components - k);
      std::nth_element(sorted.begin(), nth, sorted.begin() + components);
      return *nth;
    }
    case Kind::kCutSets: {
      double system = kInf;
      for (const auto& set : sets) {
        double cut = -kInf;
        for (int c : set) cut = std::max(cut, g[static_cast<std::size_t>(c)]);
        system = std::min(system, cut);
      }
      return system;
    }
    case Kind::kLinkSets: {
      double system = -kInf;
      for (const auto& set : sets) {
        double link = kInf;
        for (int c : set) link = std::min(link, g[static_cast<std::size_t>(c)]);
        system = std::max(system, link);
      }
      return system;
    }
  }
  return kInf;
}

namespace {

// The minimal sets among cut sets: each set's members sorted and unique, supersets of another set and
// repeats dropped; ordered as the enumeration orders failure states (smallest first, then by the
// bitmask's value, which for sets of one size is the lexicographic order of their members from the
// largest down).
std::vector<std::vector<int>> minimalAmongCutSets(std::vector<std::vector<int>> sets) {
  for (std::vector<int>& set : sets) {
    std::sort(set.begin(), set.end());
    set.erase(std::unique(set.begin(), set.end()), set.end());
  }
  std::sort(sets.begin(), sets.end(), [](const std::vector<int>& a, const std::vector<int>& b) {
    if (a.size() != b.size()) return a.size() < b.size();
    return std::lexicographical_compare(a.rbegin(), a.rend(), b.rbegin(), b.rend());
  });
  sets.erase(std::unique(sets.begin(), sets.end()), sets.end());
  std::vector<std::vector<int>> minimal;
  for (const std::vector<int>& set : sets) {
    const bool has_smaller_cut = std::any_of(minimal.begin(), minimal.end(), [&](const std::vector<int>& m) {
      return std::includes(set.begin(), set.end(), m.begin(), m.end());
    });
    if (!has_smaller_cut) minimal.push_back(set);
  }
  return minimal;
}

}  // namespace

std::vector<std::vector<int>> SystemStructure::minimalCutSets() const {
  // Cut sets (series and parallel among them) need no enumeration, at any n.
  if (kind == Kind::kCutSets) return minimalAmongCutSets(sets);
  if (components > kMaxEnumeratedComponents) {
    throw InputError("system: the minimal cut sets of " + std::string(kindName()) +
                     " are found over the 2^n " + "failure states, n <= " +
                     std::to_string(kMaxEnumeratedComponents) + ", got " + std::to_string(components));
  }
  // Cut, link and k-out-of-n structures are coherent (monotone), so a failing set is a minimal cut
  // exactly when removing any one of its components makes the system work.
  std::vector<std::uint32_t> minimal;
  const std::uint32_t states = 1u << components;
  for (std::uint32_t failed = 1; failed < states; ++failed) {
    if (!failsWhen(failed)) continue;
    bool is_minimal = true;
    for (std::uint32_t rest = failed; rest != 0 && is_minimal; rest &= rest - 1)
      is_minimal = !failsWhen(failed & ~(rest & (~rest + 1)));
    if (is_minimal) minimal.push_back(failed);
  }
  std::stable_sort(minimal.begin(), minimal.end(),
                   [](std::uint32_t a, std::uint32_t b) { return std::popcount(a) < std::popcount(b); });
  std::vector<std::vector<int>> sets;
  for (std::uint32_t m : minimal) {
    sets.emplace_back();
    for (int c = 0; c < components; ++c) {
      if ((m >> c) & 1u) sets.back().push_back(c);
    }
  }
  return sets;
}

const char* SystemStructure::kindName() const {
  switch (kind) {
    case Kind::kCutSets:
      return "cut_sets";
    case Kind::kLinkSets:
      return "link_sets";
    case Kind::kKOutOfN:
      return "k_out_of_n";
  }
  return "?";
}

}  // namespace mmrel
