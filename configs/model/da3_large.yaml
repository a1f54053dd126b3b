# DA3-Large (depth-anything/DA3-LARGE, DA3-LARGE-1.1): DINOv2 ViT-L/14 backbone with
# cross-frame blocks from 8 on, DualDPT head with the ray branch, absolute camera decoder and
# the pose-conditioning camera encoder. 410,941,767 parameters (643 state-dict entries, 637
# stored: the aux LayerNorm is tied). Schema: data/parity/README.md ("model.json"); every key
# is documented in rrr/model/model_config.h.
family: da3
backbone:
  embed_dim: 1024
  depth: 24
  num_heads: 16
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 37        # trained at 518 x 518: 1 cls + 37 x 37 position embeddings
  alt_start: 8              # camera token enters here; global blocks 9, 11, ..., 23
  qknorm_start: 8
  rope_start: 8
  rope_freq: 100.0
  out_layers: [11, 15, 19, 23]
  block_norm_eps: 1.0e-6
  final_norm_eps: 1.0e-5
  qk_norm_eps: 1.0e-5
head:
  features: 256
  out_channels: [256, 512, 1024, 1024]
  last_features: 32
  ray_branch: true
camera:
  decoder: absolute
  encoder:
    hidden: 512
    depth: 4
    num_heads: 16
weights_prefix: "model."
