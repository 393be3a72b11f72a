// The Crazyflie firmware's second-order Butterworth low-pass (lpf2pData in filter.c): a biquad designed
// by the bilinear transform with pre-warping, so the response is exactly -3 dB at the cutoff. Float, as
// on the drone. The IMU model applies it at 1 kHz with 80 Hz (gyro) and 30 Hz (accelerometer).
#pragma once

namespace snnpilot::sim {

struct Lpf2pCoeffs {
  float b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

struct Lpf2pState {
  float d1 = 0, d2 = 0;  // the firmware's delay_element_1/2
  bool operator==(const Lpf2pState&) const = default;
};

/// Coefficients for a cutoff `cutoff_hz` at sample rate `sample_hz` (cutoff must be below Nyquist).
Lpf2pCoeffs lpf2p_design(float sample_hz, float cutoff_hz);

/// One sample through the filter. A non-finite intermediate is replaced by the input (as the firmware
/// does) so one bad sample cannot poison the filter forever.
float lpf2p_apply(const Lpf2pCoeffs& c, Lpf2pState& s, float sample);

/// The state in which a constant input `x` comes out unchanged (a filter that has run for a long time).
Lpf2pState lpf2p_steady_state(const Lpf2pCoeffs& c, float x);

/// |H(e^{jw})| at frequency `f_hz` (for tests and documentation).
double lpf2p_gain(const Lpf2pCoeffs& c, double sample_hz, double f_hz);

}  // namespace snnpilot::sim
