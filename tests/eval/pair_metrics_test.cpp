// tests/eval/pair_metrics_test: the pairwise relative-pose statistics on hand-checked cases --
// geodesic and direction angles (incl. near 180 degrees and degenerate vectors), numpy's median,
// scipy's Spearman with ties, VGGT's histogram AUC, and the summary of a small pair set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "eval/confidence_bins.h"
#include "eval/pair_metrics.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

Eigen::Matrix3d Rz(double degrees) {
  return Eigen::AngleAxisd(degrees * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

TEST(PairMetrics, RotationAndDirectionAngles) {
  EXPECT_NEAR(RotationErrorDegrees(Eigen::Matrix3d::Identity(), Rz(30)), 30.0, 1e-12);
  EXPECT_NEAR(RotationErrorDegrees(Rz(10), Rz(-25)), 35.0, 1e-12);
  EXPECT_NEAR(RotationErrorDegrees(Eigen::Matrix3d::Identity(), Rz(179.9999)), 179.9999, 1e-9);
  EXPECT_NEAR(RotationErrorDegrees(Rz(1e-7), Eigen::Matrix3d::Identity()), 1e-7, 1e-15);
  EXPECT_NEAR(DirectionErrorDegrees({1, 0, 0}, {0, 2, 0}), 90.0, 1e-12);
  EXPECT_NEAR(DirectionErrorDegrees({1, 0, 0}, {-3, 0, 0}), 180.0, 1e-12);  // no sign folding
  EXPECT_NEAR(DirectionErrorDegrees({1, 1, 0}, {5, 5, 0}), 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(DirectionErrorDegrees({0, 0, 0}, {1, 0, 0})));
}

TEST(PairMetrics, MedianSpearmanAndAuc) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);  // numpy: mean of the middle two
  EXPECT_TRUE(std::isnan(Median({})));
  // scipy.stats.spearmanr([1,2,3,4,5], [5,6,7,8,7]).correlation (a tie in y).
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 0.8207826816681233, 1e-15);
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3}, {30, 20, 10}), -1.0, 1e-15);
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1, 1, 1}, {1, 2, 3})));
  // Bins [0,1) [1,2) ... [29,30]: 0.5 -> bin 0, 1.5 -> bin 1, 29.5 -> bin 29, 31 outside.
  // Cumulated fractions 0.25, then 0.5 for bins 1..28, then 0.75: mean (0.25 + 28*0.5 + 0.75)/30.
  EXPECT_NEAR(AreaUnderAccuracyCurve({0.5, 1.5, 29.5, 31.0}), 0.5, 1e-15);
  EXPECT_NEAR(AreaUnderAccuracyCurve({30.0}), 1.0 / 30.0, 1e-15);  // the last bin is closed
  EXPECT_NEAR(AreaUnderAccuracyCurve({0.0, 0.0}), 1.0, 1e-15);
}

TEST(PairMetrics, SummaryOfAPairSet) {
  std::vector<PairErrorRecord> pairs(4);
  const double rot[] = {2, 4, 10, 40}, trans[] = {1, 20, NAN, 50}, ident[] = {10, 20, 30, 40};
  const double conf[] = {4, 3, 2, 1};
  for (int k = 0; k < 4; ++k) {
    pairs[k].rot_err_deg = rot[k];
    pairs[k].trans_dir_err_deg = trans[k];
    pairs[k].identity_rot_err_deg = ident[k];
    pairs[k].rot_conf = conf[k];
    pairs[k].trans_conf = conf[k];
  }
  const PairAccuracy a = SummarisePairErrors(pairs);
  EXPECT_EQ(a.num_pairs, 4);
  EXPECT_EQ(a.num_trans_pairs, 3);
  EXPECT_DOUBLE_EQ(a.median_rot_err_deg, 7.0);
  EXPECT_DOUBLE_EQ(a.median_trans_dir_err_deg, 20.0);
  EXPECT_DOUBLE_EQ(a.rra_5, 0.5);
  EXPECT_DOUBLE_EQ(a.rra_15, 0.75);
  EXPECT_DOUBLE_EQ(a.rta_5, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.rta_30, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(a.spearman_rot_conf_err, -1.0);
  EXPECT_DOUBLE_EQ(a.median_identity_rot_err_deg, 25.0);
  EXPECT_DOUBLE_EQ(a.identity_rra_15, 0.25);
  // max errors 2, 20, 10 (rotation only), 50: bins 2, 20, 10; cumulated 0.25 from bin 2, 0.5 from
  // 10, 0.75 from 20: (8*0.25 + 10*0.5 + 10*0.75) / 30.
  EXPECT_NEAR(a.auc30, (8 * 0.25 + 10 * 0.5 + 10 * 0.75) / 30.0, 1e-15);
  EXPECT_THROW(SummarisePairErrors({}), std::exception);
}

// Length factors: predictions twice the truth are right up to the clip's scale; one pair half as
// long as the others' scale is off by a factor 2 whichever way; the constant-length baseline is the
// spread of the true lengths; zero lengths are undefined and leave the median alone.
TEST(PairMetrics, LengthFactorsUpToTheClipsScale) {
  for (double f : ClipLengthFactors({2, 4, 6}, {1, 2, 3})) EXPECT_DOUBLE_EQ(f, 1.0);
  const std::vector<double> one_short = ClipLengthFactors({2, 4, 6, 1}, {1, 2, 3, 1});
  EXPECT_DOUBLE_EQ(one_short[0], 1.0);
  EXPECT_DOUBLE_EQ(one_short[3], 2.0);
  const std::vector<double> constant = ClipLengthFactors({1, 1, 1}, {1, 2, 4});
  EXPECT_DOUBLE_EQ(constant[0], 2.0);  // ratios 1, 1/2, 1/4: median 1/2
  EXPECT_DOUBLE_EQ(constant[1], 1.0);
  EXPECT_DOUBLE_EQ(constant[2], 2.0);
  const std::vector<double> with_zero = ClipLengthFactors({2, 0, 6}, {1, 2, 3});
  EXPECT_TRUE(std::isnan(with_zero[1]));
  EXPECT_DOUBLE_EQ(with_zero[0], 1.0);
  std::vector<PairErrorRecord> pairs(3);
  for (int k = 0; k < 3; ++k) pairs[k].trans_length_factor = constant[k];
  EXPECT_DOUBLE_EQ(SummarisePairErrors(pairs).median_trans_length_factor, 2.0);
  EXPECT_TRUE(std::isnan(SummarisePairErrors(pairs).median_constant_length_factor));
}

// Seven pairs, confidence 0.1 .. 0.7 given out of order, errors falling as confidence rises; three
// bins hold 3, 2 and 2 pairs in ascending confidence. A pair with an undefined translation error is
// left out of the translation bins only.
TEST(ConfidenceBins, EqualCountBinsInAscendingConfidence) {
  std::vector<PairErrorRecord> pairs;
  const std::vector<int> order = {4, 0, 6, 2, 5, 1, 3};  // confidence rank of each input pair
  for (int k : order) {
    PairErrorRecord p;
    p.rot_conf = 0.1 * (k + 1);
    p.rot_err_deg = 10.0 - k;  // 10 at the lowest confidence ... 4 at the highest
    p.trans_conf = p.rot_conf;
    p.trans_dir_err_deg = k == 6 ? std::nan("") : 20.0 - 2 * k;
    pairs.push_back(p);
  }
  const std::vector<ConfidenceBin> rot = BinErrorsByConfidence(pairs, PairComponent::kRotation, 3);
  ASSERT_EQ(rot.size(), 3u);
  EXPECT_EQ(rot[0].count, 3);
  EXPECT_EQ(rot[1].count, 2);
  EXPECT_EQ(rot[2].count, 2);
  EXPECT_DOUBLE_EQ(rot[0].conf_min, 0.1);
  EXPECT_DOUBLE_EQ(rot[0].conf_max, 0.30000000000000004);
  EXPECT_DOUBLE_EQ(rot[0].err_mean_deg, 9.0);  // 10, 9, 8
  EXPECT_DOUBLE_EQ(rot[0].err_median_deg, 9.0);
  EXPECT_DOUBLE_EQ(rot[2].err_mean_deg, 4.5);  // 5, 4
  EXPECT_DOUBLE_EQ(rot[2].conf_mean, (0.1 * 6 + 0.1 * 7) / 2);
  const std::vector<ConfidenceBin> trans = BinErrorsByConfidence(pairs, PairComponent::kTranslation, 3);
  ASSERT_EQ(trans.size(), 3u);
  EXPECT_EQ(trans[0].count + trans[1].count + trans[2].count, 6);
  EXPECT_DOUBLE_EQ(trans[2].err_mean_deg, 11.0);  // ranks 4, 5: 12, 10
  // More bins than pairs: one pair per bin.
  EXPECT_EQ(BinErrorsByConfidence(pairs, PairComponent::kRotation, 50).size(), 7u);
  EXPECT_TRUE(BinErrorsByConfidence({}, PairComponent::kRotation, 4).empty());
  EXPECT_THROW(BinErrorsByConfidence(pairs, PairComponent::kRotation, 0), InputError);
  const std::string csv = ConfidenceBinsCsv(rot, trans);
  EXPECT_EQ(csv.rfind("component,bin,count,conf_min,conf_max,conf_mean,err_mean_deg,err_median_deg\n", 0), 0u);
  EXPECT_NE(csv.find("rotation,0,3,0.1,0.3,0.2,9,9\n"), std::string::npos) << csv;
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);
  const std::string svg = ConfidenceBinsSvg(rot, trans);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  size_t lines = 0;
  for (size_t at = svg.find("<polyline"); at != std::string::npos; at = svg.find("<polyline", at + 1)) ++lines;
  EXPECT_EQ(lines, 4u);  // median and mean, two panels
}

}  // namespace
}  // namespace rrr
