// Shared test fixtures: networks with activity like a trained one (tune_activity), seeded.
#pragma once

#include <map>
#include <span>

#include "snnpilot/snn/init.hpp"

namespace snnpilot::snn::test {

/// Random params of `kind` whose layers spike ≈15 % on synthetic flight-like inputs. Cached per kind/seed.
inline const NetworkParams& tuned_params(NetworkKind kind, std::uint64_t seed = 7) {
  static std::map<std::pair<int, std::uint64_t>, NetworkParams> cache;
  auto key = std::make_pair(static_cast<int>(kind), seed);
  auto it = cache.find(key);
  if (it == cache.end()) {
    Rng rng(seed);
    NetworkParams p = init_params(kind, rng);
    tune_activity(p, synthetic_inputs(kind, 1000, rng), 0.15);
    it = cache.emplace(key, std::move(p)).first;
  }
  return it->second;
}

inline std::span<const float> in_span(const Vector& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}
inline std::span<float> out_span(Vector& v) {
  return {v.data(), static_cast<std::size_t>(v.size())};
}

}  // namespace snnpilot::snn::test
