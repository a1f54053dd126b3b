// train/distributed: data parallelism over PyTorch's c10d process groups.
//
// Every process (rank) holds a full copy of the model, trains on its own shard of the batch, and
// the trainable gradients are averaged across ranks after each accumulation window with bucketed
// all-reduces (gradients flattened into buckets of about bucket_mb, one collective per bucket, all
// buckets in flight at once), so every rank takes the same optimiser step. Rank 0 alone writes
// logs and checkpoints. Processes are started the way torchrun or SLURM start them: RANK,
// WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT (or SLURM_PROCID, SLURM_NTASKS, SLURM_LOCALID
// with MASTER_ADDR / MASTER_PORT); rank 0 hosts the TCPStore rendezvous.
//
// Devices and back-ends: a CUDA rank works on cuda:LOCAL_RANK (RankDevice), so the ranks of a node
// share its GPUs one each. Collectives run on NCCL for CUDA tensors when the LibTorch has it
// compiled in (CUDA builds: PyTorch wheels, Debian 13's libtorch-cuda-dev), and on Gloo otherwise
// (CPU builds such as Debian's; CUDA tensors are then staged through host memory).
// `distributed.backend: auto` picks NCCL for CUDA ranks when available and Gloo for CPU ranks.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/types.h>

#include "train/train_modes.h"

namespace rrr {

enum class CollectiveBackend { kGloo, kNccl };
const char* CollectiveBackendName(CollectiveBackend backend);  // "gloo", "nccl"

// Whether the LibTorch rrr was built against has CUDA / NCCL's process group compiled in.
bool CudaCompiledIn();
bool NcclCompiledIn();

// The back-end for option `choice` (auto, nccl or gloo) on `device`: auto is NCCL for a CUDA device
// when `nccl_available`, Gloo otherwise. InputError (field distributed.backend) when nccl is asked
// for on a CPU device or without NCCL.
CollectiveBackend ResolveCollectiveBackend(BackendChoice choice, const torch::Device& device,
                                           bool nccl_available = NcclCompiledIn());

// The device a rank works on for option `device` (cpu or cuda): the CPU, or cuda:local_rank.
// InputError (field device) when CUDA is asked for and local_rank is not below `cuda_devices`
// (the visible device count; 0 on a machine or build without CUDA).
torch::Device RankDevice(const std::string& device, int local_rank, int64_t cuda_devices);
// RankDevice with the visible device count, made the current CUDA device of the process (so that
// the CUDA context, NCCL's communicators and the caching allocator live on that GPU alone).
torch::Device SelectRankDevice(const std::string& device, int local_rank);

struct DistributedEnvironment {
  int rank = 0;
  int world_size = 1;
  int local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;

  // Reads the launcher's variables; a single process (rank 0 of 1) when none is set.
  // InputError naming the variable when one is malformed or inconsistent.
  static DistributedEnvironment FromEnvironment();
  bool distributed() const { return world_size > 1; }
};

// The part of a global batch of `global_size` items that `rank` of `world_size` trains on: items
// rank, rank + world, rank + 2 world, ... (every rank gets global_size / world_size when divisible).
std::vector<int64_t> RankShard(int64_t global_size, int rank, int world_size);

class DataParallel {
 public:
  // Joins the process group (blocks until all world_size ranks have joined or `timeout` passes).
  // `device` is where the rank's tensors live (its collectives run there with NCCL; Gloo stages
  // CUDA tensors through host memory). A single process joins no group (every collective is then the
  // identity) unless `join_when_alone`, which makes a group of one so that a one-GPU machine runs
  // the back-end's real collectives (tests/bench/network_train_check).
  DataParallel(const DistributedEnvironment& environment, double bucket_mb = 25.0,
               std::chrono::milliseconds timeout = std::chrono::minutes(5),
               CollectiveBackend backend = CollectiveBackend::kGloo,
               const torch::Device& device = torch::Device(torch::kCPU), bool join_when_alone = false);
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  // Averages the gradients in place across ranks (bucketed all-reduce, then divide by world size).
  void AverageGradients(const std::vector<torch::Tensor>& grads);
  // Copies rank 0's values into every rank's tensors (initial parameters).
  void Broadcast(const std::vector<torch::Tensor>& tensors);
  // Mean of a scalar over ranks (for logging losses).
  double Mean(double value);
  void Barrier();

  int rank() const { return environment_.rank; }
  int world_size() const { return environment_.world_size; }
  bool is_main() const { return environment_.rank == 0; }
  bool joined() const;  // a process group was joined (world_size > 1, or join_when_alone)
  CollectiveBackend backend() const { return backend_; }

 private:
  struct Impl;
  // `t` on the device the collectives run on (itself, or a host copy for Gloo with CUDA tensors).
  torch::Tensor ToCollectiveDevice(const torch::Tensor& t) const;
  DistributedEnvironment environment_;
  double bucket_mb_;
  CollectiveBackend backend_;
  torch::Device device_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rrr
