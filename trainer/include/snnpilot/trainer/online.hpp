// Online training: an append-only dataset on disk fed one sample at a time, and a background trainer
// that retrains when enough new data has arrived. No DDS here; components/trainer/ wires these to topics.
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
  /// Reads Train/ and Validation/ as flight sets (flushes first). Either may be empty. A file is cut at
  /// its gaps (recorder::split_at_gaps: samples lost on the link), and a piece whose timestamps fail
  /// recorder::check_timestamps (fewer than 2 rows, not 500 Hz) is left out with its reason on stderr.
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

/// The closed-loop check of a round: `candidate` and `flying` fly the same seeded flights; accepted only
/// when the candidate flies better. Supplied by the owner (the trainer component flies the in-process
/// simulator); the trainer library does not fly.
struct ClosedLoopVerdict {
  bool accepted = false;
  double candidate = 0.0;  ///< the figure compared (the component's: step-test RMSE, deg)
  double flying = 0.0;
  std::string reason;  ///< one line with both figures
};
using ClosedLoopCheck =
    std::function<ClosedLoopVerdict(const snn::NetworkParams& candidate, const snn::NetworkParams& flying)>;

struct OnlineOptions {
  TrainConfig config;                 ///< the recipe (epochs = epochs per round)
  std::uint64_t min_new_samples = 0;  ///< retrain after this many new samples (and at start if data suffices)
  std::string model_path;             ///< where the last published model is kept
  /// true: no round runs before set_flying() gave the network the drone flies; every round fine-tunes it.
  /// false: rounds start from the last published model (model_path) or a fresh network.
  bool start_from_flying = true;
  ClosedLoopCheck closed_loop;  ///< empty: the validation loss alone decides
  /// Called (from the training thread) when a round starts: its number, the version it starts from (0: a
  /// fresh network) and the samples on disk.
  std::function<void(int round, std::uint64_t base_version, std::uint64_t samples)> on_round_start;
};

/// The outcome of one round, published or not.
struct OnlineEvent {
  bool accepted = false;
  std::string reason;              ///< why it was accepted or rejected (the figures)
  std::vector<std::uint8_t> blob;  ///< the .snnw bytes of the accepted model (empty when rejected)
  std::uint64_t version = 0;       ///< accepted: max(flying, last published) + 1
  std::uint64_t base_version = 0;  ///< the version the round started from (0: a fresh network)
  double validation_loss = 0.0;    ///< the candidate's best, on this round's validation data
  double base_validation_loss = 0.0;
  std::optional<ClosedLoopVerdict> closed_loop;  ///< when the check ran
  int round = 0;
  std::uint64_t samples = 0;  ///< on disk when the round started
};

/// Trains in its own thread. A round runs whenever `min_new_samples` new samples are on disk and the data
/// holds at least one training and one validation sequence (and, with start_from_flying, a flying network
/// is known): `epochs` epochs from the base (the flying network, else the last published model, else a
/// fresh one). The round's best model is a candidate. It is accepted when its validation loss is below the
/// base's on the same data and the closed-loop check (when set) accepts it; `on_round` hears every round's
/// verdict (from the training thread), the blob only for an accepted one.
class OnlineTrainer {
 public:
  OnlineTrainer(OnlineDataset& data, OnlineOptions options, std::function<void(const OnlineEvent&)> on_round);
  /// Trains on the union of several datasets (a fleet: one per vehicle, so that each file holds one
  /// vehicle's flight); `min_new_samples` counts over all of them. None may be null.
  OnlineTrainer(std::vector<OnlineDataset*> data, OnlineOptions options,
                std::function<void(const OnlineEvent&)> on_round);
  ~OnlineTrainer();
  void start();
  void stop();
  /// Wakes the thread to check for new data (cheap; call after appends).
  void notify();
  /// The network the drone flies now (its kind must be the recipe's; throws Error otherwise). Thread-safe;
  /// the next round starts from it.
  void set_flying(snn::NetworkParams flying);
  bool has_flying() const;
  std::uint64_t flying_version() const;
  std::uint64_t version() const { return version_.load(); }
  int rounds() const { return rounds_.load(); }
  /// The last error of a round (data that does not fit yet, …), empty if none.
  std::string last_error() const;

 private:
  void loop();
  void round();
  std::uint64_t samples() const;
  std::vector<OnlineDataset*> data_;
  OnlineOptions o_;
  std::function<void(const OnlineEvent&)> on_round_;
  std::optional<snn::NetworkParams> published_;
  std::optional<snn::NetworkParams> flying_;  // under m_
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
