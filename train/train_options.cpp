// train/train_options: see train_options.h.
#include "train/train_options.h"

#include <cmath>
#include <filesystem>

#include "data_loaders/registry.h"
#include "rrr/core/error.h"

namespace rrr {
namespace {

// Runs a section's Check() and prefixes its field names with the section's dotted name.
template <typename T>
void CheckSection(const T& section, const std::string& prefix) {
  try {
    section.Check();
  } catch (const InputError& e) {
    throw InputError(e.source(), prefix + "." + e.location(), e.problem(), e.expected());
  }
}

// A relative root is taken under data_root (when set).
std::string ResolveRoot(const std::string& root, const std::string& data_root) {
  if (root.empty() || data_root.empty() || std::filesystem::path(root).is_absolute()) return root;
  return (std::filesystem::path(data_root) / root).string();
}

// The registry name and the root folder of one dataset; `prefix` names it in errors.
void CheckDataset(const DatasetOptions& dataset, const std::string& data_root, const std::string& prefix) {
  CheckSection(dataset, prefix);
  const std::string& name = dataset.name;
  const DatasetRegistry& registry = DatasetRegistry::Builtin();
  if (name.empty() || !registry.Contains(name)) {
    std::string names;
    for (const auto& n : registry.Names()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("option", prefix + ".name", "unknown dataset '" + name + "'", "one of: " + names);
  }
  if (name != "synthetic") {
    const std::string root = ResolveRoot(dataset.root, data_root);
    RequireOption(!root.empty(), prefix + ".root", "missing: dataset '" + name + "' needs its root folder",
                  "the folder holding the dataset");
    RequireOption(std::filesystem::is_directory(root), prefix + ".root", "'" + root + "' is not a directory",
                  "an existing folder");
  }
}

}  // namespace

void TrainDatasetEntry::Check() const {
  RequireOption(std::isfinite(weight) && weight > 0, "weight", "must be positive", "> 0");
  RequireOption(max_sequences >= 0, "max_sequences", "must not be negative", ">= 0 (0 = all)");
}

void TrainDepthTeacherOptions::Check() const {
  RequireOption(mask_quantile >= 0 && mask_quantile < 1, "mask_quantile", "out of range", "in [0, 1)");
}

void TrainDataOptions::Check() const {
  if (mixture.empty()) {
    CheckDataset(dataset, data_root, "dataset");
  } else {
    RequireOption(dataset.name.empty(), "dataset.name", "set together with data.mixture",
                  "either data.dataset or data.mixture");
    for (std::size_t i = 0; i < mixture.size(); ++i) {
      const std::string prefix = "mixture[" + std::to_string(i) + "]";
      CheckSection(mixture[i], prefix);
      CheckDataset(mixture[i].dataset, data_root, prefix);
    }
  }
  RequireOption(clips_per_batch >= 1, "clips_per_batch", "must be at least 1", ">= 1");
  RequireOption(views_min >= 2, "views_min", "must be at least 2 (pairs need two views)", ">= 2");
  RequireOption(views_max >= views_min, "views_max", "must not be below views_min", ">= views_min");
  RequireOption(views_max_late >= views_min, "views_max_late", "must not be below views_min", ">= views_min");
  RequireOption(curriculum_switch >= 0 && curriculum_switch <= 1, "curriculum_switch", "out of range", "in [0, 1]");
  RequireOption(reverse_probability >= 0 && reverse_probability <= 1, "reverse_probability", "out of range",
                "in [0, 1]");
  RequireOption(far_anchor_probability >= 0 && far_anchor_probability <= 1, "far_anchor_probability", "out of range",
                "in [0, 1]");
  RequireOption(far_anchor_probability == 0 || far_anchor_max_gap >= 1, "far_anchor_max_gap",
                "must be at least 1 when far_anchor_probability > 0", ">= 1");
  RequireOption(!strides.empty(), "strides", "empty", "at least one stride >= 1");
  for (const int stride : strides)
    RequireOption(stride >= 1, "strides", "holds " + std::to_string(stride), "strides >= 1");
  RequireOption(image_width >= 14 && image_width % 14 == 0, "image_width", "must be a positive multiple of 14",
                "14, 28, ...");
  RequireOption(image_height >= 14 && image_height % 14 == 0, "image_height", "must be a positive multiple of 14",
                "14, 28, ...");
  RequireOption(views_per_batch >= 0, "views_per_batch", "must not be negative", "0 (off) or a view budget");
  RequireOption(views_per_batch == 0 || (views_per_batch >= views_max_late && views_per_batch >= views_max),
                "views_per_batch", "is below the largest clip (views_max / views_max_late)",
                "at least max(views_max, views_max_late)");
  const ClipShapeMode mode = ParseClipShapeMode(shape, "shape");
  if (mode != ClipShapeMode::kFixed) {
    RequireOption(long_side >= 14 && long_side % 14 == 0 && long_side <= 4096, "long_side",
                  "must be a multiple of 14 in 14..4096", "14, 28, ..., e.g. 518");
  }
  if (mode == ClipShapeMode::kBuckets) {
    RequireOption(!aspect_ratios.empty(), "aspect_ratios", "empty with shape: buckets",
                  "at least one width / height ratio");
  }
  for (const double ratio : aspect_ratios) {
    RequireOption(ratio >= 0.1 && ratio <= 10.0, "aspect_ratios", "holds " + std::to_string(ratio),
                  "width / height ratios in [0.1, 10]");
  }
}

ClipShapeOptions TrainDataOptions::ShapeOptions() const {
  ClipShapeOptions o;
  o.mode = ParseClipShapeMode(shape, "data.shape");
  o.width = image_width;
  o.height = image_height;
  o.long_side = long_side;
  o.aspect_ratios = aspect_ratios;
  return o;
}

std::vector<TrainDatasetEntry> TrainDataOptions::Datasets() const {
  std::vector<TrainDatasetEntry> entries = mixture;
  if (entries.empty()) {
    entries.emplace_back();
    entries.back().dataset = dataset;
    entries.back().depth_target = depth_target;
  }
  for (TrainDatasetEntry& entry : entries) entry.dataset.root = ResolveRoot(entry.dataset.root, data_root);
  return entries;
}

bool TrainDataOptions::UsesDepthTeacher() const {
  for (const TrainDatasetEntry& entry : Datasets()) {
    if (entry.depth_target == DepthTarget::kTeacher) return true;
  }
  return false;
}

void TrainLossOptions::Check() const {
  RequireOption(alpha > 0 && std::isfinite(alpha), "alpha", "must be positive", "> 0");
  RequireOption(focal_weight >= 0, "focal_weight", "must not be negative", ">= 0");
  RequireOption(depth_weight >= 0, "depth_weight", "must not be negative", ">= 0");
  RequireOption(absolute_pose_weight >= 0 && std::isfinite(absolute_pose_weight), "absolute_pose_weight",
                "must not be negative", ">= 0");
  CheckSection(depth_teacher, "depth_teacher");
}

void TrainModelOptions::Check() const {
  RequireOption(std::filesystem::is_regular_file(config), "config", "model configuration '" + config + "' not found",
                "a configs/model/*.yaml file");
  RequireOption(!trainable.empty(), "trainable", "no trainable parameter pattern", "at least one regex");
  if (!init_checkpoint.empty()) {
    RequireOption(std::filesystem::is_regular_file(init_checkpoint), "init_checkpoint",
                  "'" + init_checkpoint + "' does not exist", "a safetensors file");
  }
}

void TrainLogOptions::Check() const { RequireOption(every >= 1, "every", "must be at least 1", ">= 1"); }

void TrainDistributedOptions::Check() const { RequireOption(bucket_mb > 0, "bucket_mb", "must be positive", "> 0"); }

void TrainOptions::Check() const {
  RequireOption(stage == 1 || stage == 2, "stage", "must be 1 or 2", "1 or 2");
  RequireOption(steps >= 1, "steps", "must be at least 1", ">= 1");
  RequireOption(seed >= 0, "seed", "must not be negative", ">= 0");
  RequireOneOf(device, {"cpu", "cuda"}, "device");
  RequireOption(threads >= 0 && threads <= 1024, "threads", "out of range", "0..1024 (0 = as the command line set)");
  CheckSection(model, "model");
  CheckSection(data, "data");
  CheckSection(loss, "loss");
  CheckSection(optimizer, "optimizer");
  CheckSection(checkpoint, "checkpoint");
  CheckSection(log, "log");
  CheckSection(distributed, "distributed");
  // A teacher's depth has a scale of its own, so it cannot be compared with targets in the unit s.
  RequireOption(!(loss.depth_weight > 0 && data.UsesDepthTeacher() &&
                  loss.depth_normalization == DepthNormalization::kSceneScale),
                "loss.depth_normalization", "scene_scale needs ground-truth depth, but a dataset has depth_target teacher",
                "frame_median");
  if (loss.depth_weight > 0 && data.UsesDepthTeacher()) {
    const TrainDepthTeacherOptions& teacher = loss.depth_teacher;
    RequireOption(!teacher.checkpoint.empty(), "loss.depth_teacher.checkpoint",
                  "missing: a dataset has depth_target teacher", "DA3 weights (safetensors)");
    RequireOption(std::filesystem::is_regular_file(teacher.checkpoint), "loss.depth_teacher.checkpoint",
                  "'" + teacher.checkpoint + "' does not exist", "a safetensors file");
    RequireOption(std::filesystem::is_regular_file(teacher.model_config), "loss.depth_teacher.model_config",
                  "model configuration '" + teacher.model_config + "' not found", "a configs/model/da3_*.yaml file");
  }
}

TrainOptions LoadTrainOptions(const std::string& path, const std::vector<std::string>& overrides) {
  TrainOptions options;
  ApplyYamlFile(VisitOf(options), path);
  ApplyOverrides(VisitOf(options), overrides);
  options.Check();
  return options;
}

}  // namespace rrr
