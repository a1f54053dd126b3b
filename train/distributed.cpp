// train/distributed: see distributed.h. The c10d headers stay in this file.
#include "train/distributed.h"

#include <cstdlib>

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>
#include <torch/torch.h>
// RRR_WITH_CUDA / RRR_WITH_NCCL are set by CMake when the LibTorch has CUDA / NCCL compiled in.
#if defined(RRR_WITH_CUDA)
#include <c10/cuda/CUDAFunctions.h>
#endif
#if defined(RRR_WITH_NCCL)
#include <torch/csrc/distributed/c10d/ProcessGroupNCCL.hpp>
#endif

#include "rrr/core/error.h"
#include "rrr/core/log.h"
#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

// The value of the first set variable among `names`, or "" when none is set.
std::string FirstEnv(const std::vector<const char*>& names, const char** which) {
  for (const char* name : names) {
    if (const char* value = std::getenv(name); value != nullptr && *value != '\0') {
      *which = name;
      return value;
    }
  }
  return "";
}

int IntEnv(const std::vector<const char*>& names, int fallback, int min_value) {
  const char* which = names.front();
  const std::string text = FirstEnv(names, &which);
  if (text.empty()) return fallback;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || value < min_value || value > 1 << 30) {
    throw InputError("environment", which, "invalid value '" + text + "'",
                     "an integer >= " + std::to_string(min_value));
  }
  return static_cast<int>(value);
}

}  // namespace

const char* CollectiveBackendName(CollectiveBackend backend) {
  return backend == CollectiveBackend::kNccl ? "nccl" : "gloo";
}

bool CudaCompiledIn() {
#if defined(RRR_WITH_CUDA)
  return true;
#else
  return false;
#endif
}

bool NcclCompiledIn() {
#if defined(RRR_WITH_NCCL)
  return true;
#else
  return false;
#endif
}

CollectiveBackend ResolveCollectiveBackend(BackendChoice choice, const torch::Device& device, bool nccl_available) {
  if (choice == BackendChoice::kGloo) return CollectiveBackend::kGloo;
  if (choice == BackendChoice::kAuto) {
    return device.is_cuda() && nccl_available ? CollectiveBackend::kNccl : CollectiveBackend::kGloo;
  }
  if (!nccl_available) {
    throw InputError("option", "distributed.backend",
                     "nccl requested, but this build of rrr has no NCCL (its LibTorch " + torch_compat::TorchVersion() +
                         " is a " + (CudaCompiledIn() ? "CUDA build without NCCL" : "CPU build") + ")",
                     "gloo or auto, or rrr built against a CUDA LibTorch with NCCL");
  }
  if (!device.is_cuda()) {
    throw InputError("option", "distributed.backend",
                     "nccl requested for device " + device.str() + " (NCCL reduces CUDA tensors only)",
                     "device: cuda, or backend gloo / auto");
  }
  return CollectiveBackend::kNccl;
}

torch::Device RankDevice(const std::string& device, int local_rank, int64_t cuda_devices) {
  if (device == "cpu") return torch::Device(torch::kCPU);
  if (device != "cuda") throw InputError("option", "device", "unknown device '" + device + "'", "cpu or cuda");
  if (cuda_devices <= 0) {
    throw InputError("option", "device",
                     "cuda requested but no CUDA device is available" +
                         std::string(CudaCompiledIn() ? "" : " (rrr was built against a CPU LibTorch)"),
                     "cpu, or a machine with an NVIDIA GPU and a CUDA build of rrr");
  }
  if (local_rank >= cuda_devices) {
    throw InputError(
        "option", "device",
        "LOCAL_RANK " + std::to_string(local_rank) + " has no GPU: " + std::to_string(cuda_devices) + " visible",
        "one process per visible GPU (LOCAL_RANK < the device count)");
  }
  return torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(local_rank));
}

torch::Device SelectRankDevice(const std::string& device, int local_rank) {
  const int64_t visible =
      device == "cuda" && torch::cuda::is_available() ? static_cast<int64_t>(torch::cuda::device_count()) : 0;
  const torch::Device selected = RankDevice(device, local_rank, visible);
#if defined(RRR_WITH_CUDA)
  if (selected.is_cuda()) c10::cuda::set_device(selected.index());
#endif
  return selected;
}

DistributedEnvironment DistributedEnvironment::FromEnvironment() {
  DistributedEnvironment env;
  env.rank = IntEnv({"RANK", "SLURM_PROCID"}, 0, 0);
  env.world_size = IntEnv({"WORLD_SIZE", "SLURM_NTASKS"}, 1, 1);
  env.local_rank = IntEnv({"LOCAL_RANK", "SLURM_LOCALID"}, 0, 0);
  env.master_port = IntEnv({"MASTER_PORT"}, 29500, 1);
  const char* which = "MASTER_ADDR";
  const std::string addr = FirstEnv({"MASTER_ADDR"}, &which);
  if (!addr.empty()) env.master_addr = addr;
  if (env.rank >= env.world_size) {
    throw InputError("environment", "RANK",
                     "rank " + std::to_string(env.rank) + " is not below WORLD_SIZE " + std::to_string(env.world_size),
                     "0 <= RANK < WORLD_SIZE");
  }
  if (env.master_port > 65535) throw InputError("environment", "MASTER_PORT", "out of range", "1..65535");
  return env;
}

std::vector<int64_t> RankShard(int64_t global_size, int rank, int world_size) {
  RRR_CHECK(world_size >= 1 && rank >= 0 && rank < world_size) << "rank " << rank << " of " << world_size;
  std::vector<int64_t> items;
  for (int64_t i = rank; i < global_size; i += world_size) items.push_back(i);
  return items;
}

struct DataParallel::Impl {
  c10::intrusive_ptr<c10d::Store> store;
  c10::intrusive_ptr<torch_compat::CollectiveGroup> group;
};

DataParallel::DataParallel(const DistributedEnvironment& environment, double bucket_mb,
                           std::chrono::milliseconds timeout, CollectiveBackend backend, const torch::Device& device,
                           bool join_when_alone)
    : environment_(environment),
      bucket_mb_(bucket_mb),
      backend_(backend),
      device_(device),
      impl_(std::make_unique<Impl>()) {
  RRR_CHECK(bucket_mb_ > 0) << "bucket_mb must be positive";
  RRR_CHECK(backend_ != CollectiveBackend::kNccl || device_.is_cuda()) << "NCCL needs a CUDA device";
  if (environment_.world_size == 1 && !join_when_alone) return;  // a single process needs no group
  c10d::TCPStoreOptions store_options;
  store_options.port = static_cast<std::uint16_t>(environment_.master_port);
  store_options.isServer = environment_.rank == 0;
  store_options.numWorkers = environment_.world_size;
  store_options.waitWorkers = true;
  store_options.timeout = timeout;
  torch_compat::UseClassicTcpStore(store_options);
  try {
    auto tcp = c10::make_intrusive<c10d::TCPStore>(environment_.master_addr, store_options);
    impl_->store = c10::make_intrusive<c10d::PrefixStore>("rrr", tcp);
    if (backend_ == CollectiveBackend::kNccl) {
#if defined(RRR_WITH_NCCL)
      auto options = c10d::ProcessGroupNCCL::Options::create();
      options->timeout = timeout;
      impl_->group = c10::make_intrusive<c10d::ProcessGroupNCCL>(impl_->store, environment_.rank,
                                                                 environment_.world_size, options);
#else
      RRR_CHECK(false) << "NCCL is not compiled in (ResolveCollectiveBackend refuses it)";
#endif
    } else {
      auto options = c10d::ProcessGroupGloo::Options::create(timeout);
      options->devices.push_back(c10d::ProcessGroupGloo::createDefaultDevice());
      options->threads = 2;
      impl_->group = c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, environment_.rank,
                                                                 environment_.world_size, options);
    }
  } catch (const std::exception& e) {
    throw InputError("distributed", environment_.master_addr + ":" + std::to_string(environment_.master_port),
                     std::string("cannot join the process group: ") + e.what(),
                     "all WORLD_SIZE ranks started with the same MASTER_ADDR / MASTER_PORT");
  }
  RRR_LOG(kInfo) << "distributed: rank " << environment_.rank << " of " << environment_.world_size << " joined ("
                 << environment_.master_addr << ":" << environment_.master_port << ", "
                 << CollectiveBackendName(backend_) << ", " << device_.str() << ")";
}

DataParallel::~DataParallel() = default;

bool DataParallel::joined() const { return impl_->group.defined(); }

torch::Tensor DataParallel::ToCollectiveDevice(const torch::Tensor& t) const {
  if (backend_ == CollectiveBackend::kGloo && !t.device().is_cpu()) return t.to(torch::kCPU);
  return t;
}

void DataParallel::AverageGradients(const std::vector<torch::Tensor>& grads) {
  if (!joined()) return;
  torch::NoGradGuard no_grad;
  const int64_t bucket_bytes = static_cast<int64_t>(bucket_mb_ * 1024 * 1024);
  // Buckets of consecutive gradients of one dtype, each flattened into one contiguous tensor.
  std::vector<std::vector<torch::Tensor>> buckets;
  int64_t bytes = 0;
  for (const auto& g : grads) {
    const int64_t size = g.numel() * static_cast<int64_t>(g.element_size());
    if (buckets.empty() || bytes + size > bucket_bytes || buckets.back().front().scalar_type() != g.scalar_type()) {
      buckets.emplace_back();
      bytes = 0;
    }
    buckets.back().push_back(g);
    bytes += size;
  }
  std::vector<torch::Tensor> flat;
  std::vector<c10::intrusive_ptr<c10d::Work>> works;
  for (const auto& bucket : buckets) {
    std::vector<torch::Tensor> pieces;
    for (const auto& g : bucket) pieces.push_back(g.reshape({-1}));
    std::vector<torch::Tensor> one{ToCollectiveDevice(torch::cat(pieces))};
    works.push_back(impl_->group->allreduce(one));  // in flight while the next bucket is packed
    flat.push_back(one[0]);
  }
  for (size_t b = 0; b < buckets.size(); ++b) {
    works[b]->wait();
    flat[b].div_(static_cast<double>(environment_.world_size));
    int64_t offset = 0;
    for (const auto& g : buckets[b]) {
      g.copy_(flat[b].narrow(0, offset, g.numel()).view_as(g));  // copy_ moves a host bucket back
      offset += g.numel();
    }
  }
}

void DataParallel::Broadcast(const std::vector<torch::Tensor>& tensors) {
  if (!joined()) return;
  torch::NoGradGuard no_grad;
  for (const auto& t : tensors) {
    std::vector<torch::Tensor> one{ToCollectiveDevice(t.detach())};
    c10d::BroadcastOptions options;
    options.rootRank = 0;
    impl_->group->broadcast(one, options)->wait();
    if (!one[0].is_same(t)) t.detach().copy_(one[0]);
  }
}

double DataParallel::Mean(double value) {
  if (!joined()) return value;
  const torch::Device where = backend_ == CollectiveBackend::kNccl ? device_ : torch::Device(torch::kCPU);
  std::vector<torch::Tensor> one{torch::tensor({value}, torch::TensorOptions().dtype(torch::kDouble).device(where))};
  impl_->group->allreduce(one)->wait();
  return one[0].item<double>() / environment_.world_size;
}

void DataParallel::Barrier() {
  if (!joined()) return;
  c10d::BarrierOptions options;
  if (device_.is_cuda()) options.device_ids = {static_cast<int64_t>(device_.index())};
  impl_->group->barrier(options)->wait();
}

}  // namespace rrr
