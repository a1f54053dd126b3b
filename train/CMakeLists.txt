# rrr_train_core: the trainer's data-free parts -- losses and their targets, optimiser and
# schedules, checkpoints, c10d data parallelism. Depends on rrr_core, rrr_geometry and rrr_model
# (its LibTorch compatibility header); built in both RRR_MODULES variants.
rrr_add_library(rrr_train_core
  SOURCES
    losses.cpp
    pose_targets.cpp
    lr_schedule.cpp
    optimizer.cpp
    checkpoint.cpp
    distributed.cpp
  DEPS rrr_model rrr_geometry rrr_core ${TORCH_LIBRARIES})
target_precompile_headers(rrr_train_core PRIVATE <torch/torch.h>)
# Debian's libtorch is built with Gloo; its c10d Gloo header is guarded by this macro and needs the
# gloo headers of libgloo-dev (scripts/setup.sh). The NCCL process group header is guarded by
# USE_C10D_NCCL, which CUDA builds of LibTorch may not export.
set(rrr_distributed_definitions USE_C10D_GLOO)
if(RRR_WITH_CUDA)
  list(APPEND rrr_distributed_definitions RRR_WITH_CUDA)
endif()
if(RRR_WITH_NCCL)
  list(APPEND rrr_distributed_definitions RRR_WITH_NCCL USE_C10D_NCCL)
endif()
set_source_files_properties(distributed.cpp PROPERTIES COMPILE_DEFINITIONS "${rrr_distributed_definitions}")
if(NOT RRR_MODULES STREQUAL "all")
  return()
endif()
# rrr_train: the parts that read datasets -- the config schema (it names datasets of rrr_data's
# registry), clip batches, the metrics log and its plot.
rrr_add_library(rrr_train
  SOURCES
    metrics_log.cpp
    plot_log.cpp
    train_options.cpp
    clip_batch.cpp
  DEPS rrr_train_core rrr_data rrr_model rrr_geometry rrr_core ${TORCH_LIBRARIES}
  PRIVATE_DEPS nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
target_precompile_headers(rrr_train PRIVATE <torch/torch.h>)
# rrr_trainer: the training loop (`rrr train`), the depth teacher and the weight export -- the
# parts that need the network, so kept out of rrr_train.
rrr_add_library(rrr_trainer SOURCES export.cpp depth_teacher.cpp trainer.cpp memory_estimate.cpp DEPS rrr_train rrr_model rrr_data ${TORCH_LIBRARIES}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_precompile_headers(rrr_trainer PRIVATE <torch/torch.h>)
