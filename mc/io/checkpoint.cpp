#include "mmrel/mc/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <boost/crc.hpp>
#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/core/io/input_file.hpp"

#ifndef MMREL_VERSION
#define MMREL_VERSION "unknown"
#endif

namespace mmrel::mc {

namespace {

using nlohmann::json;

constexpr const char* kFormat = "mmrel-checkpoint-1";

std::uint32_t crc32(std::string_view bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

// Doubles as their bit patterns: the resumed tally is the interrupted one to the last bit.
json bitsOf(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(std::bit_cast<std::uint64_t>(v));
  return out;
}

// Each value is read with its field's name (run.seed, tally.component_failures[2]) for the message.
const json& fieldOf(const json& object, const std::string& path, const char* key) {
  if (!object.is_object() || !object.contains(key)) throw InputError(path + key + ": missing");
  return object.at(key);
}

// nlohmann converts -1 to 2^64 - 1 on get<std::uint64_t>(); a count or a bit pattern must be unsigned.
std::uint64_t unsignedOf(const json& value, const std::string& field) {
  if (!value.is_number_unsigned())
    throw InputError(field + ": expected an unsigned integer, got " + value.dump());
  return value.get<std::uint64_t>();
}

std::uint64_t unsignedAt(const json& object, const std::string& path, const char* key) {
  return unsignedOf(fieldOf(object, path, key), path + key);
}

std::string textAt(const json& object, const std::string& path, const char* key) {
  const json& v = fieldOf(object, path, key);
  if (!v.is_string()) throw InputError(path + key + ": expected a string, got " + v.dump());
  return v.get<std::string>();
}

const json& arrayAt(const json& object, const std::string& path, const char* key) {
  const json& v = fieldOf(object, path, key);
  if (!v.is_array()) throw InputError(path + key + ": expected an array, got " + v.dump());
  return v;
}

std::vector<std::uint64_t> countsAt(const json& object, const std::string& path, const char* key) {
  std::vector<std::uint64_t> out;
  const json& values = arrayAt(object, path, key);
  for (std::size_t i = 0; i < values.size(); ++i)
    out.push_back(unsignedOf(values[i], path + key + "[" + std::to_string(i) + "]"));
  return out;
}

// Sums as bit patterns; a sum that is not a finite number is no sum of finite samples.
std::vector<double> sumsAt(const json& object, const std::string& path, const char* key) {
  std::vector<double> out;
  const json& values = arrayAt(object, path, key);
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string field = path + key + "[" + std::to_string(i) + "]";
    const double v = std::bit_cast<double>(unsignedOf(values[i], field));
    if (!std::isfinite(v)) throw InputError(field + ": not a finite number (" + formatValue(v) + ")");
    out.push_back(v);
  }
  return out;
}

// A forged or foreign key is refused, not skipped.
void allowOnly(const json& object, const std::string& path, std::initializer_list<const char*> keys) {
  for (const auto& item : object.items()) {
    bool known = false;
    for (const char* key : keys) known = known || item.key() == key;
    if (!known) throw InputError(path + item.key() + ": not a key of an mmrel checkpoint");
  }
}

json contentOf(const CheckpointFile& c) {
  const RunIdentity& r = c.run;
  const Tally& t = c.state.tally;
  return {{"format", kFormat},
          {"run",
           {{"scenario_crc32", r.scenario_crc32},
            {"program_version", r.program_version},
            {"estimator", toString(r.estimator)},
            {"seed", r.seed},
            {"samples", r.samples},
            {"block_size", r.block_size},
            {"target", r.target},
            {"target_rel_halfwidth_bits", std::bit_cast<std::uint64_t>(r.target_rel_halfwidth)},
            {"confidence_bits", std::bit_cast<std::uint64_t>(r.confidence)},
            {"sampled_model", toString(r.sampled_model)}}},
          {"next_block", c.state.next_block},
          {"tally",
           {{"samples", t.samples},
            {"component_failures", t.component_failures},
            {"pair_failures", t.pair_failures},
            {"system_failures", t.system_failures},
            {"sum_g_bits", bitsOf(t.sum_g)},
            {"sum_g2_bits", bitsOf(t.sum_g2)},
            {"sum_gg_bits", bitsOf(t.sum_gg)},
            {"score_sum_bits", bitsOf(t.score_sum)},
            {"score_sum2_bits", bitsOf(t.score_sum2)}}}};
}

RunIdentity runOf(const json& j) {
  const json& r = fieldOf(j, "", "run");
  allowOnly(r, "run.",
            {"scenario_crc32", "program_version", "estimator", "seed", "samples", "block_size", "target",
             "target_rel_halfwidth_bits", "confidence_bits", "sampled_model"});
  RunIdentity run;
  const std::uint64_t crc = unsignedAt(r, "run.", "scenario_crc32");
  if (crc > 0xffffffffu) throw InputError("run.scenario_crc32: not a CRC-32: " + std::to_string(crc));
  run.scenario_crc32 = static_cast<std::uint32_t>(crc);
  run.program_version = textAt(r, "run.", "program_version");
  const std::string estimator = textAt(r, "run.", "estimator");
  const std::optional<Estimator> parsed = parseName<Estimator>(estimator);
  if (!parsed)
    throw InputError("run.estimator: must be " + nameList<Estimator>() + ", got \"" + estimator + "\"");
  run.estimator = *parsed;
  run.seed = unsignedAt(r, "run.", "seed");
  run.samples = unsignedAt(r, "run.", "samples");
  run.block_size = unsignedAt(r, "run.", "block_size");
  if (run.block_size == 0) throw InputError("run.block_size: must be at least 1, got 0");
  run.target = textAt(r, "run.", "target");
  run.target_rel_halfwidth = std::bit_cast<double>(unsignedAt(r, "run.", "target_rel_halfwidth_bits"));
  run.confidence = std::bit_cast<double>(unsignedAt(r, "run.", "confidence_bits"));
  if (r.contains("sampled_model")) {  // absent from the checkpoints written before --sampled-model: exact
    const std::string model = textAt(r, "run.", "sampled_model");
    const std::optional<SampledModel> parsed_model = parseName<SampledModel>(model);
    if (!parsed_model)
      throw InputError("run.sampled_model: must be " + nameList<SampledModel>() + ", got \"" + model + "\"");
    run.sampled_model = *parsed_model;
  }
  return run;
}

Tally tallyOf(const json& j) {
  const json& t = fieldOf(j, "", "tally");
  allowOnly(t, "tally.",
            {"samples", "component_failures", "pair_failures", "system_failures", "sum_g_bits", "sum_g2_bits",
             "sum_gg_bits", "score_sum_bits", "score_sum2_bits"});
  Tally tally;
  tally.samples = unsignedAt(t, "tally.", "samples");
  tally.component_failures = countsAt(t, "tally.", "component_failures");
  tally.pair_failures = countsAt(t, "tally.", "pair_failures");
  tally.system_failures = countsAt(t, "tally.", "system_failures");
  tally.sum_g = sumsAt(t, "tally.", "sum_g_bits");
  tally.sum_g2 = sumsAt(t, "tally.", "sum_g2_bits");
  tally.sum_gg = sumsAt(t, "tally.", "sum_gg_bits");
  if (t.contains("score_sum_bits") || t.contains("score_sum2_bits")) {  // since the sampled sensitivities
    tally.score_sum = sumsAt(t, "tally.", "score_sum_bits");
    tally.score_sum2 = sumsAt(t, "tally.", "score_sum2_bits");
  }
  return tally;
}

// What any run's tally satisfies: as many sums as counts, no more failures than samples, no negative
// sum of squares, and the samples the blocks before next_block hold.
void checkConsistent(const CheckpointFile& c) {
  const Tally& t = c.state.tally;
  const auto count = [](std::size_t n) { return std::to_string(n); };
  if (t.sum_g.size() != t.component_failures.size() || t.sum_g2.size() != t.component_failures.size())
    throw InputError("tally.sum_g_bits / sum_g2_bits: " + count(t.sum_g.size()) + " / " +
                     count(t.sum_g2.size()) + " sums for " + count(t.component_failures.size()) +
                     " components");
  if (t.sum_gg.size() != t.pair_failures.size())
    throw InputError("tally.sum_gg_bits: " + count(t.sum_gg.size()) + " sums for " +
                     count(t.pair_failures.size()) + " pairs");
  if (t.score_sum.size() != t.score_sum2.size())
    throw InputError("tally.score_sum2_bits: " + count(t.score_sum2.size()) + " sums beside " +
                     count(t.score_sum.size()) + " in score_sum_bits");
  const std::pair<const char*, const std::vector<std::uint64_t>*> counts[] = {
      {"component_failures", &t.component_failures},
      {"pair_failures", &t.pair_failures},
      {"system_failures", &t.system_failures}};
  for (const auto& [name, values] : counts) {
    for (std::size_t i = 0; i < values->size(); ++i) {
      if ((*values)[i] > t.samples)
        throw InputError(std::string("tally.") + name + "[" + count(i) +
                         "]: " + std::to_string((*values)[i]) + " failures in " + std::to_string(t.samples) +
                         " samples (tally.samples)");
    }
  }
  for (std::size_t i = 0; i < t.sum_g2.size(); ++i) {
    if (t.sum_g2[i] < 0.0)
      throw InputError("tally.sum_g2_bits[" + count(i) + "]: a sum of squares below 0 (" +
                       formatValue(t.sum_g2[i]) + ")");
  }
  const std::uint64_t blocks = c.run.samples / c.run.block_size + (c.run.samples % c.run.block_size != 0);
  if (c.state.next_block > blocks)
    throw InputError("next_block: " + std::to_string(c.state.next_block) + " is beyond the run's " +
                     std::to_string(blocks) + " blocks (run.samples / run.block_size)");
  const std::uint64_t held = std::min(c.run.samples, c.state.next_block * c.run.block_size);
  if (t.samples != held)
    throw InputError("tally.samples: " + std::to_string(t.samples) + ", but next_block " +
                     std::to_string(c.state.next_block) + " blocks of run.block_size " +
                     std::to_string(c.run.block_size) + " hold " + std::to_string(held));
}

CheckpointFile fromContent(const json& j) {
  allowOnly(j, "", {"format", "run", "next_block", "tally"});
  CheckpointFile c;
  c.run = runOf(j);
  c.state.next_block = unsignedAt(j, "", "next_block");
  c.state.tally = tallyOf(j);
  checkConsistent(c);
  return c;
}

// Where a checkpoint is written before it is renamed over `path`.
std::string temporaryOf(const std::string& path) {
  return path + ".tmp";
}

std::string systemError(const std::string& what, const std::string& path) {
  return "checkpoint " + path + ": " + what + ": " + std::strerror(errno);
}

// "text", appended piecewise (GCC 12 warns, wrongly, of an overlapping memcpy in "\"" + s + "\"").
std::string inQuotes(std::string_view text) {
  std::string q;
  q.reserve(text.size() + 2);
  q.append(1, '"').append(text).append(1, '"');
  return q;
}

}  // namespace

std::string RunIdentity::differenceFrom(const RunIdentity& run) const {
  auto differs = [](const char* field, const auto& mine, const auto& theirs) -> std::string {
    if (mine == theirs) return "";
    auto text = [](const auto& v) {
      if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>)
        return inQuotes(v);
      else if constexpr (std::is_enum_v<std::decay_t<decltype(v)>>)
        return inQuotes(toString(v));
      else if constexpr (std::is_floating_point_v<std::decay_t<decltype(v)>>)
        return formatValue(v);
      else
        return std::to_string(v);
    };
    return std::string(field) + ": the checkpoint's " + text(mine) + ", this run's " + text(theirs);
  };
  for (const std::string& d :
       {differs("scenario (CRC-32 of its text)", scenario_crc32, run.scenario_crc32),
        differs("program_version", program_version, run.program_version),
        differs("estimator", estimator, run.estimator), differs("seed", seed, run.seed),
        differs("samples", samples, run.samples), differs("block_size", block_size, run.block_size),
        differs("target", target, run.target),
        differs("target_rel_halfwidth", target_rel_halfwidth, run.target_rel_halfwidth),
        differs("confidence", confidence, run.confidence),
        differs("sampled_model", sampled_model, run.sampled_model)}) {
    if (!d.empty()) return d;
  }
  return "";
}

RunIdentity runIdentityOf(std::string_view scenario_text, const SamplerOptions& options, std::uint64_t seed,
                          SampledModel sampled_model) {
  RunIdentity r;
  r.sampled_model = sampled_model;
  r.scenario_crc32 = crc32(scenario_text);
  r.program_version = MMREL_VERSION;
  r.seed = seed;
  r.samples = options.samples;
  r.block_size = options.block_size;
  r.target = options.target_rel_halfwidth > 0.0 ? options.target : "";
  r.target_rel_halfwidth = options.target_rel_halfwidth;
  r.confidence = options.confidence;
  return r;
}

std::string checkpointText(const CheckpointFile& checkpoint) {
  json j = contentOf(checkpoint);
  j["crc32"] = crc32(j.dump());
  return j.dump() + "\n";
}

CheckpointFile parseCheckpoint(std::string_view text, const std::string& source) {
  const std::string broken =
      "checkpoint " + source + ": not a complete mmrel checkpoint (truncated or corrupted)";
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(broken + ": " + e.what());
  }
  const auto format = j.is_object() ? j.find("format") : j.end();  // value() throws on a non-string
  if (format == j.end() || !format->is_string() || format->get<std::string>() != kFormat)
    throw InputError(broken + ": no \"format\": \"" + kFormat + "\"");
  if (!j.contains("crc32") || !j["crc32"].is_number_unsigned()) throw InputError(broken + ": no crc32");
  const auto stored = j["crc32"].get<std::uint64_t>();
  j.erase("crc32");
  if (stored != crc32(j.dump())) throw InputError(broken + ": its CRC-32 does not match its content");
  try {  // its CRC holds: what is wrong now was written so (a forged or foreign file), field by field
    return fromContent(j);
  } catch (const json::exception& e) {
    throw InputError("checkpoint " + source + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError("checkpoint " + source + ": " + e.what());
  }
}

void checkCheckpointPath(const std::string& what, const std::string& path,
                         std::span<const std::string> inputs) {
  // The rename would replace a device, a FIFO or a symbolic link at `path` by a regular file.
  checkOutputPath(what, path, inputs);
  checkOutputPath(what, temporaryOf(path), inputs);
}

void writeCheckpointFile(const std::string& path, const CheckpointFile& checkpoint) {
  const std::string text = checkpointText(checkpoint);
  checkCheckpointPath("checkpoint", path);
  const std::string temporary = temporaryOf(path);
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) throw InputError(systemError("cannot create " + temporary, path));
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string error = systemError("cannot write " + temporary, path);
      ::close(fd);
      throw InputError(error);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw InputError(systemError("cannot flush " + temporary, path));
  if (std::rename(temporary.c_str(), path.c_str()) != 0)
    throw InputError(systemError("cannot rename " + temporary, path));
}

CheckpointFile readCheckpointFile(const std::string& path) {
  return parseCheckpoint(readInputFile(path), path);
}

std::uint32_t inputsDigest(std::string_view scenario_text, const std::string& resume_path) {
  boost::crc_32_type crc;
  crc.process_bytes(scenario_text.data(), scenario_text.size());
  if (!resume_path.empty()) {
    const std::string checkpoint = readInputFile(resume_path);
    crc.process_bytes(checkpoint.data(), checkpoint.size());
  }
  return crc.checksum();
}

}  // namespace mmrel::mc
