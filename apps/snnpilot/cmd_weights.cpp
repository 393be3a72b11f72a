// snnpilot weights init|info|verify, snnpilot merge, snnpilot prune: parameter blobs from the command line.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <fmt/format.h>

#include "cli.hpp"
#include "snnpilot/common/file.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/filter.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/snn/merge.hpp"
#include "snnpilot/snn/pid_integral.hpp"
#include "snnpilot/snn/prune.hpp"

namespace {

using namespace snnpilot::snn;

// Defaults of the commands (not network parameters: those live in snn_runtime/spec.cpp).
constexpr double kDefaultActivity = 0.15;  // fraction of neurons spiking per step after init (paper ≈15 %)
constexpr int kTuneSteps = 2000;           // synthetic steps used to tune the activity
constexpr int kPruneSequences = 4;         // synthetic test sequences for pruning
constexpr int kPruneSteps = 2000;          // steps per sequence (4 s at 500 Hz)

std::string hex32(std::uint32_t v) {
  return fmt::format("0x{:08x}", v);
}

std::string join(const std::vector<std::string>& v, const char* sep = " ") {
  std::string o;
  for (std::size_t k = 0; k < v.size(); ++k) o += (k ? sep : "") + v[k];
  return o;
}

std::int64_t dense_ops(const NetworkParams& p) {
  std::int64_t n = p.readout.w.size();
  for (auto& l : p.layers) n += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  return n;
}

void print_problems(const std::string& file, const BlobReport& r) {
  std::cerr << "snnpilot: `" << file << "` is not a valid parameter blob:\n";
  for (auto& p : r.problems) std::cerr << "  " << to_string(p.issue) << ": " << p.message << "\n";
}

BlobReport validate_file(const std::string& file) {
  return validate_blob(read_file_bytes(file));
}

NetworkParams load_or_explain(const std::string& file) {
  return snnpilot::pipeline::load_blob_or_explain(file);
}

void print_info(const std::string& file, const BlobReport& r) {
  const BlobContents& c = *r.contents;
  std::cout << "file        " << file << " (" << c.size_bytes << " bytes)\n";
  std::cout << "format      .snnw version " << c.format_version << "\n";
  std::cout << "model       "
            << (c.kind ? std::string(to_string(*c.kind)) : "unknown kind " + std::to_string(c.kind_code))
            << " \"" << c.model_name << "\", version " << c.model_version << "\n";
  if (r.params) {
    const NetworkParams& p = *r.params;
    const NetworkSpec& sp = p.spec();
    std::cout << "inputs      " << p.n_inputs() << ": " << join(sp.input_names()) << "\n";
    std::cout << "layers      " << sizes_string(p.layer_sizes(), "-") << ":";
    for (auto& l : p.layers) {
      std::cout << "  " << l.name << " " << l.size() << (l.recurrent() ? " rec" : " ff");
      if (l.integrator_count()) std::cout << " (" << l.integrator_count() << " integrators)";
      if (l.has_direct_input()) std::cout << " +direct input";
    }
    std::cout << "\n";
    std::cout << "outputs     " << p.n_outputs() << ": " << join(sp.output_names()) << "\n";
    std::cout << "parameters  " << p.parameter_count() << " float32; dense step " << dense_ops(p)
              << " additions\n";
  }
  std::cout << "checksum    CRC-32 " << hex32(c.stored_checksum)
            << (c.stored_checksum == c.computed_checksum
                    ? " (ok)"
                    : " (MISMATCH: bytes give " + hex32(c.computed_checksum) + ")")
            << "\n";
  if (c.signature) {
    std::cout << "signature   Ed25519, key id ";
    for (auto b : c.signature->key_id) std::printf("%02x", b), std::fflush(stdout);
    std::cout << " (not verified here)\n";
  } else {
    std::cout << "signature   none\n";
  }
  std::cout << "tensors     " << c.tensors.size() << "\n";
  for (auto& t : c.tensors) {
    std::string shape;
    for (std::size_t k = 0; k < t.shape.size(); ++k) {
      if (k) shape += "x";
      shape += std::to_string(t.shape[k]);
    }
    std::printf("  %-22s %-10s @%zu\n", t.name.c_str(), shape.c_str(), t.offset);
  }
  std::fflush(stdout);
}

std::vector<int> parse_sizes(const std::string& text) {
  std::vector<int> sizes;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      sizes.push_back(std::stoi(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::runtime_error("--sizes `" + text + "`: `" + item +
                               "` is not a number; give e.g. 150,100,80");
    }
  }
  return sizes;
}

void add_weights(CLI::App& root) {
  auto* weights = root.add_subcommand("weights", "Create, inspect and check .snnw parameter blobs");
  weights->require_subcommand(1);

  auto* init = weights->add_subcommand(
      "init", "Write a randomly initialised network (paper sizes, docs/method.md §1)");
  auto kind = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto version = std::make_shared<std::uint64_t>(1);
  auto activity = std::make_shared<double>(kDefaultActivity);
  auto out = std::make_shared<std::string>();
  init->add_option("--kind", *kind, "estimator | controller | merged")->required();
  init->add_option("--seed", *seed, "random seed (same seed, same bytes)")
      ->check(snnpilot::cli::whole_upto(snnpilot::cli::kMaxVersionOrSeed));
  init->add_option("--version", *version, "model version written in the blob")
      ->check(snnpilot::cli::whole_upto(snnpilot::cli::kMaxVersionOrSeed));
  init->add_option("--activity", *activity,
                   "scale each layer's random weights so this fraction spikes on synthetic flight inputs "
                   "(0: plain Kaiming init)")
      ->check(snnpilot::cli::finite_range(0.0, 1.0));
  auto filter = std::make_shared<AttitudeFilterOptions>(AttitudeFilterOptions{.pairs_per_axis = 0});
  init->add_option("--filter-pairs", filter->pairs_per_axis,
                   "estimator: integrator pairs per axis that hold the complementary filter (snn/filter.hpp; "
                   "the rest of the readout starts at zero, so the network is the filter; 0: none)")
      ->check(CLI::Range(0, 32));
  init->add_option("--filter-range", filter->range_deg, "full scale of the narrowest filter pair [deg]")
      ->check(snnpilot::cli::finite_range(1.0, 180.0));
  init->add_option("--filter-two-kp", filter->two_kp, "the filter's accelerometer gain twoKp [1/s]")
      ->check(snnpilot::cli::finite_range(0.01, 100.0));
  auto pid = std::make_shared<PidIntegralOptions>(PidIntegralOptions{.pairs = 0});
  init->add_option("--pid-integral-pairs", pid->pairs,
                   "controller: integrator pairs per PID integral that hold the expert's integrals "
                   "(snn/pid_integral.hpp, the expert's default gains; 0: the paper's 10 random integrators)")
      ->check(CLI::Range(0, 16));
  init->add_option("--out", *out, "output .snnw file")->required();
  init->callback([=] {
    const auto k = parse_network_kind(*kind);
    if (!k)
      throw std::runtime_error("--kind `" + *kind + "` is unknown; use estimator, controller or merged");
    if (*activity < 0 || *activity >= 1) throw std::runtime_error("--activity must be in [0, 1)");
    Rng rng(*seed);
    NetworkParams p = init_params(*k, rng);
    p.version = *version;
    if (filter->pairs_per_axis > 0) add_attitude_filter(p, *filter);
    if (pid->pairs > 0) add_pid_integral(p, *pid);
    if (*activity > 0) tune_activity(p, synthetic_inputs(*k, kTuneSteps, rng), *activity);
    save_blob_file(*out, p);
    std::cout << "wrote " << *out << ": " << to_string(*k) << " " << sizes_string(p.layer_sizes(), "-")
              << ", version " << p.version << ", " << p.parameter_count() << " parameters\n";
  });

  auto* info = weights->add_subcommand("info", "Print a blob's model, version, sizes, checksum and tensors");
  auto info_file = std::make_shared<std::string>();
  info->add_option("FILE", *info_file, ".snnw file")->required();
  info->callback([=] {
    const BlobReport r = validate_file(*info_file);
    if (r.contents) print_info(*info_file, r);
    if (!r.ok()) {
      print_problems(*info_file, r);
      snnpilot::cli::set_exit_code(1);
    }
  });

  auto* verify = weights->add_subcommand("verify", "Validate a blob completely; exit 1 if anything is wrong");
  auto verify_file = std::make_shared<std::string>();
  verify->add_option("FILE", *verify_file, ".snnw file")->required();
  verify->callback([=] {
    const BlobReport r = validate_file(*verify_file);
    if (!r.ok()) {
      print_problems(*verify_file, r);
      snnpilot::cli::set_exit_code(1);
      return;
    }
    const NetworkParams& p = *r.params;
    std::cout << "OK " << *verify_file << ": " << to_string(p.kind) << " \"" << p.name << "\" version "
              << p.version << ", " << sizes_string(p.layer_sizes(), "-") << ", " << p.parameter_count()
              << " parameters, " << r.contents->size_bytes << " bytes, CRC-32 "
              << hex32(r.contents->stored_checksum) << (r.contents->signature ? ", signed" : ", unsigned")
              << "\n";
  });
}

void add_merge(CLI::App& root) {
  auto* merge_cmd =
      root.add_subcommand("merge", "Merge an estimator and a controller into one network (paper eq. W_new)");
  auto est = std::make_shared<std::string>();
  auto ctrl = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto version = std::make_shared<std::uint64_t>(0);
  merge_cmd->add_option("EST", *est, "estimator .snnw")->required();
  merge_cmd->add_option("CTRL", *ctrl, "controller .snnw")->required();
  merge_cmd->add_option("--out", *out, "merged .snnw")->required();
  merge_cmd->add_option("--version", *version, "model version (default: the larger input version)")
      ->check(snnpilot::cli::whole_upto(snnpilot::cli::kMaxVersionOrSeed));
  merge_cmd->callback([=] {
    snnpilot::cli::refuse_overwrite("--out", *out, {{"the estimator", *est}, {"the controller", *ctrl}});
    NetworkParams m = merge(load_or_explain(*est), load_or_explain(*ctrl));
    if (*version) m.version = *version;
    save_blob_file(*out, m);
    std::cout << "wrote " << *out << ": merged " << sizes_string(m.layer_sizes(), "-") << ", version "
              << m.version << "\n";
  });
}

void add_prune(CLI::App& root) {
  auto* prune_cmd =
      root.add_subcommand("prune",
                          "Remove neurons down to target layer sizes (by the refit's residual or by "
                          "contribution; snn_runtime/README.md)");
  auto model = std::make_shared<std::string>();
  auto sizes = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto json = std::make_shared<std::string>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto n_seq = std::make_shared<int>(kPruneSequences);
  auto steps = std::make_shared<int>(kPruneSteps);
  prune_cmd->add_option("MODEL", *model, ".snnw to prune")->required();
  prune_cmd->add_option(
      "--sizes", *sizes,
      "layer sizes, e.g. 150,100,80 (default: the paper's for merged, at most each layer's size)");
  prune_cmd->add_option("--out", *out, "pruned .snnw")->required();
  prune_cmd->add_option("--json", *json, "write the report (sizes, kept neurons, MSE, retained) as JSON");
  prune_cmd->add_option("--seed", *seed, "seed of the synthetic test sequences")
      ->check(snnpilot::cli::whole_upto(snnpilot::cli::kMaxVersionOrSeed));
  prune_cmd->add_option("--sequences", *n_seq, "number of synthetic test sequences");
  prune_cmd->add_option("--steps", *steps, "steps per test sequence");
  auto no_refit = std::make_shared<bool>(false);
  prune_cmd->add_flag("--no-refit", *no_refit,
                      "plain removal: do not refit the weights that read a pruned layer (snn/prune.hpp)");
  auto select = std::make_shared<std::string>();
  prune_cmd
      ->add_option("--select", *select,
                   "which neurons stay: refit (default; drop one at a time the neuron the refit over the "
                   "others reproduces best) or contribution (the paper's spikes x |outgoing weights|; the "
                   "default with --no-refit)")
      ->check(CLI::IsMember({"contribution", "refit"}));
  auto test = std::make_shared<std::string>();
  prune_cmd->add_option("--test", *test,
                        "prune on the recorded flights of this folder (e.g. data/Test; the paper's way; "
                        "--steps caps each flight) instead of synthetic sequences");
  prune_cmd->callback([=] {
    if (*no_refit && *select == "refit")
      throw std::runtime_error(
          "--select refit ranks neurons by the refit's residual, so it needs the refit; drop --no-refit or "
          "use --select contribution");
    snnpilot::cli::refuse_overwrite("--out", *out, {{"the model", *model}});
    const NetworkParams p = load_or_explain(*model);
    const std::vector<int> target = sizes->empty() ? default_prune_sizes(p) : parse_sizes(*sizes);
    if (*n_seq < 1 || *steps < 1) throw std::runtime_error("--sequences and --steps must be at least 1");
    Rng rng(*seed);
    std::vector<Matrix> seqs;
    if (!test->empty())
      seqs = snnpilot::pipeline::test_sequences(p, *test, *steps);
    else
      for (int k = 0; k < *n_seq; ++k) seqs.push_back(synthetic_inputs(p.kind, *steps, rng));
    const std::string source = test->empty() ? std::to_string(*n_seq) + " synthetic sequences of " +
                                                   std::to_string(*steps) + " steps"
                                             : std::to_string(seqs.size()) + " recorded flights of " + *test;
    PruneOptions po;
    po.refit = !*no_refit;
    po.selection = !select->empty() ? parse_prune_selection(*select)
                   : *no_refit      ? PruneSelection::contribution
                                    : PruneSelection::refit;
    const PruneResult r = prune(p, target, seqs, po);
    save_blob_file(*out, r.pruned);
    std::printf("wrote %s: %s %s -> %s, dense additions/step %lld -> %lld\n", out->c_str(),
                std::string(to_string(p.kind)).c_str(), sizes_string(p.layer_sizes(), "-").c_str(),
                sizes_string(r.pruned.layer_sizes(), "-").c_str(), static_cast<long long>(r.dense_ops_before),
                static_cast<long long>(r.dense_ops_after));
    std::printf(
        "output vs. the unpruned network on %s: MSE %.6g, "
        "retained %.2f %% (1 - MSE/variance; the paper's plain removal %.2f %%, %s), activity %.1f %% -> "
        "%.1f %%\n",
        source.c_str(), r.mse, 100.0 * r.retained, 100.0 * r.retained_without_refit,
        describe_method(r).c_str(), 100.0 * r.activity_before, 100.0 * r.activity_after);
    std::fflush(stdout);
    if (!json->empty()) {
      std::vector<int> before;
      for (const auto& l : p.layers) before.push_back(l.size());
      const nlohmann::ordered_json f = {{"model", *model},
                                        {"kind", to_string(p.kind)},
                                        {"sizes_before", before},
                                        {"sizes_after", target},
                                        {"test_sequences", *n_seq},
                                        {"steps_per_sequence", *steps},
                                        {"mse", r.mse},
                                        {"reference_variance", r.reference_variance},
                                        {"retained", r.retained},
                                        {"retained_without_refit", r.retained_without_refit},
                                        {"refitted", r.refitted},
                                        {"selection", to_string(r.selection)},
                                        {"activity_before", r.activity_before},
                                        {"activity_after", r.activity_after},
                                        {"dense_ops_before", r.dense_ops_before},
                                        {"dense_ops_after", r.dense_ops_after},
                                        {"kept", r.kept}};
      snnpilot::files::write_file_atomically(
          *json, f.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n");
    }
  });
}

}  // namespace

SNNPILOT_CLI_COMMANDS(40, "weights", [](CLI::App& root) {
  add_weights(root);
  add_merge(root);
  add_prune(root);
});
