# R^3 (KevinXu02/R3 r3.safetensors / r3_long.safetensors, configs/r3-large.yaml): the DA3-Large
# backbone with frame-causal global blocks, the same DualDPT head (its ray branch is computed by
# the official code but discarded) and the relative camera decoder CameraDecRel; no camera
# encoder. 372,623,698 parameters. The checkpoint prefix of the released files is not known; the
# loader also accepts model., net., module. and bare DA3 names.
family: r3
backbone:
  embed_dim: 1024
  depth: 24
  num_heads: 16
  mlp_ratio: 4.0
  patch_size: 14
  pos_embed_grid: 37
  alt_start: 8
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
  decoder: relative
weights_prefix: "da3."
