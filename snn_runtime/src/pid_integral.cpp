#include "snnpilot/snn/pid_integral.hpp"

#include <string>

#include "snnpilot/snn/errors.hpp"

namespace snnpilot::snn {
namespace {

constexpr double kDtS = kStepSeconds;
constexpr int kMaxPairs = 16;
constexpr int kIntegrals = 5;

void check_range(double v, double lo, double hi, const char* what) {
  if (!(v > lo && v <= hi))
    throw SnnError(std::string("PID integral ") + what + " " + std::to_string(v) + " is outside (" +
                   std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace

void add_pid_integral(NetworkParams& p, const PidIntegralOptions& o) {
  if (p.kind != NetworkKind::controller)
    throw SnnError("the PID integral is built into a controller, not a " + std::string(to_string(p.kind)) +
                   " network (a merged network takes it from its controller)");
  if (o.pairs < 1 || o.pairs > kMaxPairs)
    throw SnnError("PID integral pairs " + std::to_string(o.pairs) + " is outside [1, " +
                   std::to_string(kMaxPairs) + "]");
  check_range(o.attitude_range, 0.0, 1e3, "attitude range [deg·s]");
  check_range(o.rate_range, 0.0, 1e3, "rate range [deg]");
  for (const double g : {o.attitude_kp, o.attitude_ki, o.rate_kp, o.rate_ki, o.yaw_rate_ki})
    if (!(g >= 0.0 && g <= 1e5))
      throw SnnError("PID integral gain " + std::to_string(g) + " is outside [0, 100000]");
  // The integrals that have a share of the torque, or that one with a share reads (a rate integral reads
  // the attitude integral through ki_att); a zero gain builds no pairs for it.
  const bool rate = o.rate_ki > 0.0,
             attitude = o.rate_kp * o.attitude_ki > 0.0 || (rate && o.attitude_ki > 0.0);
  const bool yaw = o.yaw_rate_ki > 0.0;
  const int integrals = 2 * (int(attitude) + int(rate)) + int(yaw);
  if (integrals == 0)
    throw SnnError(
        "the PID integral's gains give no integral a share of the torque (rate_kp·attitude_ki, "
        "rate_ki and yaw_rate_ki are all 0); set one above 0, or build no pairs");
  const NetworkSpec& sp = p.spec();
  LifLayerParams& L = p.layers.back();
  const int n = L.size();
  const int used = 2 * integrals * o.pairs;
  if (used > n)
    throw SnnError("the PID integral needs " + std::to_string(used) + " neurons of `" + L.name +
                   "`, which has " + std::to_string(n) + "; use at most " +
                   std::to_string(n / (2 * integrals)) + " pairs");
  auto in = [&](const char* name) {
    const int k = sp.input_index(name);
    if (k < 0) throw SnnError(std::string("the PID integral needs the input `") + name + "`");
    return k;
  };
  auto out = [&](const char* name) {
    const int k = sp.output_index(name);
    if (k < 0) throw SnnError(std::string("the PID integral needs the output `") + name + "`");
    return k;
  };
  const int first = n - used;
  L.integrator.setZero();
  for (int k = first; k < n; ++k) {
    L.integrator[k] = 1.0f;
    L.w_ff.row(k).setZero();
    L.w_rec.row(k).setZero();
    L.w_rec.col(k).setZero();
    p.readout.w.col(k).setZero();
  }
  // The built integrals in this order: attitude roll, pitch; rate roll, pitch; yaw rate. Pair j of the
  // i-th built one: neuron `first + 2·(i·pairs + j)` (+) and the next (−).
  int slot[kIntegrals], next = 0;
  for (int i = 0; i < kIntegrals; ++i) {
    const bool built = i < 2 ? attitude : i < 4 ? rate : yaw;
    slot[i] = built ? next++ : -1;
  }
  auto plus_of = [&](int integral, int j) { return first + 2 * (slot[integral] * o.pairs + j); };
  auto range_of = [&](double range, int j) { return range * (1.0 + 0.5 * j / o.pairs); };
  // Adds w·(column value) per step to the integral's pairs (w in integral units per column unit).
  auto feed = [&](int integral, int column, double w_units, double range) {
    for (int j = 0; j < o.pairs; ++j) {
      const int a = plus_of(integral, j);
      const double w = kDtS * w_units / (range_of(range, j) * p.input_scale[column]);
      L.w_ff(a, column) += static_cast<float>(w);
      L.w_ff(a + 1, column) -= static_cast<float>(w);
    }
  };
  // Adds gain·(source integral) per step to the integral's pairs, read from the source's spikes.
  auto couple = [&](int integral, double range, int source, double source_range, double gain) {
    for (int j = 0; j < o.pairs; ++j)
      for (int m = 0; m < o.pairs; ++m) {
        const int a = plus_of(integral, j), b = plus_of(source, m);
        const double w = kDtS * gain * range_of(source_range, m) / (o.pairs * range_of(range, j));
        L.w_rec(a, b) += static_cast<float>(w);
        L.w_rec(a, b + 1) -= static_cast<float>(w);
        L.w_rec(a + 1, b) -= static_cast<float>(w);
        L.w_rec(a + 1, b + 1) += static_cast<float>(w);
      }
  };
  auto read = [&](int integral, double range, int output, double gain) {
    for (int j = 0; j < o.pairs; ++j) {
      const int a = plus_of(integral, j);
      const double w = gain * range_of(range, j) * p.output_scale[output] / o.pairs;
      p.readout.w(output, a) += static_cast<float>(w);
      p.readout.w(output, a + 1) -= static_cast<float>(w);
    }
  };
  struct Axis {
    const char* setpoint;
    const char* estimate;
    const char* gyro;
    double rate_sign;  // the rate PID's measurement: gyro.x (roll), −gyro.y (pitch, legacy sign)
    const char* torque;
  };
  const Axis axes[] = {{"controller.roll", "stateEstimate.roll", "gyro.x", 1.0, "pid_rate.roll_output"},
                       {"controller.pitch", "stateEstimate.pitch", "gyro.y", -1.0, "pid_rate.pitch_output"}};
  for (int a = 0; a < 2; ++a) {
    const Axis& x = axes[a];
    const int att = a, rt = 2 + a;  // integrals 0-1 attitude, 2-3 rate, 4 yaw rate
    if (attitude) {
      feed(att, in(x.setpoint), 1.0, o.attitude_range);
      feed(att, in(x.estimate), -1.0, o.attitude_range);
      read(att, o.attitude_range, out(x.torque), o.rate_kp * o.attitude_ki);
    }
    if (rate) {
      feed(rt, in(x.setpoint), o.attitude_kp, o.rate_range);
      feed(rt, in(x.estimate), -o.attitude_kp, o.rate_range);
      feed(rt, in(x.gyro), -x.rate_sign, o.rate_range);
      if (attitude) couple(rt, o.rate_range, att, o.attitude_range, o.attitude_ki);
      read(rt, o.rate_range, out(x.torque), o.rate_ki);
    }
  }
  if (yaw) {
    feed(4, in("controller.yawRate"), 1.0, o.rate_range);
    feed(4, in("gyro.z"), -1.0, o.rate_range);
    read(4, o.rate_range, out("pid_rate.yaw_output"), o.yaw_rate_ki);
  }
  p.check();
}

}  // namespace snnpilot::snn
