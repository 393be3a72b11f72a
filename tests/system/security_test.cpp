// DDS Security: `snnpilot security init` makes a working set-up; only ground may publish weights; a
// participant without a valid identity (another CA, or no security at all) cannot get weights to the air
// side.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <filesystem>

#include "process.hpp"
#include "scratch.hpp"
#include "snnpilot/framework/security.hpp"
#include "snnpilot/msg/WeightBlob.h"
#include "test_components.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::framework;
using namespace snnpilot::test;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  const auto d = snnpilot::test::scratch_root() / name;
  fs::create_directories(d);
  return d;
}

msg::WeightBlob blob(std::uint64_t version) {
  msg::WeightBlob b;
  b.version(version);
  b.model_name("merged");
  b.data(std::vector<std::uint8_t>(4096, static_cast<std::uint8_t>(version)));
  return b;
}

class SecurityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One CA set-up via the real command, and a second, unrelated one (a rogue CA) via the library.
    const auto dir = temp_dir("site");
    Process p({snnpilot_binary(), "security", "init", "--out", dir.string()}, (dir / "init").string());
    const auto code = p.wait_for(60s);
    ASSERT_TRUE(code && *code == 0) << p.out() << p.err();
    site_ = new fs::path(dir);
    SecurityInitOptions rogue;
    rogue.out_dir = temp_dir("rogue").string();
    rogue.profile_suffix = "_rogue";
    rogue_ = new SecurityFiles(security_init(rogue));
  }
  static void TearDownTestSuite() {
    delete site_;
    delete rogue_;
  }
  ComponentContext ctx(std::shared_ptr<Participant> p, const std::string& name) {
    ComponentContext c;
    c.participant = std::move(p);
    c.name = name;
    c.vehicle = vehicle_;
    return c;
  }
  std::shared_ptr<Participant> participant(const std::string& profile) {
    DdsConfig cfg;
    cfg.profiles_file = profile;
    return std::make_shared<Participant>(cfg);
  }
  static fs::path* site_;
  static SecurityFiles* rogue_;
  std::string vehicle_ = unique_vehicle("sec");
};
fs::path* SecurityTest::site_ = nullptr;
SecurityFiles* SecurityTest::rogue_ = nullptr;

}  // namespace

TEST_F(SecurityTest, InitWritesSignedDocumentsAndProfiles) {
  for (const auto* f : {"ca_cert.pem", "ground_cert.pem", "ground_key.pem", "air_cert.pem", "air_key.pem",
                        "governance.p7s", "permissions.p7s", "dds_secure_ground.xml", "dds_secure_air.xml"})
    EXPECT_TRUE(fs::exists(*site_ / f)) << f;
  // The signature verifies against the CA (what Fast DDS checks at start-up).
  std::string out;
  EXPECT_EQ(run_program({"openssl", "smime", "-verify", "-in", (*site_ / "permissions.p7s").string(),
                         "-CAfile", (*site_ / "ca_cert.pem").string(), "-out", "/dev/null"},
                        out),
            0)
      << out;
  // The documents are well-formed XML, and each grant names its identity's certificate subject
  for (const auto* f : {"governance.xml", "permissions.xml", "dds_secure_ground.xml", "dds_secure_air.xml"}) {
    tinyxml2::XMLDocument doc;
    EXPECT_EQ(doc.LoadFile((*site_ / f).string().c_str()), tinyxml2::XML_SUCCESS) << f;
  }
  tinyxml2::XMLDocument perm;
  ASSERT_EQ(perm.LoadFile((*site_ / "permissions.xml").string().c_str()), tinyxml2::XML_SUCCESS);
  int grants = 0;
  for (const auto* g = perm.RootElement()->FirstChildElement("permissions")->FirstChildElement("grant"); g;
       g = g->NextSiblingElement("grant"), ++grants) {
    const std::string who = g->Attribute("name");
    ASSERT_EQ(run_program({"openssl", "x509", "-in", (*site_ / (who + "_cert.pem")).string(), "-noout",
                           "-subject", "-nameopt", "RFC2253"},
                          out),
              0);
    EXPECT_NE(out.find(g->FirstChildElement("subject_name")->GetText()), std::string::npos) << who << out;
  }
  EXPECT_EQ(grants, 2);
}

TEST_F(SecurityTest, GroundPublishesWeightsToAirOverAnEncryptedLink) {
  // GIVEN the air side subscribed to weights and the ground side publishing them, each with its identity
  auto air = participant((*site_ / "dds_secure_air.xml").string());
  auto ground = participant((*site_ / "dds_secure_ground.xml").string());
  Collector<msg::WeightBlob> snn(QosProfile::Weights, "weights");
  ASSERT_TRUE(snn.configure(ctx(air, "snn")).ok);
  ASSERT_TRUE(snn.activate().ok);
  Sender<msg::WeightBlob> trainer(QosProfile::Weights, "weights");
  ASSERT_TRUE(trainer.configure(ctx(ground, "trainer")).ok);
  ASSERT_TRUE(trainer.activate().ok);
  // WHEN a blob is published (after authentication has matched the endpoints)
  ASSERT_TRUE(trainer.pub.wait_for_matched(1, 20s)) << "the secure endpoints never matched";
  ASSERT_TRUE(trainer.send(blob(7)));
  // THEN the air side receives it whole
  ASSERT_TRUE(eventually([&] { return snn.count() == 1; }, 10s));
  EXPECT_EQ(snn.got()[0].version(), 7u);
  EXPECT_EQ(snn.got()[0].data().size(), 4096u);
  trainer.shutdown();
  snn.shutdown();
}

TEST_F(SecurityTest, AirMayNotPublishWeights) {
  // GIVEN the air identity, WHEN a component tries to publish on weights THEN access control refuses the
  // writer
  auto air = participant((*site_ / "dds_secure_air.xml").string());
  Sender<msg::WeightBlob> rogue_writer(QosProfile::Weights, "weights");
  const auto t = rogue_writer.configure(ctx(air, "rogue_writer"));
  EXPECT_FALSE(t.ok);
  EXPECT_THAT(t.error, ::testing::HasSubstr("cannot create a writer on rt/" + vehicle_ + "/weights"));
  rogue_writer.shutdown();
  // nor the ground's commands of pipelines/air.xml (setpoint_ground)
  Sender<msg::WeightBlob> fake_ground(QosProfile::Command, "setpoint_ground");
  EXPECT_FALSE(fake_ground.configure(ctx(air, "fake_ground")).ok);
  fake_ground.shutdown();
  // while its own topics of air.xml are fine
  for (const char* topic : {"torque_snn", "torque_expert", "attitude_expert"}) {
    Sender<msg::WeightBlob> w(QosProfile::Command, topic);
    EXPECT_TRUE(w.configure(ctx(air, std::string("w_") + topic)).ok) << topic;
    w.shutdown();
  }
  // as is torque
  Sender<msg::WeightBlob> torque_writer(QosProfile::Command, "torque");
  EXPECT_TRUE(torque_writer.configure(ctx(air, "torque_writer")).ok);
  torque_writer.shutdown();
}

TEST_F(SecurityTest, ParticipantsWithoutAValidIdentityCannotDeliverWeights) {
  // GIVEN the air side listening with its identity
  auto air = participant((*site_ / "dds_secure_air.xml").string());
  Collector<msg::WeightBlob> snn(QosProfile::Weights, "weights");
  ASSERT_TRUE(snn.configure(ctx(air, "snn")).ok);
  ASSERT_TRUE(snn.activate().ok);
  // WHEN an identity from another CA and an unsecured participant both publish weights
  auto rogue = participant(rogue_->ground_profile);
  Sender<msg::WeightBlob> impostor(QosProfile::Weights, "weights");
  ASSERT_TRUE(impostor.configure(ctx(rogue, "impostor")).ok);
  ASSERT_TRUE(impostor.activate().ok);
  auto plain = std::make_shared<Participant>(DdsConfig{});
  Sender<msg::WeightBlob> unsecured(QosProfile::Weights, "weights");
  ASSERT_TRUE(unsecured.configure(ctx(plain, "unsecured")).ok);
  ASSERT_TRUE(unsecured.activate().ok);
  for (int i = 0; i < 30; ++i) {
    impostor.send(blob(100 + i));
    unsecured.send(blob(200 + i));
    std::this_thread::sleep_for(100ms);
  }
  // THEN none of it reaches the air side, and neither writer ever matched it
  EXPECT_EQ(snn.count(), 0u);
  EXPECT_EQ(impostor.pub.matched(), 0);
  EXPECT_EQ(unsecured.pub.matched(), 0);
  impostor.shutdown();
  unsecured.shutdown();
  snn.shutdown();
}
