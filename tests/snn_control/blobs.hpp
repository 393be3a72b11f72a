// Blobs for the snn_control tests: seeded networks with trained-like activity, and the bad blobs a
// component must refuse (each made from a valid one by the smallest change that breaks it).
#pragma once

#include <unistd.h>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "scratch.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/snn/prune.hpp"

namespace snnpilot::test {

using snn::NetworkKind;
using snn::NetworkParams;

/// Random params of `kind` spiking ≈15 % on flight-like inputs; `version` set. Cached per kind/seed.
inline NetworkParams tuned(NetworkKind kind, std::uint64_t seed, std::uint64_t version = 1) {
  static std::map<std::pair<int, std::uint64_t>, NetworkParams> cache;
  const auto key = std::make_pair(static_cast<int>(kind), seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    snn::Rng rng(seed);
    NetworkParams p = snn::init_params(kind, rng);
    snn::tune_activity(p, snn::synthetic_inputs(kind, 1000, rng), 0.15);
    it = cache.emplace(key, std::move(p)).first;
  }
  NetworkParams p = it->second;
  p.version = version;
  p.name = std::string(snn::to_string(kind)) + "-s" + std::to_string(seed);
  return p;
}

inline std::vector<std::uint8_t> blob(NetworkKind kind, std::uint64_t seed, std::uint64_t version) {
  return snn::write_blob(tuned(kind, seed, version));
}

/// Rewrites the CRC-32 after an edit, so only the edit is wrong.
inline void fix_checksum(std::vector<std::uint8_t>& b) {
  std::uint64_t body = 0;
  std::memcpy(&body, b.data() + 24, 8);
  const std::size_t at = 64 + body;
  const std::uint32_t crc = snn::crc32(std::span<const std::uint8_t>(b.data(), at));
  std::memcpy(b.data() + at, &crc, 4);
}

/// A valid blob with one weight set to NaN (checksum recomputed).
inline std::vector<std::uint8_t> with_nan(std::vector<std::uint8_t> b) {
  const auto r = snn::validate_blob(b);
  const auto& t = r.contents->tensors.back();  // readout.w
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(b.data() + t.offset + 4, &nan, 4);
  fix_checksum(b);
  return b;
}

/// A valid blob with one data byte changed and the checksum left alone.
inline std::vector<std::uint8_t> with_bad_checksum(std::vector<std::uint8_t> b) {
  const auto r = snn::validate_blob(b);
  b[r.contents->tensors.back().offset + 1] ^= 0x40;
  return b;
}

/// The same kind with fewer neurons in the last hidden layer (as a prune would make).
inline std::vector<std::uint8_t> smaller(NetworkKind kind, std::uint64_t seed, std::uint64_t version) {
  const NetworkParams p = tuned(kind, seed, version);
  std::vector<std::vector<int>> keep;
  for (std::size_t l = 0; l < p.layers.size(); ++l) {
    std::vector<int> k;
    const int n = p.layers[l].size() - (l + 1 == p.layers.size() ? 10 : 0);
    for (int j = 0; j < n; ++j) k.push_back(j);
    keep.push_back(k);
  }
  NetworkParams q = snn::keep_neurons(p, keep);
  q.version = version;
  return snn::write_blob(q);
}

/// A fresh directory for one test's files.
inline std::string temp_dir(const std::string& tag) {
  static int n = 0;
  return scratch_dir(tag + "_" + std::to_string(n++)).string();
}

inline std::string write_to(const std::string& dir, const std::string& name,
                            const std::vector<std::uint8_t>& b) {
  const std::string path = dir + "/" + name;
  snn::write_file_bytes(path, b);
  return path;
}

}  // namespace snnpilot::test
