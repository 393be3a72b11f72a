// Helpers shared by the pipeline tests: a fresh temporary folder and a whole file as a string.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include "scratch.hpp"

namespace snnpilot::pipeline::testing {

/// An empty folder under the system's temporary directory, unique to this process.
inline std::filesystem::path fresh_dir(const std::string& name) {
  return snnpilot::test::scratch_dir(name);
}

inline std::string read(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace snnpilot::pipeline::testing
