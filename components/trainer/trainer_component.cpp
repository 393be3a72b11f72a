// trainer: subscribes to `sample` (TrainingSample, record QoS) and `weights_flying` (the blob the SNN
// component flies), appends every sample to an append-only dataset on disk (trainer/online.hpp), and in a
// background thread fine-tunes the flying network whenever enough new data arrived. A round's candidate
// goes up on `weights` (WeightBlob; reliable, TRANSIENT_LOCAL, depth 1) as version flying + 1, signed when
// a key is set, only if it beats the flying network on validation loss and on seeded step tests in the
// in-process simulator. Restarted on the same dataset_dir, it continues from the samples on disk.
//
// A fleet (`vehicles`): the same topics of each vehicle, a dataset folder each, and either one model for
// all (fleet=shared: trained on the union, sent to every vehicle) or one model per vehicle (per_vehicle:
// its status values are prefixed with the vehicle, e.g. `cf2.version`).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/snn_control/weights_check.hpp"
#include "snnpilot/trainer/online.hpp"
#include "snnpilot/trainer/trainer_component_params.hpp"  // TrainerParams, from params.xml

namespace snnpilot::trainer {
namespace {

std::vector<std::string> split_overrides(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ';'))
    if (item.find_first_not_of(" \t") != std::string::npos) out.push_back(item);
  return out;
}

// The vehicle names of `vehicles` ("cf1, cf2"): letters, digits and '_', no duplicates. Empty: none.
std::vector<std::string> parse_vehicles(const std::string& s) {
  std::vector<std::string> out;
  for (const std::string& item : split_list(s)) {
    if (item.empty()) throw Error("vehicles=\"" + s + "\": an empty name (write `cf1, cf2`)");
    for (const char c : item)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_')
        throw Error("vehicles=\"" + s + "\": `" + item +
                    "` is not a vehicle namespace (letters, digits and '_' only, as in rt/<vehicle>/...)");
    if (std::find(out.begin(), out.end(), item) != out.end())
      throw Error("vehicles=\"" + s + "\": `" + item + "` is listed twice");
    out.push_back(item);
  }
  return out;
}

// A relative recipe path names a file from where the pipeline runs, else one of the project's own
// (`trainer/recipes/merged_online.xml` then works from any folder).
std::string find_recipe(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path)) return path;
  const fs::path shipped = fs::path(SNNPILOT_SOURCE_DIR) / path;
  if (fs::exists(shipped)) return shipped.string();
  throw Error("recipe `" + path + "`: no such file here (" + fs::current_path().string() +
              ") nor in the project (" + std::string(SNNPILOT_SOURCE_DIR) + "); give its path");
}

class TrainerComponent : public framework::Component {
 public:
  static ParamTable parameters() { return trainer_binding().table(); }

 protected:
  void on_configure() override {
    p_ = trainer_binding().read(params());
    const std::string& dir = p_.dataset_dir;
    base_config_ = load_recipe(find_recipe(p_.recipe), split_overrides(p_.set));
    kind_ = base_config_.kind;
    if (kind_ == snn::NetworkKind::estimator && p_.check_runs > 0)
      throw Error("check_runs=" + std::to_string(p_.check_runs) +
                  ": an estimator does not fly alone, so its candidates cannot fly the step test; set "
                  "check_runs=0 (validation loss alone) or train a merged network");
    if (!p_.private_key.empty()) key_ = snn_control::load_secret_key(p_.private_key);
    start_from_flying_ = p_.start_from == StartFrom::flying;

    // Lanes: one model each. The pipeline's own vehicle (relative topics, dataset_dir itself); or every
    // vehicle of `vehicles` (absolute topics, dataset_dir/<vehicle>) in one shared lane or one lane each.
    const std::vector<std::string> vehicles = parse_vehicles(p_.vehicles);
    const bool per_vehicle = p_.fleet == Fleet::per_vehicle;
    if (vehicles.empty()) {
      add_lane("", {{"", dir}}, dir + "/model.snnw");
    } else if (per_vehicle) {
      for (const auto& v : vehicles) add_lane(v, {{v, dir + "/" + v}}, dir + "/" + v + "/model.snnw");
    } else {
      std::vector<std::pair<std::string, std::string>> feeds;
      for (const auto& v : vehicles) feeds.emplace_back(v, dir + "/" + v);
      add_lane("", feeds, dir + "/model.snnw");
    }
    if (start_from_flying_)
      info("waiting for the network the drone flies (on `weights_flying`); no round runs before it");
    set_status_value("vehicles", static_cast<double>(vehicles.empty() ? 1 : vehicles.size()));
    set_status_value("rounds_accepted", 0);
    set_status_value("rounds_rejected", 0);
  }
  void on_activate() override {
    for (auto& l : lanes_) l->trainer->start();
  }
  void on_deactivate() override {
    for (auto& l : lanes_) l->trainer->stop();
  }
  void on_shutdown() override {
    for (auto& l : lanes_)
      if (l->trainer) l->trainer->stop();
  }

 private:
  // One model: its datasets (one per vehicle feeding it), its trainer and where it goes up.
  struct Lane {
    std::string label;  // "" (one model), else the vehicle (fleet=per_vehicle): prefixes its status values
    std::vector<std::string> vehicles;  // "" = the pipeline's own
    std::vector<std::unique_ptr<OnlineDataset>> data;
    std::unique_ptr<OnlineTrainer> trainer;
    std::vector<framework::Publisher<msg::WeightBlob>> weights;  // one per vehicle
    std::string model_name;
    std::uint64_t seq = 0;
    int since_notify = 0;
    std::string last_reported;
    // The flying network's closed-loop flights, flown once per flying version (training thread only).
    std::optional<std::pair<std::uint64_t, pipeline::StepTestResult>> flying_check;
  };

  // The topic `t` of vehicle `v` ("": the pipeline's own).
  static std::string topic_of(const std::string& v, const std::string& t) {
    return v.empty() ? t : "/" + v + "/" + t;
  }
  std::string value_name(const Lane& l, const std::string& n) const {
    return l.label.empty() ? n : l.label + "." + n;
  }

  void add_lane(const std::string& label, const std::vector<std::pair<std::string, std::string>>& feeds,
                const std::string& model_path) {
    auto lane = std::make_unique<Lane>();
    Lane* l = lane.get();
    l->label = label;
    l->model_name = base_config_.model_name;
    std::vector<OnlineDataset*> sets;
    for (const auto& [vehicle, folder] : feeds) {
      l->vehicles.push_back(vehicle);
      l->data.push_back(std::make_unique<OnlineDataset>(folder, p_.chunk_samples, p_.validation_period));
      sets.push_back(l->data.back().get());
      if (l->data.back()->restored())
        info("continuing from " + std::to_string(l->data.back()->restored()) + " samples in " + folder);
    }
    OnlineOptions o;
    o.config = base_config_;
    o.min_new_samples = p_.min_new_samples;
    o.model_path = model_path;
    o.start_from_flying = start_from_flying_;
    if (p_.check_runs > 0)
      o.closed_loop = [this, l](const snn::NetworkParams& candidate, const snn::NetworkParams& flying) {
        return closed_loop_check(*l, candidate, flying);
      };
    o.on_round_start = [this, l](int round, std::uint64_t base, std::uint64_t samples) {
      info(head_of(*l) + "round " + std::to_string(round) + ": fine-tuning v" + std::to_string(base) +
           " on " + std::to_string(samples) + " samples");
    };
    l->trainer =
        std::make_unique<OnlineTrainer>(std::move(sets), std::move(o), [this, l](const OnlineEvent& e) {
          // From the training thread: hand the verdict (and blob) to the component's own thread.
          auto ev = std::make_shared<OnlineEvent>(e);
          post([this, l, ev] { on_round(*l, *ev); });
        });
    for (std::size_t k = 0; k < l->vehicles.size(); ++k) {
      const std::string v = l->vehicles[k];
      OnlineDataset* d = l->data[k].get();
      l->weights.push_back(
          create_publisher<msg::WeightBlob>(topic_of(v, "weights"), framework::QosProfile::Weights));
      create_subscription<msg::TrainingSample>(
          topic_of(v, "sample"), framework::QosProfile::Record,
          [this, l, d](const msg::TrainingSample& m) { on_sample(*l, *d, m); });
      if (start_from_flying_)
        create_subscription<msg::WeightBlob>(topic_of(v, "weights_flying"), framework::QosProfile::Weights,
                                             [this, l, v](const msg::WeightBlob& m) { on_flying(*l, v, m); });
    }
    set_status_value(value_name(*l, "samples"), static_cast<double>(samples_of(*l)));
    set_status_value(value_name(*l, "version"), static_cast<double>(l->trainer->version()));
    set_status_value(value_name(*l, "waiting_for_network"), start_from_flying_ ? 1.0 : 0.0);
    set_status_value(value_name(*l, "flying_version"), 0);
    set_status_value(value_name(*l, "round"), 0);
    lanes_.push_back(std::move(lane));
  }

  static std::uint64_t samples_of(const Lane& l) {
    std::uint64_t n = 0;
    for (const auto& d : l.data) n += d->samples();
    return n;
  }
  static std::string head_of(const Lane& l) { return l.label.empty() ? std::string() : l.label + ": "; }

  void on_sample(Lane& l, OnlineDataset& d, const msg::TrainingSample& m) {
    try {
      d.append(from_msg(m));
    } catch (const std::exception& e) {
      report_error(head_of(l) + e.what());
      return;
    }
    if (++l.since_notify >= 500) {
      l.since_notify = 0;
      l.trainer->notify();
      set_status_value(value_name(l, "samples"), static_cast<double>(samples_of(l)));
      const std::string err = l.trainer->last_error();
      if (!err.empty() && err != l.last_reported) report_error(head_of(l) + (l.last_reported = err));
    }
  }

  // The network a vehicle flies: checked (structure, checksum, values, kind) and handed to the trainer. A
  // fleet model fine-tunes the newest version any of its vehicles flies.
  void on_flying(Lane& l, const std::string& vehicle, const msg::WeightBlob& m) {
    const std::string who = vehicle.empty() ? std::string("the drone") : vehicle;
    const snn_control::WeightsVerdict v = snn_control::check_weights(m.data(), kind_, nullptr, nullptr);
    if (!v.ok) {
      report_error(who + ": flying network v" + std::to_string(m.version()) + " not usable: " + v.reason);
      return;
    }
    if (v.version <= l.trainer->flying_version() && l.trainer->has_flying()) return;  // already known
    try {
      l.trainer->set_flying(v.network->params());
    } catch (const std::exception& e) {
      report_error(who + ": " + e.what());
      return;
    }
    l.model_name = v.network->params().name.empty() ? l.model_name : v.network->params().name;
    set_status_value(value_name(l, "waiting_for_network"), 0);
    set_status_value(value_name(l, "flying_version"), static_cast<double>(v.version));
    info(head_of(l) + who + " flies \"" + v.model_name + "\" v" + std::to_string(v.version) +
         "; the next round fine-tunes it");
    publish_status_now();
  }

  // Both the candidate and the flying network fly the same seeded attitude step tests, the expert in
  // shadow (pipeline/flights.hpp). The candidate must fly a lower mean RMSE with no more crashes and no
  // more fallback engagements.
  ClosedLoopVerdict closed_loop_check(Lane& l, const snn::NetworkParams& candidate,
                                      const snn::NetworkParams& flying) {
    pipeline::StepTestOptions so;
    so.runs = p_.check_runs;
    so.sim.seed = p_.check_seed;
    so.sim.seed_given = true;
    auto fly = [&](const snn::NetworkParams& p) {
      auto c = pipeline::make_controller(snn::CompiledNetwork::compile(p));
      return pipeline::run_step_test(*c, so);
    };
    if (!l.flying_check || l.flying_check->first != flying.version)
      l.flying_check.emplace(flying.version, fly(flying));
    const pipeline::StepTestResult a = fly(candidate);
    const pipeline::StepTestResult& b = l.flying_check->second;
    ClosedLoopVerdict v;
    v.candidate = a.metrics.est_roll.rmse_deg;
    v.flying = b.metrics.est_roll.rmse_deg;
    const bool better = std::isfinite(v.candidate) && v.candidate < v.flying;
    const bool safe = a.crashes <= b.crashes && a.fallback_engagements <= b.fallback_engagements;
    v.accepted = better && safe;
    v.reason = fmt::format(
        "step test ({} seeded runs from {}): RMSE {:.3f} deg against the flying network's {:.3f}, crashes {} "
        "/ {}, "
        "fallback engagements {} / {}",
        p_.check_runs, p_.check_seed, v.candidate, v.flying, a.crashes, b.crashes, a.fallback_engagements,
        b.fallback_engagements);
    if (!better) v.reason += ": not better";
    if (!safe) v.reason += ": more crashes or fallback engagements";
    return v;
  }

  void on_round(Lane& l, const OnlineEvent& e) {
    set_status_value(value_name(l, "round"), e.round);
    set_status_value(value_name(l, "round_samples"), static_cast<double>(e.samples));
    set_status_value(value_name(l, "val_loss"), e.validation_loss);
    set_status_value(value_name(l, "flying_val_loss"), e.base_validation_loss);
    if (e.closed_loop) {
      set_status_value(value_name(l, "check_rmse_deg"), e.closed_loop->candidate);
      set_status_value(value_name(l, "flying_check_rmse_deg"), e.closed_loop->flying);
    }
    set_status_value(value_name(l, "accepted"), e.accepted ? 1 : 0);
    const std::string head = head_of(l) + "round " + std::to_string(e.round) + " (from v" +
                             std::to_string(e.base_version) + ", " + std::to_string(e.samples) +
                             " samples): ";
    if (!e.accepted) {
      set_status_value("rounds_rejected", static_cast<double>(++rejected_));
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
    b.seq(++l.seq);
    b.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count());
    b.kind(std::string(snn::to_string(kind_)));
    b.model_name(l.model_name);
    b.version(e.version);
    b.data(std::move(blob));
    for (auto& w : l.weights) w.publish(b);
    set_status_value("rounds_accepted", static_cast<double>(++accepted_));
    set_status_value(value_name(l, "version"), static_cast<double>(e.version));
    std::string to;
    for (const auto& v : l.vehicles) to += (to.empty() ? "" : ", ") + v;
    info(head + "published model version " + std::to_string(e.version) + (key_ ? " (signed)" : "") +
         (l.vehicles.size() > 1 || !l.vehicles.front().empty() ? " to " + to : std::string()) + ": " +
         e.reason);
    publish_status_now();
  }

  TrainerParams p_;
  TrainConfig base_config_;
  bool start_from_flying_ = true;
  std::vector<std::unique_ptr<Lane>> lanes_;
  std::uint64_t accepted_ = 0, rejected_ = 0;
  std::optional<snn_control::SecretKey> key_;
  snn::NetworkKind kind_ = snn::NetworkKind::controller;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(
    TrainerComponent, "trainer",
    "appends `sample` to an on-disk dataset, fine-tunes the network on `weights_flying` in "
    "the background, publishes `weights` (version flying + 1) when a round beats it on "
    "validation loss and seeded step tests");

}  // namespace snnpilot::trainer
