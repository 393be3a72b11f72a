// For fuzz targets of readers that take a path: the input bytes as a file, rewritten for every input.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace snnpilot::test {

/// Writes `data` to a per-process file in /tmp ending in `ext` and returns its path. Aborts when it
/// cannot: a fuzz run that reads no input must not pass.
inline const std::string& fuzz_input_file(const std::uint8_t* data, std::size_t size, const char* ext) {
  static const std::string path = "/tmp/snnpilot_fuzz_" + std::to_string(::getpid()) + ext;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
  return path;
}

}  // namespace snnpilot::test
