// rrr/model/cpu_kernels: oneDNN / row-split linear layers and query-tiled attention on the intra-op pool.
#include "rrr/model/cpu_kernels.h"

#include <ATen/ATen.h>
#include <ATen/Context.h>
#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>
#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <vector>

#include "rrr/core/error.h"
#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

// Below this many rows per thread a split product loses more to the smaller GEMM than it gains.
constexpr int64_t kMinRowsPerThread = 32;
// Below this many rows a oneDNN call costs more than it saves (and every new row count is a new
// oneDNN primitive: the pair head's few rows change with the context size).
constexpr int64_t kMinOneDnnRows = 16;

// Score elements of one attention tile (per buffer, per thread): 1 Mi floats, 4 MiB. Taller tiles
// amortise the packing of k and v inside each GEMM; this keeps a tile of a 16-frame r3_large
// context (15.6k keys) at 64 rows and a one-frame context (973 keys) at the 256-row cap.
constexpr int64_t kTileScoreElements = int64_t{1} << 20;
constexpr int64_t kMinTileRows = 16;
constexpr int64_t kMaxTileRows = 256;

bool CpuFloat(const torch::Tensor& t) { return t.defined() && t.device().is_cpu() && t.scalar_type() == torch::kFloat; }

thread_local int t_kernels_off = 0;  // live CpuInferenceKernelsOff on this thread

// The one condition of every kernel here: CPU float32 operands, no gradient to record, no CPU
// autocast, and no CpuInferenceKernelsOff on this thread.
bool InferenceOnCpuFloat(std::initializer_list<const torch::Tensor*> operands) {
  if (t_kernels_off != 0 || torch_compat::AutocastEnabled(c10::DeviceType::CPU)) return false;
  const bool grad = at::GradMode::is_enabled();
  for (const torch::Tensor* t : operands) {
    if (!CpuFloat(*t) || (grad && t->requires_grad())) return false;
  }
  return true;
}

std::atomic<CpuLinearKernel> g_linear{CpuLinearKernel::kOneDnn};

int ThreadsForSplit() { return at::in_parallel_region() ? 1 : at::get_num_threads(); }

// OpenMP workers do not inherit the caller's thread-local state (grad mode, inference mode,
// dispatch keys); each piece runs under the caller's.
template <class F>
void ParallelPieces(int64_t begin, int64_t end, int64_t grain, const F& piece) {
  const at::ThreadLocalState caller;
  at::parallel_for(begin, end, grain, [&](int64_t b, int64_t e) {
    const at::ThreadLocalStateGuard same_state(caller);
    piece(b, e);
  });
}

}  // namespace

void SetCpuLinearKernel(CpuLinearKernel kernel) { g_linear.store(kernel); }
CpuLinearKernel CurrentCpuLinearKernel() { return g_linear.load(); }

const char* CpuLinearKernelName(CpuLinearKernel kernel) {
  switch (kernel) {
    case CpuLinearKernel::kOneDnn: return "onednn";
    case CpuLinearKernel::kSplit: return "split";
    default: return "plain";
  }
}

CpuLinearKernel ParseCpuLinearKernel(const std::string& name, const std::string& field) {
  if (name == "onednn") return CpuLinearKernel::kOneDnn;
  if (name == "split") return CpuLinearKernel::kSplit;
  if (name == "plain") return CpuLinearKernel::kPlain;
  throw InputError("option", field, "unknown linear kernel '" + name + "'", "onednn, split or plain");
}

bool OneDnnAvailable() {
  static const bool available = torch_compat::kOneDnnLinearVerified && at::hasMKLDNN();
  return available && at::globalContext().userEnabledMkldnn();
}

CpuLinearKernel EffectiveCpuLinearKernel(int64_t rows) {
  const CpuLinearKernel kernel = g_linear.load();
  if (kernel != CpuLinearKernel::kOneDnn) return kernel;
  return OneDnnAvailable() && rows >= kMinOneDnnRows ? CpuLinearKernel::kOneDnn : CpuLinearKernel::kSplit;
}

CpuInferenceKernelsOff::CpuInferenceKernelsOff() { ++t_kernels_off; }
CpuInferenceKernelsOff::~CpuInferenceKernelsOff() { --t_kernels_off; }

bool CpuLinearApplies(const torch::Tensor& x, const torch::Tensor& weight) {
  return g_linear.load() != CpuLinearKernel::kPlain && InferenceOnCpuFloat({&x, &weight}) && x.dim() >= 1 &&
         weight.dim() == 2 && x.size(-1) == weight.size(1);
}

torch::Tensor CpuLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  const int64_t rows = x.numel() / std::max<int64_t>(1, x.size(-1));
  return EffectiveCpuLinearKernel(rows) == CpuLinearKernel::kOneDnn ? OneDnnLinear(x, weight, bias)
                                                                    : CpuSplitLinear(x, weight, bias);
}

torch::Tensor OneDnnLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  RRR_CHECK(OneDnnAvailable()) << "this LibTorch has no oneDNN (mkldnn)";
  const int64_t in = weight.size(1), out_features = weight.size(0);
  const torch::Tensor rows = x.reshape({-1, in}).contiguous();
  const int64_t m = rows.size(0);
  std::vector<int64_t> out_sizes = x.sizes().vec();
  out_sizes.back() = out_features;
  if (m == 0) return torch::empty(out_sizes, x.options());
  // (m, in) row-major is a channels-last (1, in, m, 1) image; the 1x1 convolution's channels-last
  // (1, out, m, 1) result is (m, out) row-major.
  const torch::Tensor image = rows.view({1, m, 1, in}).permute({0, 3, 1, 2});
  const torch::Tensor kernel = weight.contiguous().view({out_features, in, 1, 1});
  const c10::optional<at::Tensor> b = bias.defined() ? c10::optional<at::Tensor>(bias.contiguous()) : c10::nullopt;
  const torch::Tensor y = at::mkldnn_convolution(image, kernel, b, {0, 0}, {1, 1}, {1, 1}, 1);
  torch::Tensor result = y.permute({0, 2, 3, 1}).reshape({m, out_features});  // a view when channels-last
  return result.view(out_sizes);
}

torch::Tensor CpuSplitLinear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  const int64_t in = weight.size(1), out_features = weight.size(0);
  const torch::Tensor rows = x.reshape({-1, in});
  const int64_t m = rows.size(0);
  std::vector<int64_t> out_sizes = x.sizes().vec();
  out_sizes.back() = out_features;
  torch::Tensor out = torch::empty({m, out_features}, x.options());
  const torch::Tensor weight_t = weight.t();
  auto product = [&](int64_t begin, int64_t end) {
    torch::Tensor o = out.narrow(0, begin, end - begin);
    const torch::Tensor r = rows.narrow(0, begin, end - begin);
    if (bias.defined()) {
      at::addmm_out(o, bias, r, weight_t);
    } else {
      at::mm_out(o, r, weight_t);
    }
  };
  const int threads = ThreadsForSplit();
  if (threads <= 1 || m < 2 * kMinRowsPerThread) {
    product(0, m);
  } else {
    const int64_t pieces = std::min<int64_t>(threads, m / kMinRowsPerThread);
    ParallelPieces(0, m, (m + pieces - 1) / pieces, product);
  }
  return out.view(out_sizes);
}

bool CpuTiledAttentionApplies(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v) {
  return InferenceOnCpuFloat({&q, &k, &v}) && q.dim() == 3 && k.dim() == 3 && v.dim() == 3;
}

torch::Tensor CpuTiledAttention(const torch::Tensor& q, const torch::Tensor& k, const torch::Tensor& v,
                                const CausalFrames& causal) {
  const int64_t bh = q.size(0), lq = q.size(1), d = q.size(2), lk = k.size(1), dv = v.size(2);
  RRR_CHECK(k.size(0) == bh && v.size(0) == bh && k.size(2) == d && v.size(1) == lk)
      << "attention shapes q " << q.sizes() << " k " << k.sizes() << " v " << v.sizes();
  // Query segments and the keys each sees: one segment, or one per frame (block-sparse causal).
  struct Segment {
    int64_t start, rows, keys;
  };
  std::vector<Segment> segments;
  if (causal.tokens_per_frame > 0) {
    const int64_t n = causal.tokens_per_frame;
    RRR_CHECK(lq % n == 0) << lq << " queries are not whole frames of " << n << " tokens";
    for (int64_t f = 0; f < lq / n; ++f) segments.push_back({f * n, n, causal.context_tokens + (f + 1) * n});
    RRR_CHECK(segments.back().keys <= lk)
        << "frame-causal attention needs " << segments.back().keys << " keys, got " << lk;
  } else {
    segments.push_back({0, lq, lk});
  }
  int64_t max_keys = 1;
  for (const Segment& s : segments) max_keys = std::max(max_keys, s.keys);
  const int64_t tile_rows = std::clamp(kTileScoreElements / max_keys, kMinTileRows, kMaxTileRows);
  std::vector<Segment> tiles;  // (start, rows, keys) of every query tile of one head
  for (const Segment& s : segments) {
    for (int64_t r = 0; r < s.rows; r += tile_rows)
      tiles.push_back({s.start + r, std::min(tile_rows, s.rows - r), s.keys});
  }

  // The math path's rounding: q is scaled before the product, as (q * scale) k^T.
  const torch::Tensor scaled_q = q * (1.0 / std::sqrt(static_cast<double>(d)));
  torch::Tensor out = torch::empty({bh, lq, dv}, q.options());
  const int threads = ThreadsForSplit();
  const int64_t tile_elements = tile_rows * max_keys;
  const torch::Tensor scores = torch::empty({threads, tile_elements}, q.options());
  const torch::Tensor probs = torch::empty({threads, tile_elements}, q.options());
  const int64_t tiles_per_head = static_cast<int64_t>(tiles.size());
  // Items are head-major, so the static split of parallel_for gives each thread whole heads.
  ParallelPieces(0, bh * tiles_per_head, 1, [&](int64_t begin, int64_t end) {
    const int64_t t = std::min<int64_t>(at::get_thread_num(), threads - 1);
    const torch::Tensor score_buffer = scores[t], prob_buffer = probs[t];
    for (int64_t item = begin; item < end; ++item) {
      const int64_t head = item / tiles_per_head;
      const Segment& tile = tiles[item % tiles_per_head];
      torch::Tensor s = score_buffer.narrow(0, 0, tile.rows * tile.keys).view({tile.rows, tile.keys});
      torch::Tensor p = prob_buffer.narrow(0, 0, tile.rows * tile.keys).view({tile.rows, tile.keys});
      at::mm_out(s, scaled_q[head].narrow(0, tile.start, tile.rows), k[head].narrow(0, 0, tile.keys).t());
      at::_softmax_out(p, s, 1, false);
      torch::Tensor o = out[head].narrow(0, tile.start, tile.rows);
      at::mm_out(o, p, v[head].narrow(0, 0, tile.keys));
    }
  });
  return out;
}

}  // namespace rrr
