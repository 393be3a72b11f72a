// The trainer's resumable checkpoint: parameters, optimiser moments, the epoch and the best model so far,
// in one little-endian file written atomically (Training::save_checkpoint / load_checkpoint).
#include <cstring>
#include <sstream>
#include <string>

#include <fmt/printf.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::trainer {
namespace {
constexpr char kCheckpointMagic[8] = {'S', 'N', 'N', 'T', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t kCheckpointVersion = 1;

struct Writer {
  std::string bytes;
  template <class T>
  void pod(const T& v) {
    bytes.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void str(const std::string& s) {
    pod<std::uint64_t>(s.size());
    bytes.append(s);
  }
  void floats(const float* d, std::size_t n) {
    pod<std::uint64_t>(n);
    bytes.append(reinterpret_cast<const char*>(d), n * sizeof(float));
  }
};

struct Reader {
  const std::string& bytes;
  std::string path;
  std::size_t at = 0;
  void need(std::size_t n) {
    if (at + n > bytes.size())
      throw Error(SourceLocation{path, 0}, "checkpoint is truncated (byte " + std::to_string(at) + ")");
  }
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = bytes.substr(at, n);
    at += n;
    return s;
  }
  void floats(float* d, std::size_t n, const std::string& what) {
    const auto m = pod<std::uint64_t>();
    if (m != n)
      throw Error(SourceLocation{path, 0}, "checkpoint " + what + " has " + std::to_string(m) +
                                               " values but this network needs " + std::to_string(n));
    need(n * sizeof(float));
    std::memcpy(d, bytes.data() + at, n * sizeof(float));
    at += n * sizeof(float);
  }
};

void write_tensors(Writer& w, NetTensors<float>& t, const Architecture& a) {
  t.visit(a.names,
          [&](const std::string&, float* d, Eigen::Index n) { w.floats(d, static_cast<std::size_t>(n)); });
}
void read_tensors(Reader& r, NetTensors<float>& t, const Architecture& a, const std::string& what) {
  t.visit(a.names, [&](const std::string& name, float* d, Eigen::Index n) {
    r.floats(d, static_cast<std::size_t>(n), what + " `" + name + "`");
  });
}

}  // namespace

void Training::save_checkpoint(const std::string& path) const {
  Writer w;
  w.bytes.append(kCheckpointMagic, sizeof kCheckpointMagic);
  w.pod(kCheckpointVersion);
  w.str(std::string(snn::to_string(cfg_.kind)));
  w.pod<std::int32_t>(epoch_);
  w.pod<std::int32_t>(best_epoch_);
  w.pod<std::int32_t>(stale_validations_);
  w.pod<double>(best_loss_);
  w.pod<double>(elapsed_s_);
  w.pod<std::int64_t>(optimizer_->steps());
  std::ostringstream rs;
  rs << rng_;
  w.str(rs.str());
  const auto cur = snn::write_blob(current_params());
  const auto best = snn::write_blob(best_);
  w.str(std::string(cur.begin(), cur.end()));
  w.str(std::string(best.begin(), best.end()));
  write_tensors(w, optimizer_->first_moment(), arch_);
  write_tensors(w, optimizer_->second_moment(), arch_);
  w.pod<std::uint64_t>(history_.size());
  for (const auto& r : history_) {
    w.pod<std::int32_t>(r.epoch);
    w.pod(r.train_loss), w.pod(r.lr), w.pod(r.grad_norm), w.pod(r.sample_steps_per_s), w.pod(r.elapsed_s);
    w.pod<std::uint8_t>(r.validated), w.pod<std::uint8_t>(r.improved);
    w.pod(r.validation.loss);
    w.pod<std::uint64_t>(r.validation.rmse.size());
    for (std::size_t k = 0; k < r.validation.rmse.size(); ++k)
      w.pod(r.validation.rmse[k]), w.pod(r.validation.rho[k]);
  }
  files::write_file_atomically(path, w.bytes);
}

void Training::load_checkpoint(const std::string& path) {
  const std::string bytes = files::read_file(path, files::kMaxCheckpointBytes, "a trainer checkpoint");
  Reader r{bytes, path};
  r.need(sizeof kCheckpointMagic);
  if (std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
    throw Error(SourceLocation{path, 0}, "not a trainer checkpoint (bad magic)");
  r.at = sizeof kCheckpointMagic;
  const auto version = r.pod<std::uint32_t>();
  if (version != kCheckpointVersion)
    throw Error(SourceLocation{path, 0}, "checkpoint format " + std::to_string(version) +
                                             " is not known (this trainer reads " +
                                             std::to_string(kCheckpointVersion) + ")");
  const std::string kind = r.str();
  if (kind != snn::to_string(cfg_.kind))
    throw Error(SourceLocation{path, 0}, "checkpoint holds a " + kind + " network but the recipe (" +
                                             cfg_.origin + ") trains a " +
                                             std::string(snn::to_string(cfg_.kind)));
  const int epoch = r.pod<std::int32_t>();
  const int best_epoch = r.pod<std::int32_t>();
  const int stale = r.pod<std::int32_t>();
  const double best_loss = r.pod<double>();
  const double elapsed = r.pod<double>();
  const auto steps = r.pod<std::int64_t>();
  std::istringstream rs(r.str());
  std::mt19937_64 rng;
  rs >> rng;
  const std::string cur = r.str(), best = r.str();
  snn::NetworkParams pc, pb;
  try {
    pc = snn::read_blob({reinterpret_cast<const std::uint8_t*>(cur.data()), cur.size()});
    pb = snn::read_blob({reinterpret_cast<const std::uint8_t*>(best.data()), best.size()});
    base_.check_same_shapes(pc);
  } catch (const std::exception& e) {
    throw Error(SourceLocation{path, 0},
                std::string("checkpoint parameters do not fit this recipe's network: ") + e.what());
  }
  check_fits(pc, "the checkpoint's parameters");
  NetTensors<float> t = tensors_of<float>(pc);
  if (t.size() != params_.size())
    throw Error(SourceLocation{path, 0}, "checkpoint network has " + std::to_string(t.size()) +
                                             " parameters but this recipe's has " +
                                             std::to_string(params_.size()));
  read_tensors(r, optimizer_->first_moment(), arch_, "first moment");
  read_tensors(r, optimizer_->second_moment(), arch_, "second moment");
  std::vector<EpochRecord> hist(r.pod<std::uint64_t>());
  for (auto& h : hist) {
    h.epoch = r.pod<std::int32_t>();
    h.train_loss = r.pod<double>(), h.lr = r.pod<double>(), h.grad_norm = r.pod<double>();
    h.sample_steps_per_s = r.pod<double>(), h.elapsed_s = r.pod<double>();
    h.validated = r.pod<std::uint8_t>() != 0, h.improved = r.pod<std::uint8_t>() != 0;
    h.validation.loss = r.pod<double>();
    const auto k = r.pod<std::uint64_t>();
    for (std::uint64_t i = 0; i < k; ++i)
      h.validation.rmse.push_back(r.pod<double>()), h.validation.rho.push_back(r.pod<double>());
  }
  for (auto& h : hist) h.integrator_phase = h.epoch <= cfg_.integrator_epochs;
  params_ = std::move(t);
  base_ = pc;
  best_ = pb;
  epoch_ = epoch, best_epoch_ = best_epoch, stale_validations_ = stale;
  best_loss_ = best_loss, elapsed_s_ = elapsed;
  optimizer_->set_steps(steps);
  rng_ = rng;
  history_ = std::move(hist);
}

void write_history_csv(const std::string& path, const std::vector<EpochRecord>& history,
                       const std::vector<std::string>& names) {
  std::ostringstream f;
  f << "epoch,train_loss,val_loss,lr,grad_norm,sample_steps_per_s,elapsed_s,improved";
  for (const auto& n : names) f << ",val_rmse_" << n;
  for (const auto& n : names) f << ",val_rho_" << n;
  f << "\n";
  auto num = [](double x) { return fmt::sprintf("%.8g", x); };
  for (const auto& r : history) {
    f << r.epoch << "," << num(r.train_loss) << "," << (r.validated ? num(r.validation.loss) : "") << ","
      << num(r.lr) << "," << num(r.grad_norm) << "," << num(r.sample_steps_per_s) << "," << num(r.elapsed_s)
      << "," << (r.improved ? 1 : 0);
    for (std::size_t k = 0; k < names.size(); ++k)
      f << "," << (r.validated && k < r.validation.rmse.size() ? num(r.validation.rmse[k]) : "");
    for (std::size_t k = 0; k < names.size(); ++k)
      f << "," << (r.validated && k < r.validation.rho.size() ? num(r.validation.rho[k]) : "");
    f << "\n";
  }
  files::write_file_atomically(path, f.str());
}

}  // namespace snnpilot::trainer
