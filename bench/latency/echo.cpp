// The far end of a latency row: the echo component (registered as `bench_echo`), or bare DDS listeners
// that pair each seq's imu and setpoint and answer with its torque, as the SNN's pairing does.
#include "latency.hpp"

namespace snnpilot::latency {
namespace {

/// Echo component: one torque per imu, same seq (the framework's own overhead, no computation).
class BenchEcho : public Component {
 public:
  static ParamTable parameters() {
    return {param_bool("inline", false, "inline dispatch of imu (SubscribeOptions::inline_dispatch)")};
  }

 protected:
  void on_configure() override {
    pub_ = create_publisher<msg::TorqueCommand>("torque", QosProfile::Command);
    SubscribeOptions o;
    o.qos = QosProfile::Sensor;
    o.inline_dispatch = params().get_bool("inline");
    create_subscription<msg::Imu>(
        "imu",
        [this](const msg::Imu& m) {
          msg::TorqueCommand t;
          t.seq(m.seq());
          t.roll(m.gyro_x_dps());
          t.source("bench_echo");
          pub_.publish(t);
        },
        o);
    // The setpoints reach it too (as they reach the SNN), and are dropped.
    create_subscription<msg::AttitudeSetpoint>("setpoint", QosProfile::Command,
                                               [](const msg::AttitudeSetpoint&) {});
  }

 private:
  framework::Publisher<msg::TorqueCommand> pub_;
};
SNNPILOT_REGISTER_COMPONENT(BenchEcho, "bench_echo", "benchmark: one torque per imu with the same seq");

/// Raw echo: answers a seq once both its imu and its setpoint are here (the SNN steps on the pair, so the
/// floor does the same exchange), in whichever listener thread completes the pair. A small ring by seq, one
/// mutex: the least a pairing receiver does.
struct RawPair {
  static constexpr std::size_t kRing = 1024;
  struct Slot {
    std::uint64_t seq = ~0ull;
    bool imu = false, setpoint = false;
    float gyro_x = 0;
  };
  std::mutex m;
  std::vector<Slot> ring = std::vector<Slot>(kRing);
  DataWriter* out = nullptr;
  void arrived(std::uint64_t seq, bool is_imu, float gyro_x) {
    bool done = false;
    {
      std::lock_guard<std::mutex> lock(m);
      Slot& s = ring[seq % kRing];
      if (s.seq != seq) s = Slot{seq};
      (is_imu ? s.imu : s.setpoint) = true;
      if (is_imu) s.gyro_x = gyro_x;
      done = s.imu && s.setpoint;
      if (done) s = Slot{};
    }
    if (!done) return;
    msg::TorqueCommand t;
    t.seq(seq);
    t.roll(gyro_x);
    t.source("raw_echo");
    out->write(&t);
  }
};

/// Hands each imu (with its gyro x) or setpoint (Msg) that arrives to the pairing.
template <class Msg>
struct RawHalf : DataReaderListener {
  RawPair* pair = nullptr;
  void on_data_available(DataReader* r) override {
    Msg m;
    SampleInfo info;
    while (r->take_next_sample(&m, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      if constexpr (std::is_same_v<Msg, msg::Imu>)
        pair->arrived(m.seq(), true, m.gyro_x_dps());
      else
        pair->arrived(m.seq(), false, 0.0f);
    }
  }
};

/// Raw blob receiver: acks each whole blob at once on `blob_ack` (seq = version).
struct RawBlobAck : DataReaderListener {
  DataWriter* out = nullptr;
  void on_data_available(DataReader* r) override {
    msg::WeightBlob b;
    SampleInfo info;
    while (r->take_next_sample(&b, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      msg::TorqueCommand t;
      t.seq(b.version());
      t.weights_version(b.version());
      t.thrust(static_cast<float>(b.data().size()));
      t.source("blob_ack");
      out->write(&t);
    }
  }
};

}  // namespace

// The echo side of two-process runs (and of intra runs, in a thread of the same participant).
void run_echo(const Options& o, std::shared_ptr<Participant> participant) {
  if (o.mode == "raw") {
    Endpoints e(participant);
    RawPair pair;
    RawHalf<msg::Imu> echo;
    RawHalf<msg::AttitudeSetpoint> sink;
    echo.pair = sink.pair = &pair;
    RawBlobAck ack;
    const std::string imu = dds_topic_name(o.vehicle, "imu"), torque = dds_topic_name(o.vehicle, "torque");
    pair.out = writer<msg::TorqueCommandPubSubType>(e, torque, QosProfile::Command);
    ack.out =
        writer<msg::TorqueCommandPubSubType>(e, dds_topic_name(o.vehicle, "blob_ack"), QosProfile::Command);
    reader<msg::ImuPubSubType>(e, imu, QosProfile::Sensor, &echo);
    reader<msg::AttitudeSetpointPubSubType>(e, dds_topic_name(o.vehicle, "setpoint"), QosProfile::Command,
                                            &sink);
    reader<msg::WeightBlobPubSubType>(e, dds_topic_name(o.vehicle, "weights"), QosProfile::Weights, &ack);
    wait_stop();
    return;
  }
  PipelineSpec spec;
  spec.vehicle = o.vehicle;
  spec.components.push_back(component_from_args(o.component, "echo", o.params, {}));
  spec.dds.profiles_file = profile_file(o);
  spec.dds.domain_id = o.domain >= 0 ? o.domain : domain_from_env(0);
  Container c(std::move(spec));
  c.start();
  wait_stop();
  c.stop();
}

}  // namespace snnpilot::latency
