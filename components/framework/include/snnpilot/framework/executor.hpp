// A component's own thread: runs its callbacks and timers one at a time, in order.
//
// DDS listeners only take samples and post them here, so a callback may publish (which, in one process,
// delivers synchronously to the next component) without re-entering itself, and a component's state
// needs no lock against its own callbacks (like a ROS 2 mutually-exclusive callback group).
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace snnpilot::framework {

class Executor {
 public:
  using Clock = std::chrono::steady_clock;
  Executor() = default;
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  void start();
  /// Stops the thread after the callback that is running; queued work is dropped. Safe to call twice.
  void stop();
  /// Queues work; returns false once stopped.
  bool post(std::function<void()> work);
  /// A periodic timer; the first call is one period from now. Missed periods are skipped, not bunched.
  void add_timer(std::chrono::nanoseconds period, std::function<void()> callback);
  void clear_timers();
  /// Runs `work` on the executor and waits for it (from any thread but the executor's own).
  void run_sync(std::function<void()> work);
  bool on_executor_thread() const { return std::this_thread::get_id() == thread_.get_id(); }
  std::size_t queued() const;

 private:
  struct Timer {
    std::chrono::nanoseconds period;
    Clock::time_point next;
    std::function<void()> callback;
  };
  void loop();

  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::function<void()>> queue_;
  std::vector<Timer> timers_;
  bool running_ = false;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace snnpilot::framework
