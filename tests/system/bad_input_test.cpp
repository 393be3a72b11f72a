// The bad-input suite: what a careless or hostile user gives the release binary — corrupt blobs, broken
// flight logs and profiles, malformed XML, out-of-range values and outputs that would overwrite inputs.
// Every case runs `snnpilot` as a real process in a folder of its own and asserts that
//   - it exits with a non-zero code, not a signal;
//   - its message names the file (or option) and the problem;
//   - nothing was written (the case's would-be outputs do not exist) and no file it was given changed.
// The case count per category is printed as a figure.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <regex>
#include <sstream>

#include "run_cli.hpp"
#include "scratch.hpp"
#include "snnpilot/snn/blob.hpp"

namespace {

using snnpilot::test::run_cli;
using RunResult = snnpilot::test::CliResult;

namespace fs = std::filesystem;

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

struct Case {
  std::string category, name;
  std::function<void(const fs::path&)> setup;  ///< writes the bad input into the case's folder
  std::string args;                            ///< `{d}` is the case's folder
  std::string says;                            ///< a regex the output must match (after `{d}` expansion)
  std::vector<std::string> not_written;        ///< paths under {d} that must not exist afterwards
};

std::string expand(std::string s, const fs::path& d) {
  for (std::size_t k; (k = s.find("{d}")) != std::string::npos;) s.replace(k, 3, d.string());
  return s;
}

// A bad text file: its name in the case list, its contents, and what the message must say.
struct BadText {
  std::string name, text, says;
};

// One case per bad text: written to {d}/FILE, then `args` run on it. `extra` copies what else the command
// needs into {d}.
void add_text_cases(std::vector<Case>& cases, const std::string& category, const std::string& command,
                    const std::string& file, const std::vector<BadText>& bad, const std::string& args,
                    const std::vector<std::string>& not_written,
                    const std::function<void(const fs::path&)>& extra = {}) {
  for (const BadText& b : bad)
    cases.push_back({category, command + "/" + b.name,
                     [file, text = b.text, extra](const fs::path& d) {
                       write(d / file, text);
                       if (extra) extra(d);
                     },
                     args, b.says, not_written});
}

// Valid inputs every case may copy: a merged and a controller blob, a flight log, a profile.
class BadInput : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    base_ = new fs::path(snnpilot::test::scratch_dir("bad_input"));
    const fs::path b = *base_;
    ASSERT_EQ(run_cli("weights init --kind merged --out " + (b / "merged.snnw").string()).code, 0);
    ASSERT_EQ(run_cli("weights init --kind controller --out " + (b / "ctrl.snnw").string()).code, 0);
    ASSERT_EQ(
        run_cli("fly --controller expert --profile hover --seconds 0.4 --log " + (b / "flight.csv").string())
            .code,
        0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*base_);
    delete base_;
  }
  static fs::path* base_;
};
fs::path* BadInput::base_ = nullptr;

// The bytes of a valid blob with `edit` applied to its tensors, the checksum made right again: a blob
// that only the value checks can refuse.
std::string edited_blob(const fs::path& valid,
                        const std::function<void(std::vector<snnpilot::snn::BlobTensor>&)>& edit) {
  using namespace snnpilot::snn;
  const auto bytes = read_file_bytes(valid.string());
  const BlobReport r = validate_blob(bytes);
  auto tensors = r.contents->tensors;
  edit(tensors);
  const auto out =
      write_blob_tensors(r.contents->kind_code, r.contents->model_version, r.contents->model_name, tensors);
  return std::string(out.begin(), out.end());
}

std::vector<Case> blob_cases(const fs::path& base) {
  const std::string merged = read_all(base / "merged.snnw");
  // Each kind of bad blob: how it is made, and what the message must say.
  struct Bad {
    std::string name;
    std::function<void(const fs::path&)> make;  // writes {d}/x.snnw
    std::string says;
  };
  auto bytes = [](std::string s) { return [s](const fs::path& f) { write(f, s); }; };
  std::string flipped = merged, magic = merged, crc = merged;
  flipped[5000] = static_cast<char>(flipped[5000] ^ 0x55);
  magic[0] = static_cast<char>(magic[0] ^ 0xff);
  crc[crc.size() - 1] = static_cast<char>(crc[crc.size() - 1] ^ 0x01);
  const std::string zero_scale = edited_blob(base / "merged.snnw", [](auto& t) {
    for (auto& x : t)
      if (x.name == "input_scale") x.data[0] = 0.0f;
  });
  const std::string nan_weight = edited_blob(base / "merged.snnw", [](auto& t) {
    for (auto& x : t)
      if (x.name == "readout.w") x.data[3] = std::numeric_limits<float>::quiet_NaN();
  });
  const std::string inf_leak = edited_blob(base / "merged.snnw", [](auto& t) {
    for (auto& x : t)
      if (x.name == "est.l1.leak_v") x.data[0] = std::numeric_limits<float>::infinity();
  });
  const std::vector<Bad> bad = {
      {"empty", bytes(""), "0 bytes, shorter than the 64-byte header"},
      {"ten_bytes", bytes(merged.substr(0, 10)), "10 bytes, shorter than the 64-byte header"},
      {"half", bytes(merged.substr(0, merged.size() / 2)), "truncated"},
      {"one_byte_short", bytes(merged.substr(0, merged.size() - 1)), "truncated|checksum"},
      {"text", bytes("hello, I am not a blob\n"), "bad magic"},
      {"bad_magic", bytes(magic), "bad magic"},
      {"flipped_byte", bytes(flipped), "checksum mismatch"},
      {"flipped_crc", bytes(crc), "checksum mismatch"},
      {"trailing_bytes", bytes(merged + "xyz"), "trailing bytes"},
      {"zero_input_scale", bytes(zero_scale), "`input_scale` is 0 for input"},
      {"nan_weight", bytes(nan_weight), "non-finite value: tensor `readout.w`"},
      {"inf_leak", bytes(inf_leak), "non-finite value: tensor `est.l1.leak_v`"},
      {"directory", [](const fs::path& f) { fs::create_directories(f); }, "is a directory"},
      {"missing", [](const fs::path&) {}, "no such file|does not exist"},
  };
  struct Command {
    std::string name, args;  // `{f}` is the blob
    std::vector<std::string> outputs;
  };
  const std::vector<Command> commands = {
      {"verify", "weights verify {f}", {}},
      {"info", "weights info {f}", {}},
      {"fly", "fly --controller snn --model {f} --seconds 0.1 --log {d}/out.csv", {"out.csv"}},
      {"steptest", "steptest --controller snn --model {f} --runs 1 --svg {d}/out.svg", {"out.svg"}},
      {"merge", "merge {f} {d}/ctrl.snnw --out {d}/out.snnw", {"out.snnw"}},
  };
  std::vector<Case> cases;
  for (const Command& c : commands)
    for (const Bad& b : bad) {
      Case k;
      k.category = "blob";
      k.name = c.name + "/" + b.name;
      const auto make = b.make;
      k.setup = [make, base](const fs::path& d) {
        fs::copy_file(base / "ctrl.snnw", d / "ctrl.snnw");
        make(d / "x.snnw");
      };
      std::string a = c.args;
      a.replace(a.find("{f}"), 3, "{d}/x.snnw");
      k.args = a;
      k.says = "x\\.snnw[\\s\\S]*(" + b.says + ")";
      k.not_written = c.outputs;
      cases.push_back(std::move(k));
    }
  // Not a regular file: a device that never ends
  cases.push_back({"blob",
                   "verify/dev_zero",
                   [](const fs::path&) {},
                   "weights verify /dev/zero",
                   "`/dev/zero` is not a regular file",
                   {}});
  cases.push_back({"blob",
                   "fly/dev_zero",
                   [](const fs::path&) {},
                   "fly --controller snn --model /dev/zero --seconds 0.1 --log {d}/out.csv",
                   "`/dev/zero` is not a regular file",
                   {"out.csv"}});
  // The wrong kind of network where a merged one is flown
  cases.push_back({"blob",
                   "fly/controller_blob",
                   [base](const fs::path& d) { fs::copy_file(base / "ctrl.snnw", d / "x.snnw"); },
                   "fly --controller snn --model {d}/x.snnw --seconds 0.1 --log {d}/out.csv",
                   "x\\.snnw` holds the controller network, but the merged network is needed",
                   {"out.csv"}});
  return cases;
}

std::vector<Case> csv_cases(const fs::path& base) {
  const std::string flight = read_all(base / "flight.csv");
  const std::string header = flight.substr(0, flight.find('\n') + 1);
  std::vector<std::string> rows;
  {
    std::istringstream s(flight.substr(header.size()));
    for (std::string line; std::getline(s, line);) rows.push_back(line + "\n");
  }
  // The header, then rows [from, to) (line k + 2 of the file is row k).
  auto join = [&](std::size_t from, std::size_t to) {
    std::string s = from == 0 ? header : std::string();
    for (std::size_t k = from; k < to && k < rows.size(); ++k) s += rows[k];
    return s;
  };
  // Replaces the first field (the timestamp) of row k.
  auto with_time = [&](std::size_t k, const std::string& t) {
    std::string r = rows[k];
    return t + r.substr(r.find(','));
  };
  // Replaces the second field (gyro.x) of row 3.
  auto with_field = [&](const std::string& v) {
    std::string r = rows[3];
    const auto a = r.find(',') + 1, b = r.find(',', a);
    return join(0, 3) + r.substr(0, a) + v + r.substr(b) + join(4, 60);
  };
  // What each message must say after naming x.csv.
  const std::vector<BadText> bad = {
      {"empty", "", "empty|no header|header"},
      {"header_only", header, "row\\(s\\)|no rows|at least"},
      {"word_in_a_field", with_field("abc"), ":5: column 2 \\(`gyro.x`\\)"},
      {"nan_field", with_field("nan"), ":5: column 2 \\(`gyro.x`\\)"},
      {"inf_field", with_field("inf"), ":5: column 2 \\(`gyro.x`\\)"},
      {"missing_field", join(0, 3) + rows[3].substr(rows[3].find(',') + 1) + join(4, 60), ":5:"},
      {"extra_field", join(0, 3) + "1," + rows[3] + join(4, 60), ":5:"},
      {"out_of_order", join(0, 5) + with_time(5, "1") + join(6, 60), ":7: timestamp 1"},
      {"constant_time", join(0, 5) + with_time(5, rows[4].substr(0, rows[4].find(','))) + join(6, 60),
       ":7: timestamp .* does not follow"},
      {"gap", join(0, 30) + with_time(30, "100000"), ":32: a gap of"},
      {"negative_time", header + with_time(0, "-4") + join(1, 60), ":2: timestamp -4"},
      {"one_row", join(0, 1), "1 row\\(s\\)"},
      {"no_timestamp_column", header.substr(header.find(',') + 1) + rows[0].substr(rows[0].find(',') + 1),
       "missing required column `timestamp`"},
      {"binary", std::string("\x00\x01\x02\xff\xfe\n\x7f\x80", 8), "x\\.csv"},
  };
  std::vector<BadText> located;
  for (const BadText& b : bad) located.push_back({b.name, b.text, "x\\.csv[\\s\\S]*(" + b.says + ")"});
  std::vector<Case> cases;
  add_text_cases(cases, "csv", "replay", "x.csv", located,
                 "replay {d}/x.csv --model {d}/ctrl.snnw --out {d}/out.csv", {"out.csv"},
                 [base](const fs::path& d) { fs::copy_file(base / "ctrl.snnw", d / "ctrl.snnw"); });
  // Setpoint profiles flown by `fly --profile`
  const std::string ph = "t,roll,pitch,yaw_rate,thrust\n";
  const std::vector<BadText> profiles = {
      {"profile_empty", "", "x\\.csv"},
      {"profile_word", ph + "0,0,0,0,0.5\n1,abc,0,0,0.5\n", "x\\.csv:3"},
      {"profile_missing_field", ph + "0,0,0,0,0.5\n1,0,0,0.5\n", "x\\.csv:3"},
      {"profile_time_back", ph + "0,0,0,0,0.5\n2,0,0,0,0.5\n1,0,0,0,0.5\n", "x\\.csv:4"},
      {"profile_roll_720", ph + "0,0,0,0,0.5\n1,720,0,0,0.5\n", "x\\.csv:3[\\s\\S]*720"},
      {"profile_thrust_70000", ph + "0,0,0,0,0.5\n1,0,0,0,70000\n", "x\\.csv:3[\\s\\S]*thrust"},
      {"profile_nan", ph + "0,0,0,0,0.5\n1,nan,0,0,0.5\n", "x\\.csv:3"},
  };
  add_text_cases(cases, "csv", "fly", "x.csv", profiles,
                 "fly --controller expert --profile {d}/x.csv --seconds 0.1 --log {d}/out.csv", {"out.csv"});
  return cases;
}

std::vector<Case> xml_cases() {
  const std::string sim = "<?xml version=\"1.0\"?>\n<simulator name=\"x\">\n";
  const std::vector<BadText> sims = {
      {"malformed", sim + "  <param name=\"motor.tau_s\" value=\"0.03\">\n</simulator>\n", "x\\.xml:\\d"},
      {"unknown_param", sim + "  <param name=\"motor.tau\" value=\"0.03\"/>\n</simulator>\n",
       "x\\.xml:3[\\s\\S]*motor\\.tau"},
      {"out_of_range", sim + "  <param name=\"motor.tau_s\" value=\"-1\"/>\n</simulator>\n",
       "x\\.xml:3[\\s\\S]*motor\\.tau_s"},
      {"not_a_number", sim + "  <param name=\"airframe.mass_kg\" value=\"heavy\"/>\n</simulator>\n",
       "x\\.xml:3[\\s\\S]*airframe\\.mass_kg"},
      {"nan_value", sim + "  <param name=\"airframe.mass_kg\" value=\"nan\"/>\n</simulator>\n",
       "x\\.xml:3[\\s\\S]*airframe\\.mass_kg"},
      {"empty_file", "", "x\\.xml"},
      {"wrong_root", "<?xml version=\"1.0\"?>\n<pipeline/>\n", "x\\.xml[\\s\\S]*simulator"},
      {"entity_bomb",
       "<?xml version=\"1.0\"?>\n<!DOCTYPE s [<!ENTITY a \"aaaaaaaaaa\"><!ENTITY b \"&a;&a;&a;&a;&a;\">]>\n"
       "<simulator name=\"x\">\n  <param name=\"airframe.mass_kg\" value=\"&b;\"/>\n</simulator>\n",
       "x\\.xml"},
      {"duplicate_param",
       sim +
           "  <param name=\"motor.tau_s\" value=\"0.03\"/>\n  <param name=\"motor.tau_s\" value=\"0.04\"/>\n"
           "</simulator>\n",
       "x\\.xml:4[\\s\\S]*motor\\.tau_s"},
      {"missing_value", sim + "  <param name=\"motor.tau_s\"/>\n</simulator>\n", "x\\.xml:3[\\s\\S]*value"},
  };
  std::vector<Case> cases;
  add_text_cases(cases, "xml", "sim_config", "x.xml", sims,
                 "fly --controller expert --seconds 0.1 --sim-config {d}/x.xml --log {d}/out.csv",
                 {"out.csv"});
  const std::string pipe = "<?xml version=\"1.0\"?>\n<pipeline name=\"p\">\n";
  const std::vector<BadText> pipelines = {
      {"malformed", pipe + "  <component type=\"hello_talker\">\n</pipeline>\n", "x\\.xml:\\d"},
      {"unknown_type", pipe + "  <component type=\"no_such_thing\"/>\n</pipeline>\n",
       "x\\.xml:3[\\s\\S]*no_such_thing"},
      {"unknown_param",
       pipe + "  <component type=\"hello_talker\">\n    <param name=\"speed\" value=\"1\"/>\n  </component>\n"
              "</pipeline>\n",
       "x\\.xml:4[\\s\\S]*speed"},
      {"out_of_range",
       pipe + "  <component type=\"hello_talker\">\n    <param name=\"rate_hz\" value=\"1e9\"/>\n  "
              "</component>\n"
              "</pipeline>\n",
       "x\\.xml:4[\\s\\S]*rate_hz"},
      {"no_type", pipe + "  <component name=\"a\"/>\n</pipeline>\n", "x\\.xml:3[\\s\\S]*type"},
      {"no_components", pipe + "</pipeline>\n", "x\\.xml"},
  };
  add_text_cases(cases, "xml", "pipeline", "x.xml", pipelines, "run {d}/x.xml", {});
  const std::string recipe =
      "<?xml version=\"1.0\"?>\n<recipe name=\"r\">\n  <param name=\"network\" value=\"controller\"/>\n";
  const std::vector<BadText> recipes = {
      {"malformed", recipe + "  <param name=\"epochs\" value=\"3\">\n</recipe>\n", "x\\.xml:\\d"},
      {"unknown_key", recipe + "  <param name=\"epoch\" value=\"3\"/>\n</recipe>\n",
       "x\\.xml:4[\\s\\S]*epoch"},
      {"out_of_range", recipe + "  <param name=\"epochs\" value=\"-3\"/>\n</recipe>\n",
       "x\\.xml:4[\\s\\S]*epochs"},
      {"bad_layer_sizes", recipe + "  <param name=\"layer_sizes\" value=\"10,x\"/>\n</recipe>\n",
       "x\\.xml:4[\\s\\S]*layer_sizes"},
      {"bad_network",
       "<?xml version=\"1.0\"?>\n<recipe name=\"r\">\n  <param name=\"network\" value=\"brain\"/>\n"
       "</recipe>\n",
       "x\\.xml:3[\\s\\S]*network"},
  };
  add_text_cases(cases, "xml", "recipe", "x.xml", recipes,
                 "train --recipe {d}/x.xml --data {d} --out {d}/out.snnw", {"out.snnw"});
  return cases;
}

std::vector<Case> cli_cases(const fs::path& base) {
  auto none = [](const fs::path&) {};
  auto blob = [base](const fs::path& d) { fs::copy_file(base / "merged.snnw", d / "m.snnw"); };
  auto flight = [base](const fs::path& d) { fs::copy_file(base / "flight.csv", d / "p.csv"); };
  std::vector<Case> c = {
      {"cli",
       "fly/seconds_negative",
       none,
       "fly --controller expert --seconds -5 --log {d}/out.csv",
       "--seconds",
       {"out.csv"}},
      {"cli",
       "fly/seconds_zero",
       none,
       "fly --controller expert --seconds 0 --log {d}/out.csv",
       "--seconds",
       {"out.csv"}},
      {"cli",
       "fly/seconds_nan",
       none,
       "fly --controller expert --seconds nan --log {d}/out.csv",
       "--seconds",
       {"out.csv"}},
      {"cli",
       "fly/seconds_inf",
       none,
       "fly --controller expert --seconds inf --log {d}/out.csv",
       "--seconds",
       {"out.csv"}},
      {"cli",
       "fly/seed_negative",
       none,
       "fly --controller expert --seed -1 --log {d}/out.csv",
       "--seed",
       {"out.csv"}},
      {"cli",
       "fly/seed_word",
       none,
       "fly --controller expert --seed abc --log {d}/out.csv",
       "--seed",
       {"out.csv"}},
      {"cli",
       "fly/seed_huge",
       none,
       "fly --controller expert --seed 1e30 --log {d}/out.csv",
       "--seed",
       {"out.csv"}},
      {"cli",
       "fly/prime_steps_negative",
       blob,
       "fly --controller snn --model {d}/m.snnw --prime-steps -1 --log {d}/out.csv",
       "--prime-steps",
       {"out.csv"}},
      {"cli",
       "robustness/prime_steps_nan",
       blob,
       "robustness --model {d}/m.snnw --prime-steps nan --runs 1 --json {d}/out.json",
       "--prime-steps",
       {"out.json"}},
      {"cli",
       "fly/unknown_controller",
       none,
       "fly --controller pidd --log {d}/out.csv",
       "--controller",
       {"out.csv"}},
      {"cli",
       "fly/log_is_its_profile",
       flight,
       "fly --controller expert --profile {d}/p.csv --log {d}/p.csv",
       "p\\.csv",
       {}},
      {"cli",
       "init/activity_nan",
       none,
       "weights init --kind merged --activity nan --out {d}/out.snnw",
       "--activity",
       {"out.snnw"}},
      {"cli",
       "init/activity_2",
       none,
       "weights init --kind merged --activity 2 --out {d}/out.snnw",
       "--activity",
       {"out.snnw"}},
      {"cli",
       "init/version_negative",
       none,
       "weights init --kind merged --version -1 --out {d}/out.snnw",
       "--version",
       {"out.snnw"}},
      {"cli",
       "init/unknown_kind",
       none,
       "weights init --kind brain --out {d}/out.snnw",
       "brain|--kind",
       {"out.snnw"}},
      {"cli",
       "steptest/runs_zero",
       blob,
       "steptest --controller snn --model {d}/m.snnw --runs 0",
       "--runs",
       {}},
      {"cli", "merge/out_is_an_input", blob, "merge {d}/m.snnw {d}/m.snnw --out {d}/m.snnw", "m\\.snnw", {}},
      {"cli",
       "demo/prune_sizes_zero",
       none,
       "demo --prune-sizes 0,1,2 --out {d}/demo",
       "--prune-sizes",
       {"demo"}},
      {"cli",
       "demo/prune_sizes_two",
       none,
       "demo --prune-sizes 1,2 --out {d}/demo",
       "--prune-sizes",
       {"demo"}},
      {"cli",
       "deploy/serial_injection",
       blob,
       "deploy teensy {d}/m.snnw --out {d}/deck --serial 'Serial1); system(\"x\"); ('",
       "--serial",
       {"deck"}},
      {"cli",
       "deploy/sketch_escapes",
       blob,
       "deploy teensy {d}/m.snnw --out {d}/deck --sketch ../../x",
       "--sketch",
       {"deck"}},
      {"cli",
       "security/org_breaks_subject",
       none,
       "security init --out {d}/sec --org 'a/CN=root'",
       "--org",
       {"sec"}},
      {"cli",
       "security/peer_not_an_address",
       none,
       "security init --out {d}/sec --peers 10.0.0.300",
       "--peers",
       {"sec"}},
      {"cli", "record/minutes_zero", none, "record --minutes 0 --out {d}/data", "--minutes", {"data"}},
      {"cli",
       "train/unknown_set_key",
       none,
       "train --recipe " SNNPILOT_SOURCE_DIR "/trainer/recipes/controller.xml --data {d} --set epoch=3 --out "
       "{d}/out.snnw",
       "epoch",
       {"out.snnw"}},
      {"cli",
       "train/set_out_of_range",
       none,
       "train --recipe " SNNPILOT_SOURCE_DIR
       "/trainer/recipes/controller.xml --data {d} --set epochs=-1 --out "
       "{d}/out.snnw",
       "epochs",
       {"out.snnw"}},
      {"cli", "unknown_command", none, "flyy", "flyy", {}},
  };
  return c;
}

}  // namespace

TEST_F(BadInput, EveryCaseFailsCleanlyNamingTheInputAndWritesNothing) {
  std::vector<Case> cases;
  for (auto* part : {&blob_cases, &csv_cases})
    for (auto& k : (*part)(*base_)) cases.push_back(std::move(k));
  for (auto& k : xml_cases()) cases.push_back(std::move(k));
  for (auto& k : cli_cases(*base_)) cases.push_back(std::move(k));
  std::map<std::string, int> per_category;
  int passed = 0;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& k = cases[i];
    SCOPED_TRACE(k.category + " " + k.name);
    const fs::path d = *base_ / ("case_" + std::to_string(i));
    fs::create_directories(d);
    k.setup(d);
    // GIVEN the bad input, and every file the case starts with
    std::map<fs::path, std::string> before;
    for (const auto& e : fs::recursive_directory_iterator(d))
      if (e.is_regular_file()) before[e.path()] = read_all(e.path());
    // WHEN the command runs
    const std::string args = expand(k.args, d);
    const RunResult r = run_cli(args);
    // THEN it fails with an exit code, says what and where
    const bool code_ok = r.code > 0 && r.code < 128;
    EXPECT_TRUE(code_ok) << "exit " << r.code << " for: snnpilot " << args << "\n" << r.out;
    const bool says = std::regex_search(r.out, std::regex(expand(k.says, d)));
    EXPECT_TRUE(says) << "for: snnpilot " << args << "\nexpected /" << expand(k.says, d) << "/ in:\n"
                      << r.out;
    // AND wrote nothing and changed nothing it was given
    bool clean = true;
    for (const auto& o : k.not_written) {
      const bool exists = fs::exists(d / o);
      EXPECT_FALSE(exists) << (d / o) << " was written by: snnpilot " << args;
      clean = clean && !exists;
    }
    for (const auto& [p, text] : before) {
      const bool same = fs::exists(p) && read_all(p) == text;
      EXPECT_TRUE(same) << p << " changed by: snnpilot " << args;
      clean = clean && same;
    }
    ++per_category[k.category];
    passed += code_ok && says && clean;
  }
  std::string counts;
  for (const auto& [c, n] : per_category)
    counts += (counts.empty() ? "" : ", ") + c + " " + std::to_string(n);
  std::printf("[ figures ] bad-input suite: %zu cases (%s); %d fail cleanly\n", cases.size(), counts.c_str(),
              passed);
  EXPECT_GE(cases.size(), 100u);
  EXPECT_EQ(passed, static_cast<int>(cases.size()));
}
