// The BPTT time loops never allocate. Every heap allocation of this process is counted (malloc is
// interposed below) during a forward + backward pass of 1500 steps and one of 3000 steps (4 sequences),
// each after a warm-up of its shape. An allocation inside a time loop would add at least 1500; the few
// there are come from the GEMMs over all steps at once (Eigen's blocking buffers move from the stack to
// the heap as those products grow), so the counts may differ by one or two, never by the step count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "snnpilot/snn/init.hpp"
#include "snnpilot/trainer/bptt.hpp"

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace {
std::atomic<long> g_allocations{0};
}

extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}

namespace snnpilot::trainer {
namespace {

long allocations_of_a_pass(snn::NetworkKind kind, int steps) {
  snn::Rng rng(2);
  const snn::NetworkParams p = snn::init_params(kind, rng);
  const Architecture arch = architecture_of(p);
  const NetTensors<float> t = tensors_of<float>(p);
  NetTensors<float> g = t.constant_like(0.0f);
  const int batch = 4;
  const Mat<float> u = Mat<float>::Random(p.n_inputs(), steps * batch);
  const Mat<float> gy = Mat<float>::Random(p.n_outputs(), steps * batch);
  BpttWorker<float> w;
  w.forward(arch, t, u, steps, batch, {});
  w.backward(gy, g);  // warm-up: workspaces sized for this shape
  const long before = g_allocations.load();
  w.forward(arch, t, u, steps, batch, {});
  w.backward(gy, g);
  return g_allocations.load() - before;
}

TEST(Allocation, TimeLoopsDoNotAllocate) {
  for (auto kind : {snn::NetworkKind::estimator, snn::NetworkKind::controller}) {
    // GIVEN a warmed-up worker WHEN it runs 1500 and 3000 steps THEN it allocates a handful of times for
    // both, independent of the steps
    const long a_short = allocations_of_a_pass(kind, 1500);
    const long a_long = allocations_of_a_pass(kind, 3000);
    EXPECT_LE(std::labs(a_long - a_short), 2) << snn::to_string(kind) << ": " << a_short << " vs " << a_long;
    EXPECT_LT(a_long, 20) << snn::to_string(kind);
    RecordProperty(std::string(snn::to_string(kind)) + "_allocations_per_pass", std::to_string(a_long));
  }
}

}  // namespace
}  // namespace snnpilot::trainer
