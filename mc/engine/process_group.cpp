#include "mmrel/mc/engine/process_group.hpp"

#include <cstring>
#include <map>
#include <optional>
#include <string_view>

namespace mmrel::mc {

namespace {

// One process's setup: [digest (4 bytes)][failed (1 byte)][message].
std::vector<std::byte> setupMessage(std::uint32_t inputs, const std::string* failure) {
  std::vector<std::byte> bytes(5);
  std::memcpy(bytes.data(), &inputs, 4);
  bytes[4] = std::byte{failure != nullptr ? std::uint8_t{1} : std::uint8_t{0}};
  if (failure != nullptr) {
    const auto* text = reinterpret_cast<const std::byte*>(failure->data());
    bytes.insert(bytes.end(), text, text + failure->size());
  }
  return bytes;
}

std::string messageOf(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "an unknown error";
  }
}

std::string ranksText(const std::vector<int>& ranks) {
  std::string text = ranks.size() == 1 ? "rank " : "ranks ";
  for (std::size_t i = 0; i < ranks.size(); ++i) text += (i == 0 ? "" : ", ") + std::to_string(ranks[i]);
  return text;
}

}  // namespace

void agreeOnSetup(const ProcessGroup* group, std::uint32_t inputs, const std::exception_ptr& error) {
  if (group == nullptr || group->size() == 1) {
    if (error) std::rethrow_exception(error);
    return;
  }
  const std::string mine = error ? messageOf(error) : std::string();
  const std::vector<std::vector<std::byte>> all =
      group->allGather(setupMessage(inputs, error ? &mine : nullptr));
  std::map<std::string, std::vector<int>> failures;  // message -> ranks, in rank order
  std::vector<int> other_inputs;
  std::optional<int> reference;  // the first process that set up
  std::uint32_t first = 0;
  for (int k = 0; k < group->size(); ++k) {
    const std::vector<std::byte>& part = all[static_cast<std::size_t>(k)];
    if (part[4] != std::byte{0}) {  // a failed process's digest covers what it read before it failed
      failures[std::string(reinterpret_cast<const char*>(part.data()) + 5, part.size() - 5)].push_back(k);
      continue;
    }
    std::uint32_t digest = 0;
    std::memcpy(&digest, part.data(), 4);
    if (!reference) {
      reference = k;
      first = digest;
    }
    if (digest != first) other_inputs.push_back(k);
  }
  if (failures.size() == 1 && failures.begin()->second.size() == all.size())
    throw AgreedFailure(failures.begin()->first);
  std::string text;
  for (const auto& [message, ranks] : failures)
    text += (text.empty() ? "" : "; ") + ranksText(ranks) + ": " + message;
  if (!other_inputs.empty())
    text += (text.empty() ? "" : "; ") + ranksText(other_inputs) + " read other inputs than rank " +
            std::to_string(*reference) + " (the scenario or the --resume checkpoint differs)";
  if (!text.empty()) throw AgreedFailure(text);
}

void agreeOnOutcome(const ProcessGroup* group, const std::exception_ptr& error) {
  agreeOnSetup(group, 0, error);  // one digest for all: only the failures count
}

}  // namespace mmrel::mc
