# A ViT-S-shaped R^3 for CPU work (the issue's benchmark config): embed 384, 12 blocks, 6 heads,
# camera token and cross-frame (frame-causal) blocks from 6 on (global blocks 7, 9, 11), the
# DA3-Small DualDPT head and the relative camera decoder. No public checkpoint has this shape:
# it is for tests, benchmarks and training from scratch.
family: r3
backbone:
  embed_dim: 384
  depth: 12
  num_heads: 6
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 37
  alt_start: 6
  qknorm_start: 6
  rope_start: 6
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
  decoder: relative
weights_prefix: "da3."
