// eval/depth_metrics: see depth_metrics.h. The formulas follow CUT3R's
// eval/video_depth/tools.py::depth_evaluation, in double precision.
#include "eval/depth_metrics.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/io/npy.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;

// numpy's float64 np.sum / np.mean: pairwise summation with 8 accumulators in blocks of
// at most 128 values (numpy/core/src/umath/loops_utils.h.src). Reproducing its rounding
// matters: CUT3R's IRLS scale is chaotic in its input (one ulp in the initial scale moves
// the result in the 4th digit), so only numpy's exact order of operations reproduces it.
double PairwiseSum(const double* a, size_t n) {
  if (n < 8) {
    double result = 0.0;
    for (size_t i = 0; i < n; ++i) result += a[i];
    return result;
  }
  if (n <= 128) {
    double r[8];
    for (int j = 0; j < 8; ++j) r[j] = a[j];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8) {
      for (int j = 0; j < 8; ++j) r[j] += a[i + j];
    }
    double result = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) result += a[i];
    return result;
  }
  size_t n2 = n / 2;
  n2 -= n2 % 8;
  return PairwiseSum(a, n2) + PairwiseSum(a + n2, n - n2);
}
// np.add.reduce works through the iterator's buffer (np.getbufsize() = 8192 elements): the
// accumulator starts at 0 and adds the pairwise sum of each 8192-element chunk in turn.
double NumpySum(const std::vector<double>& values) {
  constexpr size_t kBufferSize = 8192;
  double result = 0.0;
  for (size_t start = 0; start < values.size(); start += kBufferSize) {
    result += PairwiseSum(values.data() + start, std::min(kBufferSize, values.size() - start));
  }
  return result;
}
double NumpyMean(const std::vector<double>& values) { return NumpySum(values) / static_cast<double>(values.size()); }

// The valid (pred, gt) pixel values of a whole sequence.
struct ValidPixels {
  std::vector<double> pred;
  std::vector<double> gt;
};

ValidPixels CollectValid(const std::vector<DepthMap>& pred, const std::vector<DepthMap>& gt,
                         const DepthEvalOptions& options, const std::string& source) {
  if (pred.size() != gt.size()) {
    throw InputError(
        source, "",
        std::to_string(pred.size()) + " predicted frames for " + std::to_string(gt.size()) + " ground-truth frames",
        "one prediction per ground-truth frame");
  }
  ValidPixels valid;
  for (size_t f = 0; f < gt.size(); ++f) {
    const DepthMap& p = pred[f];
    const DepthMap& g = gt[f];
    RRR_CHECK(p.values.size() == static_cast<size_t>(p.height) * p.width) << "depth map size mismatch";
    RRR_CHECK(g.values.size() == static_cast<size_t>(g.height) * g.width) << "depth map size mismatch";
    if (p.height != g.height || p.width != g.width) {
      throw InputError(source, "frame " + std::to_string(f),
                       "prediction is " + std::to_string(p.height) + "x" + std::to_string(p.width) + ", ground truth " +
                           std::to_string(g.height) + "x" + std::to_string(g.width),
                       "equal sizes (resize the prediction first)");
    }
    for (size_t i = 0; i < g.values.size(); ++i) {
      const double gv = g.values[i];
      // NaN ground truth fails both comparisons, so it is invalid, as in torch.
      if (!(gv > 0.0) || (options.max_depth > 0.0 && !(gv < options.max_depth))) continue;
      const double pv = p.values[i];
      if (!std::isfinite(pv)) {
        throw InputError(source, "frame " + std::to_string(f) + " pixel " + std::to_string(i),
                         "prediction is not finite at a valid ground-truth pixel", "finite predicted depth");
      }
      valid.pred.push_back(pv);
      valid.gt.push_back(gv);
    }
  }
  if (valid.gt.empty()) {
    throw InputError(source, "", "no valid ground-truth pixel",
                     options.max_depth > 0.0 ? "pixels with 0 < gt < max_depth" : "pixels with gt > 0");
  }
  return valid;
}

double MedianRatio(const ValidPixels& valid) {
  std::vector<double> g = valid.gt, p = valid.pred;
  return LowerMedian(g) / LowerMedian(p);
}

// CUT3R's "scale" mode: IRLS (Weiszfeld) for min_s sum |s p - g|, 10 iterations, with numpy's
// float64 operation order: w = 1 / (|s p - g| + 1e-8), s = sum((w p) g) / sum((w p) p).
double IrlsL1Scale(const ValidPixels& valid) {
  const size_t n = valid.gt.size();
  double s = NumpyMean(valid.gt) / NumpyMean(valid.pred);
  std::vector<double> numerator(n), denominator(n);
  for (int iteration = 0; iteration < 10; ++iteration) {
    for (size_t i = 0; i < n; ++i) {
      const double p = valid.pred[i], g = valid.gt[i];
      const double w = 1.0 / (std::abs(s * p - g) + 1e-8);
      numerator[i] = w * p * g;
      denominator[i] = w * p * p;
    }
    s = NumpySum(numerator) / NumpySum(denominator);
  }
  return std::max(s, 1e-3);
}

// CUT3R's "scale&shift" mode (absolute_value_scaling2): Adam on the L1 loss, torch's update.
void AdamL1ScaleShift(const ValidPixels& valid, const DepthEvalOptions& options, DepthMetrics* metrics) {
  constexpr double kBeta1 = 0.9, kBeta2 = 0.999, kEps = 1e-8;
  double params[2] = {MedianRatio(valid), 0.0};
  double m[2] = {0.0, 0.0}, v[2] = {0.0, 0.0};
  bool have_previous = false;
  double previous_loss = 0.0;
  int steps = 0;
  for (int iteration = 0; iteration < options.adam_max_iterations; ++iteration) {
    double loss = 0.0, grad[2] = {0.0, 0.0};
    for (size_t i = 0; i < valid.gt.size(); ++i) {
      const double r = params[0] * valid.pred[i] + params[1] - valid.gt[i];
      loss += std::abs(r);
      const double sign = r > 0.0 ? 1.0 : (r < 0.0 ? -1.0 : 0.0);  // torch: d|x|/dx = sign(x), 0 at 0
      grad[0] += sign * valid.pred[i];
      grad[1] += sign;
    }
    ++steps;
    const double bias_correction1 = 1.0 - std::pow(kBeta1, steps);
    const double bias_correction2 = 1.0 - std::pow(kBeta2, steps);
    for (int k = 0; k < 2; ++k) {
      m[k] = kBeta1 * m[k] + (1.0 - kBeta1) * grad[k];
      v[k] = kBeta2 * v[k] + (1.0 - kBeta2) * grad[k] * grad[k];
      const double denom = std::sqrt(v[k]) / std::sqrt(bias_correction2) + kEps;
      params[k] -= (options.adam_lr / bias_correction1) * m[k] / denom;
    }
    if (have_previous && std::abs(previous_loss - loss) < options.adam_tolerance) break;
    previous_loss = loss;
    have_previous = true;
  }
  metrics->scale = params[0];
  metrics->shift = params[1];
  metrics->adam_iterations = steps;
}

// Reads one depth map: 2-D, or 3-D with a singleton leading or trailing axis.
struct LoadedDepth {
  NpyArray array;
  int height = 0, width = 0;
};

LoadedDepth LoadDepthNpy(const std::string& path) {
  LoadedDepth loaded;
  loaded.array = ReadNpy(path);
  const std::vector<int64_t>& shape = loaded.array.shape;
  std::vector<int64_t> dims;
  for (int64_t d : shape) {
    if (d != 1 || shape.size() == 2) dims.push_back(d);
  }
  if (shape.size() < 2 || shape.size() > 3 || dims.size() != 2) {
    throw InputError(path, "shape", "not a single depth map", "H x W, 1 x H x W or H x W x 1");
  }
  if (dims[0] <= 0 || dims[1] <= 0 || dims[0] > (1 << 20) || dims[1] > (1 << 20)) {
    throw InputError(path, "shape", "empty or implausible depth map size", "1 <= H, W <= 2^20");
  }
  loaded.height = static_cast<int>(dims[0]);
  loaded.width = static_cast<int>(dims[1]);
  return loaded;
}

// Row-major values of a loaded map (undoing Fortran order).
template <typename T>
std::vector<T> RowMajor(const std::vector<T>& values, const LoadedDepth& d) {
  if (!d.array.fortran_order) return values;
  std::vector<T> out(values.size());
  for (int r = 0; r < d.height; ++r) {
    for (int c = 0; c < d.width; ++c)
      out[static_cast<size_t>(r) * d.width + c] = values[static_cast<size_t>(c) * d.height + r];
  }
  return out;
}

DepthMap ToDepthMap(const LoadedDepth& d) {
  DepthMap map;
  map.height = d.height;
  map.width = d.width;
  map.values = RowMajor(d.array.ToFloat64(), d);
  return map;
}

// cv2.resize(pred, (W, H), interpolation=INTER_CUBIC) as CUT3R calls it: in float32 for a
// float32 map (np.load keeps the dtype), in float64 otherwise.
DepthMap ResizeCubic(const LoadedDepth& d, int height, int width) {
  cv::Mat resized;
  if (d.array.dtype == "<f4") {
    std::vector<float> values = RowMajor(d.array.ToFloat32(), d);
    cv::Mat source(d.height, d.width, CV_32F, values.data());
    cv::resize(source, resized, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
    resized.convertTo(resized, CV_64F);
  } else {
    std::vector<double> values = RowMajor(d.array.ToFloat64(), d);
    cv::Mat source(d.height, d.width, CV_64F, values.data());
    cv::resize(source, resized, cv::Size(width, height), 0, 0, cv::INTER_CUBIC);
  }
  DepthMap map;
  map.height = height;
  map.width = width;
  map.values.assign(resized.ptr<double>(), resized.ptr<double>() + static_cast<size_t>(height) * width);
  return map;
}

std::vector<std::string> ListNpy(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".npy")
      names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

DepthMetrics EvaluateSequenceFolder(const fs::path& pred_dir, const fs::path& gt_dir, const std::string& name,
                                    const DepthEvalOptions& options) {
  const std::vector<std::string> frames = ListNpy(gt_dir);
  if (frames.empty()) throw InputError(gt_dir.string(), "", "no .npy depth maps", "NNNNNN.npy files");
  std::vector<DepthMap> pred, gt;
  for (const std::string& frame : frames) {
    const fs::path pred_path = pred_dir / frame;
    if (!fs::is_regular_file(pred_path)) {
      throw InputError(pred_dir.string(), frame, "no prediction for ground-truth frame " + frame,
                       "a .npy of the same name as each ground-truth map");
    }
    const LoadedDepth g = LoadDepthNpy((gt_dir / frame).string());
    const LoadedDepth p = LoadDepthNpy(pred_path.string());
    gt.push_back(ToDepthMap(g));
    pred.push_back(p.height == g.height && p.width == g.width ? ToDepthMap(p) : ResizeCubic(p, g.height, g.width));
  }
  DepthMetrics metrics = EvaluateDepthSequence(pred, gt, options, pred_dir.string());
  metrics.name = name;
  return metrics;
}

std::string ShortNumber(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

nlohmann::json MetricsJson(const DepthMetrics& m) {
  nlohmann::json j;
  if (!m.name.empty()) j["name"] = m.name;
  j["abs_rel"] = m.abs_rel;
  j["sq_rel"] = m.sq_rel;
  j["rmse"] = m.rmse;
  j["log_rmse"] = m.log_rmse;
  j["delta_1_25"] = m.delta_1_25;
  j["delta_1_25_2"] = m.delta_1_25_2;
  j["delta_1_25_3"] = m.delta_1_25_3;
  j["scale"] = m.scale;
  j["shift"] = m.shift;
  j["num_valid"] = m.num_valid;
  j["num_frames"] = m.num_frames;
  return j;
}

}  // namespace

const std::vector<std::string>& DepthAlignmentNames() {
  static const std::vector<std::string> names = {"none", "median", "scale", "scale-shift"};
  return names;
}

void DepthEvalOptions::Visit(OptionVisitor& v) {
  v.EnumField("align", align, DepthAlignmentNames(), "none | median | scale | scale-shift (see eval/depth_metrics.h)");
  v.Field("max_depth", max_depth, "valid pixels have 0 < gt < max_depth; 0 = no cap");
  v.Field("clip_pred", clip_pred, "clamp the aligned prediction to at most this; 0 = off");
  v.Field("adam_lr", adam_lr, "scale-shift: Adam learning rate");
  v.Field("adam_max_iterations", adam_max_iterations, "scale-shift: maximum Adam steps");
  v.Field("adam_tolerance", adam_tolerance, "scale-shift: stop when the loss changes by less");
}

void DepthEvalOptions::Check() const {
  RequireOption(std::isfinite(max_depth) && max_depth >= 0.0, "max_depth", "must be finite and >= 0",
                "0 (off) or a cap");
  RequireOption(std::isfinite(clip_pred) && clip_pred >= 0.0, "clip_pred", "must be finite and >= 0",
                "0 (off) or a cap");
  RequireOption(adam_lr > 0.0 && std::isfinite(adam_lr), "adam_lr", "must be positive", "e.g. 1e-4");
  RequireOption(adam_max_iterations >= 1, "adam_max_iterations", "must be at least 1", "e.g. 1000");
  RequireOption(adam_tolerance >= 0.0, "adam_tolerance", "must be >= 0", "e.g. 1e-6");
}

double LowerMedian(std::vector<double>& values) {
  RRR_CHECK(!values.empty()) << "median of no values";
  const size_t k = (values.size() - 1) / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

DepthMetrics EvaluateDepthSequence(const std::vector<DepthMap>& pred, const std::vector<DepthMap>& gt,
                                   const DepthEvalOptions& options, const std::string& source) {
  options.Check();
  ValidPixels valid = CollectValid(pred, gt, options, source);
  DepthMetrics metrics;
  metrics.num_frames = static_cast<int>(gt.size());
  metrics.num_valid = static_cast<int64_t>(valid.gt.size());
  switch (options.align) {
    case DepthAlignment::kNone: break;
    case DepthAlignment::kMedian: metrics.scale = MedianRatio(valid); break;
    case DepthAlignment::kScale: metrics.scale = IrlsL1Scale(valid); break;
    case DepthAlignment::kScaleShift: AdamL1ScaleShift(valid, options, &metrics); break;
  }
  if (!std::isfinite(metrics.scale) || !std::isfinite(metrics.shift)) {
    throw InputError(source, "", "alignment is degenerate (scale " + std::to_string(metrics.scale) + ")",
                     "predictions that are not all zero on the valid pixels");
  }
  // Per-pixel terms, then numpy-order means (see PairwiseSum).
  const size_t n = valid.gt.size();
  std::vector<double> abs_rel(n), sq_rel(n), sq(n), log_sq(n), within[3];
  for (auto& w : within) w.resize(n);
  const double thresholds[3] = {1.25, 1.25 * 1.25, 1.25 * 1.25 * 1.25};
  for (size_t i = 0; i < n; ++i) {
    double p = metrics.scale * valid.pred[i] + metrics.shift;
    if (options.clip_pred > 0.0) p = std::min(p, options.clip_pred);
    const double g = valid.gt[i];
    const double diff = p - g;
    abs_rel[i] = std::abs(diff) / g;
    sq_rel[i] = diff * diff / g;
    sq[i] = diff * diff;
    p = std::max(p, 1e-5);  // CUT3R clamps before the log and keeps the clamp for the deltas
    const double log_diff = std::log(p) - std::log(g);
    log_sq[i] = log_diff * log_diff;
    const double ratio = std::max(p / g, g / p);
    for (int k = 0; k < 3; ++k) within[k][i] = ratio < thresholds[k] ? 1.0 : 0.0;
  }
  metrics.abs_rel = NumpyMean(abs_rel);
  metrics.sq_rel = NumpyMean(sq_rel);
  metrics.rmse = std::sqrt(NumpyMean(sq));
  metrics.log_rmse = std::sqrt(NumpyMean(log_sq));
  metrics.delta_1_25 = NumpyMean(within[0]);
  metrics.delta_1_25_2 = NumpyMean(within[1]);
  metrics.delta_1_25_3 = NumpyMean(within[2]);
  return metrics;
}

DepthMetrics AverageDepthMetrics(const std::vector<DepthMetrics>& sequences) {
  RRR_CHECK(!sequences.empty()) << "average of no sequences";
  if (sequences.size() == 1) {
    DepthMetrics single = sequences.front();
    single.name.clear();
    return single;
  }
  DepthMetrics average;
  average.scale = 0.0;
  double total = 0.0;
  for (const DepthMetrics& m : sequences) {
    const double w = static_cast<double>(m.num_valid);
    total += w;
    average.abs_rel += w * m.abs_rel;
    average.sq_rel += w * m.sq_rel;
    average.rmse += w * m.rmse;
    average.log_rmse += w * m.log_rmse;
    average.delta_1_25 += w * m.delta_1_25;
    average.delta_1_25_2 += w * m.delta_1_25_2;
    average.delta_1_25_3 += w * m.delta_1_25_3;
    average.num_valid += m.num_valid;
    average.num_frames += m.num_frames;
  }
  for (double* value : {&average.abs_rel, &average.sq_rel, &average.rmse, &average.log_rmse, &average.delta_1_25,
                        &average.delta_1_25_2, &average.delta_1_25_3}) {
    *value /= total;
  }
  return average;
}

DepthEvaluation EvaluateDepthFolders(const std::string& pred_dir, const std::string& gt_dir,
                                     const DepthEvalOptions& options) {
  options.Check();
  for (const std::string& dir : {pred_dir, gt_dir}) {
    if (!fs::is_directory(dir)) throw InputError(dir, "", "not a directory", "a folder of NNNNNN.npy depth maps");
  }
  DepthEvaluation evaluation;
  evaluation.options = options;
  if (!ListNpy(gt_dir).empty()) {
    evaluation.sequences.push_back(EvaluateSequenceFolder(pred_dir, gt_dir, "", options));
  } else {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(gt_dir)) {
      if (entry.is_directory() && !ListNpy(entry.path()).empty()) names.push_back(entry.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    if (names.empty()) {
      throw InputError(gt_dir, "", "no .npy depth maps and no sequence folders holding them",
                       "NNNNNN.npy files, or one sub-folder of them per sequence");
    }
    for (const std::string& name : names) {
      const fs::path pred_sequence = fs::path(pred_dir) / name;
      if (!fs::is_directory(pred_sequence)) {
        throw InputError(pred_dir, name, "no prediction folder for ground-truth sequence " + name,
                         "a sub-folder of the same name");
      }
      evaluation.sequences.push_back(EvaluateSequenceFolder(pred_sequence, fs::path(gt_dir) / name, name, options));
    }
  }
  evaluation.average = AverageDepthMetrics(evaluation.sequences);
  return evaluation;
}

std::string DepthEvaluationToJson(const DepthEvaluation& evaluation, int indent) {
  nlohmann::json j = MetricsJson(evaluation.average);
  j["align"] = EnumName(evaluation.options.align, DepthAlignmentNames());
  j["max_depth"] = evaluation.options.max_depth;
  j["clip_pred"] = evaluation.options.clip_pred;
  j["num_sequences"] = evaluation.sequences.size();
  if (evaluation.sequences.size() > 1) {
    j["scale"] = nullptr;  // one scale per sequence; see "sequences"
    j["shift"] = nullptr;
  }
  if (evaluation.options.align == DepthAlignment::kScaleShift && evaluation.sequences.size() == 1) {
    j["adam_iterations"] = evaluation.sequences.front().adam_iterations;
  }
  nlohmann::json sequences = nlohmann::json::array();
  for (const DepthMetrics& m : evaluation.sequences) sequences.push_back(MetricsJson(m));
  j["sequences"] = sequences;
  return j.dump(indent);
}

std::string DepthEvaluationTable(const DepthEvaluation& evaluation) {
  std::ostringstream out;
  out << "align " << EnumName(evaluation.options.align, DepthAlignmentNames()) << ", valid 0 < gt"
      << (evaluation.options.max_depth > 0 ? " < " + ShortNumber(evaluation.options.max_depth) : "")
      << (evaluation.options.clip_pred > 0 ? ", prediction clipped at " + ShortNumber(evaluation.options.clip_pred)
                                           : "")
      << "\n";
  out << std::left << std::setw(24) << "sequence" << std::right << std::setw(10) << "abs_rel" << std::setw(10)
      << "sq_rel" << std::setw(10) << "rmse" << std::setw(10) << "log_rmse" << std::setw(9) << "d<1.25" << std::setw(9)
      << "d<1.25^2" << std::setw(9) << "d<1.25^3" << std::setw(12) << "scale" << std::setw(10) << "valid\n";
  auto row = [&](const std::string& name, const DepthMetrics& m, bool with_scale) {
    out << std::left << std::setw(24) << name << std::right << std::fixed << std::setprecision(5) << std::setw(10)
        << m.abs_rel << std::setw(10) << m.sq_rel << std::setw(10) << m.rmse << std::setw(10) << m.log_rmse
        << std::setprecision(4) << std::setw(9) << m.delta_1_25 << std::setw(9) << m.delta_1_25_2 << std::setw(9)
        << m.delta_1_25_3 << std::setprecision(5) << std::setw(12);
    if (with_scale) out << m.scale;
    else out << "-";
    out << std::setw(10) << m.num_valid << "\n";
  };
  for (const DepthMetrics& m : evaluation.sequences) row(m.name.empty() ? "(sequence)" : m.name, m, true);
  if (evaluation.sequences.size() > 1) row("weighted average", evaluation.average, false);
  return out.str();
}

}  // namespace rrr
