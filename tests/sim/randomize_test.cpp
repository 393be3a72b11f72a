// Per-flight randomisation files (sim/randomize.hpp): the draws are deterministic in the seed, inside
// their ranges, integers for int parameters; bad files are refused with file, line and field.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <set>
#include <string>

#include "snnpilot/common/error.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/randomize.hpp"

using namespace snnpilot;
using namespace snnpilot::sim;
using ::testing::HasSubstr;

namespace {
std::string write_file(const std::string& name, const std::string& body) {
  const std::string path = std::string(SNNPILOT_BINARY_DIR) + "/" + name;
  std::ofstream(path) << body;
  return path;
}

const char* kRanges =
    "<randomize>\n"
    "  <param name=\"airframe.mass_kg\" lo=\"0.031\" hi=\"0.042\"/>\n"
    "  <param name=\"motor.tau_s\" lo=\"0.02\" hi=\"0.08\" dist=\"loguniform\"/>\n"
    "  <param name=\"link.torque_delay_steps\" lo=\"1\" hi=\"2\"/>\n"
    "</randomize>\n";

// The message of the Error that loading `body` throws ("" when it loads).
std::string load_error(const std::string& name, const std::string& body) {
  try {
    load_randomization(write_file(name, body));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Randomize, LoadsTheRangesInFileOrder) {
  const Randomization r = load_randomization(write_file("randomize_ok.xml", kRanges));
  ASSERT_EQ(r.ranges.size(), 3u);
  EXPECT_EQ(r.ranges[0].name, "airframe.mass_kg");
  EXPECT_DOUBLE_EQ(r.ranges[0].lo, 0.031);
  EXPECT_DOUBLE_EQ(r.ranges[0].hi, 0.042);
  EXPECT_EQ(r.ranges[0].where.line, 2);
  EXPECT_TRUE(r.ranges[1].log_uniform);
  EXPECT_FALSE(r.ranges[0].log_uniform);
  EXPECT_TRUE(r.ranges[2].integer);
  EXPECT_FALSE(r.ranges[0].integer);
}

TEST(Randomize, SameSeedSameDrawsOtherSeedOthersAllInsideTheirRanges) {
  const Randomization r = load_randomization(write_file("randomize_draw.xml", kRanges));
  // GIVEN one seed twice THEN the same text for every parameter
  const RawParams a = draw_randomization(r, 7), b = draw_randomization(r, 7), c = draw_randomization(r, 8);
  ASSERT_EQ(a.size(), 3u);
  for (const auto& [k, v] : a) EXPECT_EQ(v.text, b.at(k).text) << k;
  // AND another seed another mass and lag
  EXPECT_NE(a.at("airframe.mass_kg").text, c.at("airframe.mass_kg").text);
  EXPECT_NE(a.at("motor.tau_s").text, c.at("motor.tau_s").text);
  // AND over 1000 seeds: every value inside [lo, hi], the delay an integer that is sometimes 1 and
  // sometimes 2, the log-uniform lag below the geometric mean sqrt(0.02 · 0.08) = 0.04 half the time, the
  // uniform mass below the middle 0.0365 half the time
  std::set<std::string> delays;
  int lag_below = 0, mass_below = 0;
  const int n = 1000;
  for (int seed = 0; seed < n; ++seed) {
    const RawParams d = draw_randomization(r, seed);
    const double m = std::stod(d.at("airframe.mass_kg").text);
    const double tau = std::stod(d.at("motor.tau_s").text);
    EXPECT_GE(m, 0.031);
    EXPECT_LE(m, 0.042);
    EXPECT_GE(tau, 0.02);
    EXPECT_LE(tau, 0.08);
    const std::string& delay = d.at("link.torque_delay_steps").text;
    EXPECT_TRUE(delay == "1" || delay == "2") << delay;
    delays.insert(delay);
    lag_below += tau < 0.04;
    mass_below += m < 0.0365;
    EXPECT_EQ(d.at("airframe.mass_kg").where.line, 2);  // errors later would point at the range's line
  }
  EXPECT_EQ(delays.size(), 2u);
  EXPECT_NEAR(lag_below, n / 2, 60);
  EXPECT_NEAR(mass_below, n / 2, 60);
}

TEST(Randomize, DrawsResolveExactlyThroughTheParameterTable) {
  // GIVEN a flight's draws as overrides of the repo's configuration
  const Randomization r = load_randomization(write_file("randomize_resolve.xml", kRanges));
  const RawParams d = draw_randomization(r, 3);
  const SimParams p = load_sim_params(config_files(), d);
  // THEN the simulator gets exactly the written values (the text is what airframes.csv records)
  EXPECT_EQ(p.mass_kg, std::stod(d.at("airframe.mass_kg").text));
  EXPECT_EQ(p.motor_tau_s, std::stod(d.at("motor.tau_s").text));
  EXPECT_EQ(p.torque_delay_steps, std::stoi(d.at("link.torque_delay_steps").text));
  EXPECT_EQ(p.inertia_ref_xx, default_sim_params().inertia_ref_xx);  // what it does not name stays
}

TEST(Randomize, TheRepositoryFileIsValidAndEveryDrawLoads) {
  // GIVEN config/randomize.xml THEN it loads, and 50 flights' draws resolve against the table
  const Randomization r = load_randomization(std::string(SNNPILOT_SOURCE_DIR) + "/config/randomize.xml");
  EXPECT_GE(r.ranges.size(), 10u);
  for (int seed = 1; seed <= 50; ++seed)
    EXPECT_NO_THROW(load_sim_params(config_files(), draw_randomization(r, seed)));
}

TEST(Randomize, BadFilesNameFileLineFieldAndRange) {
  // GIVEN a name that is not a simulator parameter, on line 2
  std::string e =
      load_error("rnd_unknown.xml",
                 "<randomize>\n  <param name=\"airframe.mas_kg\" lo=\"0.03\" hi=\"0.04\"/>\n</randomize>\n");
  EXPECT_THAT(e, HasSubstr("rnd_unknown.xml:2"));
  EXPECT_THAT(e, HasSubstr("`name`"));
  EXPECT_THAT(e, HasSubstr("airframe.mas_kg"));
  // GIVEN lo > hi on line 3
  e = load_error("rnd_order.xml",
                 "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0.02\" hi=\"0.04\"/>\n"
                 "  <param name=\"airframe.mass_kg\" lo=\"0.04\" hi=\"0.03\"/>\n</randomize>\n");
  EXPECT_THAT(e, HasSubstr("rnd_order.xml:3"));
  EXPECT_THAT(e, HasSubstr("lo = 0.04 is above hi = 0.03"));
  EXPECT_THAT(e, HasSubstr("[0.01, 0.2] kg"));
  // GIVEN hi outside the declared range
  e = load_error("rnd_range.xml",
                 "<randomize>\n  <param name=\"airframe.mass_kg\" lo=\"0.03\" hi=\"5\"/>\n</randomize>\n");
  EXPECT_THAT(e, HasSubstr("rnd_range.xml:2"));
  EXPECT_THAT(e, HasSubstr("field `hi`"));
  EXPECT_THAT(e, HasSubstr("out of range, allowed [0.01, 0.2] kg"));
  // GIVEN a malformed number
  e = load_error("rnd_number.xml",
                 "<randomize>\n\n  <param name=\"motor.tau_s\" lo=\"0.02x\" hi=\"0.04\"/>\n</randomize>\n");
  EXPECT_THAT(e, HasSubstr("rnd_number.xml:3"));
  EXPECT_THAT(e, HasSubstr("field `lo`"));
  EXPECT_THAT(e, HasSubstr("expected a number, allowed [0, 0.2] s"));
  // GIVEN a fractional bound of an int parameter
  e = load_error(
      "rnd_int.xml",
      "<randomize>\n  <param name=\"link.torque_delay_steps\" lo=\"1\" hi=\"2.5\"/>\n</randomize>\n");
  EXPECT_THAT(e, HasSubstr("rnd_int.xml:2"));
  EXPECT_THAT(e, HasSubstr("field `hi`"));
  EXPECT_THAT(e, HasSubstr("expected an integer, allowed [0, 63] steps"));
  // GIVEN a missing bound, an unknown distribution, a misspelt attribute, a duplicate, the seed, a bool
  EXPECT_THAT(load_error("rnd_missing.xml",
                         "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0.02\"/>\n</randomize>\n"),
              HasSubstr("rnd_missing.xml:2: <param> needs attribute `hi`"));
  EXPECT_THAT(load_error("rnd_dist.xml",
                         "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0.02\" hi=\"0.04\" "
                         "dist=\"normal\"/>\n</randomize>\n"),
              HasSubstr("rnd_dist.xml:2: <randomize> field `dist`"));
  EXPECT_THAT(
      load_error("rnd_attr.xml",
                 "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0.02\" high=\"0.04\"/>\n</randomize>\n"),
      HasSubstr("rnd_attr.xml:2: <randomize>: unknown attribute `high`"));
  EXPECT_THAT(load_error("rnd_twice.xml",
                         "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0.02\" hi=\"0.04\"/>\n"
                         "  <param name=\"motor.tau_s\" lo=\"0.03\" hi=\"0.04\"/>\n</randomize>\n"),
              HasSubstr("rnd_twice.xml:3: <randomize>: `motor.tau_s` given twice (first at line 2)"));
  EXPECT_THAT(
      load_error("rnd_seed.xml", "<randomize>\n  <param name=\"seed\" lo=\"1\" hi=\"9\"/>\n</randomize>\n"),
      HasSubstr("cannot be randomised"));
  EXPECT_THAT(
      load_error("rnd_bool.xml",
                 "<randomize>\n  <param name=\"env.ground_enabled\" lo=\"0\" hi=\"1\"/>\n</randomize>\n"),
      HasSubstr("cannot be randomised"));
  // GIVEN a log-uniform range from 0
  EXPECT_THAT(
      load_error("rnd_log.xml",
                 "<randomize>\n  <param name=\"motor.tau_s\" lo=\"0\" hi=\"0.04\" "
                 "dist=\"loguniform\"/>\n</randomize>\n"),
      HasSubstr("rnd_log.xml:2: <randomize> field `lo` of `motor.tau_s`: dist=\"loguniform\" needs lo > 0"));
  // GIVEN the wrong root element
  EXPECT_THAT(load_error("rnd_root.xml", "<simulator>\n</simulator>\n"), HasSubstr("expected <randomize>"));
  // AND a good file loads (the helper says "" then)
  EXPECT_EQ(load_error("rnd_fine.xml", kRanges), "");
}
