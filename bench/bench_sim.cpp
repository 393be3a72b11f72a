// Simulator and closed-loop throughput: how much faster than real time the in-process loop runs.
#include <benchmark/benchmark.h>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/flight/sim_loop.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace {
using namespace snnpilot;

void BM_SimulatorControlStep(benchmark::State& st) {
  const sim::Simulator sim(sim::default_sim_params());
  sim::State s = sim.initial_state(1);
  TorqueCommand c;
  c.thrust = float(sim.hover_command());
  for (auto _ : st) {
    sim.step(s, c);
    benchmark::DoNotOptimize(s.imu.last);
  }
  st.SetItemsProcessed(st.iterations());  // control steps (2 ms of flight each)
}
BENCHMARK(BM_SimulatorControlStep);

void BM_ExpertStep(benchmark::State& st) {
  expert::ExpertController e;
  Imu m;
  m.acc_z_g = 1;
  AttitudeSetpoint sp;
  sp.thrust = 40000;
  sp.roll_deg = 3;
  for (auto _ : st) {
    ++m.seq;
    benchmark::DoNotOptimize(e.step(m, sp));
  }
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_ExpertStep);

void BM_SimLoopManualWithDisturbances(benchmark::State& st) {
  const sim::Simulator sim(sim::default_sim_params());
  const auto cp = commander::default_commander_params();
  const commander::Commander cmd(cp, commander::make_profile("manual", cp), sim.hover_command());
  expert::ExpertController e;
  flight::SimLoopOptions opt;
  opt.disturbance = commander::disturbance_defaults(commander::DisturbanceMode::Paper);
  flight::SimLoop loop(sim, cmd, e, 1, opt);
  for (auto _ : st) benchmark::DoNotOptimize(loop.step().flown);
  st.SetItemsProcessed(st.iterations());
  st.counters["x_real_time"] =
      benchmark::Counter(double(st.iterations()) * 0.002, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimLoopManualWithDisturbances);
}  // namespace
