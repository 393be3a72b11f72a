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

  // Wait for subscribers so the one-shot write is not only for late joiners.
  eprosima::fastdds::dds::PublicationMatchedStatus st;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(o.wait_s);
  for (;;) {
    writer->get_publication_matched_status(st);
    if (st.current_count > 0 || std::chrono::steady_clock::now() > end) break;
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
  std::fflush(stdout);
  if (o.linger_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(o.linger_s));
  participant.publisher()->delete_datawriter(writer);
  if (matched == 0 || !acked) cli::set_exit_code(2);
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
        "and hot-swaps it; exit 2 when no subscriber acknowledged it");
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
