// The folders a test writes its files to, and their removal.
//
// Every test process keeps its files under one root, <tmp>/snnpilot_test_<pid>. The root is removed when
// the process exits, unless a test failed (its files are then kept for inspection: the failure's message
// names them) or SNNPILOT_KEEP_TEST_FILES is set. ctest runs each test in a process of its own, so a
// passing `make test` leaves nothing behind in the temporary directory.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace snnpilot::test {

namespace detail {
// Heap-held and never freed, so that the exit handler can still read it after static destructors ran.
inline const std::filesystem::path* scratch_root_path = nullptr;
inline pid_t scratch_root_owner = 0;

inline void remove_scratch_root() {
  if (scratch_root_path == nullptr || ::getpid() != scratch_root_owner) return;  // e.g. a forked child
  if (std::getenv("SNNPILOT_KEEP_TEST_FILES") != nullptr) return;
  if (!::testing::UnitTest::GetInstance()->Passed()) return;
  std::error_code ec;
  std::filesystem::remove_all(*scratch_root_path, ec);
}
}  // namespace detail

/// <tmp>/snnpilot_test_<pid>, created on first use; removed at exit as the header comment says.
inline const std::filesystem::path& scratch_root() {
  static const std::filesystem::path& root = *[] {
    detail::scratch_root_owner = ::getpid();
    detail::scratch_root_path =
        new std::filesystem::path(std::filesystem::temp_directory_path() /
                                  ("snnpilot_test_" + std::to_string(detail::scratch_root_owner)));
    std::filesystem::create_directories(*detail::scratch_root_path);
    std::atexit(detail::remove_scratch_root);
    return detail::scratch_root_path;
  }();
  return root;
}

/// An empty folder scratch_root()/name (whatever an earlier test of the process left there removed).
inline std::filesystem::path scratch_dir(const std::string& name) {
  const auto d = scratch_root() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The path of `name` in the folder scratch_root()/folder, which is created if missing and otherwise kept.
inline std::filesystem::path scratch_file(const std::string& folder, const std::string& name) {
  const auto d = scratch_root() / folder;
  std::filesystem::create_directories(d);
  return d / name;
}

}  // namespace snnpilot::test
