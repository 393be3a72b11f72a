// Optimisers over NetTensors<float>: Adam and RAdam (as torch.optim), global gradient-norm clipping,
// frozen scalars (mask 0: neither the parameter nor its moments change), and the learning-rate schedule.
#pragma once

#include <cstdint>
#include <string>

#include "snnpilot/common/enum_names.hpp"
#include "snnpilot/trainer/tensors.hpp"

namespace snnpilot::trainer {

enum class OptimizerKind { adam, radam };
inline constexpr EnumName<OptimizerKind> kOptimizerNames[] = {{OptimizerKind::adam, "adam"},
                                                              {OptimizerKind::radam, "radam"}};

struct OptimizerOptions {
  OptimizerKind kind = OptimizerKind::radam;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;  ///< L2 added to the gradient (torch's weight_decay)
  double clip_norm = 1.0;     ///< global L2 norm of the gradient is clipped to this; 0: off
};

class Optimizer {
 public:
  Optimizer(const NetTensors<float>& like, const Architecture& arch, OptimizerOptions options);

  /// One update with learning rate `lr`. Masks the gradient in place, clips it, then steps; with
  /// `lr_scale`, scalar k steps with lr × lr_scale[k] (Adam's step is about lr in parameter units, so a
  /// tensor much smaller than the rest needs a proportionally smaller rate). Returns the gradient norm
  /// before clipping.
  double step(NetTensors<float>& params, NetTensors<float>& grad, const NetTensors<float>& masks, double lr,
              const NetTensors<float>* lr_scale = nullptr);

  std::int64_t steps() const { return t_; }
  // State, for checkpoints.
  NetTensors<float>& first_moment() { return m_; }
  NetTensors<float>& second_moment() { return v_; }
  void set_steps(std::int64_t t) { t_ = t; }

 private:
  OptimizerOptions o_;
  const Architecture* arch_;
  NetTensors<float> m_, v_;
  std::int64_t t_ = 0;
};

enum class ScheduleKind { constant, cosine, step };
inline constexpr EnumName<ScheduleKind> kScheduleNames[] = {
    {ScheduleKind::constant, "constant"}, {ScheduleKind::cosine, "cosine"}, {ScheduleKind::step, "step"}};

/// lr(epoch): linear warm-up over `warmup_epochs`, then constant, cosine to lr_min at `epochs`, or ×gamma
/// every `step_epochs`.
struct LrSchedule {
  ScheduleKind kind = ScheduleKind::constant;
  double lr = 1e-3;
  double lr_min = 0.0;
  int epochs = 1;
  int warmup_epochs = 0;
  int step_epochs = 100;
  double gamma = 0.5;

  double at(int epoch) const;  ///< epoch counts from 0
};

/// Global L2 norm of a set of tensors.
double global_norm(NetTensors<float>& t, const Architecture& arch);

}  // namespace snnpilot::trainer
