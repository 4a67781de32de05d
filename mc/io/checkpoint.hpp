#pragma once
// A crude run's checkpoint file: the reduced state (SamplerCheckpoint: the next block and the tally of
// the blocks before it) with what identifies the run, written atomically (temporary file, fsync,
// rename) and checked on reading (format, CRC-32 of the content, the run's identity), so that a resumed
// run is the interrupted one, bit for bit, or a clear error; never a wrong number.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "mmrel/mc/estimators/sampler.hpp"

namespace mmrel::mc {

/// What a resumed run must share with the run that wrote the checkpoint.
struct RunIdentity {
  std::uint32_t scenario_crc32 = 0;  ///< of the scenario text (the file's bytes, or the embedded default)
  std::string program_version;       ///< another version may sample other numbers
  Estimator estimator = Estimator::kCrude;
  std::uint64_t seed = 0, samples = 0, block_size = 0;
  std::string target;  ///< the stopping rule's quantity ("" without one)
  double target_rel_halfwidth = 0.0;
  double confidence = 0.0;
  /// What was sampled (--sampled-model): counts of the exact and the linear model must not be mixed.
  SampledModel sampled_model = SampledModel::kExact;

  /// "" when the two runs agree, else the first field that differs, as "seed: the checkpoint's 7, this
  /// run's 8".
  std::string differenceFrom(const RunIdentity& run) const;
};

/// The identity of a crude run of `scenario_text` with these sampler options (as runSampler uses them)
/// and seed.
RunIdentity runIdentityOf(std::string_view scenario_text, const SamplerOptions& options, std::uint64_t seed,
                          SampledModel sampled_model = SampledModel::kExact);

struct CheckpointFile {
  RunIdentity run;
  SamplerCheckpoint state;
};

/// The file's text: JSON, the tally's doubles as their IEEE bit patterns (exact), and a CRC-32 of the rest.
std::string checkpointText(const CheckpointFile& checkpoint);
/// Throws InputError naming `source` for text that is not a complete, intact checkpoint.
CheckpointFile parseCheckpoint(std::string_view text, const std::string& source);

/// Checks the files a checkpoint at `path` is written to (the file and its temporary) with
/// checkOutputPath (what: the option naming it). writeCheckpointFile checks them too; a front end
/// checks them before its run, so that the run does not fail at its first checkpoint.
void checkCheckpointPath(const std::string& what, const std::string& path,
                         std::span<const std::string> inputs = {});
/// Writes `path` atomically: a reader sees the old file or the new one, never a part. Throws InputError
/// naming the path and the system's reason when it cannot.
void writeCheckpointFile(const std::string& path, const CheckpointFile& checkpoint);
/// Throws InputError naming the path for a file that is missing, truncated or corrupted.
CheckpointFile readCheckpointFile(const std::string& path);

/// A digest (CRC-32) of what a run reads: the scenario's text and the bytes of the checkpoint it resumes
/// (`resume_path`; empty: none). The ranks of a spread run compare theirs (agreeOnSetup).
std::uint32_t inputsDigest(std::string_view scenario_text, const std::string& resume_path);

}  // namespace mmrel::mc
