// For fuzz targets of readers that take a path: the input bytes as a file, rewritten for every input.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace snnpilot::test {

/// Writes `data` to a per-process file in /tmp ending in `ext` and returns its path; the file is removed
/// when the fuzz run exits normally (a crash keeps it, beside libFuzzer's own copy of the input). Aborts
/// when it cannot write: a fuzz run that reads no input must not pass.
inline const std::string& fuzz_input_file(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string path = "/tmp/snnpilot_fuzz_" + std::to_string(::getpid()) + ext;
  // Registered after `path` is built, so the handler runs before `path` is destroyed.
  static const bool removed_at_exit = std::atexit([] { std::remove(path.c_str()); }) == 0;
  (void)removed_at_exit;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
  return path;
}

}  // namespace snnpilot::test
