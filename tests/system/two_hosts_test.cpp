// Two hosts on one machine: network namespaces joined by a veth pair (scripts/netns-link), the
// config/dds_two_hosts.xml profile (UDP unicast, initial peers, interface whitelist), and the same link
// with DDS Security on (`snnpilot security init --peers`).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "netns_link.hpp"
#include "process.hpp"
#include "scratch.hpp"
#include "test_util.hpp"

using namespace snnpilot::test;
using namespace std::chrono_literals;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string log_prefix(const std::string& name) {
  return (snnpilot::test::scratch_root() / name).string();
}

/// Runs `argv` to its end (bounded); its exit code, or -1 when it did not finish in `timeout`.
int run_to_end(const std::vector<std::string>& argv, const std::string& log,
               std::chrono::seconds timeout = 60s) {
  Process p(argv, log);
  const auto code = p.wait_for(timeout);
  return code ? *code : -1;
}

}  // namespace

TEST(TwoHosts, TalkerAndListenerAcrossTheVethLinkWithTheTwoHostProfile) {
  Link link(log_prefix("netns"));
  if (!link.ok())
    GTEST_SKIP() << "network namespaces cannot be made here (needs root): see " << log_prefix("netns");
  const std::string dds = source_path("config/dds_two_hosts.xml");
  Process listener(link.in("air", {snnpilot_binary(), "component", "hello_listener", "--dds", dds, "--param",
                                   "expect=30", "--param", "timeout_s=30", "--param", "quiet=true"}),
                   log_prefix("listener"));
  Process talker(link.in("ground", {snnpilot_binary(), "component", "hello_talker", "--dds", dds, "--param",
                                    "rate_hz=100"}),
                 log_prefix("talker"));
  const auto code = listener.wait_for(40s);
  ASSERT_TRUE(code.has_value()) << listener.err();
  EXPECT_EQ(*code, 0) << listener.out() << listener.err();
  EXPECT_THAT(listener.out(), ::testing::HasSubstr("received 30 messages, done"));
  talker.signal(SIGINT);
  EXPECT_TRUE(talker.wait_for(10s).has_value());
}

TEST(TwoHosts, SecureLinkCarriesGroundWeightsToAirAndNoParticipantWithoutAValidIdentityDeliversAny) {
  Link link(log_prefix("sec_netns"), "sec");
  if (!link.ok())
    GTEST_SKIP() << "network namespaces cannot be made here (needs root): see " << log_prefix("sec_netns");
  // GIVEN the site's security set-up for the link's two addresses (`snnpilot security init --peers`: CA,
  // ground and air identities, signed governance and permissions, a secure UDP-unicast profile per
  // side) and an unrelated one made the same way (the rogue's: valid certificates of another CA)
  const std::string site = log_prefix("site"), rogue = log_prefix("rogue");
  const std::string peers = "10.77.0.1,10.77.0.2";  // scripts/netns-link's ground and air
  for (const auto& d : {site, rogue})
    ASSERT_EQ(run_to_end({snnpilot_binary(), "security", "init", "--out", d, "--peers", peers}, d + "_init"),
              0)
        << slurp(d + "_init.err");
  const std::string air_dds = site + "/dds_secure_air.xml", ground_dds = site + "/dds_secure_ground.xml";
  // models v1 (air starts on it) .. v6, all the same valid network: any of them that reached the air SNN
  // newer than the running one would be swapped in
  auto model = [&](int v) { return log_prefix("merged_v" + std::to_string(v)) + ".snnw"; };
  for (int v = 1; v <= 6; ++v)
    ASSERT_EQ(run_to_end({snnpilot_binary(), "weights", "init", "--kind", "merged", "--version",
                          std::to_string(v), "--seed", "1", "--out", model(v)},
                         log_prefix("init_v" + std::to_string(v))),
              0);
  // AND the air side's merged SNN in the air namespace, with the air identity
  const std::string vehicle = "sec" + std::to_string(::getpid() % 100000);
  Process air(link.in("air", {snnpilot_binary(), "component", "merged_snn", "--vehicle", vehicle, "--dds",
                              air_dds, "--param", "model=" + model(1)}),
              log_prefix("sec_air"));
  auto push = [&](int v, const std::string& dds, const std::string& wait_s, const std::string& linger_s) {
    return link.in("ground", {snnpilot_binary(), "weights", "push", model(v), "--vehicle", vehicle, "--dds",
                              dds, "--wait-s", wait_s, "--linger-s", linger_s});
  };
  // WHEN the ground, with its identity, pushes v2 from the ground namespace over the encrypted link, and
  // at the same time from the same namespace: a participant with an identity of another CA pushes v3, one
  // without security pushes v4 (config/dds_two_hosts.xml: the plain link, which carries a talker to a
  // listener across this link, TalkerAndListener… above), each waiting 6 s for a subscriber and staying
  // 2 s more for a late joiner; and one with the site's air identity (valid, but the permissions do not
  // let air publish weights) tries v5
  const auto t0 = std::chrono::steady_clock::now();
  Process ground(push(2, ground_dds, "15", "0"), log_prefix("push_v2"));
  Process other_ca(push(3, rogue + "/dds_secure_ground.xml", "6", "2"), log_prefix("push_v3_other_ca"));
  Process plain(push(4, source_path("config/dds_two_hosts.xml"), "6", "2"), log_prefix("push_v4_plain"));
  Process air_id(push(5, air_dds, "6", "2"), log_prefix("push_v5_air_identity"));
  const auto gcode = ground.wait_for(30s);
  ASSERT_TRUE(gcode.has_value()) << "the ground's push did not finish";
  const double v2_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // THEN the air SNN acknowledged the ground's v2 and swapped it in
  ASSERT_EQ(*gcode, 0) << ground.out() << ground.err() << air.err();
  EXPECT_THAT(ground.out(), HasSubstr("on rt/" + vehicle + "/weights: 1 subscriber(s), all acknowledged"));
  ASSERT_TRUE(eventually([&] { return air.err().find(" v2 swapped in") != std::string::npos; }, 10s))
      << air.err();
  // AND neither the other CA's nor the unsecured writer ever matched it (exit 2: no subscriber), while
  // the air identity could not even create its writer (access control, on its own side)
  const auto c3 = other_ca.wait_for(30s), c4 = plain.wait_for(30s), c5 = air_id.wait_for(30s);
  ASSERT_TRUE(c3 && c4 && c5) << "a rogue push did not finish";
  const double rogue_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(*c3, 2) << other_ca.out() << other_ca.err();
  EXPECT_THAT(other_ca.out(), HasSubstr("0 subscriber(s)"));
  EXPECT_EQ(*c4, 2) << plain.out() << plain.err();
  EXPECT_THAT(plain.out(), HasSubstr("0 subscriber(s)"));
  EXPECT_EQ(*c5, 1) << air_id.out() << air_id.err();
  EXPECT_THAT(air_id.err(), HasSubstr("cannot create a writer on rt/" + vehicle + "/weights"));
  // WHEN the ground pushes v6 after them (the air side was listening all along)
  Process ground2(push(6, ground_dds, "15", "0"), log_prefix("push_v6"));
  const auto g2 = ground2.wait_for(30s);
  ASSERT_TRUE(g2.has_value());
  EXPECT_EQ(*g2, 0) << ground2.out() << ground2.err();
  ASSERT_TRUE(eventually([&] { return air.err().find(" v6 swapped in") != std::string::npos; }, 10s))
      << air.err();
  air.signal(SIGINT);
  const auto acode = air.wait_for(20s);
  ASSERT_TRUE(acode.has_value());
  EXPECT_EQ(*acode, 0) << air.err();
  // THEN the air SNN took exactly the ground's two blobs: nothing of v3, v4, v5 arrived, not even rejected
  const std::string alog = air.err();
  for (const char* v : {" v3 ", " v4 ", " v5 "}) EXPECT_THAT(alog, Not(HasSubstr(v))) << v;
  EXPECT_THAT(alog, Not(HasSubstr("weights rejected")));
  EXPECT_EQ(count_of(alog, "swapped in"), 2u) << alog;
  std::printf(
      "[ figures ] secure two hosts: ground's v2 pushed and acknowledged in %.1f s (process start, "
      "authentication, discovery, 344 KB), swapped in on air, then v6; other-CA v3 and unsecured v4: 0 "
      "subscribers until %.1f s; air identity's v5: writer refused; the air SNN logged 2 swaps, 0 "
      "rejections\n",
      v2_s, rogue_s);
}
