#include "snnpilot/snn/lif.hpp"

namespace snnpilot::snn {

int LifLayerParams::integrator_count() const {
  int n = 0;
  for (int k = 0; k < integrator.size(); ++k) n += integrator[k] != 0.0f;
  return n;
}

void LifLayerState::resize(int n) {
  i = Vector::Zero(n);
  v = Vector::Zero(n);
  s = Vector::Zero(n);
  active.assign(static_cast<std::size_t>(n), 0);
  n_active = 0;
}

void LifLayerState::reset() {
  i.setZero();
  v.setZero();
  s.setZero();
  n_active = 0;
}

void LifLayerState::sync_active() {
  n_active = 0;
  for (int k = 0; k < s.size(); ++k)
    if (s[k] != 0.0f) active[static_cast<std::size_t>(n_active++)] = k;
}

NeuronCoefficients neuron_coefficients(const LifLayerParams& p, int k) {
  if (p.is_integrator(k)) {
    // Paper §Integrator: leaks and threshold fixed to 1; soft reset; v ≥ 0.
    return {1.0f, 1.0f, 1.0f, 0.0f, 1.0f, 0.0f};
  }
  return {sigmoid(p.leak_i[k]), sigmoid(p.leak_v[k]), relu(p.threshold[k]), 1.0f, 0.0f, -kStateLimit};
}

}  // namespace snnpilot::snn
