// train/train_options: the training config schema (configs/train/*.yaml), through rrr/core/options.
//
// A config file sets any of these fields by dotted name; an unknown key, a value of the wrong type,
// an out-of-range value or a missing dataset root is an InputError naming the key, raised by
// LoadTrainOptions before anything is built or trained. Paper settings: configs/train/stage1_large.yaml,
// configs/train/stage2_large.yaml; a CPU config on synthetic scenes: configs/train/tiny_synthetic.yaml.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "data_loaders/clip_shape.h"
#include "data_loaders/dataset.h"
#include "rrr/core/options.h"
#include "train/checkpoint.h"
#include "train/optimizer.h"
#include "train/train_modes.h"

namespace rrr {

// One dataset of a training mixture: the dataset's fields (name, root, split, sequences, params),
// its share of the clips and where its depth supervision comes from.
struct TrainDatasetEntry {
  DatasetOptions dataset;
  double weight = 1.0;                                   // share of the training clips (relative to the other entries)
  DepthTarget depth_target = DepthTarget::kGroundTruth;  // ground_truth, or teacher (loss.depth_teacher's depth)
  int64_t max_sequences = 0;                             // read only the first N sequences (0 = all)

  TrainDatasetEntry() { dataset.split = "train"; }
  void Visit(OptionVisitor& v) {
    dataset.Visit(v);
    v.Field("max_sequences", max_sequences, "read only the first N sequences of the dataset (0 = all)");
    v.Field("weight", weight, "share of the training clips, relative to the other entries");
    v.EnumField("depth_target", depth_target, {"ground_truth", "teacher"},
                "depth supervision: ground_truth or teacher");
  }
  void Check() const;
};

struct TrainDataOptions {
  // Either one dataset (`dataset`, `depth_target`) or a mixture (`mixture`, one entry per dataset).
  DatasetOptions dataset;  // which dataset (registry name, root, split = train, reader params)
  DepthTarget depth_target = DepthTarget::kGroundTruth;  // depth supervision of `dataset`: ground_truth or teacher
  std::vector<TrainDatasetEntry> mixture;                // datasets sampled by weight (instead of `dataset`)
  std::string data_root;                                 // relative dataset roots are resolved against this folder
  int clips_per_batch = 1;  // clips in one micro-batch (global, split across ranks); see views_per_batch
  // Per-rank view budget of a micro-batch (the paper's dynamic batch): a micro-batch holds clips of
  // one shape and one sampled view count v, floor(views_per_batch / v) of them per rank. 0 = off
  // (clips_per_batch clips per micro-batch).
  int views_per_batch = 0;
  // Input shapes (data_loaders/clip_shape.h): fixed (image_width x image_height for every view),
  // buckets (the nearest of aspect_ratios at long_side), native (each clip's own aspect at long_side).
  std::string shape = "fixed";
  int long_side = 518;                // buckets / native: long side in pixels (multiple of 14)
  std::vector<double> aspect_ratios;  // buckets: width / height of each bucket, e.g. [1.333, 1.778, 0.75]
  int views_min = 4;                  // views per clip are drawn uniformly in [views_min, views_max]
  int views_max = 16;
  int views_max_late = 16;               // views_max after curriculum_switch (stage 2 of the paper: 32)
  double curriculum_switch = 0.5;        // fraction of the run after which views_max_late applies
  std::vector<int> strides = {1, 2, 3};  // temporal strides inside a clip, one drawn per clip
  double reverse_probability = 0.0;      // chance that a clip is played backwards (rrr option; 0 = never)
  double far_anchor_probability = 0.0;   // chance of a far first frame (stream-shaped clips; rrr option)
  int far_anchor_max_gap = 0;            // its largest gap in frames
  int image_width = 518;                 // network input size (multiples of 14)
  int image_height = 392;
  bool cache_views = false;  // keep every preprocessed view in memory (small / synthetic datasets)

  TrainDataOptions() { dataset.split = "train"; }
  void Visit(OptionVisitor& v) {
    v.Section("dataset", dataset, "the training dataset");
    v.EnumField("depth_target", depth_target, {"ground_truth", "teacher"},
                "depth supervision of data.dataset: ground_truth or teacher");
    v.SectionList("mixture", mixture, "datasets sampled by weight, instead of data.dataset");
    v.Field("data_root", data_root, "folder that relative dataset roots are resolved against");
    v.Field("clips_per_batch", clips_per_batch, "clips per micro-batch over all ranks (when views_per_batch is 0)");
    v.Field("views_per_batch", views_per_batch,
            "per-rank view budget of a micro-batch: clips of the drawn view count are packed up to it (0 = off)");
    v.Field("shape", shape, "input shapes: fixed (image_width x image_height), buckets (aspect_ratios) or native");
    v.Field("long_side", long_side, "buckets / native: long side of the input in pixels (multiple of 14)");
    v.Field("aspect_ratios", aspect_ratios, "buckets: width / height of each shape bucket");
    v.Field("views_min", views_min, "fewest views per clip");
    v.Field("views_max", views_max, "most views per clip (first part of the run)");
    v.Field("views_max_late", views_max_late, "most views per clip after curriculum_switch");
    v.Field("curriculum_switch", curriculum_switch, "fraction of the steps after which views_max_late applies");
    v.Field("strides", strides, "temporal strides inside a clip (frames s, s + k, s + 2k, ...), one drawn per clip");
    v.Field("reverse_probability", reverse_probability, "chance that a training clip is played backwards");
    v.Field("far_anchor_probability", far_anchor_probability,
            "chance that a clip starts with a frame 1..far_anchor_max_gap frames before the rest (stream-shaped)");
    v.Field("far_anchor_max_gap", far_anchor_max_gap, "largest gap in frames of a far first frame");
    v.Field("image_width", image_width, "input width in pixels (multiple of 14)");
    v.Field("image_height", image_height, "input height in pixels (multiple of 14)");
    v.Field("cache_views", cache_views, "keep preprocessed views in memory (datasets that fit in RAM)");
  }
  void Check() const;
  // The datasets of the run, roots resolved against data_root: the mixture's entries, or
  // `dataset` as one entry of weight 1.
  std::vector<TrainDatasetEntry> Datasets() const;
  // Whether any dataset takes its depth supervision from the teacher.
  bool UsesDepthTeacher() const;
  // The shape rule of shape / image_width / image_height / long_side / aspect_ratios.
  ClipShapeOptions ShapeOptions() const;
};

// The frozen DA3 depth teacher of real-world data (the paper's §3.4): its depth is the target and
// its confidence decides the supervised pixels (train/depth_teacher.h).
struct TrainDepthTeacherOptions {
  std::string checkpoint;      // DA3 weights (safetensors), e.g. DA3-Large
  std::string model_config;    // its configs/model/*.yaml (family da3)
  double mask_quantile = 0.3;  // per frame, pixels below this quantile of the teacher's confidence are left out

  void Visit(OptionVisitor& v) {
    v.Field("checkpoint", checkpoint, "teacher weights (DA3 safetensors)");
    v.Field("model_config", model_config, "teacher model configuration (configs/model/da3_*.yaml)");
    v.Field("mask_quantile", mask_quantile,
            "per-frame confidence quantile below which teacher pixels are not supervised");
  }
  void Check() const;
};

struct TrainLossOptions {
  SupervisedPairs pairs = SupervisedPairs::kCausal;  // supervised ordered pairs: causal (i < j) or all (i != j)
  double alpha = 0.2;                                // -alpha log c regulariser
  double focal_weight = 1.0;                         // weight of the L1 focal (fov) term
  double depth_weight = 1.0;                         // weight of the depth loss (0: no depth supervision)
  // Stage 2 only: weight of the stage-1 absolute-pose loss on the relative decoder's absolute branch
  // (fc_t / fc_qvec, whose token the pair head reads), trained alongside the pairs; 0 = off.
  double absolute_pose_weight = 0.0;
  SceneScaleSource scene_scale = SceneScaleSource::kClipMean;            // unit of the translation targets
  DepthNormalization depth_normalization = DepthNormalization::kFrameMedian;  // see train_modes.h
  TrainDepthTeacherOptions depth_teacher;  // used by datasets whose depth_target is teacher

  void Visit(OptionVisitor& v) {
    v.EnumField("pairs", pairs, {"causal", "all"}, "causal or all");
    v.Field("alpha", alpha, "confidence regulariser weight");
    v.Field("focal_weight", focal_weight, "weight of the focal term");
    v.Field("depth_weight", depth_weight, "weight of the depth loss");
    v.Field("absolute_pose_weight", absolute_pose_weight, "stage 2: weight of the auxiliary absolute-pose loss");
    v.EnumField("scene_scale", scene_scale, {"clip_mean", "first_frame"},
                "unit of translation targets: clip_mean (mean of per-frame median depths) or first_frame "
                "(median depth of the clip's first frame)");
    v.EnumField("depth_normalization", depth_normalization, {"frame_median", "scene_scale"},
                "depth loss: frame_median (paper: each map over its own median) or scene_scale (target over "
                "the scene scale, so depth shares the translations' unit)");
    v.Section("depth_teacher", depth_teacher, "frozen DA3 network whose depth supervises real-world datasets");
  }
  void Check() const;
};

struct TrainModelOptions {
  std::string config = "configs/model/r3_large.yaml";  // model configuration file (configs/model/)
  std::string init_checkpoint;  // weights to start from (DA3 for stage 1, the stage-1 export for stage 2)
  // Parameters that are trained (regexes on state-dict names); everything else is frozen.
  std::vector<std::string> trainable = {"^backbone\\.pretrained\\.blocks\\.(9|11|13|15|17|19|21|23)\\.",
                                        "^cam_dec\\.(rel_backbone|fc_rel_|fc_fov\\.)"};

  void Visit(OptionVisitor& v) {
    v.Field("config", config, "model configuration YAML (configs/model/*.yaml)");
    v.Field("init_checkpoint", init_checkpoint, "initial weights (safetensors)");
    v.Field("trainable", trainable, "regexes of the trained parameter names");
  }
  void Check() const;
};

struct TrainLogOptions {
  int64_t every = 10;    // optimiser steps between metrics-log records
  bool progress = true;  // print a progress line on the terminal

  void Visit(OptionVisitor& v) {
    v.Field("every", every, "steps between log records");
    v.Field("progress", progress, "print a progress line");
  }
  void Check() const;
};

struct TrainDistributedOptions {
  BackendChoice backend =
      BackendChoice::kAuto;  // c10d back-end: auto (NCCL for CUDA ranks when built in, else Gloo), nccl, gloo
  double bucket_mb = 25.0;   // gradient all-reduce bucket size

  void Visit(OptionVisitor& v) {
    v.EnumField("backend", backend, {"auto", "nccl", "gloo"},
                "c10d back-end: auto (nccl on CUDA when built in, gloo otherwise), nccl or gloo");
    v.Field("bucket_mb", bucket_mb, "all-reduce bucket size in MiB");
  }
  void Check() const;
};

struct TrainOptions {
  int stage = 2;                                     // 1: absolute-pose adaptation, 2: relative-pose head
  int64_t steps = 25000;                             // optimiser steps
  int64_t seed = 0;                                  // seeds the model init, the sampler and LibTorch's generator
  std::string device = "cpu";                        // cpu, or cuda (each rank on cuda:LOCAL_RANK)
  TrainPrecision precision = TrainPrecision::kFp32;  // network forward in fp32, or bf16 autocast (mixed precision)
  bool gradient_checkpointing = false;               // recompute each backbone block in the backward pass
  int threads = 0;  // intra-op CPU threads for the run; 0 = as the command line set them
  TrainModelOptions model;
  TrainDataOptions data;
  TrainLossOptions loss;
  OptimizerOptions optimizer;
  CheckpointOptions checkpoint;
  TrainLogOptions log;
  TrainDistributedOptions distributed;

  void Visit(OptionVisitor& v) {
    v.Field("stage", stage, "1 (absolute pose) or 2 (relative pose)");
    v.Field("steps", steps, "optimiser steps");
    v.Field("seed", seed, "random seed");
    v.Field("device", device, "cpu, or cuda (each rank on cuda:LOCAL_RANK)");
    v.EnumField("precision", precision, TrainPrecisionNames(),
                "fp32, or bf16: the network forward under bf16 autocast (losses stay fp32)");
    v.Field("gradient_checkpointing", gradient_checkpointing,
            "recompute each backbone block in the backward pass instead of keeping its activations");
    v.Field("threads", threads, "intra-op CPU threads (0 = rrr --threads / one per core)");
    v.Section("model", model);
    v.Section("data", data);
    v.Section("loss", loss);
    v.Section("optimizer", optimizer);
    v.Section("checkpoint", checkpoint);
    v.Section("log", log);
    v.Section("distributed", distributed);
  }
  // Validates every section; InputError locations are full dotted names ("data.dataset.root").
  void Check() const;
};

// Defaults, then the YAML file, then "name=value" overrides, then Check().
TrainOptions LoadTrainOptions(const std::string& path, const std::vector<std::string>& overrides = {});

}  // namespace rrr
