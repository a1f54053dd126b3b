// rrr/model/da3_network: composition of the DA3 / R^3 network.
#include "rrr/model/da3_network.h"

#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/model/pose_encoding.h"

namespace rrr {

Da3NetworkImpl::Da3NetworkImpl(const ModelConfig& config, const torch::TensorOptions& to) : config_(config) {
  config_.Check();
  if (config_.mono()) {
    throw InputError("model config", "family", "da3_mono is the single-frame DPT network (MonoDepthNetwork)",
                     "da3 or r3 for Da3Network");
  }
  config_.head.dim_in = config_.backbone.feature_dim();
  config_.head.patch_size = config_.backbone.patch_size;
  backbone_ = register_module("backbone", Backbone(config_.backbone, to));
  head_ = register_module("head", DualDptHead(config_.head, to));
  CameraDecoderOptions dec;
  dec.dim_in = config_.backbone.feature_dim();  // the camera token is as wide as the features
  if (config_.relative()) {
    cam_dec_rel_ = register_module("cam_dec", CameraDecoderRelative(dec, to));
  } else {
    cam_dec_abs_ = register_module("cam_dec", CameraDecoder(dec, to));
  }
  if (config_.camera.encoder.enabled()) {
    cam_enc_ = register_module("cam_enc", CameraEncoder(config_.camera.encoder, config_.backbone.embed_dim, to));
  }
}

NetworkOutput Da3NetworkImpl::forward(const torch::Tensor& images, const NetworkForwardOptions& fo) const {
  const int64_t img_h = images.size(3), img_w = images.size(4);
  NetworkOutput out;
  BackboneForwardOptions bo;
  bo.attention = fo.attention;
  bo.reference_frame = fo.reference_frame;
  bo.cache = fo.cache;
  bo.frame_ids = fo.frame_ids;
  bo.commit_to_cache = fo.commit_to_cache;
  bo.checkpoint_blocks = fo.checkpoint_blocks;
  if (fo.cond_extrinsics.defined()) {
    if (!cam_enc_) {
      throw InputError("model", "camera.encoder", "pose conditioning needs a camera encoder",
                       "a config with camera.encoder and weights holding cam_enc.*");
    }
    out.cam_enc_tokens = cam_enc_->forward(fo.cond_extrinsics, fo.cond_intrinsics, img_h, img_w);
    bo.cam_tokens = out.cam_enc_tokens;
  }
  out.backbone = backbone_->forward(images, bo);

  if (fo.compute_depth) {
    const bool ray = fo.compute_ray && config_.head.ray_branch;
    DualDptOutput dense = head_->forward(out.backbone.features, img_h, img_w, ray);
    out.depth = dense.depth;
    out.depth_conf = dense.depth_conf;
    out.ray = dense.ray;
    out.ray_conf = dense.ray_conf;
  }

  if (fo.compute_camera) {
    if (cam_dec_abs_) {
      out.pose_enc = cam_dec_abs_->forward(out.backbone.camera_token).pose_enc;
      const DecodedCameras cams = DecodeCameraPoseEncoding(out.pose_enc, img_h, img_w);
      out.extrinsics = cams.cam_from_world;
      out.intrinsics = cams.intrinsics;
    } else if (fo.cache == nullptr) {
      out.relative = cam_dec_rel_->forward(out.backbone.camera_token, fo.pairs);
    } else {
      // Streaming step: the absolute (FoV) outputs of the new frames; edges are the caller's.
      out.relative.projected = cam_dec_rel_->Project(out.backbone.camera_token);
      out.relative.abs_pose_enc = cam_dec_rel_->PoseEncodingFromProjected(out.relative.projected);
      out.relative.fov_hw = out.relative.abs_pose_enc.slice(-1, 7, 9);
    }
  }
  return out;
}

}  // namespace rrr
