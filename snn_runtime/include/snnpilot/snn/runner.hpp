// A running network: a hot-swap slot of compiled parameter sets, one state, one inference path.
// The component wraps this; a simulation or a test can use it directly.
#pragma once

#include <memory>
#include <span>

#include "snnpilot/snn/hot_swap.hpp"
#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

class NetworkRunner {
 public:
  explicit NetworkRunner(std::shared_ptr<const CompiledNetwork> initial, StepMode mode = StepMode::event)
      : slot_(initial), state_(initial->make_state()), mode_(mode) {}

  /// One step with whatever parameter set is current when it starts. Never throws or allocates.
  std::uint32_t step(std::span<const float> input, std::span<float> output) noexcept {
    auto net = slot_.acquire();
    return mode_ == StepMode::event ? net->step_event(state_, input, output)
                                    : net->step_dense(state_, input, output);
  }

  /// Take-off priming (CompiledNetwork::prime) with the current parameter set.
  void prime(std::span<const float> input, std::span<float> output, int steps) noexcept {
    slot_.acquire()->prime(state_, input, output, steps);
  }

  /// Replaces the parameter set between two steps (any thread). Throws ShapeError, changing nothing,
  /// when the shapes differ from the running set (the state would not fit).
  void swap(std::shared_ptr<const CompiledNetwork> next) {
    slot_.current()->params().check_same_shapes(next->params());
    slot_.publish(std::move(next));
  }

  std::shared_ptr<const CompiledNetwork> current() const { return slot_.current(); }
  NetworkState& state() { return state_; }
  const NetworkState& state() const { return state_; }
  void reset() { state_.reset(); }
  StepMode mode() const { return mode_; }
  void set_mode(StepMode m) { mode_ = m; }

 private:
  HotSwapSlot<CompiledNetwork> slot_;
  NetworkState state_;
  StepMode mode_;
};

}  // namespace snnpilot::snn
