#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "scratch.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/recorder/csv.hpp"
#include "snnpilot/recorder/dataset.hpp"

using namespace snnpilot;
using namespace snnpilot::recorder;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

namespace {
std::string tmp(const std::string& name) {
  return test::scratch_file("recorder_test", name).string();
}
void write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}
}  // namespace

TEST(Recorder, ColumnsAreTheCrazyflieLogNames) {
  const auto& c = training_columns();
  ASSERT_EQ(c.size(), 34u);
  EXPECT_STREQ(c[0].name, "timestamp");
  EXPECT_STREQ(c[1].name, "gyro.x");
  EXPECT_STREQ(c[7].name, "controller.roll");
  EXPECT_STREQ(c[13].name, "stateEstimate.roll");
  EXPECT_STREQ(c[16].name, "pid_attitude.roll_output");
  EXPECT_STREQ(c[22].name, "pid_rate.roll_output");
  EXPECT_STREQ(c[28].name, "pid_rate.roll_outI");
  EXPECT_STREQ(c[33].name, "pid_rate.yaw_outD");
}

TEST(Recorder, CsvRoundTripIsExact) {
  // GIVEN rows with awkward floats in every column
  std::vector<TrainingSample> rows(200);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    float v = 0.1f + float(i) * 1.0e-3f;
    for (const auto& c : training_columns()) {
      rows[i].*c.field = v;
      v = -v * 1.37f + 1e-7f;
    }
    rows[i].timestamp = 2.0f * float(i);  // 500 Hz: the reader checks the time
  }
  // WHEN written and read back
  const std::string path = tmp("roundtrip.csv");
  {
    FlightCsvWriter w;
    w.open(path);
    for (const auto& r : rows) w.write(r);
    EXPECT_EQ(w.rows(), rows.size());
  }  // destructor flushes and closes
  ReadReport rep;
  const auto back = read_flight_csv(path, &rep);
  // THEN every value is bit-identical and nothing is missing or extra
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (const auto& c : training_columns())
      EXPECT_EQ(back[i].*c.field, rows[i].*c.field) << c.name << " row " << i;
  EXPECT_TRUE(rep.missing.empty());
  EXPECT_TRUE(rep.extra.empty());
}

TEST(Recorder, MalformedValueNamesFileLineAndColumn) {
  // GIVEN a log whose 3rd data row (line 4) has text in column 3 (gyro.y)
  const std::string path = tmp("bad_value.csv");
  write_file(
      path,
      "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,1,2,3,0,0,1\n2,1,2,3,0,0,1\n4,1,abc,3,0,0,1\n");
  // THEN the error says bad_value.csv:4, column 3 (`gyro.y`) and the offending text
  EXPECT_THAT([&] { read_flight_csv(path); },
              ThrowsMessage<Error>(AllOf(HasSubstr("bad_value.csv:4"), HasSubstr("column 3 (`gyro.y`)"),
                                         HasSubstr("\"abc\""))));
}

TEST(Recorder, WrongFieldCountAndMissingColumnsAreClear) {
  const std::string short_row = tmp("short_row.csv");
  write_file(short_row, "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,1,2,3,0,0,1\n2,1,2,3\n");
  EXPECT_THAT([&] { read_flight_csv(short_row); },
              ::testing::ThrowsMessage<Error>(
                  HasSubstr("short_row.csv:3: expected 7 fields (as in the header), found 4")));
  const std::string no_gyro = tmp("no_gyro.csv");
  write_file(no_gyro, "timestamp,acc.x,acc.y,acc.z\n0,0,0,1\n");
  EXPECT_THAT([&] { read_flight_csv(no_gyro); },
              ::testing::ThrowsMessage<Error>(HasSubstr("missing required column `gyro.x`")));
  EXPECT_THAT([&] { read_flight_csv(tmp("does_not_exist.csv")); },
              ::testing::ThrowsMessage<Error>(HasSubstr("no such file")));
}

TEST(Recorder, ReadsRealLogsWithExtraAndLegacyColumns) {
  // GIVEN an older real log: controller.cmd_* instead of pid_rate.*_output, plus columns we do not use
  const std::string path = tmp("legacy.csv");
  write_file(path,
             "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z,controller.cmd_roll,controller.cmd_pitch,"
             "controller.cmd_yaw,pm.vbat\n10,1,2,3,0.1,0.2,0.9,100,-200,300,3.9\r\n"
             "12,1,2,3,0.1,0.2,0.9,100,-200,300,3.9\r\n");
  ReadReport rep;
  const auto rows = read_flight_csv(path, &rep);
  ASSERT_EQ(rows.size(), 2u);
  // THEN cmd_roll/pitch become the rate PID outputs; cmd_yaw was negated by the firmware, so it is undone
  EXPECT_EQ(rows[0].pid_rate_roll_output, 100.0f);
  EXPECT_EQ(rows[0].pid_rate_pitch_output, -200.0f);
  EXPECT_EQ(rows[0].pid_rate_yaw_output, -300.0f);
  EXPECT_EQ(rows[0].acc_z, 0.9f);
  EXPECT_EQ(rows[0].stamp_ns, 10'000'000);
  EXPECT_THAT(rep.extra, ::testing::ElementsAre("pm.vbat"));
  EXPECT_THAT(rep.mapped, ::testing::Contains("controller.cmd_roll -> pid_rate.roll_output"));
  EXPECT_THAT(rep.missing, ::testing::Contains("pid_rate.roll_outI"));
  EXPECT_THAT(rep.missing, ::testing::Not(::testing::Contains("pid_rate.roll_output")));
}

TEST(Recorder, FlightsSplitIntoTrainValidationTest) {
  // GIVEN 8 flights: 6 train, then 1 validation, then 1 test
  int n[3] = {0, 0, 0};
  for (int k = 0; k < 8; ++k) ++n[static_cast<int>(split_for_flight(k, 8))];
  EXPECT_EQ(n[0], 6);
  EXPECT_EQ(n[1], 1);
  EXPECT_EQ(n[2], 1);
  EXPECT_EQ(split_for_flight(7, 8), Split::Test);
  EXPECT_STREQ(split_folder(Split::Validation), "Validation");
  EXPECT_EQ(split_for_flight(0, 1), Split::Train);
}

TEST(Recorder, TimestampsThatAreNotOneFlightAt500HzAreRefusedNamingTheLine) {
  // GIVEN logs whose time is broken in each way a careless export breaks it, the line it shows on and
  // the words the error must say
  const std::string head = "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n";
  const auto log = [&](std::initializer_list<double> ts) {
    std::string s = head;
    for (double t : ts) s += std::to_string(t) + ",0,0,0,0,0,1\n";
    return s;
  };
  struct Case {
    const char* name;
    std::string text;
    const char* want;
  };
  const Case cases[] = {
      {"out_of_order", log({0, 2, 6, 4, 8}), ":5: timestamp 4.000000 ms does not follow line 4's 6.000000"},
      {"constant", log({0, 0, 0, 0}), ":3: timestamp 0.000000 ms does not follow line 2's"},
      {"gap", log({0, 2, 4, 6, 100006, 100008, 100010}), ":6: a gap of 100000.000000 ms after line 5"},
      {"negative", log({-4, -2, 0, 2}), ":2: timestamp -4.000000 ms is negative"},
      {"duplicate_row", log({0, 2, 4, 4.1, 6, 8}), ":5: a step of 0.100000 ms after line 4"},
      {"wrong_rate", log({0, 10, 20, 30}), "the log's step is 10.000000 ms, not the 2.000000 ms"},
      {"one_row", log({0}), "1 row(s): a flight log needs at least 2"},
      {"no_timestamp", "gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,0,0,0,0,1\n",
       "missing required column `timestamp`"},
  };
  for (const Case& c : cases) {
    const std::string path = tmp(std::string("time_") + c.name + ".csv");
    write_file(path, c.text);
    // WHEN it is read as a flight log THEN it is refused naming the file and the problem
    EXPECT_THAT([&] { read_flight_csv(path); }, ::testing::ThrowsMessage<Error>(HasSubstr(path))) << c.name;
    EXPECT_THAT([&] { read_flight_csv(path); }, ::testing::ThrowsMessage<Error>(HasSubstr(c.want))) << c.name;
  }
  // AND jitter and one lost sample (a 4 ms step) pass
  const std::string ok = tmp("time_jitter.csv");
  write_file(ok, log({0, 2.3, 3.9, 6, 10, 12}));
  EXPECT_EQ(read_flight_csv(ok).size(), 6u);
}

TEST(Recorder, ALogIsCutAtItsGapsAndAStepBackIsAnError) {
  const std::string head = "timestamp,gyro.x\n";
  const std::string path = tmp("gaps.csv");
  write_file(path, head + "0,1\n2,1\n4,1\n50,1\n52,1\n54.5,1\n56,1\n900,1\n");
  // GIVEN gaps of 46 and 844 ms (over 2.5 x 2 ms) and a 2.5 ms step (within) THEN three pieces, each
  // with its rows' line numbers
  const auto pieces = split_at_gaps(read_numeric_csv(path));
  ASSERT_EQ(pieces.size(), 3u);
  EXPECT_EQ(pieces[0].rows.size(), 3u);
  EXPECT_EQ(pieces[1].rows.size(), 4u);
  EXPECT_EQ(pieces[1].line_of_row.front(), 5);
  EXPECT_EQ(pieces[2].rows.size(), 1u);
  EXPECT_EQ(pieces[2].path, path);
  EXPECT_NO_THROW(check_timestamps(pieces[1]));
  // GIVEN a step back THEN an error naming its line, not a boundary
  write_file(path, head + "0,1\n2,1\n1,1\n");
  EXPECT_THAT([&] { split_at_gaps(read_numeric_csv(path)); },
              ::testing::ThrowsMessage<Error>(HasSubstr(path + ":4: timestamp 1.000000 ms does not follow")));
}

TEST(Recorder, AByteOrderMarkIsDroppedAndALongBadFieldIsShownCut) {
  // GIVEN a spreadsheet export with a UTF-8 byte-order mark before the first column's name
  const std::string bom = tmp("bom.csv");
  write_file(bom,
             "\xEF\xBB\xBFtimestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,1,0,0,0,0,1\n2,1,0,0,0,0,1\n");
  // THEN the column is `timestamp` and the log reads
  EXPECT_EQ(read_numeric_csv(bom).header.at(0), "timestamp");
  EXPECT_EQ(read_flight_csv(bom).size(), 2u);
  // GIVEN a field of 1 MB of text
  const std::string big = tmp("big_field.csv");
  write_file(big, "timestamp,gyro.x\n0," + std::string(1 << 20, 'x') + "\n");
  // THEN the error shows its first 40 characters and its length, not the megabyte
  try {
    read_numeric_csv(big);
    ADD_FAILURE() << "the field was read";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_LT(what.size(), 400u);
    EXPECT_THAT(what, HasSubstr(std::string(40, 'x') + "…\" (1048576 characters) is not a finite number"));
  }
}

TEST(Recorder, ARowCutShortByAKillIsLeftOutAndTheRestIsRead) {
  // GIVEN a log whose writer was killed in the middle of its fourth row (no newline after it)
  const std::string path = tmp("torn.csv");
  write_file(path,
             "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,1,0,0,0,0,1\n2,1,0,0,0,0,1\n4,1,0,0,0,0,"
             "1\n6,1,0,");
  // WHEN it is read THEN the three whole rows are read and the torn line is named
  const NumericCsv csv = read_numeric_csv(path);
  EXPECT_EQ(csv.rows.size(), 3u);
  EXPECT_EQ(csv.torn_last_line, 5);
  EXPECT_EQ(read_flight_csv(path).size(), 3u);
  // AND the same short row with a newline after it (written whole, so not torn) is still an error
  write_file(path,
             "timestamp,gyro.x,gyro.y,gyro.z,acc.x,acc.y,acc.z\n0,1,0,0,0,0,1\n2,1,0,0,0,0,1\n6,1,0,\n");
  EXPECT_THAT([&] { read_numeric_csv(path); },
              ::testing::ThrowsMessage<Error>(HasSubstr("torn.csv:4: expected 7 fields")));
}
