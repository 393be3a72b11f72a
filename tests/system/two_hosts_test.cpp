// Two hosts on one machine: network namespaces joined by a veth pair (scripts/netns-link), the
// config/dds_two_hosts.xml profile (UDP unicast, initial peers, interface whitelist).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "netns_link.hpp"
#include "process.hpp"
#include "test_util.hpp"

using namespace snnpilot::test;
using namespace std::chrono_literals;

namespace {

std::string log_prefix(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("snnpilot_twohosts_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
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
