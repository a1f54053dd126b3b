# rrr_model: the DA3 / R^3 network in LibTorch (backbone, attention and KV cache, DualDPT,
# camera decoders, checkpoint loading). Depends on rrr_io and rrr_geometry.
rrr_add_library(rrr_model
  SOURCES
    tensor_io.cpp
    head_layers.cpp
    uv_position_embedding.cpp
    dpt_fusion.cpp
    dual_dpt_head.cpp
    dpt_head.cpp
    pose_encoding.cpp
    camera_decoder.cpp
    camera_decoder_relative.cpp
    parameter_summary.cpp
    model_config.cpp
    rotary_embedding_2d.cpp
    kv_cache.cpp
    attention.cpp
    transformer_block.cpp
    activation_checkpoint.cpp
    autocast.cpp
    torch_compat.cpp
    patch_embed.cpp
    position_embedding.cpp
    dino_backbone.cpp
    camera_encoder.cpp
    da3_network.cpp
    mono_depth_network.cpp
    checkpoint_loader.cpp
    forward_export.cpp
    compute_threads.cpp
    cpu_kernels.cpp
    weights_export.cpp
  DEPS rrr_io rrr_geometry ${TORCH_LIBRARIES} ${CMAKE_DL_LIBS})
target_precompile_headers(rrr_model PRIVATE <torch/torch.h>)
# at::parallel_for is a header template whose OpenMP backend is a `#pragma omp parallel`: without
# -fopenmp it silently runs on the calling thread alone. Only the CPU kernels use it. The OpenMP
# runtime is GCC's libgomp, the one Debian's LibTorch runs its own pool on (one pool, not two).
find_package(OpenMP REQUIRED COMPONENTS CXX)
set_source_files_properties(cpu_kernels.cpp PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}")
# The CUDA allocator's statistics (torch_compat.h) exist only in CUDA builds of LibTorch.
if(RRR_WITH_CUDA)
  set_source_files_properties(torch_compat.cpp PROPERTIES COMPILE_DEFINITIONS RRR_WITH_CUDA)
endif()
# The runtime library only: OpenMP::OpenMP_CXX would put -fopenmp on every consumer's compile line.
target_link_libraries(rrr_model PUBLIC ${OpenMP_CXX_LIBRARIES})
