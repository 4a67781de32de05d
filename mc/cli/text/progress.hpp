#pragma once
// A progress bar with rate and ETA on stderr, shown only when stderr is a terminal.
#include "mmrel/mc/estimators/sampler.hpp"

namespace mmrel::cli {

class ProgressBar {
 public:
  /// Enabled when `wanted` and stderr is a terminal.
  explicit ProgressBar(bool wanted);
  bool enabled() const { return enabled_; }
  void update(const mc::SamplerProgress& progress);
  /// Clears the line.
  void finish();

 private:
  bool enabled_ = false;
  bool drawn_ = false;
};

}  // namespace mmrel::cli
