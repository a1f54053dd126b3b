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
// Back-end: Gloo (CPU tensors), the one Debian's libtorch 1.13 ships. NCCL is not built in this
// version of rrr (see docs/training.md).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/types.h>

namespace rrr {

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
  DataParallel(const DistributedEnvironment& environment, double bucket_mb = 25.0,
               std::chrono::milliseconds timeout = std::chrono::minutes(5));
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

 private:
  struct Impl;
  DistributedEnvironment environment_;
  double bucket_mb_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rrr
