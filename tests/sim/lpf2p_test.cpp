#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "snnpilot/sim/lpf2p.hpp"

using namespace snnpilot::sim;

namespace {
// Amplitude of the filter's output to a unit sine at f_hz, measured after the transient.
double measured_gain(float cutoff_hz, double f_hz) {
  const auto c = lpf2p_design(1000.0f, cutoff_hz);
  Lpf2pState s;
  double peak = 0;
  for (int i = 0; i < 4000; ++i) {
    const float y = lpf2p_apply(c, s, float(std::sin(2.0 * std::numbers::pi * f_hz * i / 1000.0)));
    if (i >= 2000) peak = std::max(peak, double(std::fabs(y)));
  }
  return peak;
}
}  // namespace

TEST(Lpf2p, IsMinusThreeDecibelsAtTheCutoff) {
  for (float fc : {80.0f, 30.0f}) {
    // GIVEN the firmware's Butterworth at 1 kHz (gyro 80 Hz, accelerometer 30 Hz)
    const auto c = lpf2p_design(1000.0f, fc);
    // THEN the analytic response is 1/sqrt(2) at the cutoff, 1 at DC
    EXPECT_NEAR(lpf2p_gain(c, 1000.0, fc), 1.0 / std::sqrt(2.0), 1e-4) << fc;
    EXPECT_NEAR(lpf2p_gain(c, 1000.0, 0.0), 1.0, 1e-5) << fc;
    // AND a sine through the filter comes out at the same amplitude (within sampling of the peak)
    EXPECT_NEAR(measured_gain(fc, fc), 1.0 / std::sqrt(2.0), 0.01) << fc;
    // AND an octave above the cutoff is attenuated by about 12 dB (second order), far above much more
    EXPECT_LT(lpf2p_gain(c, 1000.0, 2.0 * fc), 0.3) << fc;
    EXPECT_LT(lpf2p_gain(c, 1000.0, 400.0), 0.05) << fc;
  }
}

TEST(Lpf2p, SteadyStatePassesAConstantUnchanged) {
  // GIVEN a filter started in the steady state of 0.98 g
  const auto c = lpf2p_design(1000.0f, 30.0f);
  Lpf2pState s = lpf2p_steady_state(c, 0.98f);
  // THEN a constant input comes out unchanged from the first sample
  for (int i = 0; i < 10; ++i) EXPECT_NEAR(lpf2p_apply(c, s, 0.98f), 0.98f, 1e-5f);  // float coefficients
}

TEST(Lpf2p, NonFiniteInputDoesNotPoisonTheFilter) {
  const auto c = lpf2p_design(1000.0f, 80.0f);
  Lpf2pState s;
  lpf2p_apply(c, s, std::numeric_limits<float>::infinity());
  for (int i = 0; i < 200; ++i) lpf2p_apply(c, s, 1.0f);
  EXPECT_NEAR(lpf2p_apply(c, s, 1.0f), 1.0f, 1e-3f);
}
