// libFuzzer harness: the `mmrel run --resume` checkpoint file. An accepted file must be intact: its
// text written again parses to the same text (the reader accepted nothing it would not write). Each
// input is read twice: as it is (the CRC-32 refuses nearly every mutation), and, when it is a JSON
// object, with its CRC made right, so that the checks of the fields behind the CRC are fuzzed too.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include <boost/crc.hpp>
#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"
#include "mmrel/mc/io/checkpoint.hpp"

namespace {

void checkRoundTrip(std::string_view text) {
  try {
    const mmrel::mc::CheckpointFile c = mmrel::mc::parseCheckpoint(text, "fuzz");
    const std::string again = mmrel::mc::checkpointText(c);
    const mmrel::mc::CheckpointFile back = mmrel::mc::parseCheckpoint(again, "fuzz (written again)");
    if (mmrel::mc::checkpointText(back) != again || !back.run.differenceFrom(c.run).empty()) std::abort();
  } catch (const mmrel::InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 65536) return -1;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  checkRoundTrip(text);
  nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) return 0;
  j.erase("crc32");
  boost::crc_32_type crc;
  const std::string content = j.dump();
  crc.process_bytes(content.data(), content.size());
  j["crc32"] = crc.checksum();
  checkRoundTrip(j.dump());
  return 0;
}
