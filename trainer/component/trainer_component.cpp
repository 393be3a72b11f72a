// trainer: subscribes to `sample` (TrainingSample, record QoS) and `weights_flying` (the blob the SNN
// component flies), appends every sample to an append-only dataset on disk (trainer/online.hpp), and in a
// background thread fine-tunes the flying network whenever enough new data arrived. A round's candidate
// goes up on `weights` (WeightBlob; reliable, TRANSIENT_LOCAL, depth 1) as version flying + 1, signed when
// a key is set, only if it beats the flying network on validation loss and on seeded step tests in the
// in-process simulator. Restarted on the same dataset_dir, it continues from the samples on disk.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>

#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/snn_control/weights_check.hpp"
#include "snnpilot/trainer/online.hpp"

namespace snnpilot::trainer {
namespace {

// msg::TrainingSample (generated accessors) → the plain struct the dataset writes.
TrainingSample from_msg(const msg::TrainingSample& m) {
  TrainingSample s;
#define SNNPILOT_COPY(f) s.f = m.f()
  SNNPILOT_COPY(seq);
  SNNPILOT_COPY(stamp_ns);
  SNNPILOT_COPY(flight_id);
  SNNPILOT_COPY(timestamp);
  SNNPILOT_COPY(gyro_x), SNNPILOT_COPY(gyro_y), SNNPILOT_COPY(gyro_z);
  SNNPILOT_COPY(acc_x), SNNPILOT_COPY(acc_y), SNNPILOT_COPY(acc_z);
  SNNPILOT_COPY(controller_roll), SNNPILOT_COPY(controller_pitch);
  SNNPILOT_COPY(controller_rollRate), SNNPILOT_COPY(controller_pitchRate), SNNPILOT_COPY(controller_yawRate);
  SNNPILOT_COPY(controller_actuatorThrust);
  SNNPILOT_COPY(stateEstimate_roll), SNNPILOT_COPY(stateEstimate_pitch), SNNPILOT_COPY(stateEstimate_yaw);
  SNNPILOT_COPY(pid_attitude_roll_output), SNNPILOT_COPY(pid_attitude_pitch_output);
  SNNPILOT_COPY(pid_attitude_yaw_output);
  SNNPILOT_COPY(pid_attitude_roll_outI), SNNPILOT_COPY(pid_attitude_pitch_outI),
      SNNPILOT_COPY(pid_attitude_yaw_outI);
  SNNPILOT_COPY(pid_rate_roll_output), SNNPILOT_COPY(pid_rate_pitch_output),
      SNNPILOT_COPY(pid_rate_yaw_output);
  SNNPILOT_COPY(pid_rate_roll_outP), SNNPILOT_COPY(pid_rate_pitch_outP), SNNPILOT_COPY(pid_rate_yaw_outP);
  SNNPILOT_COPY(pid_rate_roll_outI), SNNPILOT_COPY(pid_rate_pitch_outI), SNNPILOT_COPY(pid_rate_yaw_outI);
  SNNPILOT_COPY(pid_rate_roll_outD), SNNPILOT_COPY(pid_rate_pitch_outD), SNNPILOT_COPY(pid_rate_yaw_outD);
#undef SNNPILOT_COPY
  return s;
}

std::vector<std::string> split_overrides(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ';'))
    if (item.find_first_not_of(" \t") != std::string::npos) out.push_back(item);
  return out;
}

class TrainerComponent : public framework::Component {
 public:
  static ParamTable parameters() {
    return {
        param_required("dataset_dir", ParamType::String,
                       "folder of the append-only dataset (Train/, Validation/)"),
        param_required("recipe", ParamType::String, "training recipe XML (trainer/recipes/*.xml)"),
        param_string("set", "", "recipe overrides, `key=value;key=value` (epochs is per training round)"),
        param_int("min_new_samples", 15000, "samples", 1, 1e9,
                  "retrain after this many new samples (30 s at 500 Hz)"),
        param_int("chunk_samples", 3000, "samples", 100, 1e9,
                  "rows per dataset file (6 s at 500 Hz: validation data from the first 30 s)"),
        param_int("validation_period", 5, "chunks", 2, 1000, "every this-many-th chunk is validation data"),
        param_string("start_from", "flying",
                     "flying: wait for the network on `weights_flying` and fine-tune it; last: the last "
                     "published model in dataset_dir, else a fresh network",
                     {"flying", "last"}),
        param_int("check_runs", 3, "runs", 0, 100,
                  "seeded attitude step tests the candidate and the flying network fly before a candidate "
                  "goes up (0: validation loss alone; an estimator trainer needs 0)"),
        param_int("check_seed", 50001, "", 0, 1e9, "seed of the first check run (then +1, +2, ...)"),
        param_string("private_key", "",
                     "Ed25519 secret key file (snnpilot keygen): published blobs are signed with it"),
    };
  }

 protected:
  void on_configure() override {
    const std::string dir = params().get_string("dataset_dir");
    TrainConfig cfg = load_recipe(params().get_string("recipe"), split_overrides(params().get_string("set")));
    data_ = std::make_unique<OnlineDataset>(dir, static_cast<int>(params().get_int("chunk_samples")),
                                            static_cast<int>(params().get_int("validation_period")));
    kind_ = cfg.kind;
    model_name_ = cfg.model_name;
    check_runs_ = static_cast<int>(params().get_int("check_runs"));
    check_seed_ = static_cast<std::uint64_t>(params().get_int("check_seed"));
    if (kind_ == snn::NetworkKind::estimator && check_runs_ > 0)
      throw Error("check_runs=" + std::to_string(check_runs_) +
                  ": an estimator does not fly alone, so its candidates cannot fly the step test; set "
                  "check_runs=0 (validation loss alone) or train a merged network");
    const std::string key = params().get_string("private_key");
    if (!key.empty()) key_ = snn_control::load_secret_key(key);
    OnlineOptions o;
    o.config = std::move(cfg);
    o.min_new_samples = static_cast<std::uint64_t>(params().get_int("min_new_samples"));
    o.model_path = dir + "/model.snnw";
    o.start_from_flying = params().get_string("start_from") == "flying";
    if (check_runs_ > 0)
      o.closed_loop = [this](const snn::NetworkParams& candidate, const snn::NetworkParams& flying) {
        return closed_loop_check(candidate, flying);
      };
    o.on_round_start = [this](int round, std::uint64_t base, std::uint64_t samples) {
      info("round " + std::to_string(round) + ": fine-tuning v" + std::to_string(base) + " on " +
           std::to_string(samples) + " samples");
    };
    trainer_ = std::make_unique<OnlineTrainer>(*data_, std::move(o), [this](const OnlineEvent& e) {
      // From the training thread: hand the verdict (and blob) to the component's own thread.
      auto ev = std::make_shared<OnlineEvent>(e);
      post([this, ev] { on_round(*ev); });
    });
    weights_ = create_publisher<msg::WeightBlob>("weights", framework::QosProfile::Weights);
    create_subscription<msg::TrainingSample>("sample", framework::QosProfile::Record,
                                             [this](const msg::TrainingSample& m) { on_sample(m); });
    if (params().get_string("start_from") == "flying") {
      create_subscription<msg::WeightBlob>("weights_flying", framework::QosProfile::Weights,
                                           [this](const msg::WeightBlob& m) { on_flying(m); });
      info("waiting for the network the drone flies (on `weights_flying`); no round runs before it");
    }
    set_status_value("samples", static_cast<double>(data_->samples()));
    set_status_value("version", static_cast<double>(trainer_->version()));
    set_status_value("waiting_for_network", params().get_string("start_from") == "flying" ? 1.0 : 0.0);
    set_status_value("flying_version", 0);
    set_status_value("round", 0);
    if (data_->restored())
      info("continuing from " + std::to_string(data_->restored()) + " samples in " + dir);
  }
  void on_activate() override { trainer_->start(); }
  void on_deactivate() override { trainer_->stop(); }
  void on_shutdown() override {
    if (trainer_) trainer_->stop();
  }

 private:
  void on_sample(const msg::TrainingSample& m) {
    try {
      data_->append(from_msg(m));
    } catch (const std::exception& e) {
      report_error(e.what());
      return;
    }
    if (++since_notify_ >= 500) {
      since_notify_ = 0;
      trainer_->notify();
      set_status_value("samples", static_cast<double>(data_->samples()));
      const std::string err = trainer_->last_error();
      if (!err.empty() && err != last_reported_) report_error(last_reported_ = err);
    }
  }

  // The network the drone flies: checked (structure, checksum, values, kind) and handed to the trainer.
  void on_flying(const msg::WeightBlob& m) {
    const snn_control::WeightsVerdict v = snn_control::check_weights(m.data(), kind_, nullptr, nullptr);
    if (!v.ok) {
      report_error("flying network v" + std::to_string(m.version()) + " not usable: " + v.reason);
      return;
    }
    if (v.version <= trainer_->flying_version() && trainer_->has_flying()) return;  // already known
    try {
      trainer_->set_flying(v.network->params());
    } catch (const std::exception& e) {
      report_error(e.what());
      return;
    }
    model_name_ = v.network->params().name.empty() ? model_name_ : v.network->params().name;
    set_status_value("waiting_for_network", 0);
    set_status_value("flying_version", static_cast<double>(v.version));
    info("the drone flies \"" + v.model_name + "\" v" + std::to_string(v.version) +
         "; the next round fine-tunes it");
    publish_status_now();
  }

  // Both the candidate and the flying network fly the same seeded attitude step tests, the expert in
  // shadow (pipeline/flights.hpp). The candidate must fly a lower mean RMSE with no more crashes and no
  // more fallback engagements.
  ClosedLoopVerdict closed_loop_check(const snn::NetworkParams& candidate, const snn::NetworkParams& flying) {
    pipeline::StepTestOptions so;
    so.runs = check_runs_;
    so.sim.seed = check_seed_;
    so.sim.seed_given = true;
    auto fly = [&](const snn::NetworkParams& p) {
      auto c = pipeline::make_controller(snn::CompiledNetwork::compile(p));
      return pipeline::run_step_test(*c, so);
    };
    // The flying network's flights depend only on it and the seeds: flown once per flying version.
    if (!flying_check_ || flying_check_->first != flying.version)
      flying_check_.emplace(flying.version, fly(flying));
    const pipeline::StepTestResult a = fly(candidate);
    const pipeline::StepTestResult& b = flying_check_->second;
    ClosedLoopVerdict v;
    v.candidate = a.metrics.est_roll.rmse_deg;
    v.flying = b.metrics.est_roll.rmse_deg;
    const bool better = std::isfinite(v.candidate) && v.candidate < v.flying;
    const bool safe = a.crashes <= b.crashes && a.fallback_engagements <= b.fallback_engagements;
    v.accepted = better && safe;
    char line[256];
    std::snprintf(line, sizeof line,
                  "step test (%d seeded runs from %llu): RMSE %.3f deg against the flying network's %.3f, "
                  "crashes %d / %d, fallback engagements %llu / %llu",
                  check_runs_, static_cast<unsigned long long>(check_seed_), v.candidate, v.flying, a.crashes,
                  b.crashes, static_cast<unsigned long long>(a.fallback_engagements),
                  static_cast<unsigned long long>(b.fallback_engagements));
    v.reason = line;
    if (!better) v.reason += ": not better";
    if (!safe) v.reason += ": more crashes or fallback engagements";
    return v;
  }

  void on_round(const OnlineEvent& e) {
    set_status_value("round", e.round);
    set_status_value("round_samples", static_cast<double>(e.samples));
    set_status_value("val_loss", e.validation_loss);
    set_status_value("flying_val_loss", e.base_validation_loss);
    if (e.closed_loop) {
      set_status_value("check_rmse_deg", e.closed_loop->candidate);
      set_status_value("flying_check_rmse_deg", e.closed_loop->flying);
    }
    set_status_value("accepted", e.accepted ? 1 : 0);
    const std::string head = "round " + std::to_string(e.round) + " (from v" +
                             std::to_string(e.base_version) + ", " + std::to_string(e.samples) +
                             " samples): ";
    if (!e.accepted) {
      ++rejected_;
      set_status_value("rounds_rejected", static_cast<double>(rejected_));
      report_error(head + "candidate rejected, not published: " + e.reason);
      return;
    }
    std::vector<std::uint8_t> blob = e.blob;
    if (key_) {
      try {
        blob = snn_control::sign_blob(blob, *key_);
      } catch (const std::exception& ex) {
        report_error(head + "signing failed, not published: " + ex.what());
        return;
      }
    }
    msg::WeightBlob b;
    b.seq(++seq_);
    b.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count());
    b.kind(std::string(snn::to_string(kind_)));
    b.model_name(model_name_);
    b.version(e.version);
    b.data(std::move(blob));
    weights_.publish(b);
    ++accepted_;
    set_status_value("rounds_accepted", static_cast<double>(accepted_));
    set_status_value("version", static_cast<double>(e.version));
    info(head + "published model version " + std::to_string(e.version) + (key_ ? " (signed)" : "") + ": " +
         e.reason);
    publish_status_now();
  }

  std::unique_ptr<OnlineDataset> data_;
  std::unique_ptr<OnlineTrainer> trainer_;
  framework::Publisher<msg::WeightBlob> weights_;
  std::uint64_t seq_ = 0;
  std::uint64_t accepted_ = 0, rejected_ = 0;
  int check_runs_ = 0;
  std::uint64_t check_seed_ = 0;
  std::optional<snn_control::SecretKey> key_;
  std::optional<std::pair<std::uint64_t, pipeline::StepTestResult>> flying_check_;  // training thread only
  int since_notify_ = 0;
  std::string last_reported_;
  std::string model_name_;
  snn::NetworkKind kind_ = snn::NetworkKind::controller;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    TrainerComponent, "trainer",
    "appends `sample` to an on-disk dataset, fine-tunes the network on `weights_flying` in "
    "the background, publishes `weights` (version flying + 1) when a round beats it on "
    "validation loss and seeded step tests");

}  // namespace snnpilot::trainer
