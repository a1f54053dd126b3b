// The Ceres refinement reaches the optima that rrr's earlier solver (a hand-written L-BFGS, replaced
// by Ceres on 2026-12-23) reached on the same graphs: tests/data/refine/lbfgs_optima.json holds its
// refined poses and costs on four generated graphs (pose_graph_test_util.h), recorded before the
// switch. Ceres must agree to 1e-6 in every pose entry and not end at a higher cost.
#include <gtest/gtest.h>

#include "tests/refine/recorded_optima.h"

namespace rrr {
namespace {

const nlohmann::json& RecordedOptima() {
  static const nlohmann::json optima = testing::ReadRecordedOptima(RRR_TEST_DATA_DIR);
  return optima;
}

void ExpectRecordedOptimum(const std::string& name) {
  const nlohmann::json& rec = RecordedOptima().at(name);
  PoseGraph g = testing::RecordedGraph(rec);
  const PoseGraphReport r = RefinePoseGraph(g, PoseGraphOptions());
  EXPECT_EQ(r.termination, "converged") << r.message;
  const double worst = testing::MaxDifferenceToRecorded(g, rec);
  EXPECT_LT(worst, 1e-6) << name;
  const double recorded = rec.at("final_cost").get<double>();
  EXPECT_LE(r.final_cost, recorded * (1.0 + 1e-10)) << name;
  EXPECT_NEAR(r.final_cost, recorded, 1e-8 * recorded) << name;
  ::testing::Test::RecordProperty(name + "_max_pose_difference", std::to_string(worst));
}

TEST(RecordedOptima, NoisyGraphWithCorruptedEdges) { ExpectRecordedOptimum("window4_40"); }
TEST(RecordedOptima, AllPairsGraph) { ExpectRecordedOptimum("all_pairs_20"); }
TEST(RecordedOptima, LongWindowedGraph) { ExpectRecordedOptimum("window4_100"); }
// The earlier solver stopped at its 3000-iteration cap here, 1e-6 short of Ceres' optimum.
TEST(RecordedOptima, SixtyNodeAllPairsGraph) { ExpectRecordedOptimum("all_pairs_60"); }

}  // namespace
}  // namespace rrr
