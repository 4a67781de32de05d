// The files mmrel reads and writes: a FIFO, a directory or a socket is refused before it is opened
// (a FIFO would block), a path mmrel writes must be a regular file or not exist yet and must not be an
// input of the same run.
#include <gtest/gtest.h>

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "mmrel/core/io/input_file.hpp"
#include "test_support.hpp"

namespace mmrel {
namespace {

namespace fs = std::filesystem;

// A fresh folder of the test's own.
std::string folder(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / ("input_file_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string() + "/";
}

TEST(InputFile, OnlyRegularFilesAndCharacterDevicesAreRead) {
  const std::string dir = folder("read");
  std::ofstream(dir + "a.json") << "{}";
  EXPECT_EQ(readInputFile(dir + "a.json"), "{}");
  fs::create_symlink(dir + "a.json", dir + "link.json");  // a link to a regular file reads it
  EXPECT_EQ(readInputFile(dir + "link.json"), "{}");
  EXPECT_EQ(readInputFile("/dev/null"), "");
  ASSERT_EQ(::mkfifo((dir + "fifo").c_str(), 0600), 0);
  // Opened, the FIFO would block this test for ever (no writer): it is refused first.
  test::expectInputError([&] { readInputFile(dir + "fifo"); },
                         {dir + "fifo: a FIFO, not a file mmrel reads"});
  test::expectInputError([&] { readInputFile(dir); }, {"a directory, not a file mmrel reads"});
  test::expectInputError([&] { readInputFile(dir + "missing.json"); },
                         {"missing.json: cannot open the file"});
}

TEST(InputFile, OutputsAreRegularFilesOrNew) {
  const std::string dir = folder("write");
  EXPECT_NO_THROW(checkOutputPath("--json", dir + "new.json"));
  std::ofstream(dir + "old.json") << "{}";
  EXPECT_NO_THROW(checkOutputPath("--json", dir + "old.json"));  // overwriting a regular file is fine
  ASSERT_EQ(::mkfifo((dir + "fifo").c_str(), 0600), 0);
  fs::create_symlink(dir + "old.json", dir + "link.json");
  test::expectInputError([&] { checkOutputPath("--checkpoint", dir + "fifo"); },
                         {"--checkpoint " + dir + "fifo: a FIFO", "mmrel writes only regular files"});
  test::expectInputError([&] { checkOutputPath("--checkpoint", dir + "link.json"); }, {"a symbolic link"});
  test::expectInputError([&] { checkOutputPath("--json", "/dev/full"); }, {"/dev/full: a character device"});
  test::expectInputError([&] { checkOutputPath("--json", dir); }, {"a directory"});
  const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string socket_path = dir + "s";
  ASSERT_LT(socket_path.size(), sizeof address.sun_path);
  socket_path.copy(address.sun_path, socket_path.size());
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address), 0);
  test::expectInputError([&] { checkOutputPath("--json", socket_path); }, {"a socket"});
  ::close(fd);
}

TEST(InputFile, AnOutputMustNotBeAnInputOfTheRun) {
  const std::string dir = folder("same");
  std::ofstream(dir + "scenario.json") << "{}";
  const std::vector<std::string> inputs = {"", dir + "missing.json", dir + "scenario.json"};
  EXPECT_NO_THROW(checkOutputPath("--json", dir + "report.json", inputs));
  test::expectInputError([&] { checkOutputPath("--checkpoint", dir + "scenario.json", inputs); },
                         {"the same file as the run's input", "scenario.json"});
  // Another name of the same file: through a folder's "..", and a hard link.
  fs::create_directories(dir + "sub");
  test::expectInputError([&] { checkOutputPath("--json", dir + "sub/../scenario.json", inputs); },
                         {"the same file as the run's input"});
  fs::create_hard_link(dir + "scenario.json", dir + "hard.json");
  test::expectInputError([&] { checkOutputPath("--json", dir + "hard.json", inputs); },
                         {"the same file as the run's input"});
}

}  // namespace
}  // namespace mmrel
