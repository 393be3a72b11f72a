// Two `snnpilot component` processes exchange messages, with the default profile (shared memory + UDP)
// and with the UDP-only profile; Ctrl-C ends a component cleanly; a bad pipeline fails before starting.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "process.hpp"
#include "scratch.hpp"
#include "test_util.hpp"

using namespace snnpilot::test;
using namespace std::chrono_literals;
using ::testing::HasSubstr;

namespace {

std::string log_prefix(const std::string& name) {
  return (snnpilot::test::scratch_root() / name).string();
}

void exchange_between_processes(const std::string& profile) {
  // GIVEN a listener and a talker in two processes, on a private vehicle namespace
  const std::string vehicle = unique_vehicle("mp");
  const std::string dds = source_path("config/" + profile);
  Process listener({snnpilot_binary(), "component", "hello_listener", "--dds", dds, "--vehicle", vehicle,
                    "--param", "expect=50", "--param", "timeout_s=30", "--param", "quiet=true"},
                   log_prefix("listener_" + profile));
  Process talker({snnpilot_binary(), "component", "hello_talker", "--dds", dds, "--vehicle", vehicle,
                  "--param", "rate_hz=200"},
                 log_prefix("talker_" + profile));
  // WHEN the listener has heard 50 messages it ends its run with exit code 0
  const auto code = listener.wait_for(40s);
  ASSERT_TRUE(code.has_value()) << "listener did not finish\n" << listener.err();
  EXPECT_EQ(*code, 0) << listener.out() << listener.err();
  EXPECT_THAT(listener.out(), HasSubstr("received 50 messages, done"));
  // AND Ctrl-C (SIGINT) shuts the talker down cleanly
  ASSERT_TRUE(talker.running()) << talker.err();
  talker.signal(SIGINT);
  const auto tcode = talker.wait_for(10s);
  ASSERT_TRUE(tcode.has_value()) << "talker ignored SIGINT";
  EXPECT_EQ(*tcode, 0) << talker.err();
  EXPECT_THAT(talker.out(), HasSubstr("published"));
}

}  // namespace

TEST(MultiProcess, ExchangeWithDefaultProfile) {
  exchange_between_processes("dds_default.xml");
}

TEST(MultiProcess, ExchangeWithUdpOnlyProfile) {
  exchange_between_processes("dds_udp.xml");
}

TEST(MultiProcess, BadPipelineFailsBeforeStartingAnything) {
  const auto path = log_prefix("bad_pipeline") + ".xml";
  std::ofstream(path) << "<pipeline>\n<component type=\"hello_talker\">\n"
                         "<param name=\"rate_hz\" value=\"-3\"/>\n</component>\n</pipeline>\n";
  Process p({snnpilot_binary(), "run", path}, log_prefix("bad_pipeline"));
  const auto code = p.wait_for(20s);
  ASSERT_TRUE(code.has_value());
  EXPECT_NE(*code, 0);
  EXPECT_THAT(p.err(), HasSubstr(path + ":3"));
  EXPECT_THAT(p.err(), HasSubstr("rate_hz"));
  EXPECT_EQ(p.out(), "");  // nothing ran
}

TEST(MultiProcess, HelloPipelinePrintsWhatItExchanged) {
  Process p(
      {snnpilot_binary(), "run", source_path("pipelines/hello.xml"), "--vehicle", unique_vehicle("hello")},
      log_prefix("hello"));
  const auto code = p.wait_for(30s);
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << p.err();
  EXPECT_THAT(p.out(), HasSubstr("listener: received seq="));
  EXPECT_THAT(p.out(), HasSubstr("received 10 messages, done"));
}
