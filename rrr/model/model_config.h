// rrr/model/model_config: the architecture of a DA3 / R^3 network, as read from
// configs/model/*.yaml or a parity case's model.json (JSON is YAML; same schema):
//
//   family: da3 | r3 | da3_mono
//   backbone: {embed_dim, depth, num_heads, mlp_ratio, patch_size, pos_embed_grid, alt_start,
//              qknorm_start, rope_start, rope_freq, out_layers, block_norm_eps, final_norm_eps,
//              qk_norm_eps, cat_token}
//   head:     {features, out_channels, last_features, ray_branch}  (DualDPT; DPT for da3_mono)
//   camera:   {decoder: absolute | relative | none, encoder: {hidden, depth, num_heads}}
//
// da3_mono is the single-frame DPT network of the DA3-Metric and DA3-Mono checkpoints
// (rrr/model/mono_depth_network.h): alt_start / qknorm_start / rope_start -1, cat_token false,
// a DPT head with a sky head, no camera decoder (camera.decoder none).
//   weights_prefix: "model."
//
// Unknown keys and wrongly typed values are InputErrors naming the key (rrr/core/options);
// keys left out keep the DA3-Large defaults below. Nothing about a network is hard-coded
// elsewhere: widths, depths, grids and block roles all come from here.
#pragma once

#include <string>
#include <vector>

#include "rrr/core/options.h"
#include "rrr/model/dual_dpt_head.h"

namespace rrr {

struct BackboneOptions {
  int embed_dim = 1024;                         // token width C
  int depth = 24;                               // number of transformer blocks
  int num_heads = 16;                           // attention heads (head dim = C / heads)
  double mlp_ratio = 4.0;                       // MLP hidden width = int(C * mlp_ratio)
  int patch_size = 14;                          // pixels per patch side
  int pos_embed_grid = 37;                      // pos_embed holds 1 + grid^2 tokens
  int alt_start = 8;                            // camera token enters here; global = odd blocks >= alt_start;
                                                // -1: every block per frame, no camera token (DA3-Metric / Mono)
  int qknorm_start = 8;                         // q/k LayerNorm from this block on (-1: none)
  int rope_start = 8;                           // 2D RoPE from this block on (-1: none)
  double rope_freq = 100.0;                     // RoPE base frequency (<= 0: no RoPE)
  std::vector<int> out_layers{11, 15, 19, 23};  // blocks feeding the head, ascending
  double block_norm_eps = 1e-6;                 // norm1 / norm2 eps
  double final_norm_eps = 1e-5;                 // backbone final norm eps
  double qk_norm_eps = 1e-5;                    // q_norm / k_norm eps
  bool cat_token = true;                        // out-layer features [local | norm(x)] (2C); false: norm(x) (C)

  int head_dim() const { return embed_dim / num_heads; }
  int mlp_hidden() const { return static_cast<int>(embed_dim * mlp_ratio); }
  bool cross_frame() const { return alt_start >= 0; }  // has global blocks and the camera token
  bool IsGlobalBlock(int i) const { return cross_frame() && i >= alt_start && i % 2 == 1; }
  bool HasQkNorm(int i) const { return qknorm_start >= 0 && i >= qknorm_start; }
  bool HasRope(int i) const { return rope_freq > 0 && rope_start >= 0 && i >= rope_start; }
  int feature_dim() const { return cat_token ? 2 * embed_dim : embed_dim; }  // width of an out-layer feature
  int NumGlobalBlocks() const;
  void Visit(OptionVisitor& v);
  void Check() const;
};

// Pose conditioning (DA3's cam_enc); absent when hidden == 0.
struct CameraEncoderOptions {
  int hidden = 0;     // pose_branch hidden width (DA3-Large 512); 0 = no encoder
  int depth = 0;      // trunk blocks (DA3-Large 4)
  int num_heads = 0;  // trunk attention heads (DA3-Large 16)
  bool enabled() const { return hidden > 0; }
  void Visit(OptionVisitor& v);
  void Check() const;
};

// The camera decoder a network carries (camera.decoder: absolute, relative, none).
enum class CameraDecoderKind {
  kAbsolute,  // DA3's CameraDec: one absolute pose per view
  kRelative,  // R^3's CameraDecRel: the pair head's relative poses
  kNone,      // da3_mono: no camera decoder
};
const std::vector<std::string>& CameraDecoderKindNames();  // in enumerator order

// The network family (family: da3, r3, da3_mono).
enum class ModelFamily {
  kDa3,      // DepthAnything3Net + CameraDec
  kR3,       // the same with CameraDecRel
  kDa3Mono,  // per-frame backbone + DPT head with a sky head (DA3-Metric / Mono)
};
const std::vector<std::string>& ModelFamilyNames();  // in enumerator order
const std::string& ModelFamilyName(ModelFamily family);

struct CameraOptions {
  CameraDecoderKind decoder = CameraDecoderKind::kAbsolute;
  CameraEncoderOptions encoder;
  void Visit(OptionVisitor& v);
  void Check() const;
};

struct ModelConfig {
  ModelFamily family = ModelFamily::kDa3;
  BackboneOptions backbone;
  DualDptOptions head;  // features, out_channels, last_features, ray_branch
  CameraOptions camera;
  std::string weights_prefix = "model.";  // key prefix of the checkpoint files

  bool relative() const { return camera.decoder == CameraDecoderKind::kRelative; }
  bool mono() const { return family == ModelFamily::kDa3Mono; }
  void Visit(OptionVisitor& v);
  void Check() const;  // also fills the head's derived fields (dim_in, patch_size)
};

// Reads and checks a model config file (YAML or JSON); InputError naming file and key.
ModelConfig LoadModelConfig(const std::string& path);
// The same from YAML text; errors name `source`.
ModelConfig ParseModelConfig(const std::string& yaml_text, const std::string& source);

}  // namespace rrr
