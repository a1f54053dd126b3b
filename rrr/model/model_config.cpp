// rrr/model/model_config: parsing and validation of the network architecture.
#include "rrr/model/model_config.h"

#include <algorithm>

#include "rrr/core/enum_names.h"
#include "rrr/core/error.h"

namespace rrr {

int BackboneOptions::NumGlobalBlocks() const {
  int n = 0;
  for (int i = 0; i < depth; ++i) n += IsGlobalBlock(i) ? 1 : 0;
  return n;
}

void BackboneOptions::Visit(OptionVisitor& v) {
  v.Field("embed_dim", embed_dim, "token width");
  v.Field("depth", depth, "number of transformer blocks");
  v.Field("num_heads", num_heads, "attention heads");
  v.Field("mlp_ratio", mlp_ratio, "MLP hidden width / embed_dim");
  v.Field("patch_size", patch_size, "pixels per patch side");
  v.Field("pos_embed_grid", pos_embed_grid, "side of the stored position-embedding grid");
  v.Field("alt_start", alt_start,
          "first block with the camera token; global blocks are odd blocks >= it (-1: none, every block per frame)");
  v.Field("qknorm_start", qknorm_start, "first block with q/k LayerNorm (-1: none)");
  v.Field("rope_start", rope_start, "first block with 2D RoPE (-1: none)");
  v.Field("rope_freq", rope_freq, "RoPE base frequency");
  v.Field("out_layers", out_layers, "blocks whose outputs feed the head");
  v.Field("block_norm_eps", block_norm_eps, "norm1/norm2 LayerNorm eps");
  v.Field("final_norm_eps", final_norm_eps, "final LayerNorm eps");
  v.Field("qk_norm_eps", qk_norm_eps, "q/k LayerNorm eps");
  v.Field("cat_token", cat_token, "out-layer features are [local | norm(x)] (false: norm(x) alone)");
}

void BackboneOptions::Check() const {
  RequireOption(embed_dim > 0, "backbone.embed_dim", "must be positive", "> 0");
  RequireOption(num_heads > 0 && embed_dim % num_heads == 0, "backbone.num_heads", "must divide embed_dim",
                "a divisor of embed_dim");
  RequireOption(head_dim() % 4 == 0, "backbone.num_heads", "head dim must be a multiple of 4 (2D RoPE)",
                "embed_dim / num_heads divisible by 4");
  RequireOption(depth > 0, "backbone.depth", "must be positive", "> 0");
  RequireOption(mlp_ratio > 0 && mlp_hidden() > 0, "backbone.mlp_ratio", "must be positive", "> 0");
  RequireOption(patch_size > 0, "backbone.patch_size", "must be positive", "> 0");
  RequireOption(pos_embed_grid > 0, "backbone.pos_embed_grid", "must be positive", "> 0");
  RequireOption(alt_start == -1 || (alt_start >= 1 && alt_start < depth), "backbone.alt_start", "out of range",
                "-1 (no cross-frame blocks) or 1 <= alt_start < depth");
  RequireOption(qknorm_start >= -1, "backbone.qknorm_start", "must be >= -1", "-1 (none) or a block index");
  RequireOption(rope_start >= -1, "backbone.rope_start", "must be >= -1", "-1 (none) or a block index");
  RequireOption(!out_layers.empty(), "backbone.out_layers", "is empty", "block indices");
  for (size_t k = 0; k < out_layers.size(); ++k) {
    RequireOption(out_layers[k] >= 0 && out_layers[k] < depth, "backbone.out_layers",
                  "index " + std::to_string(out_layers[k]) + " out of range", "0 <= index < depth");
    RequireOption(k == 0 || out_layers[k] > out_layers[k - 1], "backbone.out_layers", "not strictly ascending",
                  "ascending block indices");
  }
  RequireOption(block_norm_eps > 0, "backbone.block_norm_eps", "must be positive", "> 0");
  RequireOption(final_norm_eps > 0, "backbone.final_norm_eps", "must be positive", "> 0");
  RequireOption(qk_norm_eps > 0, "backbone.qk_norm_eps", "must be positive", "> 0");
}

void CameraEncoderOptions::Visit(OptionVisitor& v) {
  v.Field("hidden", hidden, "pose_branch hidden width (0 = no camera encoder)");
  v.Field("depth", depth, "trunk blocks");
  v.Field("num_heads", num_heads, "trunk attention heads");
}

void CameraEncoderOptions::Check() const {
  if (!enabled()) return;
  RequireOption(depth > 0, "camera.encoder.depth", "must be positive", "> 0");
  RequireOption(num_heads > 0, "camera.encoder.num_heads", "must be positive", "> 0");
}

const std::vector<std::string>& CameraDecoderKindNames() {
  static const std::vector<std::string> names = {"absolute", "relative", "none"};
  return names;
}

const std::vector<std::string>& ModelFamilyNames() {
  static const std::vector<std::string> names = {"da3", "r3", "da3_mono"};
  return names;
}

const std::string& ModelFamilyName(ModelFamily family) { return EnumName(family, ModelFamilyNames()); }

void CameraOptions::Visit(OptionVisitor& v) {
  v.EnumField("decoder", decoder, CameraDecoderKindNames(),
              "absolute (DA3 CameraDec), relative (R^3 CameraDecRel) or none (da3_mono)");
  v.Section("encoder", encoder, "pose-conditioning camera encoder (DA3 only)");
}

void CameraOptions::Check() const { encoder.Check(); }

void ModelConfig::Visit(OptionVisitor& v) {
  v.EnumField("family", family, ModelFamilyNames(),
              "da3 (DepthAnything3Net + CameraDec), r3 (+ CameraDecRel) or da3_mono (DPT head, DA3-Metric / Mono)");
  v.Section("backbone", backbone, "DINOv2 backbone");
  v.Section("head", head, "DualDPT head (DPT for da3_mono)");
  v.Section("camera", camera, "camera decoder / encoder");
  v.Field("weights_prefix", weights_prefix, "key prefix of the checkpoint files");
}

void ModelConfig::Check() const {
  backbone.Check();
  camera.Check();
  const CameraDecoderKind fitting_decoder = family == ModelFamily::kR3    ? CameraDecoderKind::kRelative
                                            : family == ModelFamily::kDa3 ? CameraDecoderKind::kAbsolute
                                                                          : CameraDecoderKind::kNone;
  RequireOption(camera.decoder == fitting_decoder, "camera.decoder",
                "family " + ModelFamilyName(family) + " does not fit decoder " +
                    EnumName(camera.decoder, CameraDecoderKindNames()),
                "da3 with absolute, r3 with relative, da3_mono with none");
  if (mono()) {
    RequireOption(!backbone.cross_frame(), "backbone.alt_start", "da3_mono networks have no cross-frame blocks", "-1");
    RequireOption(!head.ray_branch, "head.ray_branch", "the DPT head of da3_mono has no ray branch", "false");
  } else {
    RequireOption(backbone.cross_frame(), "backbone.alt_start",
                  "family " + ModelFamilyName(family) + " needs the camera token and global blocks",
                  "1 <= alt_start < depth");
  }
  RequireOption(!(family != ModelFamily::kDa3 && camera.encoder.enabled()), "camera.encoder",
                "only da3 networks have a camera encoder", "no encoder section for family " + ModelFamilyName(family));
  RequireOption(camera.encoder.num_heads == 0 || backbone.embed_dim % camera.encoder.num_heads == 0,
                "camera.encoder.num_heads", "must divide embed_dim", "a divisor of embed_dim");
  RequireOption(backbone.out_layers.size() == 4, "backbone.out_layers", "the DPT heads take exactly four out layers",
                "4 block indices");
  DualDptOptions head_check = head;
  head_check.dim_in = backbone.feature_dim();
  head_check.patch_size = backbone.patch_size;
  head_check.Check();
}

namespace {

ModelConfig FinishModelConfig(ModelConfig config, const std::string& source) {
  try {
    config.Check();
  } catch (const InputError& e) {  // name the file, not just the option
    throw InputError(source, e.location(), e.problem(), e.expected());
  }
  config.head.dim_in = config.backbone.feature_dim();
  config.head.patch_size = config.backbone.patch_size;
  return config;
}

}  // namespace

ModelConfig LoadModelConfig(const std::string& path) {
  ModelConfig config;
  ApplyYamlFile(VisitOf(config), path);
  return FinishModelConfig(config, path);
}

ModelConfig ParseModelConfig(const std::string& yaml_text, const std::string& source) {
  ModelConfig config;
  ApplyYamlText(VisitOf(config), yaml_text, source);
  return FinishModelConfig(config, source);
}

}  // namespace rrr
