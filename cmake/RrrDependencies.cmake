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

# LibTorch: Debian's libtorch-dev (1.13, CPU) here; a PyTorch 2.x wheel's LibTorch on GPU
# machines. Code guards 2.x-only calls with TORCH_VERSION_MAJOR.
find_package(Torch REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(libzip REQUIRED)
find_package(Ceres REQUIRED)
find_package(Open3D REQUIRED)

# Torch's exported flags carry -D_GLIBCXX_USE_CXX11_ABI and friends; keep them on the torch
# targets only (through the imported target), not globally.
