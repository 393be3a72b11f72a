// Training sequences cut from flight logs (CSV, Crazyflie log names; the paper's public format, as
// components/recorder writes it): one file per flight in Train/, Validation/, Test/ folders.
//
// Per flight, inputs are the recipe's input columns × their scales; targets are the output columns
// `target_shift` steps later (the paper's time-shifted targets), minus the PID integral when asked
// (docs/method.md §2), × their scales. Terms named in `derivative` (the rate PID's D part) are taken at
// their own shift, `derivative_shift`, instead (docs/method.md "The target shift"). Sequences are windows of
// seq_len steps starting every `stride` samples; a batch is a list of windows. Nothing here is random: the
// caller shuffles with its seed.
#pragma once

#include <string>
#include <vector>

#include "snnpilot/common/enum_names.hpp"
#include "snnpilot/trainer/bptt.hpp"

namespace snnpilot::trainer {

enum class IntegralRemoval {
  none,     ///< targets are the output columns
  full,     ///< minus the integral column at every step (docs/method.md §2: the network does not model it)
  initial,  ///< minus the integral's value at the first step of each sequence (the paper's text)
};
inline constexpr EnumName<IntegralRemoval> kIntegralRemovalNames[] = {
    {IntegralRemoval::none, "none"}, {IntegralRemoval::full, "full"}, {IntegralRemoval::initial, "initial"}};

/// One term of an output's integral: gain × column.
struct IntegralTerm {
  double gain = 1.0;
  std::string column;
};
/// Parses an output's integral, `column` or a sum of `[gain *] column` terms joined by `+`
/// ("pid_rate.roll_outI + 250 * pid_attitude.roll_outI": the rate PID's integral plus the attitude PID's,
/// carried into the rate output by the rate loop's kp); "" is no integral. Throws snnpilot::Error naming
/// the bad term.
std::vector<IntegralTerm> parse_integral(const std::string& expression);

/// Which columns feed the network and how they are scaled.
struct ColumnRecipe {
  std::vector<std::string> inputs;
  std::vector<float> input_scales;
  std::vector<std::string> outputs;
  std::vector<float> output_scales;
  std::vector<std::string> subtract;  ///< per output: its integral (parse_integral's form; "" for none)
  IntegralRemoval integral = IntegralRemoval::none;
  int target_shift = 0;  ///< steps; target(t) = output(t + shift)
  /// Per output, terms of the output (parse_integral's form; "" for none) taken at t + derivative_shift
  /// instead of t + target_shift: target(t) = output(t + shift) − D(t + shift) + D(t + derivative_shift).
  std::vector<std::string> derivative;
  int derivative_shift = 0;  ///< steps
  std::string origin;        ///< where the recipe came from, for error messages ("recipes/x.xml")
};

/// One flight, aligned: inputs(:, t) goes with targets(:, t).
struct Flight {
  std::string path;
  Mat<float> inputs;    ///< n_inputs × length, scaled
  Mat<float> targets;   ///< n_outputs × length, scaled (shifted, the derivative terms at their own
                        ///< shift; the integral removed for `full`)
  Mat<float> integral;  ///< n_outputs × length, scaled integral columns (for `initial`), else empty
  int length() const { return static_cast<int>(inputs.cols()); }
};

/// What a batch's targets hold.
enum class TargetPart {
  all,       ///< the recipe's targets (the integral removed as the recipe says)
  integral,  ///< the integral columns' change since the sequence's first step, alone (needs `initial`):
             ///< what the integrator neurons learn first (Training, integrator_epochs)
  without_integral,  ///< the outputs minus their integral at every step (as `full`; needs `initial`):
                     ///< what the other neurons learn beside trained integrators (integral_path=separate)
};

/// A sequence: `seq_len` steps of flight `flight` from step `start`.
struct Window {
  int flight = 0;
  int start = 0;
};

class FlightSet {
 public:
  FlightSet() = default;
  explicit FlightSet(ColumnRecipe recipe) : recipe_(std::move(recipe)) {}

  /// Every *.csv in `folder` (sorted by name). Throws snnpilot::Error naming the folder or file and
  /// line for: a missing folder, no CSV files, a column the recipe needs that a file lacks, a
  /// non-numeric or non-finite value.
  static FlightSet load(const std::string& folder, const ColumnRecipe& recipe);
  /// A flight from its columns (header names + rows, as read_numeric_csv gives them).
  static Flight make_flight(const std::string& path, const std::vector<std::string>& header,
                            const std::vector<std::vector<double>>& rows, const std::vector<int>& line_of_row,
                            const ColumnRecipe& recipe);
  void add(Flight f) { flights_.push_back(std::move(f)); }

  /// Windows of seq_len steps every `stride` samples. Throws snnpilot::Error naming `what` (e.g. the
  /// folder) when not a single sequence fits.
  std::vector<Window> windows(int seq_len, int stride, const std::string& what) const;
  /// Fills `batch` with the windows (inputs and targets; the `initial` integral removal applied).
  /// TargetPart::integral needs the `initial` removal (throws snnpilot::Error otherwise).
  void fill(const std::vector<Window>& windows, int seq_len, SequenceBatch<float>& batch,
            TargetPart part = TargetPart::all) const;

  const std::vector<Flight>& flights() const { return flights_; }
  const ColumnRecipe& recipe() const { return recipe_; }
  std::size_t samples() const;
  /// Where the flights came from (the folder), for error messages.
  const std::string& origin() const { return origin_; }
  void set_origin(std::string o) { origin_ = std::move(o); }

 private:
  ColumnRecipe recipe_;
  std::string origin_;
  std::vector<Flight> flights_;
};

}  // namespace snnpilot::trainer
