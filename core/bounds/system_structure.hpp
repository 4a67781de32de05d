#pragma once
// A general system of components, beyond series and parallel: given by its minimal cut sets (it fails
// when every component of some cut set fails), its link (path) sets (it fails when every link set
// has a failed component), or as k-out-of-n:G (it works while at least k of its n components work).
// Series is the cut sets {1}, ..., {n} or 1 link set; parallel is 1 cut set or n singleton link sets.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace mmrel {

/// The one description of every figure's structure: a single component, a pair's intersection, the
/// series and the parallel system are cut-set structures like any other.
struct SystemStructure {
  static constexpr int kMaxEnumeratedComponents = 16;
  /// Components of a failure mask (failsWhen), and of a k-out-of-n structure.
  static constexpr int kMaxMaskComponents = 32;
  /// Components of a cut-set or link-set structure (a task's series of every arm at every step).
  static constexpr int kMaxSetComponents = 1 << 20;
  enum class Kind { kCutSets, kLinkSets, kKOutOfN };

  /// Fails when any of the n components fails: the cut sets {0}, ..., {n-1}.
  static SystemStructure series(int n);
  /// Fails when all n components fail: the one cut set {0, ..., n-1}.
  static SystemStructure parallel(int n);
  static SystemStructure cutSets(int n, std::vector<std::vector<int>> sets);
  static SystemStructure linkSets(int n, std::vector<std::vector<int>> sets);
  /// k-out-of-n:G: works while at least k of the n components work.
  static SystemStructure kOutOfN(int k, int n);

  Kind kind = Kind::kCutSets;
  int components = 0;                  ///< n, the components are 0 .. n-1
  std::vector<std::vector<int>> sets;  ///< cut or link sets (component indices)
  int k = 0;                           ///< kKOutOfN: the system works while >= k components work

  /// Throws InputError naming the violated constraint (a set empty or out of range, k outside [1, n]).
  void validate() const;
  /// Whether the system fails when exactly the components in the bitmask fail (n <= kMaxMaskComponents;
  /// beyond, only the components 0 .. 31 can be named failed).
  bool failsWhen(std::uint32_t failed) const;
  /// Whether the structure is the series (parallel) system of its components, whatever its form.
  bool isSeries() const;
  bool isParallel() const;
  /// A performance function of the system from the components' g (failure when <= 0), for the
  /// rare-event estimators: min over cut sets of the max over its members; max over link sets of
  /// the min over its members; for k-out-of-n the (n - k + 1)-th smallest g.
  double performance(std::span<const double> g) const;
  /// The minimal cut sets (failing component sets none of whose proper subsets fails), smallest first:
  /// for cut-set structures (series, parallel) from the sets at any n; otherwise by enumerating the
  /// 2^n failure states (n <= kMaxEnumeratedComponents).
  std::vector<std::vector<int>> minimalCutSets() const;
  /// "cut_sets", "link_sets" or "k_out_of_n".
  const char* kindName() const;
};

}  // namespace mmrel
