#include "mmrel/mc/engine/run_control.hpp"

#include <string>

namespace mmrel::mc {

Validation RunControl::validationError() const {
  if (threads < 0) return ValidationError{"threads", "must be >= 0 (0: all cores)", std::to_string(threads)};
  return std::nullopt;
}

RunControl RunControl::withoutHooks() const {
  RunControl sub;
  sub.seed = seed;
  sub.threads = threads;
  sub.processes = processes;
  sub.interrupted = interrupted;
  return sub;
}

}  // namespace mmrel::mc
