// Online training: an append-only dataset on disk fed one sample at a time, and a background trainer
// that retrains when enough new data has arrived. No DDS here; trainer/component/ wires these to topics.
//
// Dataset layout (the paper's format, readable by `snnpilot train --data DIR`):
//   DIR/Train/f<flight>_c<chunk>.csv, DIR/Validation/f<flight>_c<chunk>.csv
// A flight's samples are cut into chunks of `chunk_samples` rows; every `validation_period`-th chunk
// goes to Validation, the others to Train. Each append is written and flushed to the kernel before
// append() returns, so a crash of the process loses nothing already appended; on restart the folder is
// scanned, a torn last line is cut off, and appending continues after the last sample on disk (samples
// with a timestamp not after it are recognised as already stored and skipped).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "snnpilot/snn/network.hpp"
#include "snnpilot/trainer/recipe.hpp"
#include "snnpilot/types/messages.hpp"

namespace snnpilot::trainer {

class OnlineDataset {
 public:
  /// Opens (creating) the dataset folder and restores its state from the files in it. Throws
  /// snnpilot::Error naming a file that cannot be read or repaired.
  OnlineDataset(std::string dir, int chunk_samples, int validation_period);
  ~OnlineDataset();
  OnlineDataset(const OnlineDataset&) = delete;
  OnlineDataset& operator=(const OnlineDataset&) = delete;

  /// Appends one sample (thread-safe). False when it was already on disk (not after the flight's last
  /// stored timestamp). Throws snnpilot::Error when the file cannot be written.
  bool append(const TrainingSample& s);
  /// Samples on disk.
  std::uint64_t samples() const;
  /// Samples restored from disk when opened.
  std::uint64_t restored() const { return restored_; }
  const std::string& dir() const { return dir_; }
  /// Reads Train/ and Validation/ as flight sets (flushes first). Either may be empty.
  std::pair<FlightSet, FlightSet> load(const ColumnRecipe& recipe) const;

 private:
  struct FlightFiles {
    std::uint64_t rows = 0;  // over all chunks
    float last_timestamp = 0.0f;
    bool any = false;
    int open_chunk = -1;
    std::FILE* f = nullptr;
  };
  std::string chunk_path(std::uint32_t flight, int chunk) const;
  void close_all();
  std::string dir_;
  int chunk_samples_;
  int validation_period_;
  mutable std::mutex mutex_;
  std::map<std::uint32_t, FlightFiles> flights_;
  std::uint64_t samples_ = 0;
  std::uint64_t restored_ = 0;
  std::vector<char> line_;
};

struct OnlineOptions {
  TrainConfig config;                 ///< the recipe (epochs = epochs per round)
  std::uint64_t min_new_samples = 0;  ///< retrain after this many new samples (and at start if data suffices)
  std::string model_path;             ///< where the published model is kept (its version survives restarts)
};

/// What the background trainer tells its owner.
struct OnlineEvent {
  std::vector<std::uint8_t> blob;  ///< the .snnw bytes of the improved model
  std::uint64_t version = 0;       ///< strictly increasing, also across restarts
  double validation_loss = 0.0;
  int round = 0;
};

/// Trains in its own thread: whenever `min_new_samples` new samples are on disk and the data holds at
/// least one training and one validation sequence, runs `epochs` epochs from the last published model
/// (or a fresh one), and calls `on_improved` (from the training thread) every time the validation loss
/// beats that of the published model on the same validation data.
class OnlineTrainer {
 public:
  OnlineTrainer(OnlineDataset& data, OnlineOptions options,
                std::function<void(const OnlineEvent&)> on_improved);
  ~OnlineTrainer();
  void start();
  void stop();
  /// Wakes the thread to check for new data (cheap; call after appends).
  void notify();
  std::uint64_t version() const { return version_.load(); }
  int rounds() const { return rounds_.load(); }
  /// The last error of a round (data that does not fit yet, …), empty if none.
  std::string last_error() const;

 private:
  void loop();
  void round();
  OnlineDataset& data_;
  OnlineOptions o_;
  std::function<void(const OnlineEvent&)> on_improved_;
  std::optional<snn::NetworkParams> published_;
  std::atomic<std::uint64_t> version_{0};
  std::atomic<int> rounds_{0};
  std::uint64_t trained_at_samples_ = 0;
  bool first_ = true;
  std::thread thread_;
  mutable std::mutex m_;
  std::condition_variable cv_;
  bool stop_ = false;
  bool kicked_ = false;
  std::string last_error_;
};

}  // namespace snnpilot::trainer
