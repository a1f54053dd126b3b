// rrr/model/forward_export: one network forward on a parity-case input file, written under the
// reference key names (what `rrr forward` runs).
//
// Inputs: `images` (DA3) or `images_imagenet_normalized` (R^3), (B, S, 3, H, W), plus
// `cond_extrinsics` / `cond_intrinsics` for pose conditioning. Outputs (data/parity/README.md):
//  * da3: depth, depth_conf, ray, ray_conf, extrinsics, intrinsics, pose_enc, camera_token,
//    feat_<L> per out layer, frame_tokens_pre_global, frame_tokens_block<alt_start>; with
//    `condition` also the posecond/ versions and posecond/cam_enc_tokens;
//  * r3: depth, depth_conf, cam_token, cam_token_projected, memory_select_feat, abs_pose_enc,
//    fov_hw, focal_xy and the pair outputs rel_* over all ordered pairs i != j.
// The attention mode (full | causal) applies to the global blocks. The forward runs on `device`
// (cpu, cuda, cuda:N), in fp32 or under bf16 autocast; outputs are written as fp32.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "rrr/model/network_modes.h"

namespace rrr {

struct ForwardExportOptions {
  std::string model_config;  // model.json / configs/model/*.yaml
  std::string weights;       // safetensors checkpoint
  std::string inputs;        // safetensors with the images (and conditioning poses)
  std::string out;           // safetensors to write
  GlobalAttentionMode attention = GlobalAttentionMode::kFull;
  bool condition = false;      // DA3: also run with cond_extrinsics / cond_intrinsics (posecond/ keys)
  int frames = 0;              // use only the first `frames` views (0 = all)
  std::string device = "cpu";  // cpu | cuda | cuda:N
  NetworkPrecision precision = NetworkPrecision::kFp32;
  void Check() const;
};

// Runs the forward and writes `out` atomically; returns the written (key, shape) list.
std::vector<std::pair<std::string, std::vector<int64_t>>> RunForwardExport(const ForwardExportOptions& options);

}  // namespace rrr
