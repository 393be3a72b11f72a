// The `snnpilot weights|merge|prune` commands, run as real processes.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "run_cli.hpp"
#include "scratch.hpp"
#include "snnpilot/snn/blob.hpp"

namespace {

using snnpilot::test::run_cli;
using RunResult = snnpilot::test::CliResult;

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = snnpilot::test::scratch_dir(std::string("cli_") +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  /// Runs `snnpilot args`: success when it exits 0, else a failure giving the exit code and the output.
  static ::testing::AssertionResult succeeds(const std::string& args) {
    const RunResult r = run_cli(args);
    if (r.code == 0) return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "`snnpilot " << args << "` exited " << r.code << ":\n" << r.out;
  }
  std::filesystem::path dir_;
};

TEST_F(Cli, InitBuildsTheHandSetPairsAndRefusesThemWhereTheyDoNotFit) {
  // GIVEN an estimator with the filter's pairs and a controller with the PID's, made by `weights init`
  ASSERT_TRUE(succeeds("weights init --kind estimator --filter-pairs 4 --out " + path("e.snnw")));
  ASSERT_TRUE(succeeds("weights init --kind controller --pid-integral-pairs 2 --out " + path("c.snnw")));
  // THEN info shows 16 integrators and the direct input in est.l2, 20 in ctrl.l1, and both merge
  RunResult r = run_cli("weights info " + path("e.snnw"));
  EXPECT_NE(r.out.find("150 rec (16 integrators) +direct input"), std::string::npos) << r.out;
  r = run_cli("weights info " + path("c.snnw"));
  EXPECT_NE(r.out.find("130 rec (20 integrators)"), std::string::npos) << r.out;
  r = run_cli("merge " + path("e.snnw") + " " + path("c.snnw") + " --out " + path("m.snnw"));
  EXPECT_EQ(r.code, 0) << r.out;
  // AND pairs on the wrong network, or more than fit, are refused naming why, writing nothing
  r = run_cli("weights init --kind controller --filter-pairs 2 --out " + path("x.snnw"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("built into an estimator"), std::string::npos) << r.out;
  r = run_cli("weights init --kind estimator --filter-pairs 40 --out " + path("x.snnw"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("40"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(path("x.snnw")));
}

TEST_F(Cli, InitInfoVerifyMergePrune) {
  // GIVEN an estimator and a controller made by `weights init`
  ASSERT_TRUE(succeeds("weights init --kind estimator --seed 3 --out " + path("e.snnw")));
  ASSERT_TRUE(succeeds("weights init --kind controller --seed 4 --version 7 --out " + path("c.snnw")));
  // WHEN inspected  THEN info prints kind, version, sizes, checksum
  RunResult r = run_cli("weights info " + path("c.snnw"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("controller \"controller\", version 7"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("130 rec (10 integrators)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(ok)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pid_rate.roll_output"), std::string::npos) << r.out;
  r = run_cli("weights verify " + path("e.snnw"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("OK ", 0), 0u) << r.out;
  // WHEN merged and pruned
  ASSERT_TRUE(succeeds("merge " + path("e.snnw") + " " + path("c.snnw") + " --out " + path("m.snnw")));
  r = run_cli("prune " + path("m.snnw") + " --sizes 150,100,80 --steps 300 --sequences 1 --out " +
              path("p.snnw") + " --json " + path("p.json"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("150-150-130 -> 150-100-80"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the paper's plain removal"), std::string::npos) << r.out;
  // THEN the results are valid blobs of the right kind and sizes, and the JSON report exists
  const auto m = snnpilot::snn::load_blob_file(path("m.snnw"));
  EXPECT_EQ(m.kind, snnpilot::snn::NetworkKind::merged);
  EXPECT_EQ(m.version, 7u);
  EXPECT_EQ(snnpilot::snn::load_blob_file(path("p.snnw")).layer_sizes(), (std::vector<int>{150, 100, 80}));
  std::ifstream json(path("p.json"));
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"retained\": "), std::string::npos) << text;
  EXPECT_NE(text.find("\"selection\": "), std::string::npos) << text;
  // AND selecting by the refit while turning the refit off is refused, saying what to do instead
  r = run_cli("prune " + path("m.snnw") + " --steps 300 --sequences 1 --no-refit --select refit --out " +
              path("q.snnw"));
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("use --select contribution"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(path("q.snnw")));
}

TEST_F(Cli, BadBlobsExitNonZeroNamingTheFileAndTheProblem) {
  // GIVEN a valid blob with one byte changed, and a text file
  ASSERT_EQ(run_cli("weights init --kind controller --activity 0 --out " + path("c.snnw")).code, 0);
  auto bytes = snnpilot::snn::read_file_bytes(path("c.snnw"));
  bytes[500] ^= 0xFF;
  snnpilot::snn::write_file_bytes(path("bad.snnw"), bytes);
  std::ofstream(path("text.snnw")) << "hello\n";
  // WHEN verified / inspected  THEN exit 1 with the file and the problem named
  RunResult r = run_cli("weights verify " + path("bad.snnw"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find(path("bad.snnw")), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("checksum mismatch"), std::string::npos) << r.out;
  r = run_cli("weights info " + path("bad.snnw"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("MISMATCH"), std::string::npos) << r.out;
  r = run_cli("weights verify " + path("text.snnw"));
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad magic"), std::string::npos) << r.out;
  r = run_cli("weights verify " + path("missing.snnw"));
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("missing.snnw"), std::string::npos) << r.out;
  // AND merge refuses a corrupted input, naming it; init refuses an unknown kind
  r = run_cli("merge " + path("bad.snnw") + " " + path("c.snnw") + " --out " + path("m.snnw"));
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("bad.snnw"), std::string::npos) << r.out;
  r = run_cli("weights init --kind planner --out " + path("x.snnw"));
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("--kind `planner` is unknown"), std::string::npos) << r.out;
  r = run_cli("prune " + path("c.snnw") + " --sizes 100,20 --out " + path("y.snnw"));
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("has 1 layers (130)"), std::string::npos) << r.out;
}

TEST_F(Cli, NumbersThatWouldWrapOrNeverEndAreRefusedWithTheirRange) {
  // GIVEN values an unsigned or a plain range check lets through: -1 (wraps to 2^64 - 1), nan, inf, -5
  for (const auto& [args, want] : std::vector<std::pair<std::string, std::string>>{
           {"weights init --kind merged --version -1 --out " + path("v.snnw"),
            "`-1` is not a whole number in [0, 9007199254740992]"},
           {"weights init --kind merged --seed 1e3 --out " + path("v.snnw"), "`1e3` is not a whole number"},
           {"weights init --kind merged --activity nan --out " + path("v.snnw"),
            "`nan` is not a number in [0, 1]"},
           {"fly --seconds nan", "`nan` is not a number in [0.002, 1e+06]"},
           {"fly --seconds inf", "`inf` is not a number"},
           {"fly --seconds -5", "`-5` is not a number"},
           {"record --minutes nan --out " + path("d"), "`nan` is not a number in [0.01, 10000]"},
           {"fly --controller expert --seed -1",
            "--seed: `-1` is not a whole number in [0, 9007199254740992]"},
           {"record --seed -1 --out " + path("d"), "--seed: `-1` is not a whole number"},
           {"demo --miniature --seed -1 --out " + path("d"),
            "--seed: `-1` is not a whole number in [0, 1000000000000]"},
           {"prune " + path("none.snnw") + " --seed -2 --out " + path("v.snnw"),
            "--seed: `-2` is not a whole number"}}) {
    // WHEN the command runs THEN it stops before doing anything, naming the value and the allowed range
    const RunResult r = run_cli(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.out.find(want), std::string::npos) << args << "\n" << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(path("v.snnw")));
  EXPECT_FALSE(std::filesystem::exists(path("d")));
  // AND the largest allowed version is written as given
  ASSERT_EQ(run_cli("weights init --kind controller --version 9007199254740992 --out " + path("v.snnw")).code,
            0);
  EXPECT_NE(run_cli("weights info " + path("v.snnw")).out.find("version 9007199254740992"),
            std::string::npos);
}

TEST_F(Cli, AnOutputNeverReplacesWhatTheCommandReads) {
  // GIVEN an estimator, a controller, a profile CSV, a dataset folder and a key pair
  ASSERT_EQ(run_cli("weights init --kind estimator --out " + path("est.snnw")).code, 0);
  ASSERT_EQ(run_cli("weights init --kind controller --out " + path("ctrl.snnw")).code, 0);
  std::ofstream(path("p.csv")) << "t,roll,pitch,yaw_rate\n0,0,0,0\n1,5,0,0\n";
  std::filesystem::create_directories(path("D") + "/Train");
  ASSERT_EQ(run_cli("keygen --out " + path("k")).code, 0);
  const auto est = snnpilot::snn::read_file_bytes(path("est.snnw"));
  const auto key = snnpilot::snn::read_file_bytes(path("k.key"));
  const auto profile = snnpilot::snn::read_file_bytes(path("p.csv"));
  // WHEN a command is told to write over one of its inputs (also through ./ or into an input folder)
  for (const auto& [args, want] : std::vector<std::pair<std::string, std::string>>{
           {"merge " + path("est.snnw") + " " + path("ctrl.snnw") + " --out " + dir_.string() + "/./est.snnw",
            "would overwrite the estimator"},
           {"prune " + path("est.snnw") + " --out " + path("est.snnw"), "would overwrite the model"},
           {"fly --profile " + path("p.csv") + " --log " + path("p.csv"), "would overwrite --profile"},
           {"relabel --estimator " + path("est.snnw") + " --data " + path("D") + " --out " + path("D") +
                "/new",
            "would mix with --data"},
           {"keygen --out " + path("k"), "k.key exists: keygen never replaces a key"}}) {
    // THEN it stops with the reason, and the input is as it was
    const RunResult r = run_cli(args);
    EXPECT_NE(r.code, 0) << args;
    EXPECT_NE(r.out.find(want), std::string::npos) << args << "\n" << r.out;
  }
  EXPECT_EQ(snnpilot::snn::read_file_bytes(path("est.snnw")), est);
  EXPECT_EQ(snnpilot::snn::read_file_bytes(path("k.key")), key);
  EXPECT_EQ(snnpilot::snn::read_file_bytes(path("p.csv")), profile);
  EXPECT_FALSE(std::filesystem::exists(path("D") + "/new"));
  // AND an output beside the inputs is written
  EXPECT_EQ(run_cli("merge " + path("est.snnw") + " " + path("ctrl.snnw") + " --out " + path("m.snnw")).code,
            0);
}

TEST_F(Cli, AMistypedCommandIsNamedWithTheNearestOne) {
  // WHEN the command is mistyped THEN it exits 2 naming the word, the nearest command and the list
  RunResult r = run_cli("flyy --seconds 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command `flyy` (did you mean `fly`?)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steptest"), std::string::npos) << r.out;
  // AND a word near no command gets the list without a guess
  r = run_cli("xyzzy");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command `xyzzy`; the commands of snnpilot are"), std::string::npos) << r.out;
  // AND a mistyped command of a group is named with the group's
  r = run_cli("weights verfy x.snnw");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("unknown command `verfy` (did you mean `verify`?); the commands of snnpilot weights"),
            std::string::npos)
      << r.out;
  // AND a known command still runs
  EXPECT_EQ(run_cli("weights --help").code, 0);
}

}  // namespace
