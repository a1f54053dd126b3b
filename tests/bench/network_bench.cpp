// tests/bench/network_bench: speed of the DA3 / R^3 network on this machine.
//
// For one model config and image size it measures
//  * the matrix-multiply peak of this machine (best of a few large torch::mm on every core), the
//    yardstick, and oneDNN's (the product the linear layers take, cpu_kernels.h);
//  * streaming: frames pushed one at a time through the per-global-block KV cache ("all" cache
//    mode: frame f attends to frames 0..f), each step = backbone step + depth head (ray branch
//    skipped unless --ray; R^3 discards it) + relative pose edges from every cached frame;
//    per-step latency, analytic FLOPs, achieved GFLOP/s and the KV bytes held;
//  * a whole-clip frame-causal forward of S frames (with and without the ray branch), each run twice:
//    the first call first-touches its buffers, the second (reported) is the steady state;
//  * the process's peak resident memory.
// Weights are random (values do not change the work done). FLOPs are counted analytically:
// 2 * multiply-adds of every matmul (linear layers, attention q k^T and a v) and convolution
// (incl. transposed); element-wise work is not counted. Output: a table, and --json FILE.
// --write-checkpoint FILE saves the random network as a release checkpoint (with its config and
// the image size), so that `rrr reconstruct` can run the very network timed here. A da3_mono config
// (configs/model/da3_metric_large.yaml) times the metric-depth network's single-frame forward.
// --device cuda runs it all on a GPU (each timing waits for the GPU's queue; the yardstick is the
// GPU's own product; the CUDA allocator's peak memory is reported) and --precision bf16 under
// autocast, as a GPU deployment runs.
#include <sys/resource.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "rrr/core/process_memory.h"
#include "rrr/model/attention.h"
#include "rrr/model/autocast.h"
#include "rrr/model/compute_threads.h"
#include "rrr/model/cpu_kernels.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/kv_cache.h"
#include "rrr/model/model_config.h"
#include "rrr/model/mono_depth_network.h"
#include "rrr/model/torch_compat.h"
#include "rrr/model/weights_export.h"

namespace rrr {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double PeakRssGb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024.0 / 1024.0;  // ru_maxrss is in KiB on Linux
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Waits for the device's queued work (a GPU runs asynchronously; timings must include it).
void Sync(const torch::Device& device) {
  if (device.is_cuda()) torch::cuda::synchronize(device.index());
}

// Best-of-`repeats` GFLOP/s of an n x n x n matrix product of `dtype` on `device`.
double MatmulPeakGflops(int64_t n, int repeats, const torch::Device& device = torch::kCPU,
                        torch::ScalarType dtype = torch::kFloat) {
  torch::NoGradGuard no_grad;
  const auto options = torch::TensorOptions().device(device).dtype(dtype);
  const torch::Tensor a = torch::randn({n, n}, options), b = torch::randn({n, n}, options);
  torch::Tensor c = torch::mm(a, b);  // warm-up (and first touch of c)
  Sync(device);
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    torch::mm_out(c, a, b);
    Sync(device);
    best = std::min(best, Seconds(t0, Clock::now()));
  }
  return 2.0 * n * n * n / best / 1e9;
}

// The same for oneDNN's product (OneDnnLinear, a 1x1 convolution) on the intra-op pool: the
// yardstick of the layers that take it, which may use wider vector units than OpenBLAS's kernels.
double OneDnnPeakGflops(int64_t n, int repeats) {
  if (!OneDnnAvailable()) return 0.0;
  torch::NoGradGuard no_grad;
  const torch::Tensor a = torch::randn({n, n}), b = torch::randn({n, n});
  (void)OneDnnLinear(a, b, torch::Tensor());  // warm-up
  double best = 1e30;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    (void)OneDnnLinear(a, b, torch::Tensor());
    best = std::min(best, Seconds(t0, Clock::now()));
  }
  return 2.0 * n * n * n / best / 1e9;
}

// Random weights: N(0, 1/fan_in) for matrices and kernels, 1 for 1-D scales (norms, LayerScale),
// small values for biases and tokens, so activations stay in a normal range (no inf / denormals).
void RandomizeWeights(torch::nn::Module& net, uint64_t seed) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(seed);
  for (auto& item : net.named_parameters(true)) {
    torch::Tensor p = item.value();
    const std::string& name = item.key();
    const bool is_bias = name.size() >= 4 && name.compare(name.size() - 4, 4, "bias") == 0;
    if (p.dim() >= 2 && name.find("token") == std::string::npos && name.find("pos_embed") == std::string::npos) {
      const double fan_in = static_cast<double>(p.numel()) / p.size(0);
      p.normal_(0.0, 1.0 / std::sqrt(fan_in));
    } else if (p.dim() == 1 && !is_bias) {
      p.fill_(1.0);
    } else {
      p.normal_(0.0, 0.02);
    }
  }
}

struct FlopModel {
  const ModelConfig& c;
  int64_t ph, pw;
  int64_t tokens() const { return 1 + ph * pw; }

  // Backbone for one frame whose global blocks attend over `context` earlier frames + itself.
  double Backbone(int64_t context) const {
    const BackboneOptions& b = c.backbone;
    const double N = tokens(), C = b.embed_dim, Hm = b.mlp_hidden(), P = b.patch_size;
    double f = 2.0 * ph * pw * C * 3 * P * P;  // patch embed
    for (int i = 0; i < b.depth; ++i) {
      f += 2.0 * N * C * 3 * C + 2.0 * N * C * C + 2.0 * 2 * N * C * Hm;  // qkv, proj, mlp
      const double keys = b.IsGlobalBlock(i) ? N * (context + 1) : N;
      f += 2.0 * 2 * N * keys * C;  // q k^T and a v
    }
    return f;
  }
  static double Conv(double cin, double cout, double k, double out_h, double out_w) {
    return 2.0 * cin * cout * k * k * out_h * out_w;
  }
  // DualDPT for one frame; the aux levels 0..2 are never computed.
  double Head(bool ray) const {
    const DualDptOptions& h = c.head;
    const double F = h.features, din = 2.0 * c.backbone.embed_dim, L = h.last_features;
    const double s0h = 4.0 * ph, s0w = 4.0 * pw, s1h = 2.0 * ph, s1w = 2.0 * pw;
    const double s3h = (ph + 1) / 2, s3w = (pw + 1) / 2;
    const double oc0 = h.out_channels[0], oc1 = h.out_channels[1], oc2 = h.out_channels[2], oc3 = h.out_channels[3];
    double f = 0;
    f += 2.0 * ph * pw * din * (oc0 + oc1 + oc2 + oc3);                   // projects
    f += 2.0 * oc0 * oc0 * 16 * ph * pw + 2.0 * oc1 * oc1 * 4 * ph * pw;  // transposed convs
    f += Conv(oc3, oc3, 3, s3h, s3w);                                     // stride-2 conv
    f += Conv(oc0, F, 3, s0h, s0w) + Conv(oc1, F, 3, s1h, s1w) + Conv(oc2, F, 3, ph, pw) +
         Conv(oc3, F, 3, s3h, s3w);  // layer*_rn
    // One fusion chain: refinenet4 (RCU2 at s3, out_conv at ph), 3 (RCU1+RCU2 at ph, out at s1),
    // 2 (at s1, out at s0), 1 (at s0, out at 8ph).
    auto rcu = [&](double hh, double ww) { return 2 * Conv(F, F, 3, hh, ww); };
    double chain = rcu(s3h, s3w) + Conv(F, F, 1, ph, pw);
    chain += 2 * rcu(ph, pw) + Conv(F, F, 1, s1h, s1w);
    chain += 2 * rcu(s1h, s1w) + Conv(F, F, 1, s0h, s0w);
    chain += 2 * rcu(s0h, s0w) + Conv(F, F, 1, 8.0 * ph, 8.0 * pw);
    const double H = 14.0 * ph, W = 14.0 * pw;
    f += chain + Conv(F, F / 2, 3, s0h * 2, s0w * 2);    // main chain + output_conv1
    f += Conv(F / 2, L, 3, H, W) + Conv(L, 2, 1, H, W);  // output_conv2 at H x W
    if (ray) {
      const double rh = 8.0 * ph, rw = 8.0 * pw;
      f += chain + 3 * Conv(F, F / 2, 3, rh, rw) + 2 * Conv(F / 2, F, 3, rh, rw);  // aux chain + neck
      f += Conv(F / 2, L, 3, rh, rw) + Conv(L, 7, 1, rh, rw);
    }
    return f;
  }
  double CameraPerFrame() const {
    const double C2 = 2.0 * c.backbone.embed_dim;
    return 2.0 * 2 * C2 * C2 + 2.0 * 9 * C2;
  }
  double PerEdge() const {
    const double C2 = 2.0 * c.backbone.embed_dim;
    return c.relative() ? 2.0 * (2 * C2 * C2 + C2 * C2 + 9 * C2) : 0.0;
  }
};

}  // namespace
}  // namespace rrr

int main(int argc, char** argv) {
  using namespace rrr;
  CLI::App app{"DA3 / R^3 network benchmark: streaming step latency, whole-clip forward, GFLOP/s vs matmul peak"};
  std::string config_path, json_path;
  int height = 210, width = 280, stream_frames = 7, clip_frames = 4, threads = 0, blas_threads = 1, peak_n = 2048;
  bool ray = false, skip_clip = false;
  std::string kernel = "auto", heap = "retain", linear = "onednn", profile_path, checkpoint_path;
  std::string device_name = "cpu", precision = "fp32";
  app.add_option("--model-config", config_path, "configs/model/*.yaml")->required()->check(CLI::ExistingFile);
  app.add_option("--height", height, "image height (multiple of the patch size)")->capture_default_str();
  app.add_option("--width", width, "image width (multiple of the patch size)")->capture_default_str();
  app.add_option("--stream-frames", stream_frames, "frames pushed through the KV cache")->capture_default_str();
  app.add_option("--clip-frames", clip_frames, "frames of the whole-clip causal forward")->capture_default_str();
  app.add_option("--threads", threads, "intra-op threads (0: one per core)")->capture_default_str();
  app.add_option("--blas-threads", blas_threads, "OpenBLAS threads (see rrr/model/compute_threads.h)")
      ->capture_default_str();
  app.add_option("--peak-size", peak_n, "n of the n x n x n matmul peak measurement")->capture_default_str();
  app.add_flag("--ray", ray, "also run DualDPT's ray branch in the streaming steps");
  app.add_flag("--skip-clip", skip_clip, "skip the whole-clip forward");
  app.add_option("--attention-kernel", kernel, "auto, math, fused (LibTorch >= 2) or tiled")->capture_default_str();
  app.add_option("--heap", heap, "retain: keep freed memory in the process (rrr's default); system: glibc's defaults")
      ->check(CLI::IsMember({"retain", "system"}))
      ->capture_default_str();
  app.add_option("--linear", linear,
                 "onednn: a 1x1 oneDNN convolution (default); split: rows over the intra-op threads; plain: one "
                 "torch::linear")
      ->check(CLI::IsMember({"onednn", "split", "plain"}))
      ->capture_default_str();
  app.add_option("--device", device_name, "cpu, cuda or cuda:N (timings wait for the GPU's queue)")
      ->capture_default_str();
  app.add_option("--precision", precision, "fp32, or bf16 (autocast on the device)")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  app.add_option("--json", json_path, "also write the results as JSON to this file");
  app.add_option("--profile", profile_path,
                 "write a LibTorch operator trace (Chrome trace JSON) of the last streaming step to this file");
  app.add_option("--write-checkpoint", checkpoint_path,
                 "save the random network as a safetensors checkpoint (for `rrr reconstruct`)");
  CLI11_PARSE(app, argc, argv);
  const torch::Device device(device_name);
  if (device.is_cuda() && !torch::cuda::is_available()) {
    std::fprintf(stderr, "--device %s: this LibTorch (%s) sees no CUDA device\n", device_name.c_str(),
                 torch_compat::TorchVersion().c_str());
    return 1;
  }
  const bool bf16 = precision == "bf16";
  const int cuda_index = device.is_cuda() ? std::max<int>(0, device.index()) : -1;
  const bool heap_retained = heap == "retain" && RetainFreedMemory().applied;
  SetAttentionKernel(ParseAttentionKernel(kernel, "--attention-kernel"));
  SetCpuLinearKernel(ParseCpuLinearKernel(linear, "--linear"));
  linear = CpuLinearKernelName(EffectiveCpuLinearKernel(int64_t{1} << 20));  // what large layers get here

  // The machine's yardstick: the product on every core, OpenBLAS's own threads doing the split.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  SetComputeThreads(1, cores);
  // On a GPU the yardstick is the GPU's own product in the run's precision.
  const double machine_peak = device.is_cuda()
                                  ? MatmulPeakGflops(peak_n, 5, device, bf16 ? torch::kBFloat16 : torch::kFloat)
                                  : MatmulPeakGflops(peak_n, 5);
  const ComputeThreads pools = SetComputeThreads(threads, blas_threads);
  torch::NoGradGuard no_grad;
  const ModelConfig config = LoadModelConfig(config_path);
  const int64_t p = config.backbone.patch_size;
  if (height % p || width % p) {
    std::fprintf(stderr, "image size must be a multiple of %lld\n", static_cast<long long>(p));
    return 1;
  }
  nlohmann::ordered_json out;
  out["model_config"] = config_path;
  out["image"] = {height, width};
  out["threads"] = torch::get_num_threads();
  out["blas_threads"] = pools.blas;
  out["libtorch"] = torch_compat::TorchVersion();
  out["attention_kernel"] = AttentionKernelName(EffectiveAttentionKernel());
  out["linear"] = linear;
  out["heap"] = heap_retained ? "retain" : "system";
  out["device"] = device.str();
  out["precision"] = precision;
  // What the run's own pools reach on one big product (OpenBLAS at --blas-threads), and the
  // machine's peak on all cores; fractions below are of the machine's peak.
  const double pool_peak = device.is_cuda() ? machine_peak : MatmulPeakGflops(peak_n, 5);
  const double peak = machine_peak;
  out["machine_peak_gflops"] = machine_peak;
  out["machine_peak_cores"] = cores;
  out["matmul_peak_gflops_run_pools"] = pool_peak;
  const double onednn_peak = device.is_cuda() ? 0.0 : OneDnnPeakGflops(peak_n, 5);
  out["onednn_peak_gflops"] = onednn_peak;
  std::printf(
      "%s  %dx%d  %s %s  threads %d (OpenBLAS %d)  LibTorch %s, %s attention, %s linear, heap %s\n"
      "matmul %d^3: machine peak %.1f GFLOP/s (%s), %.1f GFLOP/s with the run's pools, oneDNN %.1f GFLOP/s\n",
      config_path.c_str(), width, height, device.str().c_str(), precision.c_str(), torch::get_num_threads(), pools.blas,
      torch_compat::TorchVersion().c_str(), AttentionKernelName(EffectiveAttentionKernel()), linear.c_str(),
      heap_retained ? "retain" : "system", peak_n, machine_peak,
      device.is_cuda() ? "the GPU" : (std::to_string(cores) + " cores").c_str(), pool_peak, onednn_peak);
  const BfloatAutocast autocast(bf16, device);

  if (config.mono()) {
    // DA3-Metric / Mono (--metric-checkpoint's network): one frame per forward, as the
    // reconstructor runs it on each anchoring frame; the first call first-touches its buffers.
    MonoDepthNetwork mono(config, torch::TensorOptions().device(device));
    RandomizeWeights(*mono, 1234);
    mono->eval();
    const torch::Tensor frame = torch::randn({1, 1, 3, height, width}).to(device);
    std::vector<double> seconds;
    for (int run = 0; run < std::max(stream_frames, 2); ++run) {
      const auto t0 = Clock::now();
      const MonoDepthOutput o = mono->forward(frame);
      (void)o;
      Sync(device);
      seconds.push_back(Seconds(t0, Clock::now()));
      std::printf("metric-depth forward %d: %.3f s\n", run, seconds.back());
    }
    const std::vector<double> steady(seconds.begin() + 1, seconds.end());
    out["mono_forward_first_s"] = seconds.front();
    out["mono_forward_median_s"] = Median(steady);
    out["peak_rss_gb"] = PeakRssGb();
    std::printf("metric-depth network: median forward (calls 1..%zu) %.3f s per frame; peak resident memory %.2f GB\n",
                seconds.size() - 1, Median(steady), PeakRssGb());
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
    return 0;
  }
  const auto t_build = Clock::now();
  Da3Network net(config, torch::TensorOptions().device(device));
  RandomizeWeights(*net, 1234);
  net->eval();
  out["build_and_init_s"] = Seconds(t_build, Clock::now());
  if (!checkpoint_path.empty()) {
    ExportWeights(*net, config, checkpoint_path, ExportDtype::kF32, width, height);
    std::printf("wrote %s (the random network, input size %dx%d)\n", checkpoint_path.c_str(), width, height);
  }
  const FlopModel flops{config, height / p, width / p};
  const torch::Tensor frames = torch::randn({1, std::max(stream_frames, clip_frames), 3, height, width}).to(device);
  if (cuda_index >= 0) torch_compat::ResetCudaPeakMemory(cuda_index);

  // --- streaming: one frame per step against every cached frame ---
  FrameKVCache cache;
  torch::Tensor memory_z;  // (1, M, 2C) projected camera tokens of the cached frames
  nlohmann::ordered_json steps = nlohmann::ordered_json::array();
  std::vector<double> step_seconds, step_fractions;
  std::printf("%6s %8s %10s %9s %9s %10s %9s\n", "frame", "context", "latency_s", "GFLOP", "GFLOP/s", "of_peak",
              "kv_MB");
  for (int f = 0; f < stream_frames; ++f) {
    const int64_t context = cache.num_frames();
    std::unique_ptr<torch::autograd::profiler::RecordProfile> profile;
    if (!profile_path.empty() && f + 1 == stream_frames) {
      profile = std::make_unique<torch::autograd::profiler::RecordProfile>(profile_path);
    }
    const auto t0 = Clock::now();
    NetworkForwardOptions fo;
    fo.attention = GlobalAttentionMode::kCausal;
    fo.compute_ray = ray;
    fo.cache = &cache;
    fo.frame_ids = {f};
    fo.reference_frame = f == 0 ? 0 : -1;
    const NetworkOutput o = net->forward(frames.slice(1, f, f + 1), fo);
    torch::Tensor z;
    if (config.relative()) {
      z = o.relative.projected;
      if (context > 0) {
        const StreamingCameraOutput e =
            net->relative_decoder()->ForwardAgainstMemory(o.backbone.camera_token, memory_z);
        (void)e;
      }
      memory_z = context == 0 ? z : torch::cat({memory_z, z}, 1);
    }
    Sync(device);
    const double s = Seconds(t0, Clock::now());
    profile.reset();  // writes the trace
    const double gflop =
        (flops.Backbone(context) + flops.Head(ray) + flops.CameraPerFrame() + context * flops.PerEdge()) / 1e9;
    const double kv_mb = cache.bytes() / 1e6;
    std::printf("%6d %8lld %10.3f %9.1f %9.1f %9.1f%% %9.1f\n", f, static_cast<long long>(context), s, gflop, gflop / s,
                100.0 * gflop / s / peak, kv_mb);
    steps.push_back({{"frame", f},
                     {"context", context},
                     {"seconds", s},
                     {"gflop", gflop},
                     {"gflops", gflop / s},
                     {"of_machine_peak", gflop / s / peak},
                     {"kv_bytes", cache.bytes()}});
    if (f >= 1) {
      step_seconds.push_back(s);
      step_fractions.push_back(gflop / s / peak);
    }
  }
  out["stream_steps"] = steps;
  out["stream_step_median_s_frames_1_on"] = Median(step_seconds);
  out["stream_step_median_of_machine_peak"] = Median(step_fractions);
  const double gflop_frame = (flops.Backbone(0) + flops.Head(ray) + flops.CameraPerFrame()) / 1e9;
  const double gflop_per_context = (flops.Backbone(1) - flops.Backbone(0) + flops.PerEdge()) / 1e9;
  out["gflop_per_frame_no_context"] = gflop_frame;
  out["gflop_per_context_frame"] = gflop_per_context;
  out["head_gflop_depth_only"] = flops.Head(false) / 1e9;
  out["head_gflop_with_ray"] = flops.Head(true) / 1e9;
  std::printf(
      "streaming: median step (frames 1..%d) %.3f s (%.1f frames/s); %.1f GFLOP per frame + %.2f GFLOP per "
      "context frame\n",
      stream_frames - 1, Median(step_seconds), 1.0 / std::max(Median(step_seconds), 1e-12), gflop_frame,
      gflop_per_context);
  if (cuda_index >= 0) {
    const double gb = torch_compat::CudaPeakAllocatedBytes(cuda_index) / 1e9;
    out["stream_peak_gpu_gb"] = gb;
    std::printf("streaming: peak GPU memory (CUDA allocator) %.2f GB\n", gb);
  }

  // --- whole clip, frame-causal, in one call ---
  if (!skip_clip) {
    for (bool clip_ray : {false, true}) {
      if (clip_ray && !config.head.ray_branch) continue;
      NetworkForwardOptions fo;
      fo.attention = GlobalAttentionMode::kCausal;
      fo.compute_ray = clip_ray;
      fo.pairs = RelativePairSet::kCausal;
      // Twice: the first call also first-touches the clip's buffers; the second is the steady state.
      double first_s = 0.0, s = 0.0;
      if (cuda_index >= 0) torch_compat::ResetCudaPeakMemory(cuda_index);
      for (int run = 0; run < 2; ++run) {
        const auto t0 = Clock::now();
        const NetworkOutput o = net->forward(frames.slice(1, 0, clip_frames), fo);
        (void)o;
        Sync(device);
        (run == 0 ? first_s : s) = Seconds(t0, Clock::now());
      }
      double gflop = 0;
      for (int f = 0; f < clip_frames; ++f) {
        gflop += flops.Backbone(f) + flops.Head(clip_ray) + flops.CameraPerFrame() + f * flops.PerEdge();
      }
      gflop /= 1e9;
      std::printf(
          "clip of %d frames (causal, ray %s): %.3f s (first call %.3f s), %.1f GFLOP, %.1f GFLOP/s (%.1f%% of peak)\n",
          clip_frames, clip_ray ? "on" : "off", s, first_s, gflop, gflop / s, 100.0 * gflop / s / peak);
      out[clip_ray ? "clip_with_ray" : "clip_depth_only"] = {{"frames", clip_frames},
                                                             {"seconds", s},
                                                             {"first_call_seconds", first_s},
                                                             {"frames_per_second", clip_frames / s},
                                                             {"gflop", gflop},
                                                             {"gflops", gflop / s},
                                                             {"of_machine_peak", gflop / s / peak}};
      if (cuda_index >= 0) {
        const double gb = torch_compat::CudaPeakAllocatedBytes(cuda_index) / 1e9;
        out[clip_ray ? "clip_with_ray" : "clip_depth_only"]["peak_gpu_gb"] = gb;
        std::printf("clip: peak GPU memory (CUDA allocator) %.2f GB\n", gb);
      }
    }
  }
  out["peak_rss_gb"] = PeakRssGb();
  std::printf("peak resident memory %.2f GB\n", PeakRssGb());
  if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
  return 0;
}
