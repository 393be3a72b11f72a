// Hot swap of an immutable parameter set between two steps, lock-free in the step path.
//
// Why not std::atomic<std::shared_ptr<const T>>: libstdc++ 12 implements it with an internal spin lock
// (is_lock_free() is false), and the reader would also touch a shared reference count that the writer
// thread contends on. This slot uses hazard pointers instead:
//   reader (the step): p = current; hazard[i] = p; re-read current until it equals p  → use *p → hazard[i] =
//   null writer (swap):     old = exchange(current, next); retire old; free retired sets no hazard points to
// The reader never blocks, allocates or frees; a parameter set is freed only by a writer, and only when no
// reader holds it, so a step always sees one set from start to end.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <vector>

namespace snnpilot::snn {

template <class T>
class HotSwapSlot {
 public:
  /// Concurrent readers supported (each Guard holds one hazard slot while it lives).
  static constexpr std::size_t kMaxReaders = 32;

  explicit HotSwapSlot(std::shared_ptr<const T> initial) {
    current_.store(initial.get(), std::memory_order_seq_cst);
    owned_current_ = std::move(initial);
  }
  HotSwapSlot(const HotSwapSlot&) = delete;
  HotSwapSlot& operator=(const HotSwapSlot&) = delete;

  /// Holds one parameter set for as long as it lives. Not copyable; movable.
  class Guard {
   public:
    Guard(Guard&& o) noexcept : hazard_(o.hazard_), ptr_(o.ptr_) { o.hazard_ = nullptr; }
    Guard& operator=(Guard&&) = delete;
    ~Guard() {
      if (hazard_) hazard_->store(nullptr, std::memory_order_release);
    }
    const T& operator*() const noexcept { return *ptr_; }
    const T* operator->() const noexcept { return ptr_; }
    const T* get() const noexcept { return ptr_; }

   private:
    friend class HotSwapSlot;
    Guard(std::atomic<const T*>* h, const T* p) noexcept : hazard_(h), ptr_(p) {}
    std::atomic<const T*>* hazard_;
    const T* ptr_;
  };

  /// The step path: lock-free (a retry only when a swap lands between two loads), no allocation.
  /// More than kMaxReaders simultaneous guards spin until one is released.
  Guard acquire() const noexcept {
    for (;;) {
      for (auto& h : hazards_) {
        const T* p = current_.load(std::memory_order_seq_cst);
        const T* expected = nullptr;
        if (!h.compare_exchange_strong(expected, p, std::memory_order_seq_cst)) continue;
        // Published the hazard; it protects p only if p is still current (else a writer may have missed it).
        for (;;) {
          const T* q = current_.load(std::memory_order_seq_cst);
          if (q == p) return Guard(&h, p);
          p = q;
          h.store(p, std::memory_order_seq_cst);
        }
      }
    }
  }

  /// Writer side (any thread; writers serialise on a mutex the step never takes). `next` becomes current
  /// for every step that starts after this returns; the previous set is freed once no step uses it.
  void publish(std::shared_ptr<const T> next) {
    std::lock_guard lock(writer_mutex_);
    current_.store(next.get(), std::memory_order_seq_cst);
    retired_.push_back(std::move(owned_current_));
    owned_current_ = std::move(next);
    collect_locked();
  }

  /// The current set, as shared ownership (writer side, takes the writer mutex).
  std::shared_ptr<const T> current() const {
    std::lock_guard lock(writer_mutex_);
    return owned_current_;
  }

  /// Frees retired sets no reader holds; returns how many remain retired.
  std::size_t collect() {
    std::lock_guard lock(writer_mutex_);
    return collect_locked();
  }

 private:
  std::size_t collect_locked() {
    std::vector<std::shared_ptr<const T>> keep;
    for (auto& r : retired_) {
      bool held = false;
      for (auto& h : hazards_) held = held || h.load(std::memory_order_seq_cst) == r.get();
      if (held) keep.push_back(std::move(r));
    }
    retired_ = std::move(keep);  // dropped shared_ptrs free their sets here, on the writer thread
    return retired_.size();
  }

  std::atomic<const T*> current_{nullptr};
  mutable std::array<std::atomic<const T*>, kMaxReaders> hazards_{};
  mutable std::mutex writer_mutex_;
  std::shared_ptr<const T> owned_current_;
  std::vector<std::shared_ptr<const T>> retired_;
};

}  // namespace snnpilot::snn
