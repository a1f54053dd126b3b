// The benchmark registry: every benchmark belongs to exactly one family, in --help order; an
// unknown name is an error listing them all; each family's summary reads its own results.json keys.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include "eval/benchmark_registry.h"
#include "rrr/core/error.h"
#include "tests/common/expect_error.h"

namespace rrr {
namespace {

TEST(BenchmarkRegistry, EveryBenchmarkHasExactlyOneFamily) {
  std::map<std::string, int> owners;
  std::vector<std::string> in_order;
  for (const BenchmarkFamily& family : BenchmarkFamilies()) {
    EXPECT_TRUE(family.run && family.summary) << family.name;
    for (const std::string& name : family.benchmarks()) {
      ++owners[name];
      in_order.push_back(name);
      EXPECT_EQ(&BenchmarkFamilyOf(name), &family) << name;
    }
  }
  EXPECT_EQ(BenchmarkFamilies().size(), 6u);
  EXPECT_EQ(in_order, BenchmarkNames());
  for (const auto& [name, count] : owners) EXPECT_EQ(count, 1) << name;
}

TEST(BenchmarkRegistry, UnknownNamesListEveryBenchmark) {
  std::vector<std::string> fragments = BenchmarkNames();
  fragments.push_back("sintel_psoe");
  testing::ExpectInputErrorMentions([] { BenchmarkFamilyOf("sintel_psoe"); }, fragments, "an unknown benchmark");
  BenchmarkRunRequest request;
  request.benchmark = "nope";
  request.predictions = "p";
  EXPECT_THROW(RunBenchmarkRequest(request), InputError);
}

TEST(BenchmarkRegistry, SummariesReadTheirFamilysResults) {
  const std::vector<SummaryValue> pose = BenchmarkSummary("tum_dynamics_pose", R"({"ate": 0.5, "rpe_trans": 0.1})");
  ASSERT_EQ(pose.size(), 3u);
  EXPECT_EQ(pose[0].header, "ATE");
  EXPECT_TRUE(pose[0].present);
  EXPECT_DOUBLE_EQ(pose[0].value, 0.5);
  EXPECT_FALSE(pose[2].present);  // rpe_rot_deg absent
  EXPECT_EQ(BenchmarkSummary("dl3dv_pose", "{}")[0].header, "ATE-norm (%)");
  const std::vector<SummaryValue> depth = BenchmarkSummary("kitti_depth", R"({"abs_rel": 0.2})");
  ASSERT_EQ(depth.size(), 2u);
  EXPECT_DOUBLE_EQ(depth[0].value, 0.2);
  const std::vector<SummaryValue> lengths = BenchmarkSummary(
      "scannet_pose_long", R"({"lengths": [{"length": 100, "ate": 0.3}, {"length": 500, "ate": 0.9}]})");
  ASSERT_EQ(lengths.size(), 2u);
  EXPECT_EQ(lengths[1].header, "ATE 500");
  EXPECT_DOUBLE_EQ(lengths[1].value, 0.9);
}

}  // namespace
}  // namespace rrr
