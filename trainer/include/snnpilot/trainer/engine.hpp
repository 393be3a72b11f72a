// The batch-parallel BPTT engine: splits a batch of sequences over threads (each a BpttWorker with its
// own workspaces and gradient), computes loss and gradient per chunk and adds the chunks up. Threads
// are started once and reused.
#pragma once

#include <functional>
#include <memory>

#include "snnpilot/trainer/bptt.hpp"
#include "snnpilot/trainer/loss.hpp"

namespace snnpilot::trainer {

/// Fixed threads that run one job per call: run(f) calls f(0) … f(n−1) in parallel (f(0) on the
/// calling thread) and returns when all are done. The first exception is rethrown.
class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;
  int size() const { return threads_; }
  void run(const std::function<void(int)>& job);

 private:
  struct Shared;
  int threads_;
  std::unique_ptr<Shared> shared_;
};

template <class S>
class BpttEngine {
 public:
  BpttEngine(Architecture arch, BpttOptions options, int threads);
  ~BpttEngine();

  /// Forward, loss and backward over the batch. `grad` is overwritten with dL/dparameters (resized to
  /// the shapes of params when it does not fit).
  LossValue loss_and_gradient(const NetTensors<S>& params, const SequenceBatch<S>& batch,
                              const LossOptions& loss, NetTensors<S>& grad);
  /// Forward and loss only; the outputs into *y (n_outputs × steps·batch) when y is not null.
  LossValue evaluate(const NetTensors<S>& params, const SequenceBatch<S>& batch, const LossOptions& loss,
                     Mat<S>* y = nullptr);

  const Architecture& architecture() const { return arch_; }
  const BpttOptions& options() const { return options_; }
  void set_options(const BpttOptions& o) { options_ = o; }
  int threads() const { return pool_.size(); }

 private:
  struct Chunk;
  LossValue run(const NetTensors<S>& params, const SequenceBatch<S>& batch, const LossOptions& loss,
                NetTensors<S>* grad, Mat<S>* y);
  void activity_terms(Chunk& c, int steps, int chunk_batch, int batch, double total_neurons,
                      const LossOptions& loss, bool gradient) const;
  Architecture arch_;
  BpttOptions options_;
  ThreadPool pool_;
  std::vector<std::unique_ptr<Chunk>> chunks_;
};

}  // namespace snnpilot::trainer
