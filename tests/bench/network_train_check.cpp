// tests/bench/network_train_check: two training steps of the R^3 network through the trainer's
// device placement, process group, losses and optimiser, without the data layer.
//
// `rrr train` needs OpenCV (the data layer's images are cv::Mat); GPU machines that have only
// PyTorch build rrr with RRR_MODULES=network, and scripts/gpu_check.sh runs this instead. It takes
// the rank's device as the trainer does (SelectRankDevice: cuda:LOCAL_RANK), joins a process group
// of WORLD_SIZE ranks (one is allowed) on the back-end `--backend` resolves to
// (ResolveCollectiveBackend: auto is NCCL for a CUDA rank when compiled in), broadcasts the
// parameters, and runs `--steps` steps on one fixed batch: forward (bf16 autocast or fp32), the
// trainer's relative-pose and depth losses in fp32, backward, the bucketed gradient all-reduce,
// clipping and AdamW (OptimizerStepper). The network and batch are the r3_tiny_a parity fixture's
// weights and images; the targets are fixed (identity rotations, small translations, depth 1 + a
// ramp). Passes (exit 0) when every loss and gradient norm is finite and the loss of the batch after
// the steps is below the first one. Prints one line per step and, with --json FILE, the results.
#include <torch/torch.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rrr/io/safetensors.h"
#include "rrr/model/autocast.h"
#include "rrr/model/checkpoint_loader.h"
#include "rrr/model/da3_network.h"
#include "rrr/model/model_config.h"
#include "rrr/model/tensor_io.h"
#include "rrr/model/torch_compat.h"
#include "train/distributed.h"
#include "train/losses.h"
#include "train/optimizer.h"

namespace rrr {
namespace {

struct FixedTargets {
  RelativePoseTargets pose;
  torch::Tensor depth, mask;
};

FixedTargets MakeTargets(int64_t b, int64_t s, int64_t h, int64_t w, const torch::Device& device) {
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32).device(device);
  FixedTargets t;
  // Camera j sits 0.1 (j - i) along x from camera i, no rotation.
  const torch::Tensor index = torch::arange(s, f32);
  t.pose.rel_t = torch::zeros({b, s, s, 3}, f32);
  t.pose.rel_t.select(3, 0).copy_((index.view({1, s}) - index.view({s, 1})).mul(0.1).expand({b, s, s}));
  t.pose.rel_q = torch::zeros({b, s, s, 4}, f32);
  t.pose.rel_q.select(3, 3).fill_(1.0);
  t.pose.valid = torch::ones({b, s, s}, f32.dtype(torch::kBool));
  t.depth = (1.0 + torch::linspace(0.0, 1.0, w, f32)).view({1, 1, 1, w}).expand({b, s, h, w}).contiguous();
  t.mask = torch::ones({b, s, h, w}, f32.dtype(torch::kBool));
  return t;
}

torch::Tensor BatchLoss(Da3Network& network, const torch::Tensor& images, const FixedTargets& targets, bool bf16,
                        const torch::Device& device) {
  NetworkForwardOptions forward;
  forward.attention = GlobalAttentionMode::kCausal;
  forward.compute_ray = false;
  forward.pairs = RelativePairSet::kAll;
  NetworkOutput out;
  {
    const BfloatAutocast autocast(bf16, device);
    out = network->forward(images, forward);
  }
  // The losses run in fp32 whatever the forward's precision, as in the trainer.
  const auto f32 = [](const torch::Tensor& t) { return t.to(torch::kFloat32); };
  const RelativePoseLoss pose =
      ComputeRelativePoseLoss(f32(out.relative.rel_t), f32(out.relative.rel_q), f32(out.relative.rel_conf_r),
                              f32(out.relative.rel_conf_t), targets.pose, SupervisedPairs::kAll);
  const DepthLoss depth = ComputeDepthLoss(f32(out.depth), f32(out.depth_conf), targets.depth, targets.mask);
  return pose.total + depth.total;
}

}  // namespace
}  // namespace rrr

int main(int argc, char** argv) {
  using namespace rrr;
  CLI::App app{"Two training steps of the R^3 network on one device through the trainer's data-parallel path"};
  std::string data_dir = "tests/data/parity/r3_tiny_a", device_name = "cuda", backend_name = "auto";
  std::string precision = "bf16", json_path;
  int steps = 2;
  double lr = 1e-4;
  app.add_option("--case", data_dir, "parity case folder (model.json, weights.safetensors, inputs.safetensors)")
      ->check(CLI::ExistingDirectory)
      ->capture_default_str();
  app.add_option("--device", device_name, "cpu or cuda (a CUDA rank works on cuda:LOCAL_RANK)")
      ->check(CLI::IsMember({"cpu", "cuda"}))
      ->capture_default_str();
  app.add_option("--backend", backend_name, "collective back-end: auto, nccl or gloo")
      ->check(CLI::IsMember({"auto", "nccl", "gloo"}))
      ->capture_default_str();
  app.add_option("--precision", precision, "fp32 or bf16 (autocast forward)")
      ->check(CLI::IsMember({"fp32", "bf16"}))
      ->capture_default_str();
  app.add_option("--steps", steps, "optimiser steps")->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--lr", lr, "AdamW learning rate (constant)")->capture_default_str();
  app.add_option("--json", json_path, "also write the results as JSON to this file");
  CLI11_PARSE(app, argc, argv);

  try {
    const DistributedEnvironment environment = DistributedEnvironment::FromEnvironment();
    const torch::Device device = SelectRankDevice(device_name, environment.local_rank);
    const BackendChoice choice = backend_name == "nccl"   ? BackendChoice::kNccl
                                 : backend_name == "gloo" ? BackendChoice::kGloo
                                                          : BackendChoice::kAuto;
    const CollectiveBackend backend = ResolveCollectiveBackend(choice, device);
    std::printf("LibTorch %s, CUDA compiled in: %s, NCCL compiled in: %s; rank %d of %d on %s, back-end %s, %s\n",
                torch_compat::TorchVersion().c_str(), CudaCompiledIn() ? "yes" : "no", NcclCompiledIn() ? "yes" : "no",
                environment.rank, environment.world_size, device.str().c_str(), CollectiveBackendName(backend),
                precision.c_str());
    DataParallel parallel(environment, 25.0, std::chrono::minutes(2), backend, device, /*join_when_alone=*/true);

    Da3Network network(LoadModelConfig(data_dir + "/model.json"), torch::TensorOptions().device(device));
    LoadCheckpoint(network, data_dir + "/weights.safetensors");
    network->train();
    std::vector<torch::Tensor> parameters;
    for (const auto& p : network->parameters()) parameters.push_back(p);
    parallel.Broadcast(parameters);

    const SafetensorsReader inputs(data_dir + "/inputs.safetensors");
    const torch::Tensor images = LoadTensorF32(inputs, "images_imagenet_normalized").to(device);
    const FixedTargets targets = MakeTargets(images.size(0), images.size(1), images.size(3), images.size(4), device);
    const bool bf16 = precision == "bf16";

    OptimizerOptions optimizer;
    optimizer.schedule.base_lr = lr;
    OptimizerStepper stepper(parameters, optimizer, [&parallel](const std::vector<torch::Tensor>& grads) {
      parallel.AverageGradients(grads);
    });
    nlohmann::ordered_json out = {{"libtorch", torch_compat::TorchVersion()},
                                  {"device", device.str()},
                                  {"backend", CollectiveBackendName(backend)},
                                  {"world_size", environment.world_size},
                                  {"precision", precision}};
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    bool finite = true;
    double first_loss = 0.0;
    for (int step = 0; step < steps; ++step) {
      const auto t0 = std::chrono::steady_clock::now();
      const torch::Tensor loss = BatchLoss(network, images, targets, bf16, device);
      stepper.Backward(loss);
      const StepReport report = stepper.Step(step);
      const double value = parallel.Mean(loss.item<double>());
      if (device.is_cuda()) torch::cuda::synchronize(device.index());
      const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (step == 0) first_loss = value;
      finite = finite && std::isfinite(value) && std::isfinite(report.grad_norm);
      std::printf("step %d: loss %.6f, gradient norm %.4f, %.3f s\n", step + 1, value, report.grad_norm, seconds);
      rows.push_back({{"step", step + 1}, {"loss", value}, {"grad_norm", report.grad_norm}, {"seconds", seconds}});
    }
    double final_loss = 0.0;
    {
      torch::NoGradGuard no_grad;
      final_loss = parallel.Mean(BatchLoss(network, images, targets, bf16, device).item<double>());
    }
    const bool fell = final_loss < first_loss;
    std::printf("loss of the batch after %d steps: %.6f (%s the first step's %.6f)\n", steps, final_loss,
                fell ? "below" : "NOT below", first_loss);
    out["steps"] = rows;
    out["final_loss"] = final_loss;
    out["passed"] = finite && fell;
    if (!json_path.empty()) std::ofstream(json_path) << out.dump(2) << "\n";
    std::printf("%s\n", finite && fell ? "network_train_check: passed" : "network_train_check: FAILED");
    return finite && fell ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "network_train_check: %s\n", e.what());
    return 1;
  }
}
