#include "snnpilot/snn/filter.hpp"

#include <numbers>
#include <string>

#include "snnpilot/snn/errors.hpp"

namespace snnpilot::snn {
namespace {

constexpr double kDtS = kStepSeconds;
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr int kMaxPairs = 32;

// One filtered angle: its gyro and accelerometer columns, their signs, and the output it feeds.
struct Axis {
  const char* output;
  const char* gyro;
  double gyro_sign;
  const char* acc;
};
constexpr Axis kAxes[] = {{"stateEstimate.pitch", "gyro.y", -1.0, "acc.x"},
                          {"stateEstimate.roll", "gyro.x", 1.0, "acc.y"}};

int index_of(int k, const char* name, const char* what) {
  if (k < 0) throw SnnError(std::string("the attitude filter needs the ") + what + " `" + name + "`");
  return k;
}

}  // namespace

void add_attitude_filter(NetworkParams& p, const AttitudeFilterOptions& o) {
  if (p.kind != NetworkKind::estimator)
    throw SnnError("the attitude filter is built into an estimator, not a " + std::string(to_string(p.kind)) +
                   " network (a merged network takes it from its estimator)");
  if (o.pairs_per_axis < 1 || o.pairs_per_axis > kMaxPairs)
    throw SnnError("filter pairs per axis " + std::to_string(o.pairs_per_axis) + " is outside [1, " +
                   std::to_string(kMaxPairs) + "]");
  if (!(o.range_deg > 0.0 && o.range_deg <= 180.0))
    throw SnnError("filter range " + std::to_string(o.range_deg) + " deg is outside (0, 180]");
  if (!(o.two_kp > 0.0 && o.two_kp <= 100.0))
    throw SnnError("filter twoKp " + std::to_string(o.two_kp) + " /s is outside (0, 100]");
  const NetworkSpec& sp = p.spec();
  const std::size_t layer = sp.layers.size() - 1;
  LifLayerParams& L = p.layers.at(layer);
  const int n = L.size();
  const int n_pairs = 2 * o.pairs_per_axis;
  if (2 * n_pairs > n)
    throw SnnError("the attitude filter needs " + std::to_string(2 * n_pairs) + " neurons of `" + L.name +
                   "`, which has " + std::to_string(n) + "; use at most " + std::to_string(n / 4) +
                   " pairs per axis");
  const int n_in = sp.layers[layer].direct_inputs;
  if (L.w_in.size() == 0) L.w_in = Matrix::Zero(n, n_in);
  p.readout.w.setZero();
  const double k = 0.5 * o.two_kp;  // the firmware's correction is twoKp times half the error
  int neuron = n - 2 * n_pairs;
  for (const Axis& axis : kAxes) {
    const int out = index_of(sp.output_index(axis.output), axis.output, "output");
    const int gyro = index_of(sp.input_index(axis.gyro), axis.gyro, "input");
    const int acc = index_of(sp.input_index(axis.acc), axis.acc, "input");
    for (int j = 0; j < o.pairs_per_axis; ++j) {
      const double range = o.range_deg * (1.0 + 0.5 * j / o.pairs_per_axis);
      const int plus = neuron++, minus = neuron++;
      for (const auto [r, sign] : {std::pair{plus, 1.0}, std::pair{minus, -1.0}}) {
        L.integrator[r] = 1.0f;
        L.w_ff.row(r).setZero();
        L.w_in.row(r).setZero();
        L.w_rec.row(r).setZero();
        L.w_in(r, gyro) = static_cast<float>(sign * axis.gyro_sign * kDtS / (range * p.input_scale[gyro]));
        L.w_in(r, acc) = static_cast<float>(sign * kDtS * k * kDegPerRad / (range * p.input_scale[acc]));
        L.w_rec(r, plus) = static_cast<float>(-sign * kDtS * k);
        L.w_rec(r, minus) = static_cast<float>(sign * kDtS * k);
      }
      const double w = range * p.output_scale[out] / o.pairs_per_axis;
      p.readout.w(out, plus) = static_cast<float>(w);
      p.readout.w(out, minus) = static_cast<float>(-w);
    }
  }
  p.check();
}

std::vector<int> fixed_integrators(const NetworkParams& p, std::size_t layer) {
  std::vector<int> k;
  const NetworkSpec& sp = p.spec();
  if (layer >= p.layers.size() || layer >= sp.layers.size() || !sp.layers[layer].fixed_integrators) return k;
  for (int j = 0; j < p.layers[layer].size(); ++j)
    if (p.layers[layer].is_integrator(j)) k.push_back(j);
  return k;
}

}  // namespace snnpilot::snn
