// rrr/model/cpu_kernels: the network's two hot products on the CPU, on both cores with one thread
// pool, and on the CPU's widest vector unit.
//
// Why: OpenBLAS keeps its own pthread pool beside LibTorch's OpenMP pool, and the two spin against
// each other on a 2-core machine (rrr/model/compute_threads.h), so rrr runs OpenBLAS at one thread.
// A plain torch::linear or torch::bmm then uses one core. Two ways around that:
//  * oneDNN (LibTorch's mkldnn, on the OpenMP pool): a linear layer is a 1x1 convolution of the
//    rows of x seen as a channels-last (1, in, rows, 1) image, whose channels-last output is the
//    (rows, out) result -- no copy either way. oneDNN picks its kernels by the CPU (AVX-512 where
//    there is one), while OpenBLAS's are whatever the machine or OPENBLAS_CORETYPE chose; on the
//    2-core AVX-512 development machine held to OpenBLAS's Haswell kernels, oneDNN's 1x1 products
//    ran at 260-400 GFLOP/s against OpenBLAS's 100-200.
//  * splitting over the OpenMP pool -- rows of a linear layer, (head, query tile) items of
//    attention -- with each piece calling the single-threaded BLAS: both cores, one pool.
//
// Attention is tiled over queries: a tile of query rows gets its scores against every visible key
// in a per-thread buffer that is allocated once per call and reused for every tile, then softmax
// and the product with v. The tile's height is chosen so that its score rows stay about cache-sized
// (kTileScoreElements). Softmax runs over a complete row of keys, so the result is the math path's
// (same products, same softmax), with no online rescaling; memory is O(threads x tile x keys)
// instead of O(heads x queries x keys). Frame-causal attention is block-sparse: a tile of frame f's
// queries is multiplied with the key prefix of the frames <= f only.
//
// Both apply to CPU float32 tensors when no gradient is needed (inference, evaluation, the
// teacher); everything else (autograd, bf16 autocast, CUDA) takes the LibTorch ops.
#pragma once

#include <torch/types.h>

#include <cstdint>
#include <string>

namespace rrr {

// How LinearLayer multiplies on the CPU in inference: kOneDnn (default; where OneDnnAvailable()
// is false, or for fewer than kMinOneDnnRows rows, kSplit), kSplit (rows over the intra-op threads,
// single-threaded BLAS in each), kPlain (one torch::linear). Benchmarks and tests switch it.
enum class CpuLinearKernel { kOneDnn, kSplit, kPlain };
void SetCpuLinearKernel(CpuLinearKernel kernel);
CpuLinearKernel CurrentCpuLinearKernel();
const char* CpuLinearKernelName(CpuLinearKernel kernel);
// "onednn", "split" or "plain"; InputError naming `field` otherwise.
CpuLinearKernel ParseCpuLinearKernel(const std::string& name, const std::string& field);
// The kernel CpuLinear takes for `rows` rows of input (after the fall-backs above).
CpuLinearKernel EffectiveCpuLinearKernel(int64_t rows);
// Whether oneDNN is compiled into this LibTorch and enabled, and its 1x1 convolution is a correct
// linear layer on this LibTorch version (torch_compat::kOneDnnLinearVerified: 1.x; on 2.x linear
// layers take kSplit).
bool OneDnnAvailable();

// Whether x @ w^T + b may take CpuLinear (kernel not kPlain, CPU float32, no autograd, no CPU
// autocast).
bool CpuLinearApplies(const torch::Tensor& x, const torch::Tensor& weight);
// torch::linear(x, weight, bias) by EffectiveCpuLinearKernel. Requires CpuLinearApplies.
torch::Tensor CpuLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);
// The two ways explicitly (tests): rows split over the intra-op threads; oneDNN's 1x1 convolution
// (requires OneDnnAvailable()).
torch::Tensor CpuSplitLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);
torch::Tensor OneDnnLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

// While one is alive on a thread, CpuLinearApplies and CpuTiledAttentionApplies are false there: a
// gradient-free forward that must equal an autograd one to the last bit (the first pass of
// activation checkpointing) takes LibTorch's ops.
class CpuInferenceKernelsOff {
 public:
  CpuInferenceKernelsOff();
  ~CpuInferenceKernelsOff();
  CpuInferenceKernelsOff(const CpuInferenceKernelsOff&) = delete;
  CpuInferenceKernelsOff& operator=(const CpuInferenceKernelsOff&) = delete;
};

// Whether q, k, v may take the tiled CPU attention (CPU float32, no autograd).
bool CpuTiledAttentionApplies(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v);

// Frame-causal structure of the queries: query row r belongs to frame r / tokens_per_frame and
// sees the first context_tokens + (frame + 1) * tokens_per_frame keys. tokens_per_frame == 0:
// every query sees every key.
struct CausalFrames {
  int64_t tokens_per_frame = 0;
  int64_t context_tokens = 0;
};

// softmax(q k^T / sqrt(d)) v for q (BH, Lq, d), k / v (BH, Lk, d) (strided views allowed, last
// dimension contiguous), tiled over queries and spread over the intra-op threads.
torch::Tensor CpuTiledAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const CausalFrames& causal = {});

}  // namespace rrr
