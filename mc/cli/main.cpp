// mmrel: the command line of the verification engine. Subcommands parse options, call the library
// and render reports; they hold no math.
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <fcntl.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "commands/commands.hpp"
#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/engine/process_group.hpp"
#include "text/output.hpp"
#ifdef MMREL_WITH_MPI
#include "mmrel/mc/mpi/mpi.hpp"
#endif

namespace {

// The subcommand, with every error reported as "mmrel: error: ..." and exit status 1.
int runGuarded(CLI::App& app, const std::string& who, bool renders, bool& agreed) {
  try {
    const int status = mmrel::cli::runSelected(app);
    mmrel::cli::flushStandardOutput();
    return status;
  } catch (const mmrel::mc::AgreedFailure& e) {
    // Every rank has this error, and ends with it: rank 0 says it once.
    if (renders) std::cerr << ("mmrel: error: " + std::string(e.what()) + "\n") << std::flush;
    agreed = true;
    return 1;
  } catch (const std::exception& e) {
    // One write: under mpirun, other ranks' and mpirun's own lines must not split it.
    std::cerr << (who + ": error: " + e.what() + "\n") << std::flush;
  }
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
#ifdef MMREL_WITH_MPI
  // Started by mpirun or srun: the ranks spread `mmrel run`'s samples (mmrel/mc/mpi.hpp).
  std::optional<mmrel::mc::MpiSession> mpi;
  if (mmrel::mc::MpiSession::launched()) {
    try {
      mpi.emplace(argc, argv);
    } catch (const std::exception& e) {
      std::cerr << "mmrel: error: " << e.what() << "\n";
      return 1;
    }
    mmrel::cli::setProcessGroup(mpi->world());
  }
#endif
  int rank = 0;
#ifdef MMREL_WITH_MPI
  if (mpi) rank = mpi->world()->rank();
#endif
  CLI::App app{
      "mmrel: kinematic reliability of multi-manipulator systems, analytic bounds verified by Monte Carlo"};
  app.set_version_flag("--version", std::string("mmrel ") + MMREL_VERSION);
  app.require_subcommand(1);
  mmrel::cli::registerCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help, --version and usage errors: every rank parsed the same arguments; rank 0 prints.
    std::ostringstream quiet;
    const int code = rank == 0 ? app.exit(e) : app.exit(e, quiet, quiet);
    return code == 0 ? 0 : 2;  // bad usage
  }
  // A closed stdout (>&-) loses the report, and a file opened later would take its descriptor.
  if (fcntl(STDOUT_FILENO, F_GETFD) == -1) {
    std::cerr << "mmrel: error: standard output is closed; the report would be lost\n";
    return 1;
  }
  std::string who = "mmrel";
#ifdef MMREL_WITH_MPI
  if (mpi && mpi->world()->size() > 1) who += " (rank " + std::to_string(rank) + ")";
  bool agreed = false;  // every rank failed alike (AgreedFailure): all end with status 1, no abort
  const int status = runGuarded(app, who, rank == 0, agreed);
  // An error on some ranks while others may wait in a collective: end every rank's process.
  if (status == 1 && !agreed && mpi && mpi->world()->size() > 1) mpi->abort(status);
  return status;
#else
  bool agreed = false;
  return runGuarded(app, who, true, agreed);
#endif
}
