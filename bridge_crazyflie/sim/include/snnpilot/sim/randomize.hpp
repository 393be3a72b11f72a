// Per-flight randomisation of simulator parameters (domain randomisation of the airframe for recordings).
//
// A file lists ranges of declared simulator parameters:
//   <randomize>
//     <param name="airframe.mass_kg" lo="0.031" hi="0.042"/>            uniform in [lo, hi]
//     <param name="motor.tau_s" lo="0.02" hi="0.07" dist="loguniform"/>  log-uniform (lo > 0)
//     <param name="link.torque_delay_steps" lo="1" hi="2"/>             an int parameter: an integer in
//     lo..hi
//   </randomize>
// Each flight draws its values from its seed on a stream of its own (the simulator's sensor-noise stream is
// untouched), and the draws replace the configured values of those parameters.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/params.hpp"

namespace snnpilot::sim {

/// One parameter's range.
struct RandomRange {
  std::string name;
  double lo = 0, hi = 0;     // inclusive, inside the parameter's declared range, lo <= hi
  bool log_uniform = false;  // dist="loguniform" (lo > 0)
  bool integer = false;      // an int parameter: drawn uniformly among the integers lo..hi
  SourceLocation where;      // the <param> element
};

/// The ranges of a randomisation file, in the file's order (empty: no randomisation).
struct Randomization {
  std::string path;
  std::vector<RandomRange> ranges;
  bool empty() const { return ranges.empty(); }
};

/// Reads and checks a `<randomize>` file. Throws Error naming file, line and field for malformed XML, an
/// unknown or non-numeric parameter (or `seed`), a parameter given twice, a missing or malformed `lo`/`hi`,
/// a bound outside the parameter's declared range (the message gives it), lo > hi, a non-integer bound of
/// an int parameter, an unknown `dist` or attribute, and a log-uniform range with lo <= 0.
Randomization load_randomization(const std::string& path);

/// The values of the flight with simulator seed `seed`, as text the parameter table resolves exactly
/// (doubles with 17 significant digits), each located at its range's line. Deterministic in `seed`.
RawParams draw_randomization(const Randomization& r, std::uint64_t seed);

}  // namespace snnpilot::sim
