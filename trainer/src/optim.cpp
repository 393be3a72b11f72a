#include "snnpilot/trainer/optim.hpp"

#include <cmath>
#include <numbers>

namespace snnpilot::trainer {

Optimizer::Optimizer(const NetTensors<float>& like, const Architecture& arch, OptimizerOptions options)
    : o_(options), arch_(&arch), m_(like.constant_like(0.0f)), v_(like.constant_like(0.0f)) {}

double global_norm(NetTensors<float>& t, const Architecture& arch) {
  double s = 0.0;
  t.visit(arch.names, [&](const std::string&, float* d, Eigen::Index n) {
    for (Eigen::Index k = 0; k < n; ++k) s += double(d[k]) * d[k];
  });
  return std::sqrt(s);
}

double Optimizer::step(NetTensors<float>& params, NetTensors<float>& grad, const NetTensors<float>& masks,
                       double lr, const NetTensors<float>* lr_scale) {
  const auto& names = arch_->names;
  // Mask first, so frozen scalars count neither in the norm nor in the moments.
  grad.visit_with(const_cast<NetTensors<float>&>(masks), names,
                  [](const std::string&, float* g, float* m, Eigen::Index n) {
                    for (Eigen::Index k = 0; k < n; ++k) g[k] *= m[k];
                  });
  const double norm = global_norm(grad, *arch_);
  const double scale = (o_.clip_norm > 0 && norm > o_.clip_norm) ? o_.clip_norm / (norm + 1e-6) : 1.0;
  ++t_;
  const double b1 = o_.beta1, b2 = o_.beta2;
  const double bc1 = 1.0 - std::pow(b1, double(t_));
  const double bc2 = 1.0 - std::pow(b2, double(t_));
  // RAdam (Liu et al. 2020, as torch.optim.RAdam): rectify the adaptive step once its variance is defined.
  const double rho_inf = 2.0 / (1.0 - b2) - 1.0;
  const double rho_t = rho_inf - 2.0 * double(t_) * std::pow(b2, double(t_)) / bc2;
  const bool rectified = o_.kind == OptimizerKind::adam || rho_t > 5.0;
  const double r =
      o_.kind == OptimizerKind::radam && rho_t > 5.0
          ? std::sqrt((rho_t - 4) * (rho_t - 2) * rho_inf / ((rho_inf - 4) * (rho_inf - 2) * rho_t))
          : 1.0;
  std::vector<float*> gs, ms, vs, mk;
  grad.visit(names, [&](const std::string&, float* d, Eigen::Index) { gs.push_back(d); });
  m_.visit(names, [&](const std::string&, float* d, Eigen::Index) { ms.push_back(d); });
  v_.visit(names, [&](const std::string&, float* d, Eigen::Index) { vs.push_back(d); });
  const_cast<NetTensors<float>&>(masks).visit(
      names, [&](const std::string&, float* d, Eigen::Index) { mk.push_back(d); });
  std::vector<float*> ls;
  if (lr_scale)
    const_cast<NetTensors<float>*>(lr_scale)->visit(
        names, [&](const std::string&, float* d, Eigen::Index) { ls.push_back(d); });
  std::size_t idx = 0;
  params.visit(names, [&](const std::string&, float* p, Eigen::Index n) {
    float* g = gs[idx];
    float* m = ms[idx];
    float* v = vs[idx];
    const float* mask = mk[idx];
    const float* rate = lr_scale ? ls[idx] : nullptr;
    ++idx;
    for (Eigen::Index k = 0; k < n; ++k) {
      if (mask[k] == 0.0f) continue;
      double gk = double(g[k]) * scale + o_.weight_decay * p[k];
      const double mk1 = b1 * m[k] + (1 - b1) * gk;
      const double vk1 = b2 * v[k] + (1 - b2) * gk * gk;
      m[k] = static_cast<float>(mk1);
      v[k] = static_cast<float>(vk1);
      const double mhat = mk1 / bc1;
      double upd;
      if (rectified) {
        const double denom = o_.kind == OptimizerKind::adam ? std::sqrt(vk1 / bc2) + o_.eps
                                                            : (std::sqrt(vk1) + o_.eps) / std::sqrt(bc2);
        upd = r * mhat / denom;
      } else {
        upd = mhat;  // RAdam's un-rectified early steps: SGD with momentum
      }
      p[k] = static_cast<float>(p[k] - (rate ? lr * double(rate[k]) : lr) * upd);
    }
  });
  return norm;
}

double LrSchedule::at(int epoch) const {
  if (warmup_epochs > 0 && epoch < warmup_epochs) return lr * double(epoch + 1) / double(warmup_epochs);
  switch (kind) {
    case ScheduleKind::constant:
      return lr;
    case ScheduleKind::cosine: {
      const double span = std::max(1, epochs - warmup_epochs);
      const double x = std::min(1.0, double(epoch - warmup_epochs) / span);
      return lr_min + 0.5 * (lr - lr_min) * (1.0 + std::cos(std::numbers::pi * x));
    }
    case ScheduleKind::step:
      return lr * std::pow(gamma, double((epoch - warmup_epochs) / std::max(1, step_epochs)));
  }
  return lr;
}

}  // namespace snnpilot::trainer
