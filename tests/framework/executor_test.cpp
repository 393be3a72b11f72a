#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "snnpilot/framework/executor.hpp"

using namespace snnpilot::framework;
using namespace std::chrono_literals;

TEST(Executor, RunsPostedWorkInOrderOnOneThread) {
  Executor ex;
  ex.start();
  std::vector<int> order;
  std::thread::id worker;
  for (int i = 0; i < 100; ++i)
    ex.post([&, i] {
      if (i == 0) worker = std::this_thread::get_id();
      EXPECT_EQ(std::this_thread::get_id(), worker);
      order.push_back(i);
    });
  ex.run_sync([] {});
  ASSERT_EQ(order.size(), 100u);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(order[i], i);
  EXPECT_NE(worker, std::this_thread::get_id());
  ex.stop();
  EXPECT_FALSE(ex.post([] {}));
}

TEST(Executor, TimerFiresPeriodicallyAndStops) {
  Executor ex;
  ex.start();
  std::atomic<int> ticks{0};
  ex.add_timer(10ms, [&] { ++ticks; });
  std::this_thread::sleep_for(205ms);
  ex.stop();
  const int n = ticks.load();
  // 20 periods in 205 ms; generous bounds because the machine is shared
  EXPECT_GE(n, 5);
  EXPECT_LE(n, 21);
  std::this_thread::sleep_for(30ms);
  EXPECT_EQ(ticks.load(), n);
}
