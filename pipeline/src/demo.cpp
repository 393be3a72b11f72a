// The demo: the paper's pipeline as stages over files in a work folder, then the report.
#include "snnpilot/pipeline/demo.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/deploy/teensy.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/expert/fallback.hpp"
#include "snnpilot/flight/json.hpp"
#include "snnpilot/flight/svg_plot.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/pipeline/integrator_task.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/pipeline/robustness.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/replay/replay.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/spec.hpp"

#ifndef SNNPILOT_SOURCE_DIR
#define SNNPILOT_SOURCE_DIR "."
#endif

namespace snnpilot::pipeline {
namespace fs = std::filesystem;

const std::vector<std::pair<Stage, std::string>>& stage_names() {
  static const std::vector<std::pair<Stage, std::string>> n = {
      {Stage::record, "record"}, {Stage::train, "train"},   {Stage::merge, "merge"},
      {Stage::prune, "prune"},   {Stage::dagger, "dagger"}, {Stage::steptest, "steptest"},
      {Stage::report, "report"}};
  return n;
}

Stage parse_stage(const std::string& name) {
  std::string all;
  for (const auto& [s, n] : stage_names()) {
    if (n == name) return s;
    all += (all.empty() ? "" : ", ") + n;
  }
  throw Error("stage `" + name + "` is unknown; use one of " + all);
}

DemoConfig DemoConfig::full() {
  DemoConfig c;
  c.record_minutes = 20;
  c.flight_minutes = 2.5;
  c.dagger_minutes = 10;
  c.controller_epochs = 300;
  c.retrain_epochs = 100;
  c.seq_len = 2000;
  c.batch = 100;
  c.estimator_sets = {"batch=32"};  // its recipe's 4000-step sequences (estimator.xml), a larger batch
  c.prune_steps = 0;
  return c;
}

std::string default_randomization_file() {
  return std::string(SNNPILOT_SOURCE_DIR) + "/config/randomize.xml";
}

DemoConfig DemoConfig::miniature() {
  DemoConfig c;
  c.record_minutes = 0.2;
  c.slow_minutes = 0.2;
  c.step_pilot_minutes = 0.2;
  c.flight_minutes = 0.04;  // 5 flights: Train 3, Validation 1, Test 1
  c.dagger_minutes = 0.12;
  c.dagger_step_pilot_minutes = 0.12;
  c.estimator_epochs = 2;
  c.controller_epochs = 2;
  c.retrain_epochs = 1;
  c.seq_len = 150;
  c.batch = 4;
  c.threads = 1;
  c.estimator_sets = {"layer_sizes=12,12", "filter_pairs=2",  "batches_per_epoch=2",
                      "validate_every=1",  "seq_len=150",     "skip_steps=20",
                      "batch=4",           "train_stride=50", "validation_stride=75"};
  // One pair per PID integral (10 neurons; the recipe's pid_integral_pairs=2 would take 20), and 2
  // learned neurons left after pruning.
  c.controller_sets = {"layer_sizes=16", "pid_integral_pairs=1", "batches_per_epoch=2", "validate_every=1",
                       "skip_steps=20"};
  c.prune_sizes = {12, 8, 12};
  c.prune_steps = 500;
  c.runs = 2;
  c.robustness_conditions = {"nominal", "offset"};
  c.candidates = 2;
  c.selection_runs = 1;
  c.selection_conditions = {"nominal"};
  c.dagger_running_targets = true;
  c.integrator_task_epochs = 3;
  return c;
}

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The four SNN variants of Table I and how each controller is trained.
struct Variant {
  std::string key;    // file stem
  std::string label;  // Table I row
  bool shifted;       // targets `shift` steps ahead
  bool augmented;     // disturbance data + the second collection
  double paper_rmse, paper_sd, paper_rt_ms;
};

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"final", "SNN (time-shifted & augm.)", true, true, 3.03, 0.77, 145},
      {"augmented", "SNN (augmented)", false, true, 3.10, 0.95, 130},
      {"shifted", "SNN (time-shifted)", true, false, 3.24, 0.92, 145},
      {"baseline", "SNN (baseline)", false, false, 3.14, 1.16, 135},
  };
  return v;
}

struct Paths {
  fs::path work, report;
  std::string data_aug() const { return (work / "data_augmented").string(); }
  std::string data_clean() const { return (work / "data_clean").string(); }
  std::string data_dagger() const { return (work / "data_dagger").string(); }
  std::string data_dagger_steps() const { return (work / "data_dagger_steps").string(); }
  std::string data_slow() const { return (work / "data_slow").string(); }
  std::string data_steps(bool augmented) const {
    return (work / (augmented ? "data_steps" : "data_steps_clean")).string();
  }
  std::string estimator() const { return (work / "estimator.snnw").string(); }
  std::string ctrl(const std::string& v, bool round1 = false) const {
    return (work / ("controller_" + v + (round1 ? "_r1" : "") + ".snnw")).string();
  }
  std::string merged(const std::string& v, bool round1 = false) const {
    return (work / ("merged_" + v + (round1 ? "_r1" : "") + ".snnw")).string();
  }
  std::string pruned(const std::string& v, bool round1 = false) const {
    return (work / ("pruned_" + v + (round1 ? "_r1" : "") + ".snnw")).string();
  }
};

std::string sizes_str(const std::vector<int>& s) {
  std::string o;
  for (std::size_t k = 0; k < s.size(); ++k) o += (k ? "-" : "") + std::to_string(s[k]);
  return o;
}

std::int64_t dense_ops(const snn::NetworkParams& p) {
  std::int64_t n = p.readout.w.size();
  for (auto& l : p.layers) n += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  return n;
}

void require(const std::string& file, const std::string& stage) {
  if (!fs::exists(file))
    throw Error("`" + file + "` is missing: it is written by the `" + stage +
                "` stage (run `snnpilot demo --from " + stage + "` or without --from)");
}

std::string fmt(const char* f, double v) {
  char b[64];
  if (!std::isfinite(v)) return "n/a";
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Causal moving mean over `n` columns (the first columns average what there is).
constexpr int kDelayAverageSteps = 4;
snn::Matrix moving_mean(const snn::Matrix& x, int n) {
  snn::Matrix y(x.rows(), x.cols());
  for (Eigen::Index r = 0; r < x.rows(); ++r) {
    double sum = 0;
    for (Eigen::Index t = 0; t < x.cols(); ++t) {
      sum += x(r, t);
      if (t >= n) sum -= x(r, t - n);
      y(r, t) = static_cast<float>(sum / double(std::min<Eigen::Index>(t + 1, n)));
    }
  }
  return y;
}

// ---- stages --------------------------------------------------------------------------------------------

class Demo {
 public:
  explicit Demo(const DemoConfig& c) : c_(c) {
    const fs::path out(c.out);
    p_.work = c.work_dir.empty() ? out / "demo_work" : fs::path(c.work_dir);
    p_.report = c.report_dir.empty() ? out / "report" : fs::path(c.report_dir);
    fs::create_directories(p_.work);
    fs::create_directories(p_.report);
    sim_.configs = c.sim_configs;
    sim_.seed = c.seed;
    sim_.seed_given = true;
    if (!c.randomize.empty()) randomization_ = load_randomization(c.randomize);
  }

  DemoResult run() {
    const auto& names = stage_names();
    const auto t_all = Clock::now();
    int index = 0;
    for (const auto& [stage, name] : names) {
      ++index;
      if (static_cast<int>(stage) < static_cast<int>(c_.from)) continue;
      std::printf("\n==== [%d/%zu] %s ==== (demo elapsed %.0f s)\n", index, names.size(), name.c_str(),
                  since(t_all));
      std::fflush(stdout);
      const auto t0 = Clock::now();
      switch (stage) {
        case Stage::record:
          record();
          break;
        case Stage::train:
          train();
          break;
        case Stage::merge:
          merge(false);
          break;
        case Stage::prune:
          prune(false);
          break;
        case Stage::dagger:
          dagger();
          break;
        case Stage::steptest:
          steptest();
          break;
        case Stage::report:
          report();
          break;
      }
      res_.stages.push_back({name, since(t0)});
      std::printf("==== %s done in %.1f s\n", name.c_str(), res_.stages.back().wall_s);
      std::fflush(stdout);
    }
    double total = 0;
    std::printf("\nstage wall times:");
    for (const auto& s : res_.stages) {
      std::printf(" %s %.0f s,", s.stage.c_str(), s.wall_s);
      total += s.wall_s;
    }
    std::printf(" total %.0f s (%.1f min)\n", total, total / 60);
    write_stage_times();
    return res_;
  }

 private:
  // 1. The expert flies the manual profile: with the paper's disturbances (augmented) and without.
  void record() {
    expert::ExpertController expert;
    // One row per recording. Seeds: different flights, not the same ones undisturbed, and clear of the
    // second collection's (seed + 20000, + 90000) and the step and position tests' (seed + 30000).
    struct Recording {
      const char* label;
      std::string out;
      double minutes;
      bool disturbed, optional;  // optional: skipped at 0 minutes
      std::uint64_t seed_offset;
      std::vector<std::string> commander_sets;
    };
    const Recording recordings[] = {
        {"record (augmented)", p_.data_aug(), c_.record_minutes, true, false, 0, {}},
        {"record (clean)", p_.data_clean(), c_.record_minutes, false, false, 10000, {}},
        // for the estimator
        {"record (slow pilot)", p_.data_slow(), c_.slow_minutes, true, true, 60000, c_.slow_commander_sets},
        // for the controllers
        {"record (step pilot, augmented)", p_.data_steps(true), c_.step_pilot_minutes, true, true, 70000,
         c_.step_pilot_commander_sets},
        {"record (step pilot, clean)", p_.data_steps(false), c_.step_pilot_minutes, false, true, 80000,
         c_.step_pilot_commander_sets},
    };
    for (const Recording& rec : recordings) {
      if (rec.optional && rec.minutes <= 0) continue;
      RecordOptions o;
      o.minutes = rec.minutes;
      o.flight_minutes = c_.flight_minutes;
      o.disturbance = rec.disturbed ? c_.disturbance : "off";
      o.out = rec.out;
      o.sim = sim_;
      o.sim.seed = c_.seed + rec.seed_offset;
      o.sim.randomize = randomization_;
      o.label = rec.label;
      o.commander_sets = rec.commander_sets;
      fs::remove_all(o.out);
      const RecordResult r = record_dataset(expert, o);
      std::printf(
          "%s: %.1f simulated min, %d flights (Train %d, Validation %d, Test %d), %llu rows, "
          "disturbance %s (%.1f %% of steps), %.1f s wall, ground steps %llu -> %s\n",
          o.label.c_str(), o.minutes, r.flights, r.train, r.validation, r.test,
          static_cast<unsigned long long>(r.rows), o.disturbance.c_str(),
          100.0 * double(r.disturbed_steps) / double(std::max<std::uint64_t>(r.rows, 1)), r.wall_s,
          static_cast<unsigned long long>(r.ground_steps), o.out.c_str());
    }
  }

  std::vector<std::string> common_sets(int epochs) const {
    return {"epochs=" + std::to_string(epochs),  "seq_len=" + std::to_string(c_.seq_len),
            "batch=" + std::to_string(c_.batch), "threads=" + std::to_string(c_.threads),
            "seed=" + std::to_string(c_.seed),   "checkpoint_every=100000"};
  }

  // A controller's datasets: the manual pilot's (augmented or clean), the second collection's after it,
  // and the step pilot's when it was recorded.
  std::vector<std::string> controller_data(bool augmented, bool with_dagger) const {
    std::vector<std::string> d{augmented ? p_.data_aug() : p_.data_clean()};
    if (with_dagger) d.push_back(p_.data_dagger());
    if (with_dagger && c_.dagger_step_pilot_minutes > 0) d.push_back(p_.data_dagger_steps());
    if (c_.step_pilot_minutes > 0) {
      require(p_.data_steps(augmented), "record");
      d.push_back(p_.data_steps(augmented));
    }
    return d;
  }

  TrainJob controller_job(const Variant& v, int epochs) const {
    TrainJob j;
    j.recipe = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/controller.xml";
    j.sets = common_sets(epochs);
    j.sets.push_back("target_shift=" + std::to_string(v.shifted ? c_.shift : 0));
    j.sets.push_back("derivative_shift=" + std::to_string(v.shifted ? c_.derivative_shift : 0));
    // Per-epoch cosine schedules restart at every round; keep the stride fine enough for short data.
    j.sets.push_back("train_stride=" + std::to_string(std::max(50, c_.seq_len / 4)));
    j.sets.push_back("validation_stride=" + std::to_string(std::max(50, c_.seq_len / 2)));
    for (const auto& s : c_.controller_sets) j.sets.push_back(s);
    j.quiet = false;
    return j;
  }

  // 2. The estimator (IMU → roll, pitch; no command inputs) and the controllers, separately.
  void train() {
    {
      TrainJob j;
      j.recipe = std::string(SNNPILOT_SOURCE_DIR) + "/trainer/recipes/estimator.xml";
      j.data = {p_.data_aug()};
      if (c_.slow_minutes > 0) j.data.push_back(p_.data_slow());
      j.out = p_.estimator();
      // The estimator keeps its recipe's sequences (long, with a skipped warm-up: estimator.xml says why).
      j.sets = {"epochs=" + std::to_string(c_.estimator_epochs), "threads=" + std::to_string(c_.threads),
                "seed=" + std::to_string(c_.seed), "checkpoint_every=100000"};
      for (const auto& s : c_.estimator_sets) j.sets.push_back(s);
      j.title = "estimator (IMU -> roll, pitch)";
      j.prefix = "[estimator] ";
      train_network(j);
    }
    for (const auto& v : variants()) {
      // Augmented variants: first round on the disturbance data (the second round follows the DAgger
      // collection); the others get both rounds' epochs on the clean data at once.
      TrainJob j =
          controller_job(v, v.augmented ? c_.controller_epochs : c_.controller_epochs + c_.retrain_epochs);
      j.data = controller_data(v.augmented, false);
      j.out = p_.ctrl(v.key, v.augmented);
      j.title = "controller, " + v.label + (v.augmented ? ", round 1" : "");
      j.prefix = "[ctrl " + v.key + (v.augmented ? " r1" : "") + "] ";
      train_network(j);
    }
  }

  // 3. Merge estimator + controller into one network (the augmented ones: their first round).
  void merge(bool second_round) {
    require(p_.estimator(), "train");
    for (const auto& v : variants()) {
      if (second_round && !v.augmented) continue;
      const bool r1 = v.augmented && !second_round;
      require(p_.ctrl(v.key, r1), second_round ? "dagger" : "train");
      merge_one(v.key, p_.ctrl(v.key, r1), p_.merged(v.key, r1));
    }
  }

  void merge_one(const std::string& key, const std::string& ctrl, const std::string& merged) {
    const auto m = merge_files(p_.estimator(), ctrl, merged);
    std::printf("merge %-10s %s + %s -> %s (%s)\n", key.c_str(), p_.estimator().c_str(), ctrl.c_str(),
                merged.c_str(), sizes_str(m.layer_sizes()).c_str());
  }

  // 3b. Prune each merged network on the recorded Test flights (snn/prune.hpp;
  // DemoConfig::prune_selection).
  void prune(bool second_round) {
    for (const auto& v : variants()) {
      if (second_round && !v.augmented) continue;
      const bool r1 = v.augmented && !second_round;
      require(p_.merged(v.key, r1), second_round ? "dagger" : "merge");
      prune_one(v, p_.merged(v.key, r1), p_.pruned(v.key, r1));
    }
  }

  void prune_one(const Variant& v, const std::string& merged, const std::string& pruned) {
    const auto p = load_blob_or_explain(merged);
    const auto seqs = test_sequences(
        p, (fs::path(v.augmented ? p_.data_aug() : p_.data_clean()) / "Test").string(), c_.prune_steps);
    snn::PruneOptions po;
    po.selection = c_.prune_selection;
    // A layer already smaller than its prune size (the estimator recipe's filter layers) stays as it is.
    const auto r = prune_file(merged, pruned, snn::at_most_layer_sizes(c_.prune_sizes, p), seqs, po);
    std::printf(
        "prune %-10s %s -> %s, dense additions/step %lld -> %lld, output retained %.2f %% on %zu "
        "Test flights (the paper's plain removal %.2f %%; %s), activity %.1f %% -> %.1f %%\n",
        v.key.c_str(), sizes_str(p.layer_sizes()).c_str(), sizes_str(r.pruned.layer_sizes()).c_str(),
        static_cast<long long>(r.dense_ops_before), static_cast<long long>(r.dense_ops_after),
        100.0 * r.retained, seqs.size(), 100.0 * r.retained_without_refit, snn::describe_method(r).c_str(),
        100.0 * r.activity_before, 100.0 * r.activity_after);
  }

  // 4. The second data collection: the (pruned, merged) time-shifted & augmented SNN flies, the expert
  // in shadow gives the targets; both augmented controllers retrain on the union, then merge and prune.
  void dagger() {
    const std::string flyer = p_.pruned("final", true);
    require(flyer, "prune");
    {
      auto c = make_controller({"snn", flyer, ""});
      // The manual pilot, then (when asked for) the step pilot of record(): the SNN flying, the expert in
      // shadow. Seeds clear of record()'s and of the tests' (seed + 30000).
      struct Collection {
        const char* label;
        std::string out;
        double minutes;
        std::uint64_t seed_offset;
        int first_flight_id;
        std::vector<std::string> commander_sets;
      };
      const Collection collections[] = {
          {"dagger (SNN flying)", p_.data_dagger(), c_.dagger_minutes, 20000, 1000, {}},
          {"dagger (SNN flying, step pilot)", p_.data_dagger_steps(), c_.dagger_step_pilot_minutes, 90000,
           2000, c_.step_pilot_commander_sets},
      };
      for (const Collection& col : collections) {
        fs::remove_all(col.out);
        if (col.minutes <= 0) continue;
        RecordOptions o;
        o.minutes = col.minutes;
        o.flight_minutes = c_.flight_minutes;
        o.disturbance = "off";
        o.out = col.out;
        o.sim = sim_;
        o.sim.seed = c_.seed + col.seed_offset;
        o.sim.randomize = randomization_;
        o.running_shadow_targets = c_.dagger_running_targets && c_.hold_shadow_integral;
        o.fallback = true;  // as the firmware fork: the PID takes over while a rate error exceeds 35 deg/s
        o.hold_shadow_integral = c_.hold_shadow_integral;
        o.label = col.label;
        o.first_flight_id = col.first_flight_id;
        o.commander_sets = col.commander_sets;
        const RecordResult r = record_dataset(*c, o);
        std::printf(
            "%s: %s flew %.1f simulated min (%d flights), %llu rows of shadow-expert targets, "
            "PID fallback on %.2f %% of steps (shadow integrals %s), ground steps %llu -> %s\n",
            col.label, flyer.c_str(), o.minutes, r.flights, static_cast<unsigned long long>(r.rows),
            100.0 * double(r.fallback_steps) / double(std::max<std::uint64_t>(r.rows, 1)),
            o.hold_shadow_integral ? "held" : "running", static_cast<unsigned long long>(r.ground_steps),
            o.out.c_str());
      }
    }
    fs::remove(p_.report / "selection.md");
    for (const auto& v : variants()) {
      if (!v.augmented) continue;
      if (v.key == "final" && c_.candidates > 1) {
        select_final(v);
        continue;
      }
      train_round2(v, p_.ctrl(v.key), "", "");
    }
    merge(true);
    prune(true);
  }

  void train_round2(const Variant& v, const std::string& out, const std::string& seed_set,
                    const std::string& tag) {
    TrainJob j = controller_job(v, c_.retrain_epochs);
    j.data = controller_data(true, true);
    j.init = p_.ctrl(v.key, true);
    j.sets.push_back("lr=1e-3");              // fine-tuning: a quarter of the first round's starting rate
    j.sets.push_back("integrator_epochs=0");  // the first round trained the integrators
    if (!seed_set.empty()) j.sets.push_back(seed_set);
    require(j.init, "train");
    j.out = out;
    j.title = "controller, " + v.label + ", round 2 (union with the second collection)" + tag;
    j.prefix = "[ctrl " + v.key + " r2" + tag + "] ";
    train_network(j);
  }

  // The final variant's round 2 as DemoConfig::candidates trainings that differ in their seed; each is
  // merged, pruned and flown through the robustness conditions on validation seeds (seed + 50000, clear of
  // every recording's and of the test seeds) under validation_conditions() (other airframes than the
  // test's), and the best by pipeline::ValidationScore becomes
  // controller_final.snnw. The test seeds judge the chosen one only. report/selection.md has the figures.
  void select_final(const Variant& v) {
    RobustnessOptions ro = robustness_options(c_.selection_conditions, validation_conditions());
    ro.runs = c_.selection_runs;
    ro.base_seed = c_.seed + 50000;
    ro.progress = false;
    std::vector<std::vector<RobustnessRow>> all_rows;
    std::vector<ValidationScore> scores;
    int best = 0;
    for (int k = 0; k < c_.candidates; ++k) {
      const std::string key = v.key + "_c" + std::to_string(k);
      const std::string tag = " c" + std::to_string(k);
      // Candidate 0 trains with the recipe's seed as given; candidate k with seed + 1000·k.
      train_round2(v, p_.ctrl(key), k == 0 ? "" : "seed=" + std::to_string(c_.seed + 1000 * k), tag);
      merge_one(key, p_.ctrl(key), p_.merged(key));
      prune_one(v, p_.merged(key), p_.pruned(key));
      auto c = make_controller({"snn", p_.pruned(key), ""});
      all_rows.push_back(run_robustness(*c, "candidate " + std::to_string(k), ro));
      scores.push_back(validation_score(all_rows.back(), "candidate " + std::to_string(k)));
      const ValidationScore& s = scores.back();
      std::printf(
          "[select] candidate %d: %d crashes, %llu engagements beyond the PID's, mean %.3fx the PID "
          "over %zu conditions x %d validation runs\n",
          k, s.crashes, static_cast<unsigned long long>(s.excess_engagements), s.mean_ratio,
          ro.conditions.size(), ro.runs);
      std::fflush(stdout);
      if (s < scores[best]) best = k;
    }
    std::printf("[select] candidate %d becomes %s\n", best, p_.ctrl(v.key).c_str());
    const std::string chosen = v.key + "_c" + std::to_string(best);
    for (const char* ext : {".snnw", ".loss.csv", ".loss.svg"}) {
      const auto stem = [&](const std::string& k) { return (p_.work / ("controller_" + k + ext)).string(); };
      if (fs::exists(stem(chosen)))
        fs::copy_file(stem(chosen), stem(v.key), fs::copy_options::overwrite_existing);
    }
    write_selection(all_rows, scores, best, ro);
  }

  void write_selection(const std::vector<std::vector<RobustnessRow>>& rows,
                       const std::vector<ValidationScore>& scores, int best, const RobustnessOptions& ro) {
    std::ostringstream o;
    o << "The final controller's round 2, trained " << scores.size()
      << " times with different seeds; each merged, pruned and flown on validation seeds " << ro.base_seed
      << "..." << ro.base_seed + ro.runs - 1
      << " under each condition. The chosen one has the fewest crashes, then the fewest fallback "
         "engagements beyond the PID's, then the lowest mean RMSE ratio to the PID.\n\n"
         "| candidate | crashes | engagements beyond the PID's | mean / PID |";
    for (const auto& c : ro.conditions) o << " " << c.name << " |";
    o << "\n|---|---|---|---|";
    for (std::size_t i = 0; i < ro.conditions.size(); ++i) o << "---|";
    o << "\n";
    for (std::size_t k = 0; k < scores.size(); ++k) {
      o << "| " << k << (int(k) == best ? " (chosen)" : "") << " | " << scores[k].crashes << " | "
        << scores[k].excess_engagements << " | " << fmt("%.3f", scores[k].mean_ratio) << " |";
      for (const auto& r : rows[k])
        if (r.controller != "PID")
          o << " " << fmt("%.3f", r.ratio_to_pid) << " / " << r.engagements << " / "
            << fmt("%.2f", r.plateau_max_abs_deg) << " |";
      o << "\n";
    }
    o << "\n(per condition: ratio to the PID / fallback engagements / largest plateau [deg])\n";
    write_text((p_.report / "selection.md").string(), o.str());
  }

  struct Eval {
    std::string label;
    StepTestResult step;
    double dense_ops = 0;
  };

  // 5. The attitude step test for the four SNNs and the PID, the position test, the delay analysis.
  void steptest() {
    std::vector<Eval> evals;
    StepTestOptions so;
    so.runs = c_.runs;
    so.sim = sim_;
    so.sim.seed = c_.seed + 30000;  // flights none of the networks was trained on
    so.hold_shadow_integral = c_.hold_shadow_integral;
    for (const auto& v : variants()) {
      require(p_.pruned(v.key), v.augmented ? "dagger" : "prune");
      auto c = make_controller({"snn", p_.pruned(v.key), ""});
      Eval e{v.label, run_step_test(*c, so), double(dense_ops(load_blob_or_explain(p_.pruned(v.key))))};
      print_eval(e);
      evals.push_back(std::move(e));
    }
    {
      expert::ExpertController expert;
      Eval e{"PID", run_step_test(expert, so), 0};
      print_eval(e);
      evals.push_back(std::move(e));
    }
    StepTestOptions po = so;
    po.profile = "position";
    auto snn = make_controller({"snn", p_.pruned("final"), ""});
    StepTestResult pos_snn = run_step_test(*snn, po);
    expert::ExpertController expert;
    StepTestResult pos_pid = run_step_test(expert, po);
    print_position(pos_snn);
    print_position(pos_pid);
    write_steptest_figures(evals);
    write_position_figure(pos_snn, pos_pid);
    write_delay_analysis();
    write_results_json(evals, pos_snn, pos_pid);
    write_robustness(*snn, so);
    write_teensy_report();
    write_integrator_task();
  }

  // The final SNN and the PID on the perturbed airframes (pipeline/robustness.hpp), the step test's seeds;
  // any --sim-config applies under each condition's own overrides.
  void write_robustness(Controller& snn, const StepTestOptions& so) {
    const fs::path md = p_.report / "robustness.md";
    fs::remove(md);
    if (c_.robustness_conditions.empty()) return;
    RobustnessOptions ro = robustness_options(c_.robustness_conditions, default_conditions());
    ro.runs = c_.runs;
    ro.base_seed = so.sim.seed;
    const auto rows = run_robustness(snn, "final SNN", ro);
    TorqueStepOptions to = torque_step_options();
    to.sim = so.sim;
    to.hold_shadow_integral = so.hold_shadow_integral;
    const auto steps = run_torque_steps(snn, "final SNN", to, c_.runs);
    for (const auto& s : steps)
      std::printf("torque step %-10s error 3 s after: mean %.2f deg, worst %.2f deg, crashes %d/%d\n",
                  s.controller.c_str(), s.mean_deg, s.worst_deg, s.crashes, s.runs);
    write_text(md.string(),
               robustness_markdown(rows, ro.conditions) + "\n" + torque_step_markdown(steps, to));
    auto j = robustness_json(rows);
    j.set("torque_step", torque_step_json(steps));
    j.write((p_.report / "robustness.json").string());
  }

  // The named conditions of `all`, any --sim-config applied under each one's own overrides.
  RobustnessOptions robustness_options(const std::vector<std::string>& names,
                                       const std::vector<Condition>& all) const {
    RobustnessOptions ro;
    ro.hold_shadow_integral = c_.hold_shadow_integral;
    ro.conditions.clear();
    for (const auto& name : names) {
      const auto it =
          std::find_if(all.begin(), all.end(), [&](const Condition& c) { return c.name == name; });
      if (it == all.end()) {
        std::string known;
        for (const auto& c : all) known += (known.empty() ? "" : ", ") + c.name;
        throw Error("demo: no condition `" + name + "`; the known ones: " + known);
      }
      Condition c = *it;
      c.sim_configs.insert(c.sim_configs.begin(), sim_.configs.begin(), sim_.configs.end());
      ro.conditions.push_back(std::move(c));
    }
    return ro;
  }

  // The final network on the Teensy 4.0: flash, RAM, and its step's instructions counted in qemu.
  void write_teensy_report() {
    const fs::path md = p_.report / "teensy.md";
    fs::remove(md);
    if (!c_.teensy_report) return;
    std::string text;
    try {
      const auto params = load_blob_or_explain(p_.pruned("final"));
      const std::string dir = (p_.work / "teensy").string();
      deploy::write_project(params, dir);
      text = deploy::build_report(params, dir).table();
    } catch (const std::exception& e) {
      text = std::string("not measured: ") + e.what() + "\n";
    }
    std::printf("teensy: %s", text.c_str());
    write_text(md.string(), text);
  }

  // The paper's integration task (Fig. 5): fixed against free integrator parameters.
  void write_integrator_task() {
    if (c_.integrator_task_epochs <= 0) return;
    IntegratorTaskOptions o;
    o.out = p_.report.string();
    o.epochs = c_.integrator_task_epochs;
    o.threads = c_.threads;
    const IntegratorTaskResult r = run_integrator_task(o);
    std::printf("integrator task: %s (%.1f s)\n", r.svg.c_str(), r.wall_s);
  }

  void print_eval(const Eval& e) {
    const auto& m = e.step.metrics.est_roll;
    std::printf(
        "steptest %-28s %d runs: RMSE %.2f deg (true roll %.2f), avg SD %.2f, rise 10-90 %.0f ms, "
        "t50 %.0f ms, crashes %d, PID fallback would engage %llu times (%llu steps; rate error > 35 "
        "deg/s on %llu steps, longest stretch %d steps, engages at %d), %.1f s wall\n",
        e.label.c_str(), c_.runs, m.rmse_deg, e.step.metrics.true_roll.rmse_deg, m.avg_sd_deg,
        1000 * m.rise_time_s, 1000 * m.time_to_half_s, e.step.crashes,
        static_cast<unsigned long long>(e.step.fallback_engagements),
        static_cast<unsigned long long>(e.step.fallback_steps),
        static_cast<unsigned long long>(e.step.rate_error_steps), e.step.longest_over_steps,
        expert::FallbackRule{}.engage_steps, e.step.wall_s);
    std::fflush(stdout);
  }

  static bool held(const StepTestRun& r) {
    return !r.crashed && std::fabs(r.final_x_m) < 0.25 && r.max_abs_x_error_m < 1.5;
  }

  void print_position(const StepTestResult& r) {
    int ok = 0;
    double worst_final = 0, worst_err = 0;
    for (const auto& run : r.runs) {
      ok += held(run) ? 1 : 0;
      worst_final = std::max(worst_final, std::fabs(run.final_x_m));
      worst_err = std::max(worst_err, run.max_abs_x_error_m);
    }
    std::printf(
        "position test %-10s %zu runs: held %d/%zu (no crash, |x_end| < 0.25 m, |x - x_sp| < 1.5 m), "
        "crashes %d, worst |x_end| %.3f m, worst |x - x_sp| %.2f m\n",
        r.controller.c_str(), r.runs.size(), ok, r.runs.size(), r.crashes, worst_final, worst_err);
  }

  // Fig. 4: one panel per controller, the runs overlaid, the mean bold; stacked in one SVG.
  void write_steptest_figures(const std::vector<Eval>& evals) {
    std::vector<std::string> panels;
    const char* letters = "ABCDE";
    for (std::size_t k = 0; k < evals.size(); ++k) {
      const auto& runs = evals[k].step.runs;
      std::vector<flight::Series> s;
      std::vector<std::vector<double>> est;
      for (const auto& r : runs) {
        s.push_back({"", r.roll.t_s, r.roll.est_deg, "#d7191c", 1.0, 0.35});
        est.push_back(r.roll.est_deg);
      }
      s.push_back(
          {"mean (estimated roll)", runs[0].roll.t_s, flight::mean_response(est), "#d7191c", 2.5, 1.0});
      s.push_back({"setpoint", runs[0].roll.t_s, runs[0].roll.setpoint_deg, "#555555", 1.5, 1.0, true});
      flight::PlotOptions po;
      po.title = std::string(1, letters[k]) + ") " + evals[k].label + ": roll step response, " +
                 std::to_string(runs.size()) + " runs (RMSE " +
                 fmt("%.2f", evals[k].step.metrics.est_roll.rmse_deg) + " deg)";
      po.x_label = "time [s]";
      po.y_label = "roll [deg]";
      po.y_min = -18;
      po.y_max = 18;
      po.height_px = 300;
      panels.push_back(flight::svg_line_plot(s, po));
      write_text((p_.report / ("steptest_" + std::to_string(k) + ".svg")).string(), panels.back());
    }
    write_text((p_.report / "steptest.svg").string(), stack_svgs(panels, 900, 300));
  }

  // Fig. 3: x of the 10 runs, SNN on top, PID below.
  void write_position_figure(const StepTestResult& snn, const StepTestResult& pid) {
    std::vector<std::string> panels;
    for (const auto* r : {&snn, &pid}) {
      std::vector<flight::Series> s;
      for (const auto& run : r->runs) s.push_back({"", run.roll.t_s, run.x_m, "#2c7bb6", 1.2, 0.6});
      s.push_back({"x setpoint", r->runs[0].roll.t_s, r->runs[0].x_sp_m, "#555555", 1.5, 1.0, true});
      flight::PlotOptions po;
      po.title = (r == &snn ? "SNN (time-shifted & augm.)" : std::string("PID")) + ": position step, " +
                 std::to_string(r->runs.size()) + " runs";
      po.x_label = "time [s]";
      po.y_label = "x [m]";
      po.y_min = -0.4;
      po.y_max = 1.4;
      po.height_px = 300;
      panels.push_back(flight::svg_line_plot(s, po));
    }
    write_text((p_.report / "position.svg").string(), stack_svgs(panels, 900, 300));
  }

  // Fig. 2: Pearson r between each SNN's output at t + d and the expert's target at t, d = 0…12, over the
  // clean Test flights; below, a short stretch of the baseline's roll output shifted by 0, 6 and 12.
  void write_delay_analysis() {
    std::vector<std::vector<TrainingSample>> flights;
    for (const auto& e : fs::directory_iterator(fs::path(p_.data_clean()) / "Test"))
      if (e.path().extension() == ".csv") flights.push_back(recorder::read_flight_csv(e.path().string()));
    if (flights.empty()) throw Error("delay analysis: no Test flights in " + p_.data_clean());
    std::vector<TrainingSample> rows;
    for (auto& f : flights) rows.insert(rows.end(), f.begin(), f.end());
    const char* colors[] = {"#d7191c", "#fdae61", "#2c7bb6", "#1a9641"};
    std::vector<flight::Series> top;
    flight::JsonObject j;
    std::ostringstream txt;
    snn::Matrix base_out, base_target;
    for (std::size_t k = 0; k < variants().size(); ++k) {
      const auto& v = variants()[k];
      const auto net = snn::CompiledNetwork::compile(load_blob_or_explain(p_.pruned(v.key)));
      // Open loop per flight (state reset between flights), then concatenated.
      snn::Matrix out(net->n_outputs(), static_cast<Eigen::Index>(rows.size()));
      Eigen::Index col = 0;
      for (const auto& f : flights) {
        const snn::Matrix o = replay::run_open_loop(*net, f);
        out.middleCols(col, o.cols()) = o;
        col += o.cols();
      }
      const snn::Matrix target = replay::logged_targets(net->params().spec(), rows);
      std::vector<std::string> names;
      for (const auto& o : net->params().spec().outputs) names.push_back(o.name);
      const auto d_raw = replay::delay_analysis(out, target, rows, names, c_.delay_max_shift);
      // The expert's estimator runs at 250 Hz, so its rate-PID target alternates from one 2 ms step to the
      // next (and the D term carries the gyro's vibration noise): r per shift then zig-zags with the shift's
      // parity. Both series get the same causal 4-step (8 ms) mean, which leaves their relative delay as it
      // is; the unaveraged figures stay in delay.json (`mean_r_unaveraged`).
      const auto d =
          replay::delay_analysis(moving_mean(out, kDelayAverageSteps),
                                 moving_mean(target, kDelayAverageSteps), rows, names, c_.delay_max_shift);
      flight::Series s;
      s.label = v.label;
      for (std::size_t i = 0; i < d.shifts.size(); ++i) {
        s.x.push_back(d.shifts[i]);
        s.y.push_back(d.mean[i]);
      }
      s.color = colors[k];
      s.width = 2;
      top.push_back(s);
      flight::JsonObject jv;
      jv.set("mean_r", d.mean).set("best_shift", d.best_shift).set("average_steps", kDelayAverageSteps);
      jv.set("mean_r_unaveraged", d_raw.mean).set("best_shift_unaveraged", d_raw.best_shift);
      j.set(v.key, jv);
      txt << v.label << ": best shift " << d.best_shift << " steps (" << 2 * d.best_shift << " ms), r";
      for (double r : d.mean) txt << " " << fmt("%.3f", r);
      txt << "\n";
      if (v.key == "baseline") {
        base_out = moving_mean(out, kDelayAverageSteps);
        base_target = moving_mean(target, kDelayAverageSteps);
      }
    }
    flight::PlotOptions po;
    po.title =
        "Delay analysis: Pearson r of the SNN output at t + d and the PID target at t (Test flights; "
        "both averaged over 8 ms)";
    po.x_label = "shift d [steps of 2 ms]";
    po.y_label = "Pearson r (mean over roll, pitch, yaw)";
    po.height_px = 320;
    std::vector<std::string> panels{flight::svg_line_plot(top, po)};
    // Bottom: 0.6 s of roll from the middle of the first Test flight.
    const Eigen::Index n = base_out.cols();
    const Eigen::Index len = std::min<Eigen::Index>(300, n / 2), t0 = std::max<Eigen::Index>(0, n / 4);
    std::vector<flight::Series> bottom;
    flight::Series tg{"PID target (roll, 8 ms mean)"};
    tg.color = "#000000";
    tg.width = 2;
    for (Eigen::Index t = 0; t < len; ++t) {
      tg.x.push_back(0.002 * double(t));
      tg.y.push_back(base_target(0, t0 + t));
    }
    bottom.push_back(tg);
    const char* sc[] = {"#d7191c", "#1a9641", "#2c7bb6"};
    int si = 0;
    for (int d : {0, 6, 12}) {
      flight::Series s{"baseline SNN, d = " + std::to_string(d)};
      s.color = sc[si++];
      for (Eigen::Index t = 0; t < len && t0 + t + d < n; ++t) {
        s.x.push_back(0.002 * double(t));
        s.y.push_back(base_out(0, t0 + t + d));
      }
      bottom.push_back(s);
    }
    flight::PlotOptions pb;
    pb.title = "Baseline SNN roll output shifted by d vs the PID target (both averaged over 8 ms)";
    pb.x_label = "time [s]";
    pb.y_label = "roll torque (pid_rate units)";
    pb.height_px = 320;
    panels.push_back(flight::svg_line_plot(bottom, pb));
    write_text((p_.report / "delay.svg").string(), stack_svgs(panels, 900, 320));
    j.write((p_.report / "delay.json").string());
    std::printf("delay analysis (Pearson r for shifts 0..%d):\n%s", c_.delay_max_shift, txt.str().c_str());
    delay_text_ = txt.str();
  }

  void write_results_json(const std::vector<Eval>& evals, const StepTestResult& pos_snn,
                          const StepTestResult& pos_pid) {
    flight::JsonObject j;
    flight::JsonObject rows;
    for (const auto& e : evals) {
      const auto& m = e.step.metrics;
      flight::JsonObject r;
      r.set("rmse_deg", m.est_roll.rmse_deg).set("rmse_true_deg", m.true_roll.rmse_deg);
      r.set("avg_sd_deg", m.est_roll.avg_sd_deg).set("rise_10_90_ms", 1000 * m.est_roll.rise_time_s);
      r.set("t50_ms", 1000 * m.est_roll.time_to_half_s).set("overshoot_pct", m.est_roll.overshoot_pct);
      r.set("crashes", e.step.crashes);
      set_fallback_figures(r, e.step);
      r.set("rmse_per_run", m.est_roll.rmse_per_run);
      for (const auto& [label, a] : e.step.activity) {
        r.set("activity", a.activity).set("additions_per_step", a.ops_per_step);
        r.set("step_us_mean", a.step_us_mean);
      }
      r.set("dense_additions_per_step", e.dense_ops);
      rows.set(e.label, r);
    }
    j.set("steptest", rows);
    for (const auto* p : {&pos_snn, &pos_pid}) {
      flight::JsonObject r;
      int ok = 0;
      std::vector<double> fin, err;
      for (const auto& run : p->runs) {
        ok += held(run) ? 1 : 0;
        fin.push_back(run.final_x_m);
        err.push_back(run.max_abs_x_error_m);
      }
      r.set("runs", static_cast<int>(p->runs.size())).set("held", ok).set("crashes", p->crashes);
      r.set("final_x_m", fin).set("max_abs_x_error_m", err);
      j.set(p == &pos_snn ? "position_snn" : "position_pid", r);
    }
    j.set("runs", c_.runs).set("first_seed", static_cast<long long>(c_.seed + 30000));
    j.write((p_.work / "results.json").string());
  }

  // 6. The report: Table I (text, Markdown, JSON, HTML), figures, loss curves, the final .snnw, index.html.
  void report() {
    const std::string results = (p_.work / "results.json").string();
    require(results, "steptest");
    const std::string final_model = (p_.report / "final.snnw").string();
    require(p_.pruned("final"), "dagger");
    fs::copy_file(p_.pruned("final"), final_model, fs::copy_options::overwrite_existing);
    res_.final_model = final_model;
    write_loss_figure();
    write_table(flight::read_json(results));
    write_index();
  }

  void write_table(const flight::Json& json) {
    using flight::json_number;
    struct Row {
      std::string label;
      double rmse, rmse_true, sd, rt, t50, crashes, engagements, longest, fork, act, adds, dense;
      double p_rmse, p_sd, p_rt;
    };
    std::vector<Row> rows;
    auto member = [&](const flight::Json& o, const std::string& key) -> const flight::Json& {
      if (!o.is_object() || !o.contains(key) || !o.at(key).is_object())
        throw Error("results.json has no object `" + key + "`; rerun --from steptest");
      return o.at(key);
    };
    const flight::Json& steptest = member(json, "steptest");
    auto row_of = [&](const std::string& label, double pr, double ps, double prt) {
      const flight::Json& at = member(steptest, label);
      rows.push_back({label, json_number(at, "rmse_deg"), json_number(at, "rmse_true_deg"),
                      json_number(at, "avg_sd_deg"), json_number(at, "rise_10_90_ms"),
                      json_number(at, "t50_ms"), json_number(at, "crashes"),
                      json_number(at, "fallback_engagements"), json_number(at, "longest_over_steps"),
                      json_number(at, "fork_rule_engagements"),
                      label == "PID" ? NAN : json_number(at, "activity"),
                      label == "PID" ? NAN : json_number(at, "additions_per_step"),
                      label == "PID" ? NAN : json_number(at, "dense_additions_per_step"), pr, ps, prt});
    };
    for (const auto& v : variants()) row_of(v.label, v.paper_rmse, v.paper_sd, v.paper_rt_ms);
    row_of("PID", 2.67, 0.23, 125);
    const double pid = rows.back().rmse;
    const flight::Json& pos_snn = member(json, "position_snn");
    const double held = json_number(pos_snn, "held"), pos_runs = json_number(pos_snn, "runs");
    const auto& f = rows.front();
    // Which rule the switch's figures are under (results.json: shadow_integrals "held" or "running").
    const bool held_rule = member(steptest, rows.front().label).value("shadow_integrals", "") == "held";
    const std::string rule = held_rule ? "the shadow's attitude integrals held while the SNN flies"
                                       : "the shadow's attitude integrals running, as in the firmware fork";
    const double ratio = f.rmse / pid;
    res_.targets_met = f.crashes == 0 && f.engagements == 0 && ratio <= 1.15 && held == pos_runs;

    std::ostringstream t, md, html;
    char b[512];
    t << "Table I — roll step test (0 / +10 / -10 / 0 deg), " << c_.runs
      << " runs each, ours beside the paper's (real drone).\n"
      << "RMSE and avg SD on the estimated roll (the expert's complementary filter, as on the paper's "
         "drone);\n"
      << "rise = 10-90 % rise time, t50 = time to 50 % (paper's RT column compared to both);\n"
      << "fallbk = times the PID fallback would engage, longest = the longest stretch with a rate error over "
      << expert::FallbackRule{}.limit_dps << " deg/s (steps, max of runs; it engages at "
      << expert::FallbackRule{}.engage_steps << "), with " << rule << ";\n"
      << "fork = times it would engage on the same flights with the integrals running (the firmware fork's "
         "rule; expert/fallback.hpp says why they are held).\n";
    const char* const txt_row = "%-27s %10s %10s %8s %8s %8s %7s %7s %6s %6s %7s %5s %7s %8s\n";
    std::snprintf(b, sizeof b, txt_row, "controller", "RMSE ours", "RMSE pap.", "SD ours", "SD pap.",
                  "rise ms", "t50 ms", "RT pap.", "crash", "fallbk", "longest", "fork", "act. %", "adds/st");
    t << b;
    md << "| controller | RMSE ours [deg] | RMSE paper | ratio to PID | avg SD ours | avg SD paper | rise "
          "10–90 % ours [ms] "
          "| time to 50 % ours [ms] | RT paper [ms] | RMSE true roll [deg] | crashes | PID fallback would "
          "engage (times) | longest stretch over "
       << expert::FallbackRule{}.limit_dps << " °/s, max of runs [steps; engages at "
       << expert::FallbackRule{}.engage_steps
       << "] | PID fallback would engage with the integrals running (the fork's rule) "
          "| activity [%] | additions/step (event) | additions/step (dense) "
          "|\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    html << "<table><tr><th>controller</th><th>RMSE ours</th><th>RMSE paper</th><th>ratio to PID</th><th>avg "
            "SD "
            "ours</th><th>avg SD paper</th><th>rise 10–90 % [ms]</th><th>t50 [ms]</th><th>RT paper "
            "[ms]</th><th>RMSE true roll</th><th>crashes</th><th>PID fallback would engage</th><th>longest "
            "stretch over "
         << expert::FallbackRule{}.limit_dps << " °/s, max of runs [steps; engages at "
         << expert::FallbackRule{}.engage_steps
         << "]</th><th>PID fallback would engage, the fork's rule (integrals running)</th><th>activity "
            "%</th><th>additions/step</th><th>dense additions/step</th></tr>\n";
    for (const auto& r : rows) {
      std::snprintf(b, sizeof b, txt_row, r.label.c_str(), fmt("%.2f", r.rmse).c_str(),
                    fmt("%.2f", r.p_rmse).c_str(), fmt("%.2f", r.sd).c_str(), fmt("%.2f", r.p_sd).c_str(),
                    fmt("%.0f", r.rt).c_str(), fmt("%.0f", r.t50).c_str(), fmt("%.0f", r.p_rt).c_str(),
                    fmt("%.0f", r.crashes).c_str(), fmt("%.0f", r.engagements).c_str(),
                    fmt("%.0f", r.longest).c_str(), fmt("%.0f", r.fork).c_str(),
                    fmt("%.1f", 100 * r.act).c_str(), fmt("%.0f", r.adds).c_str());
      t << b;
      const std::string cells[] = {r.label,
                                   fmt("%.2f", r.rmse),
                                   fmt("%.2f", r.p_rmse),
                                   fmt("%.3f", r.rmse / pid),
                                   fmt("%.2f", r.sd),
                                   fmt("%.2f", r.p_sd),
                                   fmt("%.0f", r.rt),
                                   fmt("%.0f", r.t50),
                                   fmt("%.0f", r.p_rt),
                                   fmt("%.2f", r.rmse_true),
                                   fmt("%.0f", r.crashes),
                                   fmt("%.0f", r.engagements),
                                   fmt("%.0f", r.longest),
                                   fmt("%.0f", r.fork),
                                   fmt("%.1f", 100 * r.act),
                                   fmt("%.0f", r.adds),
                                   fmt("%.0f", r.dense)};
      md << "|";
      html << "<tr>";
      for (const auto& c : cells) {
        md << " " << c << " |";
        html << "<td>" << c << "</td>";
      }
      md << "\n";
      html << "</tr>\n";
    }
    html << "</table>\n";
    std::snprintf(
        b, sizeof b,
        "final SNN / PID RMSE: %.3f (paper 3.03 / 2.67 = 1.13; target <= 1.15, aim 1.05); crashes %0.f "
        "of %d runs; PID fallback would engage %.0f times (integrals %s; %.0f with them running); position "
        "step held in %.0f/%.0f runs -> targets %s\n",
        ratio, f.crashes, c_.runs, f.engagements, held_rule ? "held" : "running", f.fork, held, pos_runs,
        res_.targets_met ? "MET" : "NOT MET");
    t << b;
    md << "\n" << b;
    html << "<p>" << b << "</p>\n";
    std::snprintf(
        b, sizeof b,
        "paper: 42,500 additions per step dense, about 7,500 at 15-20 %% activity (150-150-130 trained, "
        "150-100-80 deployed)\n");
    t << b;
    md << "\n" << b;
    res_.table = t.str();
    std::printf("\n%s", res_.table.c_str());
    write_text((p_.report / "table.txt").string(), res_.table);
    write_text((p_.report / "table.md").string(), md.str());
    write_text((p_.report / "table.html").string(), html.str());
    fs::copy_file(p_.work / "results.json", p_.report / "table.json", fs::copy_options::overwrite_existing);
    table_html_ = html.str();
  }

  // Validation loss of every training, from the loss-curve CSVs the trainer wrote.
  void write_loss_figure() {
    std::vector<flight::Series> est, ctrl;
    const char* colors[] = {"#d7191c", "#fdae61", "#2c7bb6", "#1a9641", "#7b3294", "#555555"};
    int ci = 0;
    std::vector<std::pair<std::string, std::string>> curves = {
        {"estimator", (p_.work / "estimator.loss.csv").string()}};
    for (const auto& v : variants()) {
      if (v.augmented)
        curves.push_back({v.label + " r1", (p_.work / ("controller_" + v.key + "_r1.loss.csv")).string()});
      curves.push_back(
          {v.label + (v.augmented ? " r2" : ""), (p_.work / ("controller_" + v.key + ".loss.csv")).string()});
    }
    double r1_epochs = 0;  // the second round is drawn after the first: its epochs continue r1's
    for (const auto& [label, path] : curves) {
      if (!fs::exists(path)) continue;
      const bool r1 = label.size() > 3 && label.compare(label.size() - 3, 3, " r1") == 0;
      const bool r2 = label.size() > 3 && label.compare(label.size() - 3, 3, " r2") == 0;
      const double x0 = r2 ? r1_epochs : 0.0;
      std::ifstream in(path);
      std::string line;
      std::getline(in, line);  // header: epoch,train_loss,val_loss,...
      flight::Series tr{label + " (train)"}, va{label + " (validation)"};
      while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string e, a, v;
        std::getline(ss, e, ',');
        std::getline(ss, a, ',');
        std::getline(ss, v, ',');
        tr.x.push_back(x0 + std::atof(e.c_str()));
        tr.y.push_back(std::atof(a.c_str()));
        if (!v.empty() && v != "nan") {
          va.x.push_back(x0 + std::atof(e.c_str()));
          va.y.push_back(std::atof(v.c_str()));
        }
      }
      if (r1 && !tr.x.empty()) r1_epochs = tr.x.back();
      const bool is_est = label == "estimator";
      tr.color = va.color = is_est ? "#1f77b4" : colors[ci++ % 6];
      tr.opacity = 0.4;
      tr.dashed = true;
      va.width = 2;
      (is_est ? est : ctrl).push_back(tr);
      (is_est ? est : ctrl).push_back(va);
    }
    flight::PlotOptions po;
    po.x_label = "epoch";
    po.y_label = "loss";
    po.log_y = true;
    po.height_px = 320;
    po.title = "Estimator training loss (smooth-L1)";
    std::vector<std::string> panels{flight::svg_line_plot(est, po)};
    po.title =
        "Controller training loss (MSE + 0.5 (1 - Pearson)); r2 (after the second collection) continues r1";
    po.height_px = 420;
    panels.push_back(flight::svg_line_plot(ctrl, po));
    write_text((p_.report / "loss.svg").string(), stack_svgs(panels, 900, 0, {320, 420}));
  }

  void write_index() {
    std::ostringstream h;
    h << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>snnpilot demo report</title>\n"
         "<style>body{font-family:sans-serif;max-width:1000px;margin:auto}table{border-collapse:collapse}"
         "td,th{border:1px solid #999;padding:3px "
         "6px;font-size:13px}pre{background:#f4f4f4;padding:6px}</style>"
         "</head><body>\n<h1>snnpilot demo: neuromorphic attitude estimation and control</h1>\n"
         "<p>The paper's method end to end in the simulator: record (expert with disturbance injection) → "
         "train "
         "estimator and controller separately → merge → prune to "
      << sizes_str(c_.prune_sizes)
      << " → second data collection (SNN flying, expert in shadow) → retrain → evaluate. The SNN sees only "
         "IMU "
         "readings and setpoints.</p>\n<h2>Table I</h2>\n"
      << table_html_
      << "<p>Also as <a href=\"table.md\">Markdown</a>, <a href=\"table.json\">JSON</a>, <a "
         "href=\"table.txt\">text</a>. Final network: <a href=\"final.snnw\">final.snnw</a>.</p>\n"
      << "<h2>Attitude step responses (Fig. 4)</h2><img src=\"steptest.svg\" width=\"900\">\n"
      << "<h2>Position step (Fig. 3)</h2><img src=\"position.svg\" width=\"900\">\n"
      << "<h2>Delay analysis (Fig. 2)</h2><img src=\"delay.svg\" width=\"900\"><pre>" << delay_text()
      << "</pre>\n"
      << "<h2>Loss curves</h2><img src=\"loss.svg\" width=\"900\">\n";
    if (fs::exists(p_.report / "robustness.md"))
      h << "<h2>Robustness: the final SNN and the PID on other airframes</h2><pre>"
        << html_escape(read_text((p_.report / "robustness.md").string()))
        << "</pre><p>Also as <a href=\"robustness.md\">Markdown</a>, <a "
           "href=\"robustness.json\">JSON</a>.</p>\n";
    if (fs::exists(p_.report / "selection.md"))
      h << "<h2>Model selection: the final controller's candidates on validation seeds</h2><pre>"
        << html_escape(read_text((p_.report / "selection.md").string())) << "</pre>\n";
    if (fs::exists(p_.report / "teensy.md"))
      h << "<h2>The final network on the Teensy 4.0</h2><pre>"
        << html_escape(read_text((p_.report / "teensy.md").string())) << "</pre>\n";
    if (fs::exists(p_.report / "integrator_task.svg"))
      h << "<h2>Integrator neurons: the integration task (Fig. 5)</h2><img src=\"integrator_task.svg\" "
           "width=\"900\"><p>Validation loss of one layer learning running integrals, with the integrator "
           "neurons' leaks and threshold fixed to 1 (only weights trained) against the same neurons as free "
           "LIF "
           "(every parameter trained), from the same start (<a href=\"integrator_task.csv\">CSV</a>).</p>\n";
    h << "<h2>Stage wall times</h2><pre>";
    for (const auto& s : res_.stages) h << s.stage << ": " << fmt("%.1f", s.wall_s) << " s\n";
    h << "report: (this stage)</pre>\n</body></html>\n";
    res_.report_index = (p_.report / "index.html").string();
    write_text(res_.report_index, h.str());
    std::printf(
        "report: %s (table.md, table.json, steptest.svg, position.svg, delay.svg, loss.svg, final.snnw)\n",
        res_.report_index.c_str());
  }

  std::string delay_text() {
    if (delay_text_.empty() && fs::exists(p_.report / "delay.json"))
      return read_text((p_.report / "delay.json").string());
    return delay_text_;
  }

  void write_stage_times() {
    flight::JsonObject j;
    for (const auto& s : res_.stages) j.set(s.stage, s.wall_s);
    j.write((p_.work / ("stage_times_from_" + stage_names()[static_cast<int>(c_.from)].second + ".json"))
                .string());
  }

  // Panels stacked vertically into one SVG document (each panel an <svg> nested at its y).
  static std::string stack_svgs(const std::vector<std::string>& panels, int width, int height,
                                std::vector<int> heights = {}) {
    if (heights.empty()) heights.assign(panels.size(), height);
    int total = 0;
    for (int h : heights) total += h;
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << total
      << "\" viewBox=\"0 0 " << width << " " << total << "\">\n";
    int y = 0;
    for (std::size_t k = 0; k < panels.size(); ++k) {
      std::string p = panels[k];
      if (p.rfind("<?xml", 0) == 0) p = p.substr(p.find('\n') + 1);
      const auto at = p.find("<svg ");
      if (at != std::string::npos) p.insert(at + 5, "x=\"0\" y=\"" + std::to_string(y) + "\" ");
      o << p << "\n";
      y += heights[k];
    }
    o << "</svg>\n";
    return o.str();
  }

  static std::string html_escape(const std::string& t) {
    std::string o;
    for (char ch : t) o += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
    return o;
  }

  static void write_text(const std::string& path, const std::string& text) {
    files::write_file_atomically(path, text);
  }
  static std::string read_text(const std::string& path) {
    return files::read_file(path, files::kMaxTextBytes, "a report file");
  }

  DemoConfig c_;
  Paths p_;
  SimSetup sim_;
  Randomization randomization_;  // the recordings' (DemoConfig::randomize); the step tests fly nominal
  DemoResult res_;
  std::string table_html_, delay_text_;
};

}  // namespace

DemoResult run_demo(const DemoConfig& cfg) {
  return Demo(cfg).run();
}

}  // namespace snnpilot::pipeline
