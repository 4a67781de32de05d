#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace mmrel::cli {

ProgressBar::ProgressBar(bool wanted) : enabled_(wanted && isatty(STDERR_FILENO) == 1) {}

void ProgressBar::update(const mc::SamplerProgress& p) {
  if (!enabled_ || p.samples_planned == 0) return;
  const double fraction = static_cast<double>(p.samples_done) / static_cast<double>(p.samples_planned);
  const double rate = p.seconds > 0 ? static_cast<double>(p.samples_done) / p.seconds : 0.0;
  const double eta = rate > 0 ? static_cast<double>(p.samples_planned - p.samples_done) / rate : 0.0;
  constexpr int width = 30;
  char bar[width + 1];
  const int filled = static_cast<int>(fraction * width);
  for (int i = 0; i < width; ++i) bar[i] = i < filled ? '#' : '.';
  bar[width] = '\0';
  std::fprintf(stderr, "\r[%s] %5.1f%%  %.3g %s/s  ETA %.1f s ", bar, 100.0 * fraction, rate, p.unit, eta);
  std::fflush(stderr);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r%80s\r", "");
  std::fflush(stderr);
}

}  // namespace mmrel::cli
