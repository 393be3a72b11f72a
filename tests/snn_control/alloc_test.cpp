// The SNN Controllers' step allocates nothing (500 Hz path): merged and split, thrust on and off,
// non-finite inputs. This binary replaces operator new to count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "blobs.hpp"
#include "snnpilot/snn_control/snn_controllers.hpp"

// Counts heap allocations while `g_count_allocations` is set (the whole test binary uses this operator new).
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace
// GCC cannot see that this operator new and operator delete are a malloc/free pair.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) {
  return operator new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return operator new(n, t);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  std::free(p);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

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
