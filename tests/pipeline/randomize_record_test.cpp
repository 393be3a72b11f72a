// Randomised airframes in the flight stages: load_sim draws each run's values from its seed, and a
// recording lists them per flight file in OUT/airframes.csv.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "snnpilot/expert/expert.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/sim/simulator.hpp"
#include "test_util.hpp"

namespace fs = std::filesystem;
using namespace snnpilot;

namespace {
using pipeline::testing::fresh_dir;

pipeline::Randomization ranges(const fs::path& dir) {
  const fs::path path = dir / "ranges.xml";
  std::ofstream(path) << "<randomize>\n"
                         "  <param name=\"airframe.mass_kg\" lo=\"0.031\" hi=\"0.042\"/>\n"
                         "  <param name=\"link.torque_delay_steps\" lo=\"1\" hi=\"2\"/>\n"
                         "</randomize>\n";
  return pipeline::load_randomization(path.string());
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream f(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(f, l);) out.push_back(l);
  return out;
}
}  // namespace

TEST(Randomize, LoadSimDrawsEachRunFromItsSeedAndLeavesTheSensorStreamAlone) {
  const fs::path dir = fresh_dir("randomize_load");
  pipeline::SimSetup plain;
  plain.seed = 40;
  plain.seed_given = true;
  pipeline::SimSetup rnd = plain;
  rnd.randomize = ranges(dir);
  // GIVEN run 3 of a randomised setup THEN its seed is the run's, its values are the draw of that seed
  RawParams drawn;
  const sim::SimParams p = pipeline::load_sim(rnd, 3, &drawn);
  EXPECT_EQ(p.seed, 43u);
  ASSERT_EQ(drawn.size(), 2u);
  EXPECT_EQ(drawn.at("airframe.mass_kg").text,
            sim::draw_randomization(rnd.randomize, 43).at("airframe.mass_kg").text);
  EXPECT_EQ(p.mass_kg, std::stod(drawn.at("airframe.mass_kg").text));
  EXPECT_NE(p.mass_kg, pipeline::load_sim(rnd, 4).mass_kg);  // another run, another airframe
  // AND the sensor-noise stream of the flight is the non-randomised flight's
  const sim::SimParams q = pipeline::load_sim(plain, 3, &drawn);
  EXPECT_TRUE(drawn.empty());
  EXPECT_EQ(q.mass_kg, 0.035);
  EXPECT_EQ(sim::Simulator(p).initial_state(p.seed).rng, sim::Simulator(q).initial_state(q.seed).rng);
  fs::remove_all(dir);
}

namespace {
// Options of a quiet recording of `minutes` in flights of `flight_minutes` into dir/data.
pipeline::RecordOptions quiet_recording(const fs::path& dir, double minutes, double flight_minutes) {
  pipeline::RecordOptions o;
  o.minutes = minutes;
  o.flight_minutes = flight_minutes;
  o.out = (dir / "data").string();
  o.progress = false;
  return o;
}
}  // namespace

TEST(Record, AShortRecordingIsStillSplitIntoTrainValidationAndTest) {
  // GIVEN a recording shorter than one flight of the asked length (0.006 of 2.5 min)
  const fs::path dir = fresh_dir("record_short");
  expert::ExpertController e;
  const pipeline::RecordResult r = pipeline::record_dataset(e, quiet_recording(dir, 0.006, 2.5));
  // THEN it is 3 flights of a third of the minutes each, one in each split, so train can use it
  EXPECT_EQ(r.flights, pipeline::kMinRecordFlights);
  EXPECT_NEAR(r.flight_s, 0.006 * 60 / 3, 1e-9);
  EXPECT_EQ(r.train, 1);
  EXPECT_EQ(r.validation, 1);
  EXPECT_EQ(r.test, 1);
  for (const char* split : {"Train", "Validation", "Test"})
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "data" / split), fs::directory_iterator{}), 1)
        << split;
  fs::remove_all(dir);
}

TEST(Randomize, RecordingWritesEachFlightsAirframe) {
  // GIVEN a recording of 3 short flights on a randomised airframe
  const fs::path dir = fresh_dir("randomize_record");
  expert::ExpertController e;
  pipeline::RecordOptions o = quiet_recording(dir, 0.03, 0.01);
  o.sim.seed = 100;
  o.sim.seed_given = true;
  o.sim.randomize = ranges(dir);
  const pipeline::RecordResult r = pipeline::record_dataset(e, o);
  ASSERT_EQ(r.flights, 3);
  // THEN airframes.csv has a header and one row per flight file: its path in the dataset, its seed and
  // the drawn values, the same as the draw of that seed
  EXPECT_EQ(r.airframes_csv, (dir / "data" / "airframes.csv").string());
  const auto rows = lines(r.airframes_csv);
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0], "file,seed,airframe.mass_kg,link.torque_delay_steps");
  for (int k = 0; k < 3; ++k) {
    const auto d = sim::draw_randomization(o.sim.randomize, 100 + k);
    std::ostringstream want;
    want << fs::relative(r.files[k], dir / "data").generic_string() << "," << 100 + k << ","
         << d.at("airframe.mass_kg").text << "," << d.at("link.torque_delay_steps").text;
    EXPECT_EQ(rows[k + 1], want.str());
    EXPECT_TRUE(fs::exists(r.files[k]));
  }
  // AND without randomisation no airframes.csv
  o.sim.randomize = {};
  o.out = (dir / "plain").string();
  EXPECT_TRUE(pipeline::record_dataset(e, o).airframes_csv.empty());
  EXPECT_FALSE(fs::exists(dir / "plain" / "airframes.csv"));
  fs::remove_all(dir);
}
