#include "snnpilot/sim/lpf2p.hpp"

#include <cmath>
#include <complex>
#include <numbers>

namespace snnpilot::sim {

Lpf2pCoeffs lpf2p_design(float sample_hz, float cutoff_hz) {
  Lpf2pCoeffs c;
  if (cutoff_hz <= 0.0f || sample_hz <= 0.0f) return c;  // pass-through
  const float pi = std::numbers::pi_v<float>;
  const float fr = sample_hz / cutoff_hz;
  const float ohm = std::tan(pi / fr);         // pre-warped analogue cutoff
  const float k = 2.0f * std::cos(pi / 4.0f);  // sqrt(2): Butterworth damping
  const float denom = 1.0f + k * ohm + ohm * ohm;
  c.b0 = ohm * ohm / denom;
  c.b1 = 2.0f * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0f * (ohm * ohm - 1.0f) / denom;
  c.a2 = (1.0f - k * ohm + ohm * ohm) / denom;
  return c;
}

float lpf2p_apply(const Lpf2pCoeffs& c, Lpf2pState& s, float sample) {
  float d0 = sample - s.d1 * c.a1 - s.d2 * c.a2;
  if (!std::isfinite(d0)) d0 = sample;
  const float out = d0 * c.b0 + s.d1 * c.b1 + s.d2 * c.b2;
  s.d2 = s.d1;
  s.d1 = d0;
  return out;
}

Lpf2pState lpf2p_steady_state(const Lpf2pCoeffs& c, float x) {
  // In steady state d0 = d1 = d2 = d and d = x - d (a1 + a2).
  const float d = x / (1.0f + c.a1 + c.a2);
  return {d, d};
}

double lpf2p_gain(const Lpf2pCoeffs& c, double sample_hz, double f_hz) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * std::numbers::pi * f_hz / sample_hz);
  const std::complex<double> z2 = z1 * z1;
  const auto num = double(c.b0) + double(c.b1) * z1 + double(c.b2) * z2;
  const auto den = 1.0 + double(c.a1) * z1 + double(c.a2) * z2;
  return std::abs(num / den);
}

}  // namespace snnpilot::sim
