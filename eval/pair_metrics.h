// eval/pair_metrics: pairwise relative-pose accuracy, the protocol of relative-pose benchmarks
// (RelPose++ / PoseDiffusion / VGGT's camera-pose evaluation) as `rrr eval-pairs` reports it.
//
// For each evaluated ordered pair (i, j) with ground-truth edge T*_ij and prediction T_ij:
//  * rotation error: the angle of R*_ij^T R_ij in degrees (geodesic distance, in [0, 180]);
//  * translation-direction error: the angle between t*_ij and t_ij in degrees, in [0, 180], with
//    no sign folding (a random direction scores 90 on average); undefined, and the pair left out of
//    the translation statistics, when either vector is shorter than 1e-9 (no baseline);
//  * RRA@tau / RTA@tau: the fraction of pairs with rotation / translation error below tau;
//  * AUC@30: VGGT's calculate_auc_np -- a histogram of max(rot, trans) errors over the bins
//    [0,1), [1,2), ..., [29,30], normalised by the number of pairs, cumulated, averaged over the 30
//    bins (pairs without a translation error use their rotation error);
//  * Spearman's rank correlation between a confidence and its error (average ranks for ties, as
//    scipy.stats.spearmanr); a well-calibrated confidence correlates negatively;
//  * the identity predictor as baseline: its rotation error is the angle of R*_ij;
//  * translation-length factor: lengths are defined up to one scale per clip, so with
//    rho_ij = (|t_ij| / |t*_ij|) / median over the clip's pairs of the same ratio, the factor is
//    max(rho, 1 / rho) >= 1 (1: every length right up to the clip's scale; 1.5: half again too long
//    or too short). Its baseline is a constant length for every pair (the spread of the true
//    lengths themselves). Undefined (NaN) where the direction error is.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

namespace rrr {

struct PairErrorRecord {
  double rot_err_deg = 0.0;
  double trans_dir_err_deg = 0.0;     // NaN when undefined (see above)
  double identity_rot_err_deg = 0.0;  // the rotation angle of the ground-truth edge
  double rot_conf = 0.0;              // predicted rotation confidence (any monotone scale)
  double trans_conf = 0.0;            // predicted translation confidence
  // Translation-length factor (see above) and the constant-length baseline's; NaN: undefined.
  double trans_length_factor = std::numeric_limits<double>::quiet_NaN();
  double constant_length_factor = std::numeric_limits<double>::quiet_NaN();
};

struct PairAccuracy {
  int64_t num_pairs = 0;
  int64_t num_trans_pairs = 0;  // pairs with a defined translation-direction error
  double median_rot_err_deg = 0.0, mean_rot_err_deg = 0.0;
  double median_trans_dir_err_deg = 0.0, mean_trans_dir_err_deg = 0.0;
  double rra_5 = 0.0, rra_15 = 0.0, rra_30 = 0.0;
  double rta_5 = 0.0, rta_15 = 0.0, rta_30 = 0.0;
  double auc30 = 0.0;
  double spearman_rot_conf_err = 0.0, spearman_trans_conf_err = 0.0;
  // Median translation-length factor over the pairs where it is defined, and the constant-length
  // baseline's (NaN when no pair has one).
  double median_trans_length_factor = 0.0, median_constant_length_factor = 0.0;
  // Identity-rotation baseline.
  double median_identity_rot_err_deg = 0.0;
  double identity_rra_5 = 0.0, identity_rra_15 = 0.0, identity_rra_30 = 0.0;
};

// Angle of a^T b in degrees (both rotation matrices).
double RotationErrorDegrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);
// Angle between two vectors in degrees; NaN when either is shorter than 1e-9.
double DirectionErrorDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// Median of the values (mean of the two middle ones for an even count, as numpy); NaN when empty.
double Median(std::vector<double> values);
// Spearman's rho of x and y (equal lengths >= 2); NaN when either has no spread.
double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);
// VGGT's AUC over thresholds 1..max_threshold degrees (see the header comment).
double AreaUnderAccuracyCurve(const std::vector<double>& errors_deg, int max_threshold = 30);

// Length factors of one clip's pairs (see the header comment) from predicted and true translation
// lengths (equal counts); a pair with either length below 1e-9 gets NaN and does not count in the
// clip's median.
std::vector<double> ClipLengthFactors(const std::vector<double>& predicted, const std::vector<double>& truth);

// Every statistic above; rrr::Error when `pairs` is empty.
PairAccuracy SummarisePairErrors(const std::vector<PairErrorRecord>& pairs);

}  // namespace rrr
