# DA3-Metric-Large (depth-anything/DA3METRIC-LARGE; DA3-Mono-Large has the same architecture):
# the official da3metric-large.yaml. DINOv2 ViT-L/14 whose 24 blocks all attend within a frame
# (no camera token, QK-norm or RoPE), out layers 4 / 11 / 17 / 23 as norm(x) features, and a DPT
# head with a sky head; no camera decoder. Its depth is canonical (metres at a 300-pixel focal
# length; rrr/model/mono_depth_network.h). Used by `rrr reconstruct --metric-checkpoint`.
# Key list of the released file's architecture: tests/data/parity/da3_metric_large_keys.tsv.
family: da3_mono
backbone:
  embed_dim: 1024
  depth: 24
  num_heads: 16
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 37
  alt_start: -1             # every block per frame
  qknorm_start: -1
  rope_start: -1
  rope_freq: 100.0
  cat_token: false          # features are norm(x), 1024 wide
  out_layers: [4, 11, 17, 23]
  block_norm_eps: 1.0e-6
  final_norm_eps: 1.0e-5
  qk_norm_eps: 1.0e-5
head:
  features: 256
  out_channels: [256, 512, 1024, 1024]
  last_features: 32
  ray_branch: false
camera:
  decoder: none
weights_prefix: "model."
