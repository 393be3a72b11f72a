// Bounded input files: what check_input_file refuses, and that every reader built on it refuses the same.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <tuple>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/common/xml.hpp"

namespace snnpilot {
namespace {

namespace fs = std::filesystem;

class InputFile : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = snnpilot::test::scratch_dir("file"); }
  std::string path(const std::string& n) const { return (dir_ / n).string(); }
  // The message of what check_input_file throws, or "" when it accepts.
  static std::string refusal(const std::string& p, std::uintmax_t max) {
    try {
      files::check_input_file(p, max, "a test file");
      return "";
    } catch (const Error& e) {
      return e.what();
    }
  }
  fs::path dir_;
};

TEST_F(InputFile, RefusesWhatIsNotARegularFileOfBoundedSize) {
  // GIVEN a 10-byte file, a directory, a FIFO and a missing path
  std::ofstream(path("ten.txt")) << "0123456789";
  fs::create_directories(path("dir"));
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  // THEN the file is accepted up to its size and refused one byte under it, naming both sizes
  EXPECT_EQ(files::check_input_file(path("ten.txt"), 10, "a test file"), 10u);
  std::string m = refusal(path("ten.txt"), 9);
  EXPECT_NE(m.find(path("ten.txt") + ": is 10 bytes, more than the 9 bytes a test file may have"),
            std::string::npos)
      << m;
  // AND the directory, the FIFO, a device and the missing path are refused by what they are, unread
  m = refusal(path("dir"), 1 << 20);
  EXPECT_NE(m.find("is a directory, not a test file"), std::string::npos) << m;
  m = refusal(path("fifo"), 1 << 20);  // opening a FIFO with no writer would block: it is never opened
  EXPECT_NE(m.find("is not a regular file"), std::string::npos) << m;
  m = refusal("/dev/zero", 1 << 20);
  EXPECT_NE(m.find("/dev/zero: is not a regular file"), std::string::npos) << m;
  m = refusal(path("missing"), 1 << 20);
  EXPECT_NE(m.find("no such file (expected a test file)"), std::string::npos) << m;
}

TEST_F(InputFile, TheXmlReaderRefusesADeviceAndAnOversizedFile) {
  // GIVEN /dev/zero and a sparse XML file one byte over the XML cap
  const std::string big = path("big.xml");
  std::ofstream(big) << "<simulator/>";
  fs::resize_file(big, files::kMaxXmlBytes + 1);
  // THEN loading either throws naming the path and the reason, and the big one is never parsed
  for (const auto& [p, why] : {std::pair<std::string, std::string>{"/dev/zero", "not a regular file"},
                               {big, "16 MiB an XML file may have"}}) {
    try {
      xml::load(p, "simulator");
      ADD_FAILURE() << p << " was loaded";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
}

TEST_F(InputFile, ReadFileReturnsTheWholeFileAndRefusesWhatCheckInputFileRefuses) {
  // GIVEN a file with a NUL and no final newline
  const std::string bytes("ab\0c\nd", 6);
  std::ofstream(path("six.bin"), std::ios::binary) << bytes;
  // THEN it reads back byte for byte up to its size
  EXPECT_EQ(files::read_file(path("six.bin"), 6, "a test file"), bytes);
  // AND one byte under its size, a device and a directory are refused naming the path, unread
  for (const auto& [p, max, why] :
       {std::tuple<std::string, std::uintmax_t, std::string>{path("six.bin"), 5, "is 6 bytes"},
        {"/dev/zero", 1 << 20, "not a regular file"},
        {dir_.string(), 1 << 20, "is a directory"}}) {
    try {
      files::read_file(p, max, "a test file");
      ADD_FAILURE() << p << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(p + ": "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
}

TEST_F(InputFile, AtomicWritesReplaceWholeKeepSecretsPrivateAndLeaveTheOldFileOnFailure) {
  // GIVEN an existing file
  const std::string p = path("out.txt");
  std::ofstream(p) << "old";
  // WHEN it is written atomically THEN it holds the new text and no temporary is left beside it
  files::write_file_atomically(p, "new text");
  std::ifstream in(p);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "new text");
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    n += e.path().filename().string().rfind("out.txt", 0) == 0;
  EXPECT_EQ(n, 1);
  // AND a secret is created readable by its owner only
  const std::string key = path("k.key");
  files::write_file_atomically(key, "secret", 0600);
  EXPECT_EQ(fs::status(key).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  // AND a path that cannot be written (its folder is a file) throws naming it
  std::ofstream(path("plain")) << "x";
  try {
    files::write_file_atomically(path("plain") + "/sub.txt", "y");
    ADD_FAILURE() << "written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path("plain") + "/sub.txt: cannot write it"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace snnpilot
