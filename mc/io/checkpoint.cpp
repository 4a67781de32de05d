#include "mmrel/mc/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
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

// nlohmann converts -1 to 2^64 - 1 on get<std::uint64_t>(); a count or a bit pattern must be unsigned.
std::uint64_t unsignedOf(const json& value) {
  if (!value.is_number_unsigned()) throw InputError("expected an unsigned integer, got " + value.dump());
  return value.get<std::uint64_t>();
}

std::uint64_t unsignedAt(const json& object, const char* key) {
  return unsignedOf(object.at(key));
}

std::vector<std::uint64_t> countsAt(const json& object, const char* key) {
  std::vector<std::uint64_t> out;
  for (const json& v : object.at(key)) out.push_back(unsignedOf(v));
  return out;
}

std::vector<double> doublesAt(const json& object, const char* key) {
  std::vector<double> out;
  for (const json& b : object.at(key)) out.push_back(std::bit_cast<double>(unsignedOf(b)));
  return out;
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
            {"confidence_bits", std::bit_cast<std::uint64_t>(r.confidence)}}},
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

CheckpointFile fromContent(const json& j) {
  CheckpointFile c;
  const json& r = j.at("run");
  const std::uint64_t crc = unsignedAt(r, "scenario_crc32");
  if (crc > 0xffffffffu) throw InputError("scenario_crc32 is not a CRC-32: " + std::to_string(crc));
  c.run.scenario_crc32 = static_cast<std::uint32_t>(crc);
  c.run.program_version = r.at("program_version").get<std::string>();
  const std::string estimator = r.at("estimator").get<std::string>();
  const std::optional<Estimator> parsed = parseName<Estimator>(estimator);
  if (!parsed)
    throw InputError("estimator: must be " + nameList<Estimator>() + ", got \"" + estimator + "\"");
  c.run.estimator = *parsed;
  c.run.seed = unsignedAt(r, "seed");
  c.run.samples = unsignedAt(r, "samples");
  c.run.block_size = unsignedAt(r, "block_size");
  c.run.target = r.at("target").get<std::string>();
  c.run.target_rel_halfwidth = std::bit_cast<double>(unsignedAt(r, "target_rel_halfwidth_bits"));
  c.run.confidence = std::bit_cast<double>(unsignedAt(r, "confidence_bits"));
  c.state.next_block = unsignedAt(j, "next_block");
  const json& t = j.at("tally");
  Tally& tally = c.state.tally;
  tally.samples = unsignedAt(t, "samples");
  tally.component_failures = countsAt(t, "component_failures");
  tally.pair_failures = countsAt(t, "pair_failures");
  tally.system_failures = countsAt(t, "system_failures");
  tally.sum_g = doublesAt(t, "sum_g_bits");
  tally.sum_g2 = doublesAt(t, "sum_g2_bits");
  tally.sum_gg = doublesAt(t, "sum_gg_bits");
  if (t.contains("score_sum_bits")) {  // written since the sampled sensitivities
    tally.score_sum = doublesAt(t, "score_sum_bits");
    tally.score_sum2 = doublesAt(t, "score_sum2_bits");
  }
  return c;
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
        differs("confidence", confidence, run.confidence)}) {
    if (!d.empty()) return d;
  }
  return "";
}

RunIdentity runIdentityOf(std::string_view scenario_text, const SamplerOptions& options, std::uint64_t seed) {
  RunIdentity r;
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
  try {
    return fromContent(j);
  } catch (const json::exception& e) {
    throw InputError(broken + ": " + e.what());
  } catch (const InputError& e) {
    throw InputError(broken + ": " + e.what());
  }
}

void writeCheckpointFile(const std::string& path, const CheckpointFile& checkpoint) {
  const std::string text = checkpointText(checkpoint);
  const std::string temporary = path + ".tmp";
  // The rename would replace a device, a FIFO or a symbolic link at `path` by a regular file.
  checkOutputPath("checkpoint", path);
  checkOutputPath("checkpoint", temporary);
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

}  // namespace mmrel::mc
