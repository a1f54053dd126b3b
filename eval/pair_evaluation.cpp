// eval/pair_evaluation: see pair_evaluation.h.
#include "eval/pair_evaluation.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/stream/pair_edge.h"  // Softplus, as the back-end ranks confidences
#include "rrr/reconstruct/reconstructor.h"
#include "train/clip_batch.h"
#include "train/pose_targets.h"

namespace rrr {
namespace {

Eigen::Matrix3d RotationOfXyzw(double x, double y, double z, double w) {
  Eigen::Quaterniond q(w, x, y, z);
  q.normalize();
  return q.toRotationMatrix();
}

}  // namespace

void PairEvaluationOptions::Check() const {
  RequireOption(!checkpoint.empty(), "checkpoint", "no checkpoint given", "an R^3 safetensors file");
  RequireOption(synthetic_seed >= 0 || !dataset.name.empty(), "dataset", "neither a dataset nor a synthetic seed",
                "--dataset NAME --root DIR, or --synthetic-seed S");
  RequireOption(sequences >= 0, "sequences", "must not be negative", ">= 0 (0 = all)");
  RequireOption(synthetic_seed < 0 || sequences >= 1, "sequences", "synthetic evaluation needs a count", ">= 1");
  RequireOption(synthetic_frames >= 0, "synthetic_frames", "must not be negative", ">= 0 (0 = one clip's span)");
  RequireOption(clips_per_sequence >= 1, "clips_per_sequence", "must be at least 1", ">= 1");
  RequireOption(views >= 2, "views", "a clip needs two frames to make a pair", ">= 2");
  RequireOption(stride >= 1, "stride", "must be at least 1", ">= 1");
  RequireOption((image_width == 0) == (image_height == 0), "image_size", "give both sides or neither", "WxH");
  RequireOption(image_width % 14 == 0 && image_height % 14 == 0 && image_width >= 0 && image_height >= 0, "image_size",
                "sides must be multiples of 14", "e.g. 518x392");
}

PairEvaluationResult EvaluatePairs(const PairEvaluationOptions& options) {
  options.Check();
  const auto start = std::chrono::steady_clock::now();
  PairEvaluationResult result;
  int width = options.image_width, height = options.image_height;
  if (width == 0 && !CheckpointInputSize(options.checkpoint, &width, &height)) {
    width = 518;  // R^3's 4:3 input
    height = 392;
  }
  result.image_width = width;
  result.image_height = height;
  result.reversed = options.reverse;

  DatasetOptions dataset_options = options.dataset;
  if (options.synthetic_seed >= 0) {
    const int frames =
        options.synthetic_frames > 0 ? options.synthetic_frames : std::max(24, options.views * options.stride + 1);
    dataset_options = DatasetOptions();
    dataset_options.name = "synthetic";
    dataset_options.params = {"scenes=" + std::to_string(options.sequences),
                              "seed=" + std::to_string(options.synthetic_seed), "width=" + std::to_string(width),
                              "height=" + std::to_string(height), "frames=" + std::to_string(frames)};
    dataset_options.params.insert(dataset_options.params.end(), options.synthetic_params.begin(),
                                  options.synthetic_params.end());
  }
  const DatasetPtr dataset = OpenDataset(dataset_options);
  std::vector<std::string> names = dataset->ListSequences();
  if (options.sequences > 0 && static_cast<int>(names.size()) > options.sequences) names.resize(options.sequences);
  if (names.empty())
    throw InputError(dataset_options.name, "sequences", "the dataset has no sequences", "at least one");

  // The reconstructor's loader: resolves the config, refuses absolute decoders, sets eval mode.
  const Da3Network network(LoadReconstructionNetwork(options.checkpoint, options.model_config, options.device));
  const torch::Device device(options.device);
  torch::NoGradGuard no_grad;

  const int span = (options.views - 1) * options.stride + 1;
  for (const std::string& name : names) {
    const SequencePtr sequence = dataset->OpenSequence(name);
    const int frames = static_cast<int>(sequence->size());
    if (frames < span) {
      RRR_LOG(kWarning) << name << ": " << frames << " frames, fewer than a clip's " << span << "; skipped";
      continue;
    }
    ++result.sequences;
    for (int c = 0; c < options.clips_per_sequence; ++c) {
      // Evenly spaced clip starts over the sequence, the first at frame 0.
      const int first = options.clips_per_sequence == 1 ? 0 : c * (frames - span) / (options.clips_per_sequence - 1);
      ClipRef ref;
      for (int v = 0; v < options.views; ++v)
        ref.frames.push_back(static_cast<std::size_t>(first + v * options.stride));
      if (options.reverse) std::reverse(ref.frames.begin(), ref.frames.end());  // as the training sampler does
      const ClipTensors clip = LoadClipTensors({sequence}, {ref}, options.views, width, height);
      NetworkForwardOptions forward;
      forward.attention = GlobalAttentionMode::kCausal;
      forward.compute_depth = false;  // poses only
      forward.compute_ray = false;
      forward.pairs = RelativePairSet::kCausal;
      const NetworkOutput out = network->forward(clip.images.to(device), forward);
      const RelativePoseTargets targets = MakeRelativePoseTargets(clip.cameras, {1.0}, torch::kDouble);
      const torch::Tensor t = out.relative.rel_t[0].to(torch::kCPU, torch::kDouble);
      const torch::Tensor q = out.relative.rel_q[0].to(torch::kCPU, torch::kDouble);
      const torch::Tensor cr = out.relative.rel_conf_r[0].to(torch::kCPU, torch::kDouble);
      const torch::Tensor ct = out.relative.rel_conf_t[0].to(torch::kCPU, torch::kDouble);
      auto ta = t.accessor<double, 3>(), qa = q.accessor<double, 3>();
      auto cra = cr.accessor<double, 2>(), cta = ct.accessor<double, 2>();
      const torch::Tensor target_t = targets.rel_t[0], target_q = targets.rel_q[0], target_valid = targets.valid[0];
      auto gt_t = target_t.accessor<double, 3>(), gt_q = target_q.accessor<double, 3>();
      auto valid = target_valid.accessor<bool, 2>();
      const size_t clip_first_pair = result.pairs.size();
      std::vector<double> predicted_length, true_length;
      for (int j = 1; j < options.views; ++j) {
        for (int i = 0; i < j; ++i) {
          if (!valid[i][j]) continue;
          predicted_length.push_back(Eigen::Vector3d(ta[i][j][0], ta[i][j][1], ta[i][j][2]).norm());
          true_length.push_back(Eigen::Vector3d(gt_t[i][j][0], gt_t[i][j][1], gt_t[i][j][2]).norm());
          const Eigen::Matrix3d pred_r = RotationOfXyzw(qa[i][j][0], qa[i][j][1], qa[i][j][2], qa[i][j][3]);
          const Eigen::Matrix3d gt_r = RotationOfXyzw(gt_q[i][j][0], gt_q[i][j][1], gt_q[i][j][2], gt_q[i][j][3]);
          PairErrorRecord rec;
          rec.rot_err_deg = RotationErrorDegrees(gt_r, pred_r);
          rec.identity_rot_err_deg = RotationErrorDegrees(gt_r, Eigen::Matrix3d::Identity());
          rec.trans_dir_err_deg = DirectionErrorDegrees(Eigen::Vector3d(gt_t[i][j][0], gt_t[i][j][1], gt_t[i][j][2]),
                                                        Eigen::Vector3d(ta[i][j][0], ta[i][j][1], ta[i][j][2]));
          rec.rot_conf = Softplus(cra[i][j]);
          rec.trans_conf = Softplus(cta[i][j]);
          result.pairs.push_back(rec);
        }
      }
      const std::vector<double> length_factors = ClipLengthFactors(predicted_length, true_length);
      const std::vector<double> constant_factors =
          ClipLengthFactors(std::vector<double>(true_length.size(), 1.0), true_length);
      for (size_t k = 0; k < length_factors.size(); ++k) {
        result.pairs[clip_first_pair + k].trans_length_factor = length_factors[k];
        result.pairs[clip_first_pair + k].constant_length_factor = constant_factors[k];
      }
      ++result.clips;
    }
  }
  if (result.pairs.empty()) {
    throw InputError(dataset_options.name, "sequences",
                     "no sequence is long enough for a clip of " + std::to_string(span) + " frames",
                     "fewer --views or a smaller --stride");
  }
  result.accuracy = SummarisePairErrors(result.pairs);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

std::string PairEvaluationJson(const PairEvaluationResult& r) {
  const PairAccuracy& a = r.accuracy;
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j;
  j["num_pairs"] = a.num_pairs;
  j["num_trans_pairs"] = a.num_trans_pairs;
  j["median_rot_err_deg"] = num(a.median_rot_err_deg);
  j["mean_rot_err_deg"] = num(a.mean_rot_err_deg);
  j["median_trans_dir_err_deg"] = num(a.median_trans_dir_err_deg);
  j["mean_trans_dir_err_deg"] = num(a.mean_trans_dir_err_deg);
  j["rra_5"] = num(a.rra_5);
  j["rra_15"] = num(a.rra_15);
  j["rra_30"] = num(a.rra_30);
  j["rta_5"] = num(a.rta_5);
  j["rta_15"] = num(a.rta_15);
  j["rta_30"] = num(a.rta_30);
  j["auc30"] = num(a.auc30);
  j["spearman_rot_conf_err"] = num(a.spearman_rot_conf_err);
  j["spearman_trans_conf_err"] = num(a.spearman_trans_conf_err);
  j["median_trans_length_factor"] = num(a.median_trans_length_factor);
  j["median_constant_length_factor"] = num(a.median_constant_length_factor);
  j["median_identity_rot_err_deg"] = num(a.median_identity_rot_err_deg);
  j["identity_rra_5"] = num(a.identity_rra_5);
  j["identity_rra_15"] = num(a.identity_rra_15);
  j["identity_rra_30"] = num(a.identity_rra_30);
  j["sequences"] = r.sequences;
  j["clips"] = r.clips;
  j["reversed"] = r.reversed;
  j["image_size"] = std::to_string(r.image_width) + "x" + std::to_string(r.image_height);
  j["seconds"] = r.seconds;
  return j.dump(2);
}

}  // namespace rrr
