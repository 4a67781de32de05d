#include "mmrel/core/io/input_file.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <system_error>
#include <vector>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "mmrel/core/base/error.hpp"

namespace mmrel {

namespace {

// What a file that is not a regular file is, for a message.
const char* kindOf(std::filesystem::file_type type) {
  using std::filesystem::file_type;
  switch (type) {
    case file_type::directory:
      return "a directory";
    case file_type::symlink:
      return "a symbolic link";
    case file_type::block:
      return "a block device";
    case file_type::character:
      return "a character device";
    case file_type::fifo:
      return "a FIFO";
    case file_type::socket:
      return "a socket";
    default:
      return "not a regular file";
  }
}

// The directory a new output file `path` goes to exists and takes files: checked before a run, so that
// a mistyped directory is not found only when the report is written (after the samples, and under
// mpirun on one rank while the others have finished).
void checkOutputDirectory(const std::string& what, const std::string& path) {
  std::filesystem::path directory = std::filesystem::path(path).parent_path();
  if (directory.empty()) directory = ".";
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(directory, error);
  if (!std::filesystem::exists(status))
    throw InputError(what + " " + path + ": the directory " + directory.string() + " does not exist");
  if (!std::filesystem::is_directory(status))
    throw InputError(what + " " + path + ": " + directory.string() + " is not a directory");
  if (::access(directory.c_str(), W_OK | X_OK) != 0)
    throw InputError(what + " " + path + ": the directory " + directory.string() + " is not writable");
}

}  // namespace

std::string readInputFile(const std::string& path, std::size_t max_bytes) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::exists(status)) throw InputError(path + ": cannot open the file (it does not exist)");
  // A FIFO would block the open until a writer comes; character devices (/dev/null, /dev/zero) are
  // read and refused by what they hold.
  if (status.type() != std::filesystem::file_type::regular &&
      status.type() != std::filesystem::file_type::character)
    throw InputError(path + ": " + kindOf(status.type()) + ", not a file mmrel reads");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file");
  std::string text(max_bytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  const auto got = static_cast<std::size_t>(in.gcount());
  if (got > max_bytes) {
    throw InputError(path + ": larger than " + std::to_string(max_bytes >> 20) +
                     " MiB, not a file mmrel reads (a device, or the wrong path?)");
  }
  text.resize(got);
  return text;
}

namespace {

// A SAX pass that tracks the JSON pointer of the current value, the keys of every open object and
// the depth. Values themselves are not stored.
class StructureCheck : public nlohmann::json::json_sax_t {
 public:
  explicit StructureCheck(const std::string& source) : source_(source) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(true); }
  bool start_array(std::size_t) override { return open(false); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& name) override {
    Frame& f = frames_.back();
    f.segment = name;
    if (!f.keys.insert(name).second) fail("duplicate key (its first value would be silently replaced)");
    return true;
  }
  bool parse_error(std::size_t, const std::string& token, const nlohmann::json::exception& e) override {
    // 406: a number that overflows a double (1e999); nlohmann's own message names no place.
    constexpr int kNumberOverflow = 406;
    if (e.id == kNumberOverflow) {
      value();
      fail("the number " + token + " is beyond the range of a double (about 1.8e308)");
    }
    return false;  // otherwise malformed: the parser proper reports it with its position
  }

 private:
  struct Frame {
    bool object = false;
    std::set<std::string> keys;
    std::string segment;    // the current key
    std::size_t index = 0;  // the next array element
  };

  // Every value inside an array advances its index (containers too, when they open).
  bool value() {
    if (!frames_.empty() && !frames_.back().object)
      frames_.back().segment = std::to_string(frames_.back().index++);
    return true;
  }
  bool open(bool object) {
    value();
    if (static_cast<int>(frames_.size()) >= kMaxJsonDepth)
      fail("nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    frames_.push_back({object, {}, {}, 0});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
  [[noreturn]] void fail(const std::string& what) const {
    std::string pointer;
    for (const Frame& f : frames_) pointer += "/" + f.segment;
    throw InputError(source_ + ": " + (pointer.empty() ? "/" : pointer) + ": " + what);
  }

  const std::string& source_;
  std::vector<Frame> frames_;
};

}  // namespace

void checkJsonStructure(std::string_view text, const std::string& source) {
  StructureCheck check(source);
  nlohmann::json::sax_parse(text.begin(), text.end(), &check);
}

Eigen::MatrixXd parseMatrixJson(std::string_view text, const std::string& source, std::size_t m) {
  using nlohmann::json;
  // A value in an error message: its first 60 characters, invalid UTF-8 replaced.
  auto shown = [](const json& value) {
    return value.dump(-1, ' ', false, json::error_handler_t::replace).substr(0, 60);
  };
  checkJsonStructure(text, source);
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw InputError(source + ": malformed JSON: " + e.what());
  }
  if (!j.is_array() || j.size() != m) {
    throw InputError(source + ": expected an array of " + std::to_string(m) + " rows, got " + shown(j));
  }
  Eigen::MatrixXd r(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(m));
  for (std::size_t i = 0; i < m; ++i) {
    if (!j[i].is_array() || j[i].size() != m) {
      throw InputError(source + ": row " + std::to_string(i) + " must have " + std::to_string(m) +
                       " numbers, got " + shown(j[i]));
    }
    for (std::size_t k = 0; k < m; ++k) {
      if (!j[i][k].is_number()) {
        throw InputError(source + ": entry [" + std::to_string(i) + "][" + std::to_string(k) +
                         "] must be a number, got " + shown(j[i][k]));
      }
      r(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = j[i][k].get<double>();
    }
  }
  return r;
}

void checkOutputPath(const std::string& what, const std::string& path, std::span<const std::string> inputs) {
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::symlink_status(path, error);
  if (!std::filesystem::exists(status)) {
    checkOutputDirectory(what, path);
    return;
  }
  if (status.type() != std::filesystem::file_type::regular) {
    throw InputError(what + " " + path + ": " + kindOf(status.type()) +
                     ", which writing would replace or block on; mmrel writes only regular files");
  }
  for (const std::string& input : inputs) {
    if (input.empty() || !std::filesystem::equivalent(path, input, error)) continue;
    throw InputError(what + " " + path + ": the same file as the run's input " + input +
                     ", which writing would overwrite");
  }
}

}  // namespace mmrel
