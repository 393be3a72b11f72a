// trainer: subscribes to `sample` (TrainingSample, command QoS), appends every sample to an append-only
// dataset on disk (trainer/online.hpp), retrains in a background thread when enough new data arrived,
// and publishes the model on `weights` (WeightBlob; reliable, TRANSIENT_LOCAL, depth 1) with a strictly
// increasing version whenever validation improves. Restarted on the same dataset_dir, it continues from
// the samples and the model on disk.
#include <memory>
#include <sstream>

#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/msg/WeightBlob.h"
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
        param_int("chunk_samples", 15000, "samples", 100, 1e9, "rows per dataset file"),
        param_int("validation_period", 5, "chunks", 2, 1000, "every this-many-th chunk is validation data"),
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
    OnlineOptions o;
    o.config = std::move(cfg);
    o.min_new_samples = static_cast<std::uint64_t>(params().get_int("min_new_samples"));
    o.model_path = dir + "/model.snnw";
    trainer_ = std::make_unique<OnlineTrainer>(*data_, std::move(o), [this](const OnlineEvent& e) {
      // From the training thread: hand the blob to the component's own thread to publish.
      auto ev = std::make_shared<OnlineEvent>(e);
      post([this, ev] { publish(*ev); });
    });
    weights_ = create_publisher<msg::WeightBlob>("weights", framework::QosProfile::Weights);
    create_subscription<msg::TrainingSample>("sample", framework::QosProfile::Record,
                                             [this](const msg::TrainingSample& m) { on_sample(m); });
    set_status_value("samples", static_cast<double>(data_->samples()));
    set_status_value("version", static_cast<double>(trainer_->version()));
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

  void publish(const OnlineEvent& e) {
    msg::WeightBlob b;
    b.seq(++seq_);
    b.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count());
    b.kind(std::string(snn::to_string(kind_)));
    b.model_name(model_name_);
    b.version(e.version);
    b.data(e.blob);
    weights_.publish(b);
    set_status_value("version", static_cast<double>(e.version));
    set_status_value("val_loss", e.validation_loss);
    info("published model version " + std::to_string(e.version) + " (validation loss " +
         std::to_string(e.validation_loss) + ", round " + std::to_string(e.round) + ")");
  }

  std::unique_ptr<OnlineDataset> data_;
  std::unique_ptr<OnlineTrainer> trainer_;
  framework::Publisher<msg::WeightBlob> weights_;
  std::uint64_t seq_ = 0;
  int since_notify_ = 0;
  std::string last_reported_;
  std::string model_name_;
  snn::NetworkKind kind_ = snn::NetworkKind::controller;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(TrainerComponent, "trainer",
                            "appends `sample` to an on-disk dataset, retrains in the background, publishes "
                            "`weights` (versioned .snnw) when validation improves");

}  // namespace snnpilot::trainer
