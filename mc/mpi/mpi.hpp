#pragma once
// MPI ranks as the ProcessGroup of a run (the library mmrel::mpi, built when CMake finds MPI; Debian's
// Open MPI). Every rank calls verify() / runSampler() with the same scenario and options and the
// group of MPI_COMM_WORLD; each evaluates a share of every wave of blocks and all of them reduce every
// block in block order, so every rank holds the report of one process, bit for bit.
#include <memory>

#include "mmrel/mc/engine/process_group.hpp"

namespace mmrel::mc {

/// MPI for the life of the object: MPI_Init_thread (funneled: only the thread that runs the block
/// loop calls MPI; the workers never do), MPI_Finalize at the end.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

  /// The ranks of MPI_COMM_WORLD.
  const std::shared_ptr<const ProcessGroup>& world() const { return world_; }
  /// Ends the processes of every rank with `status` (MPI_Abort): for an error on some ranks only,
  /// while others may be waiting in a collective.
  [[noreturn]] void abort(int status) const;

  /// Whether an MPI launcher (mpirun, mpiexec, srun --mpi=pmix) started this process: the variables
  /// it sets (OMPI_COMM_WORLD_SIZE, PMIX_RANK, PMI_RANK).
  static bool launched();

 private:
  std::shared_ptr<const ProcessGroup> world_;
};

}  // namespace mmrel::mc
