#include "mmrel/mc/engine/tally.hpp"

#include "mmrel/mc/engine/detail/block_runner.hpp"

namespace mmrel::mc {

void Tally::reset(std::size_t components, std::size_t pairs, std::size_t systems, std::size_t scores) {
  samples = 0;
  score_sum.assign(scores, 0.0);
  score_sum2.assign(scores, 0.0);
  system_failures.assign(systems, 0);
  component_failures.assign(components, 0);
  pair_failures.assign(pairs, 0);
  sum_g.assign(components, 0.0);
  sum_g2.assign(components, 0.0);
  sum_gg.assign(pairs, 0.0);
}

void Tally::add(const Tally& o) {
  samples += o.samples;
  for (std::size_t i = 0; i < system_failures.size(); ++i) system_failures[i] += o.system_failures[i];
  for (std::size_t i = 0; i < component_failures.size(); ++i) {
    component_failures[i] += o.component_failures[i];
    sum_g[i] += o.sum_g[i];
    sum_g2[i] += o.sum_g2[i];
  }
  for (std::size_t i = 0; i < pair_failures.size(); ++i) {
    pair_failures[i] += o.pair_failures[i];
    sum_gg[i] += o.sum_gg[i];
  }
  for (std::size_t i = 0; i < score_sum.size(); ++i) {
    score_sum[i] += o.score_sum[i];
    score_sum2[i] += o.score_sum2[i];
  }
}

void appendBlockBytes(const Tally& t, std::vector<std::byte>& out) {
  appendBlockBytes(t.samples, out);
  for (const auto* counts : {&t.component_failures, &t.pair_failures, &t.system_failures})
    appendBlockBytes(*counts, out);
  for (const auto* sums : {&t.sum_g, &t.sum_g2, &t.sum_gg, &t.score_sum, &t.score_sum2})
    appendBlockBytes(*sums, out);
}

std::span<const std::byte> readBlockBytes(std::span<const std::byte> in, Tally& t) {
  in = readBlockBytes(in, t.samples);
  for (auto* counts : {&t.component_failures, &t.pair_failures, &t.system_failures})
    in = readBlockBytes(in, *counts);
  for (auto* sums : {&t.sum_g, &t.sum_g2, &t.sum_gg, &t.score_sum, &t.score_sum2})
    in = readBlockBytes(in, *sums);
  return in;
}

}  // namespace mmrel::mc
