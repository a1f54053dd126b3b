// rrr/model/torch_compat: every difference between the LibTorch versions rrr builds against,
// in one place.
//
// rrr builds on Debian 12's LibTorch 1.13 (CPU), Debian 13's 2.6 (CPU or CUDA) and the LibTorch
// of PyTorch 2.x wheels. The modules call the functions below instead of testing
// TORCH_VERSION_* themselves; a new version difference is one more entry here.
//  * autocast state: 2.4 replaced the per-backend calls (set_cpu_enabled, set_autocast_cpu_dtype,
//    ...) by ones taking a device type, and deprecated the old ones (newer wheels remove them);
//  * fused attention (at::scaled_dot_product_attention) exists from 2.0;
//  * optimiser state maps are keyed by the TensorImpl address printed as a string in 1.x, by the
//    address itself in 2.x;
//  * c10d's TCPStore gained a libuv back-end in 2.2 and made it the default in 2.4; builds without
//    libuv (Debian's) must ask for the classic one.
#pragma once

#include <c10/core/DeviceType.h>
#include <c10/core/ScalarType.h>
#include <torch/version.h>

#include <cstdint>
#include <sstream>
#include <string>
#include <type_traits>

// True when the LibTorch being compiled against is at least major.minor.
#define RRR_TORCH_AT_LEAST(major, minor) \
  (TORCH_VERSION_MAJOR > (major) || (TORCH_VERSION_MAJOR == (major) && TORCH_VERSION_MINOR >= (minor)))

namespace c10 {
struct TensorImpl;
}
namespace c10d {
class Backend;
class ProcessGroup;
}  // namespace c10d

namespace rrr::torch_compat {

// "MAJOR.MINOR.PATCH" of the LibTorch compiled against.
inline std::string TorchVersion() {
  return std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
         std::to_string(TORCH_VERSION_PATCH);
}

// at::scaled_dot_product_attention is available.
constexpr bool kHasFusedAttention = RRR_TORCH_AT_LEAST(2, 0);
// at::mkldnn_convolution computes a linear layer as a channels-last 1x1 convolution correctly
// (rrr/model/cpu_kernels.h). Checked on 1.13; on Debian 13's 2.6 (oneDNN 3.x) the same calls
// returned wrong values for some channel counts (301 x 96 -> 130: 1.5 % of the outputs off by up
// to 2) and stopped on a floating-point exception for others, so 2.x takes the split product.
constexpr bool kOneDnnLinearVerified = !RRR_TORCH_AT_LEAST(2, 0);
// c10d::TCPStoreOptions has the useLibUV switch.
constexpr bool kTcpStoreHasLibuvSwitch = RRR_TORCH_AT_LEAST(2, 2);

// Autocast state of one backend (c10::DeviceType::CPU or CUDA). Defined in torch_compat.cpp, so
// that the autocast header stays out of the callers.
bool AutocastEnabled(c10::DeviceType device);
void SetAutocastEnabled(c10::DeviceType device, bool enabled);
c10::ScalarType AutocastDtype(c10::DeviceType device);
void SetAutocastDtype(c10::DeviceType device, c10::ScalarType dtype);

// The CUDA caching allocator's peak of allocated bytes on GPU `device_index` since the last
// ResetCudaPeakMemory (or the start), and its reset. In a build without CUDA (RRR_WITH_CUDA, set for
// torch_compat.cpp when LibTorch has torch_cuda) the peak is -1 and the reset does nothing.
int64_t CudaPeakAllocatedBytes(int device_index);
void ResetCudaPeakMemory(int device_index);

// Whether CUDA fp32 matrix products and convolutions may use TF32 (10-bit mantissa) tensor cores.
// LibTorch lets cuDNN convolutions do so by default, which breaks fp32 parity at 2e-5; the strict
// fp32 paths (rrr forward, the parity suites) turn it off for their forward.
class ScopedStrictFloat32 {
 public:
  ScopedStrictFloat32();
  ~ScopedStrictFloat32();
  ScopedStrictFloat32(const ScopedStrictFloat32&) = delete;
  ScopedStrictFloat32& operator=(const ScopedStrictFloat32&) = delete;

 private:
  bool cublas_tf32_, cudnn_tf32_;
};

// The key of a parameter in an optimiser's state map (`Key` is the map's key type: std::string
// in LibTorch 1.x, void* in 2.x).
template <typename Key>
Key OptimizerStateKey(c10::TensorImpl* impl) {
  if constexpr (std::is_same_v<Key, std::string>) {
    std::ostringstream text;  // what c10::guts::to_string(impl) printed in 1.x
    text << static_cast<const void*>(impl);
    return text.str();
  } else {
    return static_cast<Key>(impl);
  }
}

// The base class of c10d's Gloo and NCCL process groups (c10d::Backend from 2.0, ProcessGroup in 1.x).
#if RRR_TORCH_AT_LEAST(2, 0)
using CollectiveGroup = c10d::Backend;
#else
using CollectiveGroup = c10d::ProcessGroup;
#endif

// Asks c10d's TCPStore for its classic socket back-end where it has the libuv switch: 2.4 made libuv
// the default, and builds without libuv (Debian's) then refuse to start a store.
template <typename TcpStoreOptions>
void UseClassicTcpStore(TcpStoreOptions& options) {
  if constexpr (kTcpStoreHasLibuvSwitch) options.useLibUV = false;
}

}  // namespace rrr::torch_compat
