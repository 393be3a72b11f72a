#include "snnpilot/framework/executor.hpp"

#include <future>

namespace snnpilot::framework {

Executor::~Executor() {
  stop();
}

void Executor::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (running_) return;
  running_ = true;
  stopping_ = false;
  thread_ = std::thread([this] { loop(); });
}

void Executor::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_) return;
    stopping_ = true;
    queue_.clear();
  }
  cv_.notify_all();
  // From a callback: the loop ends when it returns; the owner's next stop() (or the destructor) joins.
  if (on_executor_thread()) return;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  running_ = false;
  timers_.clear();
}

bool Executor::post(std::function<void()> work) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!running_ || stopping_) return false;
    queue_.push_back(std::move(work));
  }
  cv_.notify_one();
  return true;
}

void Executor::add_timer(std::chrono::nanoseconds period, std::function<void()> callback) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    timers_.push_back({period, Clock::now() + period, std::move(callback)});
  }
  cv_.notify_one();
}

void Executor::clear_timers() {
  std::lock_guard<std::mutex> lock(mutex_);
  timers_.clear();
}

void Executor::run_sync(std::function<void()> work) {
  std::promise<void> done;
  auto fut = done.get_future();
  if (!post([&] {
        work();
        done.set_value();
      })) {
    work();  // not running: nothing else can run concurrently
    return;
  }
  fut.wait();
}

std::size_t Executor::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

void Executor::loop() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    if (!queue_.empty()) {
      auto work = std::move(queue_.front());
      queue_.pop_front();
      lock.unlock();
      work();
      lock.lock();
      continue;
    }
    // Due timers run one at a time; the lock is released while a callback runs.
    const auto now = Clock::now();
    Clock::time_point next = Clock::time_point::max();
    std::function<void()> due;
    for (auto& t : timers_) {
      if (t.next <= now) {
        due = t.callback;
        // Skip missed periods instead of firing a burst after a stall.
        while (t.next <= now) t.next += t.period;
        break;
      }
      next = std::min(next, t.next);
    }
    if (due) {
      lock.unlock();
      due();
      lock.lock();
      continue;
    }
    if (next == Clock::time_point::max()) {
      cv_.wait(lock);
    } else {
      cv_.wait_until(lock, next);
    }
  }
}

}  // namespace snnpilot::framework
