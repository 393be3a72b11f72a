// Pruning by contribution: sizes, which neurons go, and the output retained.
#include <gtest/gtest.h>

#include <algorithm>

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
  // AND every kept neuron contributes at least as much as every dropped one, per layer
  for (std::size_t l = 0; l < 3; ++l) {
    const auto& c = r.contributions[l];
    double min_kept = 1e300, max_dropped = -1;
    std::vector<bool> kept(c.size(), false);
    for (int k : r.kept[l]) kept[static_cast<std::size_t>(k)] = true;
    for (std::size_t k = 0; k < c.size(); ++k)
      (kept[k] ? min_kept = std::min(min_kept, c[k]) : max_dropped = std::max(max_dropped, c[k]));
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

}  // namespace
}  // namespace snnpilot::snn
