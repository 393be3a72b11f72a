#include "snnpilot/common/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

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

std::string read_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  check_input_file(path, max_bytes, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error({path, 0}, std::string("cannot open it: ") + std::strerror(errno));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error({path, 0}, "reading it failed");
  return text;
}

void write_file_atomically(const std::string& path, std::string_view bytes, unsigned mode) {
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, static_cast<mode_t>(mode));
  if (fd < 0)
    throw Error({path, 0}, std::string("cannot write it: ") + std::strerror(errno) +
                               " (check that its folder exists and is writable)");
  const auto fail = [&](const std::string& what) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    ::unlink(tmp.c_str());
    throw Error({path, 0}, what + ": " + why + "; the file is left as it was");
  };
  for (std::size_t at = 0; at < bytes.size();) {
    const ssize_t n = ::write(fd, bytes.data() + at, bytes.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("writing it failed");
    at += static_cast<std::size_t>(n);
  }
  if (::fchmod(fd, static_cast<mode_t>(mode)) != 0) fail("cannot set its permissions");
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw Error({path, 0}, std::string("writing it failed: ") + std::strerror(errno));
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw Error({path, 0}, "cannot replace it: " + why);
  }
}

}  // namespace snnpilot::files
