#include "snnpilot/trainer/engine.hpp"

#include <algorithm>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "snnpilot/common/error.hpp"
#if defined(__x86_64__) || defined(__i386__)
#include <xmmintrin.h>
#define SNNPILOT_HAVE_MXCSR 1
#endif

namespace snnpilot::trainer {

struct ThreadPool::Shared {
  std::mutex m;
  std::condition_variable start, done;
  const std::function<void(int)>* job = nullptr;
  std::uint64_t generation = 0;
  int pending = 0;
  bool stop = false;
  std::exception_ptr error;
  std::vector<std::thread> threads;
};

ThreadPool::ThreadPool(int threads) : threads_(std::max(1, threads)), shared_(std::make_unique<Shared>()) {
  for (int w = 1; w < threads_; ++w) {
    shared_->threads.emplace_back([this, w] {
      Shared& s = *shared_;
      std::uint64_t seen = 0;
      for (;;) {
        const std::function<void(int)>* job = nullptr;
        {
          std::unique_lock lock(s.m);
          s.start.wait(lock, [&] { return s.stop || s.generation != seen; });
          if (s.stop) return;
          seen = s.generation;
          job = s.job;
        }
        std::exception_ptr err;
        try {
          (*job)(w);
        } catch (...) {
          err = std::current_exception();
        }
        std::lock_guard lock(s.m);
        if (err && !s.error) s.error = err;
        if (--s.pending == 0) s.done.notify_all();
      }
    });
  }
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(shared_->m);
    shared_->stop = true;
  }
  shared_->start.notify_all();
  for (auto& t : shared_->threads) t.join();
}

void ThreadPool::run(const std::function<void(int)>& job) {
  Shared& s = *shared_;
  {
    std::lock_guard lock(s.m);
    s.job = &job;
    s.pending = threads_ - 1;
    s.error = nullptr;
    ++s.generation;
  }
  s.start.notify_all();
  std::exception_ptr err;
  try {
    job(0);
  } catch (...) {
    err = std::current_exception();
  }
  std::unique_lock lock(s.m);
  s.done.wait(lock, [&] { return s.pending == 0; });
  if (!err) err = s.error;
  if (err) std::rethrow_exception(err);
}

namespace {

// Sets FTZ and DAZ on this thread for the scope, restoring the previous mode after.
class DenormalsOff {
 public:
  explicit DenormalsOff(bool on) {
#ifdef SNNPILOT_HAVE_MXCSR
    if (on) {
      saved_ = _mm_getcsr();
      _mm_setcsr(saved_ | 0x8040u);  // FTZ (bit 15) | DAZ (bit 6)
      active_ = true;
    }
#else
    (void)on;
#endif
  }
  ~DenormalsOff() {
#ifdef SNNPILOT_HAVE_MXCSR
    if (active_) _mm_setcsr(saved_);
#endif
  }

 private:
  unsigned saved_ = 0;
  bool active_ = false;
};

}  // namespace

template <class S>
struct BpttEngine<S>::Chunk {
  BpttWorker<S> worker;
  Mat<S> inputs, targets, grad_y;
  NetTensors<S> grad;
  LossValue loss;
  std::vector<int> skips;  ///< per sequence of the chunk: unscored steps (capacity kept between passes)
  Mat<S> spike_grad;       ///< layers × sequences: the activity penalty's dL/ds (LIF neurons)
};

// The chunk's spike rate and, when asked, the activity penalty (loss.hpp) and its gradient: per layer and
// sequence, r = Σ_t Σ_{LIF k} s / (T·n_LIF); penalty Σ_l max(0, r − r*)² / B; dP/ds = 2·max(0, r − r*) /
// (T·n_LIF·B) times the weight, the same for every LIF neuron and step of that sequence.
template <class S>
void BpttEngine<S>::activity_terms(Chunk& c, int T, int bw, int B, double total_neurons,
                                   const LossOptions& loss, bool gradient) const {
  const int L = arch_.layer_count();
  if (gradient && (c.spike_grad.rows() != L || c.spike_grad.cols() != bw)) c.spike_grad.resize(L, bw);
  double spikes_all = 0.0;
  for (int l = 0; l < L; ++l) {
    const Mat<S>& s = c.worker.spikes(l);
    const Vec<float>& integ = arch_.integrator[static_cast<std::size_t>(l)];
    const int n = arch_.sizes[static_cast<std::size_t>(l)];
    int n_lif = 0;
    for (int k = 0; k < n; ++k) n_lif += integ[k] == 0.0f;
    for (int b = 0; b < bw; ++b) {
      double all = 0.0, lif = 0.0;
      for (int t = 0; t < T; ++t) {
        const S* col = s.col(static_cast<Eigen::Index>(t) * bw + b).data();
        for (int k = 0; k < n; ++k) {
          all += double(col[k]);
          if (integ[k] == 0.0f) lif += double(col[k]);
        }
      }
      spikes_all += all;
      const double r = n_lif > 0 ? lif / (double(T) * n_lif) : 0.0;
      const double excess = std::max(0.0, r - loss.activity_target);
      if (loss.activity_weight > 0.0) c.loss.activity += excess * excess / double(B);
      if (gradient)
        c.spike_grad(l, b) =
            n_lif > 0 ? static_cast<S>(loss.activity_weight * 2.0 * excess / (double(T) * n_lif * B)) : S(0);
    }
  }
  c.loss.spike_rate = spikes_all / (double(T) * total_neurons * B);
}

template <class S>
BpttEngine<S>::BpttEngine(Architecture arch, BpttOptions options, int threads)
    : arch_(std::move(arch)), options_(options), pool_(threads) {
  for (int w = 0; w < pool_.size(); ++w) chunks_.push_back(std::make_unique<Chunk>());
}

template <class S>
BpttEngine<S>::~BpttEngine() = default;

template <class S>
LossValue BpttEngine<S>::loss_and_gradient(const NetTensors<S>& params, const SequenceBatch<S>& batch,
                                           const LossOptions& loss, NetTensors<S>& grad) {
  return run(params, batch, loss, &grad, nullptr);
}

template <class S>
LossValue BpttEngine<S>::evaluate(const NetTensors<S>& params, const SequenceBatch<S>& batch,
                                  const LossOptions& loss, Mat<S>* y) {
  return run(params, batch, loss, nullptr, y);
}

template <class S>
LossValue BpttEngine<S>::run(const NetTensors<S>& params, const SequenceBatch<S>& batch,
                             const LossOptions& loss, NetTensors<S>* grad, Mat<S>* y) {
  const int T = batch.steps;
  const int B = batch.batch;
  const int workers = std::min(pool_.size(), std::max(B, 1));
  if (y && (y->rows() != arch_.n_outputs || y->cols() != static_cast<Eigen::Index>(T) * B))
    y->resize(arch_.n_outputs, static_cast<Eigen::Index>(T) * B);
  if (!batch.skip.empty() && batch.skip.size() != static_cast<std::size_t>(B))
    throw Error("bptt: the batch has " + std::to_string(batch.skip.size()) + " skip counts for " +
                std::to_string(B) + " sequences");
  auto skip_of = [&](int b) {
    const int k = batch.skip.empty() ? loss.skip_steps : batch.skip[static_cast<std::size_t>(b)];
    return std::min(std::max(k, 0), T);
  };
  double total_scored = 0;
  for (int b = 0; b < B; ++b) total_scored += T - skip_of(b);
  double total_neurons = 0;
  for (int n : arch_.sizes) total_neurons += n;
  auto job = [&](int w) {
    if (w >= workers) return;
    const DenormalsOff ftz(options_.flush_denormals && std::is_same_v<S, float>);
    Chunk& c = *chunks_[static_cast<std::size_t>(w)];
    const int b0 = B * w / workers, b1 = B * (w + 1) / workers, bw = b1 - b0;
    const Eigen::Index cols = static_cast<Eigen::Index>(T) * bw;
    if (c.inputs.rows() != batch.inputs.rows() || c.inputs.cols() != cols)
      c.inputs.resize(batch.inputs.rows(), cols);
    if (c.targets.rows() != batch.targets.rows() || c.targets.cols() != cols)
      c.targets.resize(batch.targets.rows(), cols);
    for (int t = 0; t < T; ++t) {
      c.inputs.middleCols(static_cast<Eigen::Index>(t) * bw, bw) =
          batch.inputs.middleCols(static_cast<Eigen::Index>(t) * B + b0, bw);
      c.targets.middleCols(static_cast<Eigen::Index>(t) * bw, bw) =
          batch.targets.middleCols(static_cast<Eigen::Index>(t) * B + b0, bw);
    }
    const Mat<S>& out = c.worker.forward(arch_, params, c.inputs, T, bw, options_);
    c.skips.resize(static_cast<std::size_t>(bw));
    for (int b = 0; b < bw; ++b) c.skips[static_cast<std::size_t>(b)] = skip_of(b0 + b);
    c.loss =
        sequence_loss<S>(out, c.targets, T, bw, total_scored, c.skips, B, loss, grad ? &c.grad_y : nullptr);
    const bool penalise = loss.activity_weight > 0.0;
    // The spike rate is for validation's figures; a training pass without the penalty skips the count.
    if (penalise || !grad) activity_terms(c, T, bw, B, total_neurons, loss, penalise && grad);
    if (grad) {
      if (c.grad.layers.size() != params.layers.size() || c.grad.size() != params.size()) c.grad = params;
      c.grad.set_constant(S(0));
      c.worker.backward(c.grad_y, c.grad, penalise ? &c.spike_grad : nullptr);
    }
    if (y)
      for (int t = 0; t < T; ++t)
        y->middleCols(static_cast<Eigen::Index>(t) * B + b0, bw) =
            out.middleCols(static_cast<Eigen::Index>(t) * bw, bw);
  };
  pool_.run(job);
  LossValue total;
  for (int w = 0; w < workers; ++w) total += chunks_[static_cast<std::size_t>(w)]->loss;
  if (grad) {
    if (grad->layers.size() != params.layers.size() || grad->size() != params.size()) *grad = params;
    *grad = chunks_[0]->grad;
    for (int w = 1; w < workers; ++w) {
      auto& g = chunks_[static_cast<std::size_t>(w)]->grad;
      grad->visit_with(g, arch_.names, [](const std::string&, S* a, S* b, Eigen::Index n) {
        for (Eigen::Index k = 0; k < n; ++k) a[k] += b[k];
      });
    }
  }
  return total;
}

template class BpttEngine<float>;
template class BpttEngine<double>;

}  // namespace snnpilot::trainer
