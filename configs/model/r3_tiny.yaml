# A tiny R^3 for CPU training from scratch on synthetic scenes (configs/train/tiny_synthetic.yaml)
# and the checkpoint bundled in models/: embed 128, 8 blocks, 4 heads, camera token and
# frame-causal global blocks from block 2 on (global blocks 3, 5, 7), a small DualDPT head without
# the ray branch, the relative camera decoder. About 2.5M parameters.
family: r3
backbone:
  embed_dim: 128
  depth: 8
  num_heads: 4
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 8
  alt_start: 2
  qknorm_start: 2
  rope_start: 2
  rope_freq: 100.0
  out_layers: [1, 3, 5, 7]
  block_norm_eps: 1.0e-6
  final_norm_eps: 1.0e-5
  qk_norm_eps: 1.0e-5
head:
  features: 32
  out_channels: [16, 32, 64, 64]
  last_features: 16
  ray_branch: false
camera:
  decoder: relative
weights_prefix: "da3."
