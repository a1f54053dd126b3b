// eval/pair_metrics: see pair_metrics.h.
#include "eval/pair_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <Eigen/Geometry>

#include "rrr/core/error.h"

namespace rrr {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegrees = 180.0 / M_PI;

// 1-based average ranks (ties share the mean of their positions).
std::vector<double> AverageRanks(const std::vector<double>& values) {
  std::vector<size_t> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(values.size());
  for (size_t start = 0; start < order.size();) {
    size_t end = start + 1;
    while (end < order.size() && values[order[end]] == values[order[start]]) ++end;
    const double rank = 0.5 * static_cast<double>(start + 1 + end);  // mean of start+1 .. end
    for (size_t k = start; k < end; ++k) ranks[order[k]] = rank;
    start = end;
  }
  return ranks;
}

double Fraction(const std::vector<double>& errors, double threshold) {
  if (errors.empty()) return kNaN;
  const auto below = std::count_if(errors.begin(), errors.end(), [&](double e) { return e < threshold; });
  return static_cast<double>(below) / static_cast<double>(errors.size());
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

}  // namespace

double RotationErrorDegrees(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  // atan2 of the rotation's sine and cosine parts is accurate near 0 and 180 degrees, where acos of
  // the trace is not.
  const Eigen::Matrix3d r = a.transpose() * b;
  const double cos_part = 0.5 * (r.trace() - 1.0);
  const Eigen::Vector3d axis(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const double sin_part = 0.5 * axis.norm();
  return std::atan2(sin_part, cos_part) * kDegrees;
}

double DirectionErrorDegrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double na = a.norm(), nb = b.norm();
  if (!(na > 1e-9) || !(nb > 1e-9)) return kNaN;
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegrees;
}

double Median(std::vector<double> values) {
  if (values.empty()) return kNaN;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  RRR_CHECK(x.size() == y.size()) << "Spearman correlation of " << x.size() << " and " << y.size() << " values";
  if (x.size() < 2) return kNaN;
  const std::vector<double> rx = AverageRanks(x), ry = AverageRanks(y);
  const double mx = Mean(rx), my = Mean(ry);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t k = 0; k < rx.size(); ++k) {
    sxy += (rx[k] - mx) * (ry[k] - my);
    sxx += (rx[k] - mx) * (rx[k] - mx);
    syy += (ry[k] - my) * (ry[k] - my);
  }
  if (sxx == 0 || syy == 0) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

double AreaUnderAccuracyCurve(const std::vector<double>& errors_deg, int max_threshold) {
  RRR_CHECK(max_threshold >= 1) << "AUC threshold " << max_threshold;
  if (errors_deg.empty()) return kNaN;
  // np.histogram(errors, bins=arange(max+1)): bins [k, k+1), the last one closed [max-1, max].
  std::vector<int64_t> histogram(static_cast<size_t>(max_threshold), 0);
  for (double e : errors_deg) {
    if (!(e >= 0) || e > max_threshold) continue;
    const int bin = std::min(static_cast<int>(std::floor(e)), max_threshold - 1);
    ++histogram[static_cast<size_t>(bin)];
  }
  double cumulative = 0, sum = 0;
  for (int64_t count : histogram) {
    cumulative += static_cast<double>(count) / static_cast<double>(errors_deg.size());
    sum += cumulative;
  }
  return sum / max_threshold;
}

std::vector<double> ClipLengthFactors(const std::vector<double>& predicted, const std::vector<double>& truth) {
  RRR_CHECK(predicted.size() == truth.size()) << "length factors of " << predicted.size() << " and " << truth.size()
                                              << " lengths";
  std::vector<double> ratios(predicted.size(), kNaN), defined;
  for (size_t k = 0; k < predicted.size(); ++k) {
    if (predicted[k] > 1e-9 && truth[k] > 1e-9) {
      ratios[k] = predicted[k] / truth[k];
      defined.push_back(ratios[k]);
    }
  }
  const double median = Median(defined);
  for (double& r : ratios) {
    if (std::isfinite(r)) r = std::max(r / median, median / r);
  }
  return ratios;
}

PairAccuracy SummarisePairErrors(const std::vector<PairErrorRecord>& pairs) {
  if (pairs.empty()) throw Error("pairwise accuracy of no pairs");
  std::vector<double> rot, trans, identity, max_err, rot_conf, trans_conf, trans_for_conf, length, constant_length;
  for (const PairErrorRecord& p : pairs) {
    if (std::isfinite(p.trans_length_factor)) length.push_back(p.trans_length_factor);
    if (std::isfinite(p.constant_length_factor)) constant_length.push_back(p.constant_length_factor);
    rot.push_back(p.rot_err_deg);
    identity.push_back(p.identity_rot_err_deg);
    rot_conf.push_back(p.rot_conf);
    if (std::isfinite(p.trans_dir_err_deg)) {
      trans.push_back(p.trans_dir_err_deg);
      trans_conf.push_back(p.trans_conf);
      max_err.push_back(std::max(p.rot_err_deg, p.trans_dir_err_deg));
    } else {
      max_err.push_back(p.rot_err_deg);
    }
  }
  PairAccuracy a;
  a.num_pairs = static_cast<int64_t>(pairs.size());
  a.num_trans_pairs = static_cast<int64_t>(trans.size());
  a.median_rot_err_deg = Median(rot);
  a.mean_rot_err_deg = Mean(rot);
  a.median_trans_dir_err_deg = Median(trans);
  a.mean_trans_dir_err_deg = Mean(trans);
  a.rra_5 = Fraction(rot, 5);
  a.rra_15 = Fraction(rot, 15);
  a.rra_30 = Fraction(rot, 30);
  a.rta_5 = Fraction(trans, 5);
  a.rta_15 = Fraction(trans, 15);
  a.rta_30 = Fraction(trans, 30);
  a.auc30 = AreaUnderAccuracyCurve(max_err, 30);
  a.spearman_rot_conf_err = SpearmanCorrelation(rot_conf, rot);
  a.spearman_trans_conf_err = trans.size() >= 2 ? SpearmanCorrelation(trans_conf, trans) : kNaN;
  a.median_trans_length_factor = Median(length);
  a.median_constant_length_factor = Median(constant_length);
  a.median_identity_rot_err_deg = Median(identity);
  a.identity_rra_5 = Fraction(identity, 5);
  a.identity_rra_15 = Fraction(identity, 15);
  a.identity_rra_30 = Fraction(identity, 30);
  return a;
}

}  // namespace rrr
