// rrr/model/torch_compat: see torch_compat.h.
#include "rrr/model/torch_compat.h"

#include <ATen/Context.h>
#include <ATen/autocast_mode.h>
#if defined(RRR_WITH_CUDA)
#include <c10/cuda/CUDACachingAllocator.h>
#endif

namespace rrr::torch_compat {

#if RRR_TORCH_AT_LEAST(2, 4)

bool AutocastEnabled(c10::DeviceType device) { return at::autocast::is_autocast_enabled(device); }
void SetAutocastEnabled(c10::DeviceType device, bool enabled) { at::autocast::set_autocast_enabled(device, enabled); }
c10::ScalarType AutocastDtype(c10::DeviceType device) { return at::autocast::get_autocast_dtype(device); }
void SetAutocastDtype(c10::DeviceType device, c10::ScalarType dtype) {
  at::autocast::set_autocast_dtype(device, dtype);
}

#else  // 1.13 - 2.3: one call per backend; "gpu" / plain names are CUDA's

bool AutocastEnabled(c10::DeviceType device) {
  return device == c10::DeviceType::CPU ? at::autocast::is_cpu_enabled() : at::autocast::is_enabled();
}
void SetAutocastEnabled(c10::DeviceType device, bool enabled) {
  if (device == c10::DeviceType::CPU) {
    at::autocast::set_cpu_enabled(enabled);
  } else {
    at::autocast::set_enabled(enabled);
  }
}
c10::ScalarType AutocastDtype(c10::DeviceType device) {
  return device == c10::DeviceType::CPU ? at::autocast::get_autocast_cpu_dtype()
                                        : at::autocast::get_autocast_gpu_dtype();
}
void SetAutocastDtype(c10::DeviceType device, c10::ScalarType dtype) {
  if (device == c10::DeviceType::CPU) {
    at::autocast::set_autocast_cpu_dtype(dtype);
  } else {
    at::autocast::set_autocast_gpu_dtype(dtype);
  }
}

#endif

#if defined(RRR_WITH_CUDA)
int64_t CudaPeakAllocatedBytes(int device_index) {
  const auto stats = c10::cuda::CUDACachingAllocator::getDeviceStats(static_cast<c10::DeviceIndex>(device_index));
  return stats.allocated_bytes[0].peak;  // [0]: the aggregate over small and large pools
}
void ResetCudaPeakMemory(int device_index) {
  c10::cuda::CUDACachingAllocator::resetPeakStats(static_cast<c10::DeviceIndex>(device_index));
}
#else
int64_t CudaPeakAllocatedBytes(int) { return -1; }
void ResetCudaPeakMemory(int) {}
#endif

ScopedStrictFloat32::ScopedStrictFloat32()
    : cublas_tf32_(at::globalContext().allowTF32CuBLAS()), cudnn_tf32_(at::globalContext().allowTF32CuDNN()) {
  at::globalContext().setAllowTF32CuBLAS(false);
  at::globalContext().setAllowTF32CuDNN(false);
}
ScopedStrictFloat32::~ScopedStrictFloat32() {
  at::globalContext().setAllowTF32CuBLAS(cublas_tf32_);
  at::globalContext().setAllowTF32CuDNN(cudnn_tf32_);
}

}  // namespace rrr::torch_compat
