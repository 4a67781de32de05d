#include "mmrel/mc/mpi/mpi.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <mpi.h>

namespace mmrel::mc {

namespace {

class MpiWorld final : public ProcessGroup {
 public:
  MpiWorld() {
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }

  // Sizes first (MPI_Allgather), then the bytes (MPI_Allgatherv). MPI's default error handler
  // aborts every rank on a communication error, so no rank waits for one that has failed.
  std::vector<std::vector<std::byte>> allGather(std::span<const std::byte> mine) const override {
    if (mine.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw std::length_error("allGather: " + std::to_string(mine.size()) + " bytes exceed MPI's int counts");
    const int count = static_cast<int>(mine.size());
    std::vector<int> counts(static_cast<std::size_t>(size_)), offsets(static_cast<std::size_t>(size_));
    MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
    long long total = 0;
    for (int k = 0; k < size_; ++k) {
      offsets[static_cast<std::size_t>(k)] = static_cast<int>(total);
      total += counts[static_cast<std::size_t>(k)];
    }
    if (total > std::numeric_limits<int>::max())
      throw std::length_error("allGather: " + std::to_string(total) + " bytes exceed MPI's int counts");
    std::vector<std::byte> all(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), count, MPI_BYTE, all.data(), counts.data(), offsets.data(), MPI_BYTE,
                   MPI_COMM_WORLD);
    std::vector<std::vector<std::byte>> parts;
    for (int k = 0; k < size_; ++k) {
      const auto begin = all.begin() + offsets[static_cast<std::size_t>(k)];
      parts.emplace_back(begin, begin + counts[static_cast<std::size_t>(k)]);
    }
    return parts;
  }

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace

MpiSession::MpiSession(int& argc, char**& argv) {
  int provided = 0;
  if (MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided) != MPI_SUCCESS)
    throw std::runtime_error("MPI_Init_thread failed");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw std::runtime_error("MPI: this MPI library does not support MPI_THREAD_FUNNELED");
  }
  world_ = std::make_shared<MpiWorld>();
}

MpiSession::~MpiSession() {
  world_.reset();
  MPI_Finalize();
}

void MpiSession::abort(int status) const {
  // The launcher forwards each rank's stderr asynchronously, and an abort right after the error message
  // can end it before the message arrives (seen once under load: the test saw no message). Flushed,
  // and a quarter second for the forwarding, so that the user reads why the run ended.
  std::cerr.flush();
  std::fflush(stderr);
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  MPI_Abort(MPI_COMM_WORLD, status);
  std::_Exit(status);  // MPI_Abort does not return; if it did, this process still ends
}

bool MpiSession::launched() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"}) {
    if (std::getenv(name) != nullptr) return true;
  }
  return false;
}

}  // namespace mmrel::mc
