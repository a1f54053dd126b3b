// rrr/model/forward_export: `rrr forward` -- a forward on a fixture input, reference key names.
#include "rrr/model/forward_export.h"

#include <torch/torch.h>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/core/options.h"
#include "rrr/io/safetensors.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/mono_depth_network.h"
#include "rrr/model/pose_encoding.h"
#include "rrr/model/tensor_io.h"
#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

using Named = std::vector<std::pair<std::string, torch::Tensor>>;

torch::Device ParseForwardDevice(const std::string& device) {
  try {
    const torch::Device parsed(device);
    if (parsed.is_cpu() || parsed.is_cuda()) return parsed;
  } catch (const std::exception&) {
  }
  throw InputError("option", "--device", "is '" + device + "'", "cpu, cuda or cuda:N");
}

// Outputs as fp32 on the CPU (bf16 autocast leaves some in bf16), as the reference files hold them.
Named ToHostFloat(Named outputs) {
  for (auto& [name, t] : outputs) {
    t = t.to(torch::kCPU);
    if (t.is_floating_point() && t.scalar_type() != torch::kFloat32) t = t.to(torch::kFloat32);
  }
  return outputs;
}

torch::Tensor ReadInput(const SafetensorsReader& reader, const std::string& name, int64_t dims, int frames) {
  if (reader.Find(name) == nullptr) throw InputError(reader.path(), "tensor '" + name + "'", "missing");
  torch::Tensor t = LoadTensorF32(reader, name);
  if (t.dim() != dims) {
    throw InputError(reader.path(), "tensor '" + name + "'", "has " + std::to_string(t.dim()) + " dimensions",
                     std::to_string(dims));
  }
  if (frames > 0) {
    if (t.size(1) < frames) {
      throw InputError(reader.path(), "tensor '" + name + "'",
                       "holds " + std::to_string(t.size(1)) + " views, fewer than --frames " + std::to_string(frames));
    }
    t = t.narrow(1, 0, frames).contiguous();
  }
  return t;
}

void AddDa3Outputs(const NetworkOutput& o, const ModelConfig& config, const std::string& prefix, Named& out) {
  out.emplace_back(prefix + "depth", o.depth);
  out.emplace_back(prefix + "depth_conf", o.depth_conf);
  if (o.ray.defined()) {
    out.emplace_back(prefix + "ray", o.ray);
    out.emplace_back(prefix + "ray_conf", o.ray_conf);
  }
  out.emplace_back(prefix + "extrinsics", o.extrinsics);
  out.emplace_back(prefix + "intrinsics", o.intrinsics);
  out.emplace_back(prefix + "pose_enc", o.pose_enc);
  out.emplace_back(prefix + "camera_token", o.backbone.camera_token);
  if (!prefix.empty()) return;  // the conditioned run's references hold only the keys above
  for (size_t k = 0; k < o.backbone.features.size(); ++k) {
    out.emplace_back("feat_" + std::to_string(config.backbone.out_layers[k]), o.backbone.features[k]);
  }
  out.emplace_back("frame_tokens_pre_global", o.backbone.frame_tokens_pre_global);
  out.emplace_back("frame_tokens_block" + std::to_string(config.backbone.alt_start), o.backbone.frame_tokens_alt_start);
}

void AddR3Outputs(const NetworkOutput& o, int64_t img_h, int64_t img_w, Named& out) {
  const RelativeCameraOutput& r = o.relative;
  out.emplace_back("depth", o.depth);
  out.emplace_back("depth_conf", o.depth_conf);
  out.emplace_back("cam_token", o.backbone.camera_token);
  out.emplace_back("cam_token_projected", r.projected);
  out.emplace_back("memory_select_feat", o.backbone.memory_select_feat);
  out.emplace_back("abs_pose_enc", r.abs_pose_enc);
  out.emplace_back("fov_hw", r.fov_hw);
  out.emplace_back("focal_xy", FovToFocal(r.fov_hw, img_h, img_w));
  out.emplace_back("rel_t", r.rel_t);
  out.emplace_back("rel_q", r.rel_q);
  out.emplace_back("rel_fov", r.rel_fov);
  out.emplace_back("rel_conf_r", r.rel_conf_r);
  out.emplace_back("rel_conf_t", r.rel_conf_t);
  out.emplace_back("rel_conf", r.rel_conf);
  out.emplace_back("rel_mask", r.rel_mask.to(torch::kFloat32));
}

// da3_mono (DA3-Metric / Mono): one forward of the single-frame network on `images`.
Named MonoOutputs(const ForwardExportOptions& options, const ModelConfig& config) {
  if (options.condition) {
    throw InputError("option", "--condition", "needs a DA3 model with a camera encoder",
                     "family da3 with camera.encoder");
  }
  const torch::Device device = ParseForwardDevice(options.device);
  MonoDepthNetwork network(config, torch::TensorOptions().device(device));
  LoadCheckpoint(network, options.weights);
  network->eval();
  const SafetensorsReader inputs(options.inputs);
  const torch::Tensor images = ReadInput(inputs, "images", 5, options.frames).to(device);
  if (images.size(2) != 3) throw InputError(options.inputs, "images", "not 3 channels", "(B, S, 3, H, W)");
  c10::InferenceMode inference;
  const torch_compat::ScopedStrictFloat32 strict_fp32;
  const BfloatAutocast autocast(options.precision == NetworkPrecision::kBf16, device);
  const MonoDepthOutput o = network->forward(images);
  Named out;
  out.emplace_back("depth", o.depth);
  out.emplace_back("depth_head", o.depth_head);
  out.emplace_back("sky", o.sky);
  if (o.sky_depth.defined()) out.emplace_back("sky_max_depth", o.sky_depth.reshape({1}));
  for (size_t k = 0; k < o.backbone.features.size(); ++k) {
    out.emplace_back("feat_" + std::to_string(config.backbone.out_layers[k]), o.backbone.features[k]);
  }
  return ToHostFloat(std::move(out));
}

}  // namespace

void ForwardExportOptions::Check() const {
  RequireOption(!model_config.empty(), "--model-config", "is required", "a model config file");
  RequireOption(!weights.empty(), "--weights", "is required", "a safetensors checkpoint");
  RequireOption(!inputs.empty(), "--inputs", "is required", "a safetensors input file");
  RequireOption(!out.empty(), "--out", "is required", "an output path");
  RequireOption(frames >= 0, "--frames", "must be >= 0", "0 (all) or a view count");
  ParseForwardDevice(device);
}

std::vector<std::pair<std::string, std::vector<int64_t>>> RunForwardExport(const ForwardExportOptions& options) {
  options.Check();
  const ModelConfig config = LoadModelConfig(options.model_config);
  if (config.mono()) {
    const Named outputs = MonoOutputs(options, config);
    SaveTensors(options.out, outputs, {{"producer", "rrr forward"}, {"family", ModelFamilyName(config.family)}});
    std::vector<std::pair<std::string, std::vector<int64_t>>> written;
    for (const auto& [name, t] : outputs) written.emplace_back(name, t.sizes().vec());
    return written;
  }
  const torch::Device device = ParseForwardDevice(options.device);
  Da3Network network(config, torch::TensorOptions().device(device));
  LoadCheckpoint(network, options.weights);
  network->eval();

  const SafetensorsReader inputs(options.inputs);
  const bool r3 = config.family == ModelFamily::kR3;
  const torch::Tensor images =
      ReadInput(inputs, r3 ? "images_imagenet_normalized" : "images", 5, options.frames).to(device);
  if (images.size(2) != 3) throw InputError(options.inputs, "images", "not 3 channels", "(B, S, 3, H, W)");
  const int64_t img_h = images.size(3), img_w = images.size(4);
  if (options.condition && (r3 || !config.camera.encoder.enabled())) {
    throw InputError("option", "--condition", "needs a DA3 model with a camera encoder",
                     "family da3 with camera.encoder");
  }

  c10::InferenceMode inference;
  const torch_compat::ScopedStrictFloat32 strict_fp32;  // fp32 means fp32 on a GPU too (no TF32)
  const BfloatAutocast autocast(options.precision == NetworkPrecision::kBf16, device);
  NetworkForwardOptions fo;
  fo.attention = options.attention;
  fo.compute_ray = !r3;  // R^3 discards the ray branch; DA3's references hold it
  fo.pairs = RelativePairSet::kAll;
  Named outputs;
  const NetworkOutput o = network->forward(images, fo);
  if (r3) {
    AddR3Outputs(o, img_h, img_w, outputs);
  } else {
    AddDa3Outputs(o, config, "", outputs);
    if (options.condition) {
      NetworkForwardOptions cond = fo;
      cond.cond_extrinsics = ReadInput(inputs, "cond_extrinsics", 4, options.frames).to(device);
      cond.cond_intrinsics = ReadInput(inputs, "cond_intrinsics", 4, options.frames).to(device);
      const NetworkOutput c = network->forward(images, cond);
      outputs.emplace_back("posecond/cam_enc_tokens", c.cam_enc_tokens);
      AddDa3Outputs(c, config, "posecond/", outputs);
    }
  }
  outputs = ToHostFloat(std::move(outputs));
  SaveTensors(options.out, outputs,
              {{"producer", "rrr forward"},
               {"attention", EnumName(options.attention, GlobalAttentionModeNames())},
               {"condition", options.condition ? "true" : "false"},
               {"family", ModelFamilyName(config.family)},
               {"device", options.device},
               {"precision", EnumName(options.precision, NetworkPrecisionNames())}});
  std::vector<std::pair<std::string, std::vector<int64_t>>> written;
  for (const auto& [name, t] : outputs) written.emplace_back(name, t.sizes().vec());
  return written;
}

}  // namespace rrr
