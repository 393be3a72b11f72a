#include "snnpilot/trainer/online.hpp"

#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>

#include <fmt/format.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/recorder/csv.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::trainer {
namespace fs = std::filesystem;

namespace {

// Cuts a torn last line (a crash mid-write) and returns the number of complete data rows.
std::uint64_t repair_and_count(const std::string& path, float& last_timestamp, bool& any) {
  std::string text = files::read_file(path, files::kMaxCsvBytes, "a dataset CSV file");
  const auto last_nl = text.rfind('\n');
  const std::size_t keep = last_nl == std::string::npos ? 0 : last_nl + 1;
  if (keep != text.size()) {
    std::error_code ec;
    fs::resize_file(path, keep, ec);
    if (ec) throw Error(SourceLocation{path, 0}, "cannot cut the torn last line: " + ec.message());
    text.resize(keep);
  }
  std::uint64_t rows = 0;
  std::size_t start = text.find('\n');  // skip the header
  if (start == std::string::npos) return 0;
  ++start;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    const auto comma = text.find(',', start);
    float ts = 0.0f;
    std::from_chars(text.data() + start, text.data() + std::min(end, comma), ts);
    last_timestamp = ts;  // column 0 is `timestamp` (recorder::training_columns)
    any = true;
    ++rows;
    start = end + 1;
  }
  return rows;
}

}  // namespace

OnlineDataset::OnlineDataset(std::string dir, int chunk_samples, int validation_period)
    : dir_(std::move(dir)),
      chunk_samples_(std::max(1, chunk_samples)),
      validation_period_(std::max(2, validation_period)) {
  std::error_code ec;
  for (const char* sub : {"Train", "Validation"}) {
    fs::create_directories(fs::path(dir_) / sub, ec);
    if (ec) throw Error(SourceLocation{dir_, 0}, "cannot create the dataset folder: " + ec.message());
  }
  const std::regex name(R"(f(\d+)_c(\d+)\.csv)");
  for (const char* sub : {"Train", "Validation"}) {
    for (const auto& e : fs::directory_iterator(fs::path(dir_) / sub)) {
      std::smatch m;
      const std::string file = e.path().filename().string();
      if (!std::regex_match(file, m, name)) continue;
      const auto flight = static_cast<std::uint32_t>(std::stoul(m[1]));
      const int chunk = std::stoi(m[2]);
      FlightFiles& ff = flights_[flight];
      float ts = 0.0f;
      bool any = false;
      const std::uint64_t rows = repair_and_count(e.path().string(), ts, any);
      ff.rows += rows;
      samples_ += rows;
      if (any && (!ff.any || ts > ff.last_timestamp)) ff.last_timestamp = ts, ff.any = true;
      (void)chunk;
    }
  }
  restored_ = samples_;
  line_.assign(recorder::training_columns().size() * 24 + 16, '\0');
}

OnlineDataset::~OnlineDataset() {
  close_all();
}

void OnlineDataset::close_all() {
  for (auto& [id, ff] : flights_)
    if (ff.f) std::fclose(ff.f), ff.f = nullptr;
}

std::string OnlineDataset::chunk_path(std::uint32_t flight, int chunk) const {
  const bool val = chunk % validation_period_ == validation_period_ - 1;
  const std::string name = fmt::format("f{:05}_c{:04}.csv", flight, chunk);
  return (fs::path(dir_) / (val ? "Validation" : "Train") / name).string();
}

bool OnlineDataset::append(const TrainingSample& s) {
  std::lock_guard lock(mutex_);
  FlightFiles& ff = flights_[s.flight_id];
  if (ff.any && !(s.timestamp > ff.last_timestamp)) return false;
  const int chunk = static_cast<int>(ff.rows / static_cast<std::uint64_t>(chunk_samples_));
  if (chunk != ff.open_chunk || !ff.f) {
    if (ff.f) std::fclose(ff.f);
    const std::string path = chunk_path(s.flight_id, chunk);
    const bool fresh = !fs::exists(path) || fs::file_size(path) == 0;
    ff.f = std::fopen(path.c_str(), "a");
    if (!ff.f) throw Error(SourceLocation{path, 0}, "cannot append to this dataset file");
    ff.open_chunk = chunk;
    if (fresh) {
      const auto& cols = recorder::training_columns();
      for (std::size_t i = 0; i < cols.size(); ++i) std::fprintf(ff.f, "%s%s", i ? "," : "", cols[i].name);
      std::fputc('\n', ff.f);
    }
  }
  char* p = line_.data();
  char* const end = line_.data() + line_.size();
  bool first = true;
  for (const auto& c : recorder::training_columns()) {
    if (!first) *p++ = ',';
    first = false;
    const float v = std::isfinite(s.*c.field) ? s.*c.field : 0.0f;
    p = std::to_chars(p, end, v).ptr;
  }
  *p++ = '\n';
  // One write and a flush: the row is in the kernel (survives a crash of this process) when we return.
  if (std::fwrite(line_.data(), 1, static_cast<std::size_t>(p - line_.data()), ff.f) !=
          static_cast<std::size_t>(p - line_.data()) ||
      std::fflush(ff.f) != 0)
    throw Error(SourceLocation{chunk_path(s.flight_id, chunk), 0}, "writing the sample failed (disk full?)");
  ff.rows += 1;
  ff.last_timestamp = s.timestamp;
  ff.any = true;
  ++samples_;
  return true;
}

std::uint64_t OnlineDataset::samples() const {
  std::lock_guard lock(mutex_);
  return samples_;
}

std::pair<FlightSet, FlightSet> OnlineDataset::load(const ColumnRecipe& recipe) const {
  std::pair<FlightSet, FlightSet> out{FlightSet(recipe), FlightSet(recipe)};
  std::lock_guard lock(mutex_);
  int k = 0;
  for (const char* sub : {"Train", "Validation"}) {
    FlightSet& set = k++ == 0 ? out.first : out.second;
    const fs::path folder = fs::path(dir_) / sub;
    set.set_origin(folder.string());
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(folder))
      if (e.path().extension() == ".csv") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      // Samples lost on the link leave gaps: each stretch between two is a flight of its own, and one
      // whose timestamps are not a 500 Hz series is left out with the reason (the others still train).
      for (const recorder::NumericCsv& piece : recorder::split_at_gaps(recorder::read_numeric_csv(f))) {
        try {
          recorder::check_timestamps(piece);
        } catch (const Error& e) {
          std::fprintf(stderr, "online dataset: rows left out of training: %s\n", e.what());
          continue;
        }
        set.add(FlightSet::make_flight(f, piece.header, piece.rows, piece.line_of_row, recipe));
      }
    }
  }
  return out;
}

// ------------------------------------------------------------------------------------------------------

OnlineTrainer::OnlineTrainer(OnlineDataset& data, OnlineOptions options,
                             std::function<void(const OnlineEvent&)> on_round)
    : OnlineTrainer(std::vector<OnlineDataset*>{&data}, std::move(options), std::move(on_round)) {}

OnlineTrainer::OnlineTrainer(std::vector<OnlineDataset*> data, OnlineOptions options,
                             std::function<void(const OnlineEvent&)> on_round)
    : data_(std::move(data)), o_(std::move(options)), on_round_(std::move(on_round)) {
  if (data_.empty() || std::find(data_.begin(), data_.end(), nullptr) != data_.end())
    throw Error("the online trainer needs at least one dataset, and no null one");
  if (!o_.model_path.empty() && fs::exists(o_.model_path)) {
    snn::NetworkParams p = snn::load_blob_file(o_.model_path);
    if (p.kind != o_.config.kind)
      throw Error(SourceLocation{o_.model_path, 0},
                  "holds a " + std::string(snn::to_string(p.kind)) + " network but the recipe (" +
                      o_.config.origin + ") trains a " + std::string(snn::to_string(o_.config.kind)) +
                      "; move it away or use another dataset folder");
    version_ = p.version;
    published_ = std::move(p);
  }
}

OnlineTrainer::~OnlineTrainer() {
  stop();
}

void OnlineTrainer::start() {
  std::lock_guard lock(m_);
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { loop(); });
}

void OnlineTrainer::stop() {
  {
    std::lock_guard lock(m_);
    stop_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void OnlineTrainer::notify() {
  {
    std::lock_guard lock(m_);
    kicked_ = true;
  }
  cv_.notify_all();
}

void OnlineTrainer::set_flying(snn::NetworkParams flying) {
  if (flying.kind != o_.config.kind)
    throw Error("the flying network is a " + std::string(snn::to_string(flying.kind)) +
                " network but the recipe (" + o_.config.origin + ") trains a " +
                std::string(snn::to_string(o_.config.kind)) + "; give the trainer a " +
                std::string(snn::to_string(flying.kind)) + " recipe (trainer/recipes/)");
  {
    std::lock_guard lock(m_);
    flying_ = std::move(flying);
    kicked_ = true;
  }
  cv_.notify_all();
}

bool OnlineTrainer::has_flying() const {
  std::lock_guard lock(m_);
  return flying_.has_value();
}

std::uint64_t OnlineTrainer::flying_version() const {
  std::lock_guard lock(m_);
  return flying_ ? flying_->version : 0;
}

std::string OnlineTrainer::last_error() const {
  std::lock_guard lock(m_);
  return last_error_;
}

std::uint64_t OnlineTrainer::samples() const {
  std::uint64_t n = 0;
  for (const OnlineDataset* d : data_) n += d->samples();
  return n;
}

void OnlineTrainer::loop() {
  for (;;) {
    {
      std::unique_lock lock(m_);
      cv_.wait_for(lock, std::chrono::milliseconds(500), [&] { return stop_ || kicked_; });
      if (stop_) return;
      kicked_ = false;
      if (o_.start_from_flying && !flying_) continue;  // nothing to fine-tune yet
    }
    const std::uint64_t n = samples();
    const bool due = first_ ? n > 0 : n >= trained_at_samples_ + o_.min_new_samples;
    if (!due || (first_ && n < o_.min_new_samples)) continue;
    try {
      round();
      std::lock_guard lock(m_);
      last_error_.clear();
    } catch (const std::exception& e) {
      // Typically: not yet one sequence in Train/ or Validation/. Try again after min_new_samples more.
      trained_at_samples_ = n;
      first_ = false;
      std::lock_guard lock(m_);
      last_error_ = e.what();
    }
  }
}

void OnlineTrainer::round() {
  const std::uint64_t n = samples();
  std::optional<snn::NetworkParams> flying;
  {
    std::lock_guard lock(m_);
    flying = flying_;
  }
  const snn::NetworkParams base = flying ? *flying : (published_ ? *published_ : initial_params(o_.config));
  const bool fresh = !flying && !published_;
  // A network that flies keeps its own scales and name: they are part of what it learned.
  TrainConfig cfg = o_.config;
  if (!fresh) adopt_scales_of(base, cfg);
  auto [train, val] = data_.front()->load(cfg.columns);
  for (std::size_t k = 1; k < data_.size(); ++k) {
    auto [t, v] = data_[k]->load(cfg.columns);
    for (auto& f : t.flights()) train.add(f);
    for (auto& f : v.flights()) val.add(f);
    train.set_origin(train.origin() + " + " + t.origin());
    val.set_origin(val.origin() + " + " + v.origin());
  }
  // Throws (and the round is retried after more data) while no sequence fits.
  Training run(std::move(cfg), std::move(train), std::move(val), base);
  trained_at_samples_ = n;
  first_ = false;
  OnlineEvent ev;
  ev.round = ++rounds_;
  ev.samples = n;
  ev.base_version = fresh ? 0 : base.version;
  if (o_.on_round_start) o_.on_round_start(ev.round, ev.base_version, n);
  // The bar to beat: the base on this round's validation data (a fresh network has none).
  ev.base_validation_loss =
      fresh ? std::numeric_limits<double>::infinity() : run.validate(tensors_of<float>(base)).loss;
  double best = std::numeric_limits<double>::infinity();
  while (!run.done()) {
    {
      std::lock_guard lock(m_);
      if (stop_) return;
    }
    const EpochRecord r = run.run_epoch();
    if (r.validated && !r.integrator_phase && r.validation.loss < best) best = r.validation.loss;
  }
  ev.validation_loss = best;
  if (!(best < ev.base_validation_loss)) {
    ev.reason = fmt::format(
        "validation loss {:.6g} is not below {:.6g}, the starting network's (v{}), on the same data", best,
        ev.base_validation_loss, ev.base_version);
    if (on_round_) on_round_(ev);
    return;
  }
  snn::NetworkParams candidate = run.best_params();
  if (o_.closed_loop && !fresh) {
    ev.closed_loop = o_.closed_loop(candidate, base);
    if (!ev.closed_loop->accepted) {
      ev.reason = ev.closed_loop->reason;
      if (on_round_) on_round_(ev);
      return;
    }
  }
  candidate.version = std::max(base.version, version_.load()) + 1;
  ev.reason = fmt::format("validation loss {:.6g} below {:.6g}, the starting network's (v{})", best,
                          ev.base_validation_loss, ev.base_version);
  if (ev.closed_loop) ev.reason += "; " + ev.closed_loop->reason;
  ev.accepted = true;
  ev.blob = snn::write_blob(candidate);
  ev.version = candidate.version;
  if (!o_.model_path.empty()) {
    const std::string tmp = o_.model_path + ".tmp";
    snn::write_file_bytes(tmp, ev.blob);
    fs::rename(tmp, o_.model_path);
  }
  version_ = candidate.version;
  published_ = std::move(candidate);
  if (on_round_) on_round_(ev);
}

}  // namespace snnpilot::trainer
