// tests/train/toy_problem: a small regression problem that exercises the trainer's parts the way
// the R^3 trainer uses them (AdamW stepper, accumulation, clipping, schedule, dropout RNG, a clip
// sampler with state), for the resume and data-parallel tests, which need no full network.
#pragma once

#include <random>
#include <sstream>
#include <string>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

namespace rrr::testing {

struct ToyModelImpl : torch::nn::Module {
  ToyModelImpl(int64_t width, double dropout)
      : body(register_module("body", torch::nn::Linear(4, width))),
        drop(register_module("drop", torch::nn::Dropout(dropout))),
        head(register_module("head", torch::nn::Linear(width, 2))) {}
  torch::Tensor forward(const torch::Tensor& x) { return head(drop(torch::relu(body(x)))); }
  torch::nn::Linear body;
  torch::nn::Dropout drop;
  torch::nn::Linear head;
};
TORCH_MODULE(ToyModel);

// A fixed data set of 64 samples, y = sin(W x) + noise, independent of the global RNG.
struct ToyData {
  torch::Tensor x, y;
  ToyData() {
    auto generator = at::detail::createCPUGenerator(1234);
    x = torch::randn({64, 4}, generator, torch::kFloat32);
    const torch::Tensor w = torch::randn({4, 2}, generator, torch::kFloat32);
    y = torch::sin(x.matmul(w)) + 0.05 * torch::randn({64, 2}, generator, torch::kFloat32);
  }
};

// Draws random batches of sample indices; its state is what a checkpoint stores.
class ToySampler {
 public:
  explicit ToySampler(uint64_t seed) : engine_(seed) {}
  torch::Tensor Next(int64_t batch) {
    std::uniform_int_distribution<int64_t> pick(0, 63);
    std::vector<int64_t> idx(batch);
    for (auto& i : idx) i = pick(engine_);
    return torch::tensor(idx, torch::kLong);
  }
  std::string State() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void Restore(const std::string& state) {
    std::istringstream in(state);
    in >> engine_;
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace rrr::testing
