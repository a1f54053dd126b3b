# rrr_train: the two-stage trainer's parts -- losses and their targets, optimiser and schedules,
# checkpoints, c10d data parallelism, metrics log and its plot. Depends on rrr_core, rrr_geometry
# (and, through the trainer, on rrr_model and rrr_data).
rrr_add_library(rrr_train
  SOURCES
    losses.cpp
    pose_targets.cpp
  DEPS rrr_geometry rrr_core ${TORCH_LIBRARIES})
target_precompile_headers(rrr_train PRIVATE <torch/torch.h>)
