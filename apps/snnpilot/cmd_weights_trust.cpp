// snnpilot keygen, snnpilot weights sign, snnpilot weights push: signing blobs (Ed25519, libsodium) and
// publishing one on the `weights` topic by hand.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

#include "cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/framework/component.hpp"
#include "snnpilot/framework/container.hpp"
#include "snnpilot/framework/participant.hpp"
#include "snnpilot/msg/WeightBlob.h"
#include "snnpilot/msg/WeightBlobPubSubTypes.h"
#include "snnpilot/msg/WeightVerdict.h"
#include "snnpilot/msg/WeightVerdictPubSubTypes.h"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn_control/weights_check.hpp"

namespace {

using namespace snnpilot;
using namespace std::chrono_literals;

struct KeygenOptions {
  std::string out;
};

void run_keygen(const KeygenOptions& o) {
  // A second keygen on the same name would replace the secret key every signed blob depends on.
  for (const char* ext : {".key", ".pub"})
    if (std::filesystem::exists(o.out + ext))
      throw Error(o.out + ext +
                  " exists: keygen never replaces a key (blobs signed with it would no longer "
                  "verify); move it away or choose another --out");
  const auto key = snn_control::generate_key();
  snn_control::save_key_pair(o.out, key);
  std::printf("wrote %s.key (secret, mode 0600: keep it on the ground station) and %s.pub (public)\n",
              o.out.c_str(), o.out.c_str());
  std::printf("key id %s; components take it as public_key=%s.pub\n",
              snn_control::to_hex(key.public_key.id).c_str(), o.out.c_str());
}

struct SignOptions {
  std::string file, key, out;
};

void run_sign(const SignOptions& o) {
  const auto bytes = snn::read_file_bytes(o.file);
  const snn::BlobReport r = snn::validate_blob(bytes);
  if (!r.ok())
    throw Error("`" + o.file + "` is not a valid parameter blob, refusing to sign it: " + r.summary());
  if (!std::filesystem::exists(o.key))
    throw Error("key file `" + o.key + "` does not exist; make a key pair with `snnpilot keygen --out NAME`");
  const auto key = snn_control::load_secret_key(o.key);
  const auto signed_blob = snn_control::sign_blob(bytes, key);
  const std::string out = o.out.empty() ? o.file : o.out;
  snn::write_file_bytes(out, signed_blob);
  std::printf("signed %s (\"%s\" %s v%llu) with key %s -> %s (%zu bytes)\n", o.file.c_str(),
              r.contents->model_name.c_str(), std::string(snn::to_string(*r.contents->kind)).c_str(),
              static_cast<unsigned long long>(r.contents->model_version),
              snn_control::to_hex(key.public_key.id).c_str(), out.c_str(), signed_blob.size());
}

struct PushOptions {
  std::string file;
  std::string vehicle = "cf1";
  std::string topic = "weights";
  std::string dds;
  int domain = -1;
  double wait_s = 5.0;
  double linger_s = 0.0;
  bool force = false;
};

void run_push(const PushOptions& o) {
  const auto bytes = snn::read_file_bytes(o.file);
  const snn::BlobReport r = snn::validate_blob(bytes);
  if (!r.ok() && !o.force)
    throw Error("`" + o.file +
                "` is not a valid parameter blob, not pushing it (--force pushes it anyway, to test "
                "receivers): " +
                r.summary());
  msg::WeightBlob m;
  m.stamp_ns(std::chrono::duration_cast<std::chrono::nanoseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count());
  if (r.contents) {
    m.seq(r.contents->model_version);
    m.model_name(r.contents->model_name);
    m.kind(r.contents->kind ? std::string(snn::to_string(*r.contents->kind)) : std::string());
    m.version(r.contents->model_version);
  }
  m.data(bytes);

  framework::DdsConfig cfg;
  if (!o.dds.empty()) cfg.profiles_file = framework::resolve_profiles_file(o.dds, "");
  cfg.domain_id = o.domain >= 0 ? o.domain : framework::domain_from_env(0);
  framework::Participant participant(cfg);
  const std::string name = framework::dds_topic_name(o.vehicle, o.topic);
  auto* topic = participant.topic<msg::WeightBlobPubSubType>(name);
  auto* writer = participant.publisher()->create_datawriter(
      topic, participant.writer_qos(framework::QosProfile::Weights));
  if (!writer)
    throw Error("cannot create a writer on " + name +
                " (with DDS Security: may this participant publish it?)");

  // The receivers' answers (msg::WeightVerdict), read from before the write. Status QoS (TRANSIENT_LOCAL,
  // keep-last 1): a receiver whose verdict writer matches this reader only after it answered still
  // delivers its last verdict, the one for this blob.
  const std::string verdict_name = framework::dds_topic_name(o.vehicle, o.topic + "_verdict");
  auto* verdict_topic = participant.topic<msg::WeightVerdictPubSubType>(verdict_name);
  auto* reader = participant.subscriber()->create_datareader(
      verdict_topic, participant.reader_qos(framework::QosProfile::Status));
  if (!reader) throw Error("cannot create a reader on " + verdict_name);

  // Wait for subscribers so the one-shot write is not only for late joiners, and for their verdict
  // writers (a receiver creates both; a reader of `weights` that gives no verdict is waited for until
  // --wait-s).
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  eprosima::fastdds::dds::SubscriptionMatchedStatus vst;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
  for (;;) {
    writer->get_publication_matched_status(st);
    reader->get_subscription_matched_status(vst);
    const bool past = std::chrono::steady_clock::now() > end;
    if ((st.current_count > 0 && vst.current_count >= st.current_count) || past) break;
    std::this_thread::sleep_for(10ms);
  }
  if (!writer->write(&m)) throw Error("writing the blob on " + name + " failed");
  const int matched = st.current_count;
  bool acked = true;
  if (matched > 0) {
    const auto timeout = eprosima::fastrtps::Duration_t(std::max(o.wait_s, 1.0));
    acked = writer->wait_for_acknowledgments(timeout) == ReturnCode_t::RETCODE_OK;
  }
  std::printf("pushed %s (\"%s\" %s v%llu, %zu bytes) on %s: %d subscriber(s)%s\n", o.file.c_str(),
              m.model_name().c_str(), m.kind().c_str(), static_cast<unsigned long long>(m.version()),
              bytes.size(), name.c_str(), matched,
              matched == 0 ? " (none within --wait-s)"
              : acked      ? ", all acknowledged"
                           : ", NOT all acknowledged");
  // Each receiver's verdict on this blob (its stamp says which push a verdict answers).
  // A receiver of another kind (an estimator beside the controller a blob is for) answers wrong_kind:
  // not for it, neither taken nor refused.
  int accepted = 0, rejected = 0, other_kind = 0;
  if (matched > 0) {
    const auto verdict_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
    msg::WeightVerdict v;
    eprosima::fastdds::dds::SampleInfo info;
    while (accepted + rejected + other_kind < matched && std::chrono::steady_clock::now() < verdict_end) {
      if (reader->take_next_sample(&v, &info) != ReturnCode_t::RETCODE_OK) {
        std::this_thread::sleep_for(5ms);
        continue;
      }
      if (!info.valid_data || v.blob_stamp_ns() != m.stamp_ns()) continue;
      if (v.accepted()) {
        ++accepted;
        std::printf("  %s: swapped in, flying v%llu\n", v.receiver().c_str(),
                    static_cast<unsigned long long>(v.flying_version()));
      } else if (std::string(v.issue()) == "wrong_kind") {
        ++other_kind;
        std::printf("  %s: not for it (%s)\n", v.receiver().c_str(), v.reason().c_str());
      } else {
        ++rejected;
        std::printf("  %s: REJECTED (%s), still flying v%llu: %s\n", v.receiver().c_str(), v.issue().c_str(),
                    static_cast<unsigned long long>(v.flying_version()), v.reason().c_str());
      }
    }
    const int answered = accepted + rejected + other_kind;
    if (answered < matched)
      std::printf("  %d of %d subscriber(s) gave no verdict within --wait-s %.1f s\n", matched - answered,
                  matched, o.wait_s);
    else if (accepted == 0 && rejected == 0)
      std::printf("  no subscriber flies a %s network: nothing took it\n", m.kind().c_str());
  }
  std::fflush(stdout);
  if (o.linger_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(o.linger_s));
  participant.subscriber()->delete_datareader(reader);
  participant.publisher()->delete_datawriter(writer);
  if (matched == 0 || !acked || rejected > 0 || accepted == 0 || accepted + other_kind < matched)
    cli::set_exit_code(2);
}

SNNPILOT_CLI_COMMANDS(41, "weights trust", [](CLI::App& root) {
  {
    auto o = std::make_shared<KeygenOptions>();
    auto* c = root.add_subcommand("keygen",
                                  "Make an Ed25519 key pair for signing weight blobs (NAME.key, NAME.pub)");
    c->add_option("--out", o->out, "path without extension: writes OUT.key and OUT.pub")->required();
    c->callback([o] { run_keygen(*o); });
  }
  auto* weights = root.get_subcommand("weights");
  {
    auto o = std::make_shared<SignOptions>();
    auto* c =
        weights->add_subcommand("sign", "Sign a blob with an Ed25519 secret key (replaces any signature)");
    c->add_option("file", o->file, ".snnw blob")->required();
    c->add_option("--key", o->key, "secret key file from `snnpilot keygen` (NAME.key)")->required();
    c->add_option("--out", o->out, "where to write the signed blob (default: in place)");
    c->callback([o] { run_sign(*o); });
  }
  {
    auto o = std::make_shared<PushOptions>();
    auto* c = weights->add_subcommand(
        "push",
        "Publish a blob on rt/<vehicle>/weights (reliable, TRANSIENT_LOCAL): every *_snn component checks it "
        "and hot-swaps it; prints each receiver's verdict; exit 2 when no subscriber acknowledged it, one "
        "rejected it or one gave no verdict within --wait-s");
    c->add_option("file", o->file, ".snnw blob")->required();
    c->add_option("--vehicle", o->vehicle, "vehicle namespace of the topic (default cf1)");
    c->add_option("--topic", o->topic, "local topic name (default weights)");
    c->add_option("--dds", o->dds, "Fast DDS XML profiles file");
    c->add_option("--domain", o->domain, "DDS domain id (default $SNNPILOT_DOMAIN_ID, else 0)")
        ->check(CLI::Range(0, 232));
    c->add_option("--wait-s", o->wait_s, "wait this long for a subscriber, and for acknowledgements (s)")
        ->check(cli::finite_range(0.0, 600.0));
    c->add_option("--linger-s", o->linger_s, "stay this long after the write, serving late joiners (s)")
        ->check(cli::finite_range(0.0, 1e6));
    c->add_flag("--force", o->force, "push even a blob that fails validation (to test receivers)");
    c->callback([o] { run_push(*o); });
  }
});

}  // namespace
