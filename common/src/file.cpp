#include "snnpilot/common/file.hpp"

#include <filesystem>

#include "snnpilot/common/error.hpp"

namespace snnpilot::files {
namespace {
std::string mib(std::uintmax_t n) {
  return n >= (std::uintmax_t{1} << 20) ? std::to_string(n >> 20) + " MiB" : std::to_string(n) + " bytes";
}
}  // namespace

std::uintmax_t check_input_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw Error({path, 0}, "no such file (expected " + what + ")");
  if (fs::is_directory(st)) throw Error({path, 0}, "is a directory, not " + what);
  if (!fs::is_regular_file(st))
    throw Error({path, 0}, "is not a regular file (a device, pipe or socket, which may never end): " + what +
                               " is read from a file");
  const std::uintmax_t n = fs::file_size(path, ec);
  if (ec) throw Error({path, 0}, "cannot read its size: " + ec.message());
  if (n > max_bytes)
    throw Error({path, 0}, "is " + std::to_string(n) + " bytes, more than the " + mib(max_bytes) + " " +
                               what + " may have: not read");
  return n;
}

}  // namespace snnpilot::files
