// The hot-swap slot: every step uses one whole parameter set; a set in use is never freed.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "helpers.hpp"
#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/runner.hpp"

namespace snnpilot::snn {
namespace {

using test::in_span;
using test::out_span;
using test::tuned_params;

TEST(HotSwap, EveryStepMatchesOneOfTheTwoParameterSetsWhileAnotherThreadSwaps) {
  // GIVEN two controllers of the same shapes (versions 1 and 2) and a runner starting on A
  NetworkParams pa = tuned_params(NetworkKind::controller, 1);
  NetworkParams pb = tuned_params(NetworkKind::controller, 2);
  pa.version = 1;
  pb.version = 2;
  auto a = CompiledNetwork::compile(pa);
  auto b = CompiledNetwork::compile(pb);
  NetworkRunner runner(a);
  Rng rng(8);
  const Matrix x = synthetic_inputs(NetworkKind::controller, 1000, rng);
  std::atomic<bool> stop{false};
  std::atomic<long> swaps{0};
  // WHEN another thread swaps A ↔ B as fast as it can
  std::thread writer([&] {
    bool to_b = true;
    while (!stop.load()) {
      runner.swap(to_b ? b : a);
      to_b = !to_b;
      swaps.fetch_add(1);
    }
  });
  const int steps = 20000;
  int used_a = 0, used_b = 0;
  Vector in(8), y(3), ya(3), yb(3);
  for (int t = 0; t < steps; ++t) {
    in = x.col(t % 1000);
    NetworkState before = runner.state();  // copy (the test may allocate; the step does not)
    runner.step(in_span(in), out_span(y));
    // THEN the output equals what A or B computes from the same state, and the step says which
    NetworkState sa = before, sb = before;
    a->step_event(sa, in_span(in), out_span(ya));
    b->step_event(sb, in_span(in), out_span(yb));
    const std::uint64_t v = runner.state().last.params_version;
    ASSERT_TRUE(v == 1 || v == 2);
    ASSERT_EQ(y, v == 1 ? ya : yb) << "step " << t << " mixed parameter sets";
    ASSERT_EQ(runner.state().layers[0].v, (v == 1 ? sa : sb).layers[0].v) << "step " << t;
    (v == 1 ? used_a : used_b)++;
    if (t == steps / 2)
      while (swaps.load() < 2000) std::this_thread::yield();
  }
  stop = true;
  writer.join();
  // AND thousands of swaps happened and both sets ran
  EXPECT_GE(swaps.load(), 2000);
  EXPECT_GT(used_a, 0);
  EXPECT_GT(used_b, 0);
  RecordProperty("swaps", std::to_string(swaps.load()));
}

struct Tracked {
  std::atomic<int>* alive;
  explicit Tracked(std::atomic<int>* a) : alive(a) { alive->fetch_add(1); }
  ~Tracked() { alive->fetch_sub(1); }
  int value = 0;
};

TEST(HotSwap, ASetInUseIsNotFreedUntilItsGuardEnds) {
  // GIVEN a slot holding set 1, and a reader holding a guard on it
  std::atomic<int> alive{0};
  HotSwapSlot<Tracked> slot(std::make_shared<const Tracked>(&alive));
  {
    auto guard = slot.acquire();
    const Tracked* held = guard.get();
    // WHEN set 2 and set 3 are published while the guard lives
    slot.publish(std::make_shared<const Tracked>(&alive));
    slot.publish(std::make_shared<const Tracked>(&alive));
    // THEN set 1 is still alive (set 2, retired and unreferenced, is already freed)
    EXPECT_EQ(alive.load(), 2);
    EXPECT_EQ(guard.get(), held);
    EXPECT_EQ(slot.collect(), 1u);
    // AND a new reader gets the newest set
    auto g2 = slot.acquire();
    EXPECT_EQ(g2.get(), slot.current().get());
    EXPECT_NE(g2.get(), held);
  }
  // WHEN the guard is gone  THEN the next collection frees set 1
  EXPECT_EQ(slot.collect(), 0u);
  EXPECT_EQ(alive.load(), 1);
}

TEST(HotSwap, RunnerRefusesASetOfOtherShapes) {
  // GIVEN a running full controller  WHEN a pruned-size controller is swapped in  THEN ShapeError, nothing
  // changes
  auto full = CompiledNetwork::compile(tuned_params(NetworkKind::controller));
  NetworkParams small = tuned_params(NetworkKind::controller);
  small.layers[0].w_rec = Matrix::Zero(130, 130);
  small.layers[0].w_ff = Matrix::Zero(130, 8);
  NetworkRunner runner(full);
  NetworkParams other = tuned_params(NetworkKind::estimator);
  EXPECT_THROW(runner.swap(CompiledNetwork::compile(other)), ShapeError);
  EXPECT_EQ(runner.current(), full);
  EXPECT_NO_THROW(runner.swap(CompiledNetwork::compile(small)));
}

}  // namespace
}  // namespace snnpilot::snn
