// The .snnw byte-level helpers blob.cpp (writing, signatures, files) and blob_read.cpp (validation)
// share: little-endian fields, alignment, the text fields' rules and the numbers in error messages.
// Internal to snn_runtime.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

namespace snnpilot::snn::blob_bytes {

using Bytes = std::span<const std::uint8_t>;

inline std::uint16_t get_u16(Bytes b, std::size_t at) {
  return static_cast<std::uint16_t>(b[at] | (b[at + 1] << 8));
}
inline std::uint32_t get_u32(Bytes b, std::size_t at) {
  return static_cast<std::uint32_t>(b[at]) | (static_cast<std::uint32_t>(b[at + 1]) << 8) |
         (static_cast<std::uint32_t>(b[at + 2]) << 16) | (static_cast<std::uint32_t>(b[at + 3]) << 24);
}
inline std::uint64_t get_u64(Bytes b, std::size_t at) {
  return static_cast<std::uint64_t>(get_u32(b, at)) | (static_cast<std::uint64_t>(get_u32(b, at + 4)) << 32);
}
inline void put_u16(std::vector<std::uint8_t>& o, std::size_t at, std::uint16_t v) {
  o[at] = static_cast<std::uint8_t>(v);
  o[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::vector<std::uint8_t>& o, std::size_t at, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) o[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
inline void put_u64(std::vector<std::uint8_t>& o, std::size_t at, std::uint64_t v) {
  for (int k = 0; k < 8; ++k) o[at + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(v >> (8 * k));
}
inline std::uint64_t round_up(std::uint64_t n, std::uint64_t a) {
  return (n + a - 1) / a * a;
}

inline std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

inline std::string hex_bytes(Bytes b, std::size_t n) {
  std::string s;
  char buf[4];
  for (std::size_t k = 0; k < n && k < b.size(); ++k) {
    std::snprintf(buf, sizeof buf, k ? " %02x" : "%02x", b[k]);
    s += buf;
  }
  return s;
}

inline std::string shape_str(const std::vector<std::uint32_t>& shape) {
  std::string s;
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (k) s += "×";
    s += std::to_string(shape[k]);
  }
  return s.empty() ? "scalar" : s;
}

inline bool valid_name_char(std::uint8_t c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.';
}

// Reads a NUL-padded text field; false when it has no NUL, a non-allowed byte, or bytes after the NUL.
inline bool read_padded_text(Bytes b, std::size_t at, std::size_t size, bool name_chars, std::string& out) {
  out.clear();
  std::size_t k = 0;
  for (; k < size && b[at + k] != 0; ++k) {
    const std::uint8_t c = b[at + k];
    if (name_chars ? !valid_name_char(c) : (c < 0x20 || c > 0x7E)) return false;
    out.push_back(static_cast<char>(c));
  }
  if (k == size) return false;  // no terminating NUL
  for (; k < size; ++k)
    if (b[at + k] != 0) return false;
  return true;
}

}  // namespace snnpilot::snn::blob_bytes
