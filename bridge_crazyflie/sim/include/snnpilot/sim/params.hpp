// Every parameter of the simulated Crazyflie, declared once with unit, range and meaning in
// bridge_crazyflie/sim/params.xml (SimParams and its table are generated from it). Defaults are
// docs/method.md §4 (the 35 g Teensy-deck airframe); config/crazyflie_teensy.xml lists them all, and
// `--sim-config FILE` overrides any subset.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/common/params.hpp"
#include "snnpilot/sim/sim_params.hpp"  // SimParams, generated from bridge_crazyflie/sim/params.xml

namespace snnpilot::sim {

/// Inertia diagonal scaled by mass (kg·m²).
inline double ixx(const SimParams& p) {
  return p.inertia_ref_xx * p.mass_kg / p.inertia_ref_mass_kg;
}
inline double iyy(const SimParams& p) {
  return p.inertia_ref_yy * p.mass_kg / p.inertia_ref_mass_kg;
}
inline double izz(const SimParams& p) {
  return p.inertia_ref_zz * p.mass_kg / p.inertia_ref_mass_kg;
}

/// The declaration table (names, defaults, units, ranges, meaning).
const ParamTable& sim_param_table();

/// Typed parameters from a resolved set.
SimParams sim_params_from(const ParamSet& set);

/// The defaults of the table.
SimParams default_sim_params();

/// Reads `<simulator><param name=".." value=".."/>...</simulator>` (file:line errors on bad XML).
RawParams read_sim_config(const std::string& path);

/// Loads the files in order (later ones override earlier ones), then `overrides` (e.g. `seed` from the
/// command line), and checks everything against the table. An unknown or out-of-range parameter throws
/// Error with its file and line.
SimParams load_sim_params(const std::vector<std::string>& files, const RawParams& overrides = {});

/// The files a run's simulator is configured from: the repository's config/crazyflie_teensy.xml (when it
/// exists), then `extra` in order (empty names skipped), each overriding the one before.
std::vector<std::string> config_files(const std::vector<std::string>& extra = {});

}  // namespace snnpilot::sim
