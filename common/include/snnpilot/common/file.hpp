// Bounded input files: every reader checks what it is about to read before it reads a byte of it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace snnpilot::files {

/// Largest files the readers take, per format (what the format can hold, with room to spare).
inline constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{2} << 30;           ///< 2 GiB: hours at 500 Hz
inline constexpr std::uintmax_t kMaxXmlBytes = std::uintmax_t{16} << 20;          ///< 16 MiB: configuration
inline constexpr std::uintmax_t kMaxKeyBytes = 4096;                              ///< a key file is one line
inline constexpr std::uintmax_t kMaxCheckpointBytes = std::uintmax_t{512} << 20;  ///< parameters + moments
inline constexpr std::uintmax_t kMaxTextBytes = std::uintmax_t{64} << 20;         ///< a report or JSON file

/// Throws snnpilot::Error naming `path` when it does not exist, is a directory, is not a regular file
/// (a device, pipe or socket: these can go on for ever) or is larger than `max_bytes`; `what` says what
/// was expected ("a CSV log", "an XML file"). Returns the file's size.
std::uintmax_t check_input_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

/// The whole file, after check_input_file's checks. Throws snnpilot::Error naming `path` if it cannot.
std::string read_file(const std::string& path, std::uintmax_t max_bytes, const std::string& what);

/// Writes `bytes` to `path` through a temporary sibling and a rename: a reader sees the old file or the
/// whole new one, never half of it, and a failed write (disk full) leaves the old file as it was. The file
/// is created with `mode` (0600 for a secret: it is never readable by others, not even for a moment).
/// The folder must exist. Throws snnpilot::Error naming the path and the system's reason.
void write_file_atomically(const std::string& path, std::string_view bytes, unsigned mode = 0644);

}  // namespace snnpilot::files
