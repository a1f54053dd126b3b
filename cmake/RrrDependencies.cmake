# Third-party packages, found once here. Every one is a Debian 12 package installed by
# scripts/setup.sh; LibTorch may instead come from a PyTorch wheel
# (-DCMAKE_PREFIX_PATH="$(python3 -c 'import torch;print(torch.utils.cmake_prefix_path)')").
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
if(RRR_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# LibTorch: Debian 12's libtorch-dev (1.13, CPU) here, Debian 13's (2.6, CPU or CUDA), or a
# PyTorch 2.x wheel's LibTorch on GPU machines. Version differences live in
# rrr/model/torch_compat.h.
find_package(Torch REQUIRED)
# A CUDA LibTorch has the torch_cuda target; its NCCL process group header is present when it was
# built with NCCL. RRR_WITH_CUDA / RRR_WITH_NCCL go to the sources that place ranks and reduce.
set(RRR_WITH_CUDA OFF)
set(RRR_WITH_NCCL OFF)
if(TARGET torch_cuda)
  set(RRR_WITH_CUDA ON)
  find_file(RRR_NCCL_HEADER torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp PATHS ${TORCH_INCLUDE_DIRS} NO_DEFAULT_PATH)
  if(RRR_NCCL_HEADER)
    set(RRR_WITH_NCCL ON)
  endif()
endif()
message(STATUS "rrr: LibTorch ${Torch_VERSION}, CUDA ${RRR_WITH_CUDA}, NCCL ${RRR_WITH_NCCL}")
message(STATUS "rrr: modules ${RRR_MODULES}")
if(RRR_MODULES STREQUAL "all")
  find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
  find_package(HDF5 REQUIRED COMPONENTS C)
  find_package(libzip REQUIRED)
  find_package(Ceres REQUIRED)
  find_package(Open3D REQUIRED)
endif()

# Torch's exported flags carry -D_GLIBCXX_USE_CXX11_ABI and friends; keep them on the torch
# targets only (through the imported target), not globally.
