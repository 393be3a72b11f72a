// The SNN Controllers' step allocates nothing (500 Hz path): merged and split, thrust on and off,
// non-finite inputs. This binary replaces operator new to count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "blobs.hpp"
#include "snnpilot/snn_control/snn_controllers.hpp"

#include "alloc_counter.hpp"  // this binary's counting operator new

using namespace snnpilot;
using namespace snnpilot::snn_control;
using snn::NetworkKind;

namespace {

long allocations_while_flying(Controller& c) {
  Imu imu;
  AttitudeSetpoint sp;
  c.reset();
  g_allocations = 0;
  g_count_allocations = true;
  for (std::uint64_t t = 0; t < 2000; ++t) {
    imu.seq = sp.seq = t;
    imu.gyro_x_dps = static_cast<float>(t % 200) - 100.0f;
    imu.acc_z_g = 1.0f;
    imu.gyro_y_dps = t % 500 == 7 ? std::numeric_limits<float>::quiet_NaN() : 3.0f;
    sp.roll_deg = (t / 250) % 2 ? 10.0f : -10.0f;
    sp.thrust = t % 400 < 10 ? 0.0f : 36000.0f;  // motors off now and then: resets
    const TorqueCommand cmd = c.step(imu, sp);
    if (cmd.seq != t) break;
  }
  g_count_allocations = false;
  return g_allocations.load();
}

}  // namespace

TEST(NoAllocation, MergedAndSplitStepsAllocateNothing) {
  // GIVEN merged and split controllers of trained-like activity
  MergedSnnController merged(snn::CompiledNetwork::compile(test::tuned(NetworkKind::merged, 1)));
  SplitSnnController split(snn::CompiledNetwork::compile(test::tuned(NetworkKind::estimator, 2)),
                           snn::CompiledNetwork::compile(test::tuned(NetworkKind::controller, 3)));
  // WHEN each flies 2000 steps (thrust-0 resets and NaN gyro samples included)
  // THEN no step allocated
  EXPECT_EQ(allocations_while_flying(merged), 0);
  EXPECT_EQ(allocations_while_flying(split), 0);
  EXPECT_GT(merged.stage().totals().spikes, 0u);
}
