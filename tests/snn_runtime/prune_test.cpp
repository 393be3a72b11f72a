// Pruning by contribution: sizes, which neurons go, and the output retained.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "helpers.hpp"
#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/prune.hpp"

namespace snnpilot::snn {
namespace {

using test::tuned_params;

std::vector<Matrix> sequences(NetworkKind kind, int n, int steps, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<Matrix> s;
  for (int k = 0; k < n; ++k) s.push_back(synthetic_inputs(kind, steps, rng));
  return s;
}

TEST(Prune, MergedToThePaperSizesKeepsTheHighestContributions) {
  // GIVEN the merged network (150-150-130) and test sequences
  const NetworkParams& p = tuned_params(NetworkKind::merged);
  const auto seqs = sequences(NetworkKind::merged, 2, 1000, 3);
  // WHEN pruned to the default 150-100-80
  const PruneResult r = prune(p, default_prune_sizes(NetworkKind::merged), seqs);
  // THEN the sizes are right, the network is consistent, and it has fewer dense operations
  EXPECT_EQ(r.pruned.layer_sizes(), (std::vector<int>{150, 100, 80}));
  EXPECT_NO_THROW(r.pruned.check());
  EXPECT_LT(r.dense_ops_after, r.dense_ops_before * 7 / 10);
  // AND every kept LIF neuron contributes at least as much as every dropped one, per layer (integrator
  // neurons are kept whatever their contribution: Prune.IntegratorNeuronsAreAlwaysKept)
  for (std::size_t l = 0; l < 3; ++l) {
    const auto& c = r.contributions[l];
    double min_kept = 1e300, max_dropped = -1;
    std::vector<bool> kept(c.size(), false);
    for (int k : r.kept[l]) kept[static_cast<std::size_t>(k)] = true;
    for (std::size_t k = 0; k < c.size(); ++k) {
      if (p.layers[l].is_integrator(static_cast<int>(k))) continue;
      (kept[k] ? min_kept = std::min(min_kept, c[k]) : max_dropped = std::max(max_dropped, c[k]));
    }
    EXPECT_GE(min_kept, max_dropped) << "layer " << l;
    EXPECT_DOUBLE_EQ(*std::max_element(c.begin(), c.end()), 1.0);
  }
  // AND the retained fraction is reported honestly (a number ≤ 1; random weights do not promise > 0.99)
  EXPECT_LE(r.retained, 1.0);
  EXPECT_GE(r.mse, 0.0);
  EXPECT_GT(r.reference_variance, 0.0);
  RecordProperty("retained", std::to_string(r.retained));
}

TEST(Prune, KeepingEverythingRetainsTheOutputExactly) {
  // GIVEN a controller  WHEN "pruned" to its own size  THEN outputs are identical: retained = 1, mse = 0
  const NetworkParams& p = tuned_params(NetworkKind::controller);
  const PruneResult r = prune(p, {130}, sequences(NetworkKind::controller, 1, 500, 4));
  EXPECT_EQ(r.mse, 0.0);
  EXPECT_EQ(r.retained, 1.0);
}

TEST(Prune, RemovingSilentNeuronsChangesNothing) {
  // GIVEN an estimator where 20 layer-2 neurons can never spike (threshold out of reach)
  NetworkParams p = tuned_params(NetworkKind::estimator);
  for (int k = 0; k < 20; ++k) p.layers[1].threshold[k * 7] = 1e30f;
  const auto seqs = sequences(NetworkKind::estimator, 1, 800, 5);
  // WHEN layer 2 is pruned to 130
  const PruneResult r = prune(p, {150, 130}, seqs);
  // THEN the silent neurons score 0, only zero-score neurons went, and the outputs are unchanged
  for (int k = 0; k < 20; ++k) EXPECT_EQ(r.contributions[1][static_cast<std::size_t>(k * 7)], 0.0);
  for (int k = 0; k < 150; ++k) {
    if (!std::binary_search(r.kept[1].begin(), r.kept[1].end(), k)) {
      EXPECT_EQ(r.contributions[1][static_cast<std::size_t>(k)], 0.0) << "dropped neuron " << k;
    }
  }
  EXPECT_EQ(r.mse, 0.0);
  EXPECT_EQ(r.retained, 1.0);
}

// Output of `b` against `a` on the sequences: 1 − Σ squared difference / Σ variance of a's output.
double retained(const NetworkParams& a, const NetworkParams& b, const std::vector<Matrix>& seqs) {
  auto na = CompiledNetwork::compile(a), nb = CompiledNetwork::compile(b);
  double se = 0, s1 = 0, s2 = 0, n = 0;
  for (const Matrix& x : seqs) {
    const Matrix ya = run_sequence(*na, x), yb = run_sequence(*nb, x);
    se += (ya - yb).cast<double>().squaredNorm();
    s1 += ya.cast<double>().sum();
    s2 += ya.cast<double>().squaredNorm();
    n += double(ya.size());
  }
  return 1.0 - se / (s2 - s1 * s1 / n);
}

// A controller whose neurons 65..129 are twins of 0..64 (same incoming weights, leaks and threshold, so
// they spike together) with outgoing weights of their own.
NetworkParams twin_controller() {
  NetworkParams p = tuned_params(NetworkKind::controller);
  LifLayerParams& L = p.layers[0];
  for (int k = 0; k < 65; ++k) {
    const int t = k + 65;
    L.w_ff.row(t) = L.w_ff.row(k);
    L.w_rec.row(t) = L.w_rec.row(k);
    L.leak_i[t] = L.leak_i[k];
    L.leak_v[t] = L.leak_v[k];
    L.threshold[t] = L.threshold[k];
    L.integrator[t] = L.integrator[k];
  }
  return p;
}

TEST(Prune, RefitHandsARemovedTwinsWeightsToTheKeptOne) {
  // GIVEN a controller whose neurons 65..129 are twins of 0..64 (same incoming weights, leaks and
  // threshold, so they spike together) with outgoing weights of their own
  const NetworkParams p = twin_controller();
  const auto seqs = sequences(NetworkKind::controller, 2, 800, 8);
  std::vector<std::vector<int>> keep(1);
  for (int k = 0; k < 65; ++k) keep[0].push_back(k);
  // WHEN the twins are removed, plainly and with the refit
  const NetworkParams plain = keep_neurons(p, keep);
  const NetworkParams fitted = keep_neurons_refitted(p, keep, seqs, 1e-9);
  // THEN plain removal loses the twins' share of every current, and the refit gives it to the kept
  // neuron: the output is the unpruned network's (retained ≈ 1; its weights are the summed columns)
  const double r_plain = retained(p, plain, seqs), r_fit = retained(p, fitted, seqs);
  EXPECT_LT(r_plain, 0.9);
  EXPECT_GT(r_fit, 0.999) << "plain removal " << r_plain;
  const int active = 3;  // a neuron that fires on these sequences (checked below)
  EXPECT_NEAR(fitted.readout.w(0, active), p.readout.w(0, active) + p.readout.w(0, active + 65), 1e-3);
  // AND prune() uses the refit when it retains more, and says how much plain removal would have kept
  // (it picks by contribution, so not necessarily one neuron of each pair: the refit helps, it cannot be
  // exact)
  const PruneResult r = prune(p, {65}, seqs);
  EXPECT_TRUE(r.refitted) << "refit " << r.retained << ", plain " << r.retained_without_refit;
  EXPECT_GT(r.retained, r.retained_without_refit + 0.05);
  PruneOptions off;
  off.refit = false;
  const PruneResult r_off = prune(p, {65}, seqs, off);
  EXPECT_FALSE(r_off.refitted);
  EXPECT_EQ(r_off.retained, r_off.retained_without_refit);
  EXPECT_GT(spike_gram(p, seqs)[0](active, active), 10.0);
}

TEST(Prune, SelectionByTheRefitKeepsOneOfEachFiringPairAndLosesNothing) {
  // GIVEN the controller of the test above: neurons 65..129 twins of 0..64
  const NetworkParams p = twin_controller();
  const auto seqs = sequences(NetworkKind::controller, 2, 800, 8);
  const Eigen::MatrixXd g = spike_gram(p, seqs)[0];
  // WHEN pruned to 65 by the refit's residual and by contribution, both refitted
  PruneOptions by_refit;
  by_refit.ridge = 1e-9;
  by_refit.selection = PruneSelection::refit;
  PruneOptions by_contribution = by_refit;
  by_contribution.selection = PruneSelection::contribution;
  const PruneResult r = prune(p, {65}, seqs, by_refit);
  const PruneResult rc = prune(p, {65}, seqs, by_contribution);
  // THEN every pair that fires keeps one of its two neurons (a twin is free to drop, its partner is not)
  ASSERT_EQ(r.kept[0].size(), 65u);
  const std::set<int> kept(r.kept[0].begin(), r.kept[0].end());
  int firing_pairs = 0;
  for (int k = 0; k < 65; ++k) {
    if (g(k, k) == 0) continue;
    ++firing_pairs;
    EXPECT_TRUE(kept.count(k) || kept.count(k + 65)) << "pair " << k << " fired " << g(k, k) << " times";
  }
  EXPECT_GT(firing_pairs, 10);
  // AND the output is the unpruned network's, which the contribution ranking (both twins of the busiest
  // pairs, and neither of some quieter ones) does not reach
  EXPECT_TRUE(r.refitted);
  EXPECT_EQ(r.selection, PruneSelection::refit);  // the elimination's neurons beat the ranking's, refitted
  EXPECT_EQ(rc.selection, PruneSelection::contribution);
  EXPECT_EQ(describe_method(r), "kept by the refit's residual, weights refitted");
  EXPECT_EQ(parse_prune_selection(to_string(r.selection)), PruneSelection::refit);
  EXPECT_THROW(parse_prune_selection("best"), SnnError);
  EXPECT_GT(r.retained, 0.999) << "by contribution " << rc.retained;
  EXPECT_LT(rc.retained, r.retained - 0.01);
  EXPECT_EQ(r.retained_without_refit, rc.retained_without_refit);  // the same baseline: the paper's way
  // AND selecting by the refit without the refit is refused
  PruneOptions no_refit = by_refit;
  no_refit.refit = false;
  EXPECT_THROW(prune(p, {65}, seqs, no_refit), SnnError);
}

TEST(Prune, IntegratorNeuronsAreAlwaysKeptEvenWhenSilent) {
  // GIVEN the merged network whose controller layer's integrator neurons never receive input (their
  // contribution is 0, the lowest of the layer)
  NetworkParams p = tuned_params(NetworkKind::merged);
  LifLayerParams& last = p.layers.back();
  std::vector<int> integ;
  for (int k = 0; k < last.size(); ++k)
    if (last.is_integrator(k)) integ.push_back(k);
  ASSERT_EQ(integ.size(), 10u);
  for (int k : integ) {
    last.w_ff.row(k).setZero();
    last.w_in.row(k).setZero();
    last.w_rec.row(k).setZero();
  }
  const auto seqs = sequences(NetworkKind::merged, 2, 600, 8);
  const auto contributions = neuron_contributions(p, seqs).back();
  for (int k : integ) ASSERT_EQ(contributions[static_cast<std::size_t>(k)], 0.0);
  for (const PruneSelection sel : {PruneSelection::contribution, PruneSelection::refit}) {
    PruneOptions o;
    o.selection = sel;
    // WHEN pruned to 150-100-80 by either selection
    const PruneResult r = prune(p, {150, 100, 80}, seqs, o);
    // THEN all 10 stay, still flagged as integrators, and the pruned layer has 80 neurons
    const auto& kept = r.kept.back();
    for (int k : integ)
      EXPECT_TRUE(std::find(kept.begin(), kept.end(), k) != kept.end()) << to_string(sel) << " dropped " << k;
    EXPECT_EQ(r.pruned.layers.back().integrator_count(), 10) << to_string(sel);
    EXPECT_EQ(r.pruned.layers.back().size(), 80);
  }
  // AND a size below the integrator count is refused, naming it
  try {
    prune(p, {150, 100, 8}, seqs);
    FAIL();
  } catch (const SnnError& e) {
    EXPECT_NE(std::string(e.what()).find("below its 10 integrator neurons"), std::string::npos) << e.what();
  }
}

TEST(Prune, BadSizesAreRejectedWithTheLayerSizes) {
  const NetworkParams& p = tuned_params(NetworkKind::merged);
  const auto seqs = sequences(NetworkKind::merged, 1, 10, 6);
  // GIVEN sizes of the wrong length  WHEN pruning  THEN the message shows the network's sizes
  try {
    prune(p, {150, 100}, seqs);
    FAIL();
  } catch (const SnnError& e) {
    EXPECT_NE(std::string(e.what()).find("has 3 layers (150,150,130)"), std::string::npos) << e.what();
  }
  // AND growing a layer is refused
  EXPECT_THROW(prune(p, {150, 160, 80}, seqs), SnnError);
  EXPECT_THROW(prune(p, {150, 0, 80}, seqs), SnnError);
}

TEST(Prune, DefaultSizesNeverAskALayerToGrow) {
  // GIVEN a merged network whose est.l2 is already smaller than the paper's deployed 100 (as one made
  // from an estimator of the filter's pairs alone is)
  const NetworkParams& m = tuned_params(NetworkKind::merged);
  std::vector<std::vector<int>> keep(3);
  for (int k = 0; k < 150; ++k) keep[0].push_back(k);
  for (int k = 0; k < 50; ++k) keep[1].push_back(k);
  for (int k = 0; k < 130; ++k) keep[2].push_back(k);
  const NetworkParams small = keep_neurons(m, keep);
  // THEN its default sizes keep that layer as it is and prune the others to the paper's
  EXPECT_EQ(default_prune_sizes(small), (std::vector<int>{150, 50, 80}));
  EXPECT_EQ(default_prune_sizes(m), (std::vector<int>{150, 100, 80}));
}

}  // namespace
}  // namespace snnpilot::snn
