// The three networks of the paper: their layers, input/output columns (Crazyflie log names) and the
// default scalings of docs/method.md §2. Data loaders map CSV columns with these names; the runtime
// multiplies inputs by `input_scale` and divides outputs by `output_scale`, so callers use Crazyflie units.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "snnpilot/common/enum_names.hpp"

namespace snnpilot::snn {

/// One network step: the 500 Hz control loop's 2 ms.
inline constexpr double kStepSeconds = 0.002;

enum class NetworkKind : std::uint16_t { estimator = 1, controller = 2, merged = 3 };
inline constexpr EnumName<NetworkKind> kNetworkKindNames[] = {{NetworkKind::estimator, "estimator"},
                                                              {NetworkKind::controller, "controller"},
                                                              {NetworkKind::merged, "merged"}};

std::string_view to_string(NetworkKind kind);
/// "estimator" | "controller" | "merged"; std::nullopt otherwise.
std::optional<NetworkKind> parse_network_kind(std::string_view text);

/// One hidden layer as the network defines it (sizes are defaults: pruning changes them).
struct LayerSpec {
  std::string name;  ///< tensor prefix, e.g. "est.l2"
  int default_size;  ///< neurons as trained in the paper
  bool recurrent;    ///< has w_rec
  /// w_in reads the first `direct_inputs` input columns (analog network input straight into this
  /// layer); 0: no w_in.
  int direct_inputs;
  /// w_in may be absent (a network without it reads no direct input there): the estimator's est.l2,
  /// whose direct input only the attitude filter neurons use (snn/filter.hpp).
  bool direct_input_optional;
  int default_integrators;  ///< integrator neurons at init (the last ones of the layer)
  /// Its integrator neurons are set by hand, never trained: the attitude filter (snn/filter.hpp).
  bool fixed_integrators;
  float leak_init_std;  ///< raw leaks ~ N(2, std) at init (docs/method.md §1)
};

/// One input or output column.
struct ColumnSpec {
  std::string name;  ///< Crazyflie log variable name, e.g. "gyro.x"
  std::string unit;  ///< "deg/s", "g", "deg", "cmd" (PID-output units)
  float scale;       ///< network value = column value × scale (docs/method.md §2)
};

struct NetworkSpec {
  NetworkKind kind;
  std::vector<ColumnSpec> inputs;
  std::vector<ColumnSpec> outputs;
  /// Training target of output k is outputs[k] minus the column target_subtract[k] (empty: nothing).
  /// Controller: the rate-PID integral `pid_rate.*_outI` (docs/method.md §2).
  std::vector<std::string> target_subtract;
  std::vector<LayerSpec> layers;
  /// The first layer's input projection reads the first `first_layer_inputs` input columns only:
  /// in the merged network the estimator layers never see the setpoints (paper §III-C, "no connections
  /// between the input command and the attitude estimation layer").
  int first_layer_inputs = 0;

  std::vector<std::string> input_names() const;
  std::vector<std::string> output_names() const;
  /// Index of an input column by name, or -1.
  int input_index(std::string_view name) const;
  int output_index(std::string_view name) const;
};

/// The specification of a kind. Static data; never throws.
const NetworkSpec& network_spec(NetworkKind kind);

}  // namespace snnpilot::snn
