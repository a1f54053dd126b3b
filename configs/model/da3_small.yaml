# DA3-Small (official configs/da3-small.yaml): DINOv2 ViT-S/14 (384 wide, 12 blocks, 6 heads),
# cross-frame blocks from 4 on, DualDPT with features 64 / out_channels [48, 96, 192, 384],
# absolute camera decoder and camera encoder (384 wide, 16 heads as in the official CameraEnc
# default). 34,299,463 parameters as built by the official code. A CPU-sized DA3.
family: da3
backbone:
  embed_dim: 384
  depth: 12
  num_heads: 6
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 37
  alt_start: 4
  qknorm_start: 4
  rope_start: 4
  rope_freq: 100.0
  out_layers: [5, 7, 9, 11]
  block_norm_eps: 1.0e-6
  final_norm_eps: 1.0e-5
  qk_norm_eps: 1.0e-5
head:
  features: 64
  out_channels: [48, 96, 192, 384]
  last_features: 32
  ray_branch: true
camera:
  decoder: absolute
  encoder:
    hidden: 192
    depth: 4
    num_heads: 16
weights_prefix: "model."
