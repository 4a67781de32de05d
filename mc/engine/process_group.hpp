#pragma once
// The processes a run is spread over (MPI ranks; mmrel/mc/mpi.hpp). The block runner hands each
// process a share of every wave of blocks and exchanges the blocks' results, so that every process
// reduces all of them in block order: the numbers are those of one process, bit for bit, whoever ran
// which block. A null group is this process alone.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "mmrel/core/base/error.hpp"

namespace mmrel::mc {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;  ///< this process, in [0, size())
  virtual int size() const = 0;
  /// Collective: every process contributes `mine`; returns every process's contribution in rank
  /// order, the same on every process.
  virtual std::vector<std::vector<std::byte>> allGather(std::span<const std::byte> mine) const = 0;
};

/// How a run was spread: the processes, and the exchanges of its waves' results.
struct SpreadSummary {
  int ranks = 1;
  std::uint64_t exchanges = 0;
  std::uint64_t exchanged_bytes = 0;  ///< summed over the processes and the exchanges
  double exchange_seconds = 0.0;  ///< this process's time in the exchanges, waiting for the slowest included
  /// The exchanges' own cost: per exchange, the least time any process spent in it.
  double reduction_seconds = 0.0;
};

/// The processes of a spread run could not all set it up (one failed, or they read different inputs),
/// or one could not write the report: every process throws it with the same text, so one of them
/// prints it and all end alike, without MPI_Abort (which can hang while other ranks finalize).
class AgreedFailure : public Error {
 public:
  using Error::Error;
};

/// A process of the group failed while the run sampled: every process ends the run with it.
class RankFailed : public AgreedFailure {
 public:
  RankFailed(int rank, const std::string& what)
      : AgreedFailure("rank " + std::to_string(rank) + " failed: " + what), rank_(rank) {}
  int rank() const { return rank_; }

 private:
  int rank_;
};

/// Collective, once each process has set up a run (read its inputs, checked its options) and before
/// any of them samples. `inputs` is a digest of what this process read, `error` its failure (null if
/// none). If any process failed, or the digests differ, every process throws AgreedFailure: the failure's
/// message if every process had it, else one line per distinct message with its ranks. A null group
/// (this process alone) rethrows `error`.
void agreeOnSetup(const ProcessGroup* group, std::uint32_t inputs, const std::exception_ptr& error);

/// Collective, once each process has done its last part of a run (rank 0: rendered and written the
/// report; `error`, its failure or null): if any failed, every process throws AgreedFailure, as
/// agreeOnSetup does. A null group rethrows `error`.
void agreeOnOutcome(const ProcessGroup* group, const std::exception_ptr& error);

}  // namespace mmrel::mc
