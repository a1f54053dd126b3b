// Tests of the trainer's machinery on a toy problem: learning-rate schedules, the AdamW stepper
// (accumulation, clipping, trainable filter), checkpoints (exact resume, keep-last-K, a process
// killed mid-write, corrupt files) and Gloo data parallelism (two processes on loopback against
// one). Child processes are this test binary itself, re-run on a DISABLED_ worker case.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "rrr/core/error.h"
#include "tests/common/child_process.h"
#include "tests/train/toy_problem.h"
#include "train/checkpoint.h"
#include "train/distributed.h"
#include "train/lr_schedule.h"
#include "train/optimizer.h"

extern char** environ;

namespace rrr {
namespace {

namespace fs = std::filesystem;
using testing::FreePort;
using testing::LaunchWorker;
using testing::ToyData;
using testing::ToyModel;
using testing::ToySampler;
using testing::WaitExit;

std::string TempDir(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("rrr_train_" + name + "_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  fs::create_directories(dir);
  return dir.string();
}

// ---------------------------------------------------------------- schedules and the stepper

TEST(LrSchedule, ConstantCosineAndWarmup) {
  LrScheduleOptions constant;
  EXPECT_DOUBLE_EQ(LearningRateAt(constant, 0), 1e-4);
  EXPECT_DOUBLE_EQ(LearningRateAt(constant, 14999), 1e-4);
  LrScheduleOptions cosine;
  cosine.kind = LrScheduleKind::kCosine;
  cosine.total_steps = 25000;
  EXPECT_DOUBLE_EQ(LearningRateAt(cosine, 0), 1e-4);
  EXPECT_NEAR(LearningRateAt(cosine, 12500), 0.5 * (1e-4 + 1e-5), 1e-18);
  EXPECT_NEAR(LearningRateAt(cosine, 25000), 1e-5, 1e-18);
  EXPECT_NEAR(LearningRateAt(cosine, 40000), 1e-5, 1e-18);
  // Quarter of the way: final + (base - final) (1 + cos(pi / 4)) / 2.
  EXPECT_NEAR(LearningRateAt(cosine, 6250), 1e-5 + 9e-5 * (1 + std::sqrt(0.5)) / 2, 1e-18);
  cosine.warmup_steps = 1000;
  cosine.total_steps = 26000;
  EXPECT_NEAR(LearningRateAt(cosine, 0), 1e-7, 1e-20);
  EXPECT_NEAR(LearningRateAt(cosine, 499), 5e-5, 1e-18);
  EXPECT_DOUBLE_EQ(LearningRateAt(cosine, 1000), 1e-4);
  cosine.final_lr = 2e-4;
  EXPECT_THROW(cosine.Check(), InputError);
}

std::vector<torch::Tensor> ParameterCopies(torch::nn::Module& m) {
  std::vector<torch::Tensor> out;
  for (auto& p : m.parameters()) out.push_back(p.detach().clone());
  return out;
}

double MaxDifference(const std::vector<torch::Tensor>& a, const std::vector<torch::Tensor>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (size_t k = 0; k < a.size(); ++k) d = std::max(d, (a[k] - b[k]).abs().max().item<double>());
  return d;
}

TEST(OptimizerStepper, AccumulatingTwoHalvesEqualsOneWholeBatch) {
  const ToyData data;
  OptimizerOptions options;
  options.grad_clip_norm = 0;
  torch::manual_seed(0);
  ToyModel whole(16, 0.0);
  ToyModel halves(16, 0.0);
  {
    torch::NoGradGuard g;
    for (size_t k = 0; k < whole->parameters().size(); ++k) halves->parameters()[k].copy_(whole->parameters()[k]);
  }
  OptimizerStepper one(whole->parameters(), options);
  options.accumulation_steps = 2;
  OptimizerStepper two(halves->parameters(), options);
  for (int64_t step = 0; step < 3; ++step) {
    const torch::Tensor x = data.x.slice(0, 16 * step, 16 * step + 16), y = data.y.slice(0, 16 * step, 16 * step + 16);
    one.Backward(torch::mse_loss(whole->forward(x), y));
    one.Step(step);
    for (int half = 0; half < 2; ++half) {
      EXPECT_FALSE(two.ReadyToStep());
      two.Backward(
          torch::mse_loss(halves->forward(x.slice(0, 8 * half, 8 * half + 8)), y.slice(0, 8 * half, 8 * half + 8)));
    }
    two.Step(step);
  }
  EXPECT_LT(MaxDifference(ParameterCopies(*whole), ParameterCopies(*halves)), 1e-6);
}

TEST(OptimizerStepper, ClipsTheGlobalNormLikeClipGradNormThenAdamW) {
  const ToyData data;
  torch::manual_seed(1);
  ToyModel ours(8, 0.0), reference(8, 0.0);
  {
    torch::NoGradGuard g;
    for (size_t k = 0; k < ours->parameters().size(); ++k) reference->parameters()[k].copy_(ours->parameters()[k]);
  }
  OptimizerOptions options;
  options.grad_clip_norm = 0.05;
  options.schedule.base_lr = 3e-3;
  OptimizerStepper stepper(ours->parameters(), options);
  torch::optim::AdamW adamw(reference->parameters(),
                            torch::optim::AdamWOptions(3e-3).betas({0.9, 0.999}).eps(1e-8).weight_decay(0.05));
  for (int64_t step = 0; step < 3; ++step) {
    stepper.Backward(torch::mse_loss(ours->forward(data.x), data.y));
    torch::mse_loss(reference->forward(data.x), data.y).backward();
    const double norm = torch::nn::utils::clip_grad_norm_(reference->parameters(), 0.05);
    adamw.step();
    adamw.zero_grad();
    const StepReport report = stepper.Step(step);
    EXPECT_NEAR(report.grad_norm, norm, 1e-6 * norm);
    EXPECT_GT(report.grad_norm, 0.05);  // clipping was active
    EXPECT_DOUBLE_EQ(report.learning_rate, 3e-3);
  }
  EXPECT_LT(MaxDifference(ParameterCopies(*ours), ParameterCopies(*reference)), 1e-7);
}

TEST(TrainableFilter, FreezesEverythingElseAndRejectsUnmatchedPatterns) {
  ToyModel model(16, 0.0);
  const auto trainable = SelectTrainableParameters(*model, {"^head\\."});
  ASSERT_EQ(trainable.size(), 2u);
  EXPECT_EQ(trainable[0].first, "head.weight");
  EXPECT_EQ(trainable[1].first, "head.bias");
  std::vector<torch::Tensor> tensors;
  for (const auto& t : trainable) tensors.push_back(t.second);
  EXPECT_EQ(CountElements(tensors), 16 * 2 + 2);
  EXPECT_FALSE(model->body->weight.requires_grad());
  EXPECT_TRUE(model->head->weight.requires_grad());
  try {
    SelectTrainableParameters(*model, {"^head\\.", "^global_blocks\\."});
    FAIL() << "unmatched pattern accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("global_blocks"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- checkpoints

OptimizerOptions ToyOptimizerOptions() {
  OptimizerOptions options;
  options.accumulation_steps = 2;
  options.grad_clip_norm = 0.5;
  options.schedule.kind = LrScheduleKind::kCosine;
  options.schedule.base_lr = 1e-2;
  options.schedule.final_lr = 1e-3;
  options.schedule.warmup_steps = 2;
  options.schedule.total_steps = 12;
  return options;
}

// Trains the toy problem (dropout on, so the torch RNG matters) up to optimiser step `stop`,
// checkpointing every 4 steps; resumes from the directory's latest checkpoint when `resume`.
// Returns the loss of every optimiser step run, keyed by step (1-based).
std::map<int64_t, double> RunToy(const std::string& dir, bool resume, int64_t stop) {
  const ToyData data;
  torch::manual_seed(resume ? 999 : 5);  // a resumed run must not depend on its own seed
  ToyModel model(32, 0.2);
  OptimizerStepper stepper(model->parameters(), ToyOptimizerOptions());
  ToySampler sampler(resume ? 1 : 77);
  CheckpointManager checkpoints(dir, 2);
  int64_t step = 0;
  if (resume) {
    const TrainingState state = LoadCheckpoint(checkpoints.Latest(), *model, &stepper.adamw());
    step = state.step;
    sampler.Restore(state.sampler_state);
  }
  std::map<int64_t, double> losses;
  for (; step < stop; ++step) {
    double sum = 0;
    for (int micro = 0; micro < 2; ++micro) {
      const torch::Tensor idx = sampler.Next(8);
      const torch::Tensor loss = torch::mse_loss(model->forward(data.x.index({idx})), data.y.index({idx}));
      sum += loss.item<double>();
      stepper.Backward(loss);
    }
    stepper.Step(step);
    losses[step + 1] = sum / 2;
    if ((step + 1) % 4 == 0) checkpoints.Save(*model, stepper.adamw(), {step + 1, sampler.State(), "toy"});
  }
  return losses;
}

TEST(Checkpoint, ResumedRunReproducesTheUninterruptedLosses) {
  torch::set_num_threads(1);
  const std::map<int64_t, double> full = RunToy(TempDir("full"), false, 12);
  const std::string dir = TempDir("stopped");
  RunToy(dir, false, 6);  // stopped after step 6; the latest checkpoint is that of step 4
  EXPECT_EQ(ReadCheckpointState(CheckpointManager(dir, 2).Latest()).step, 4);
  const std::map<int64_t, double> resumed = RunToy(dir, true, 12);
  ASSERT_EQ(resumed.size(), 8u);
  for (const auto& [step, loss] : resumed) {
    EXPECT_NEAR(loss, full.at(step), 1e-6 * std::abs(full.at(step))) << "step " << step;
  }
  // The losses did move (the toy problem learns), so equality is not trivial.
  EXPECT_LT(full.at(12), full.at(1));
}

TEST(Checkpoint, KeepsTheNewestKAndPointsLatestAtTheLastOne) {
  const std::string dir = TempDir("keep");
  ToyModel model(4, 0.0);
  OptimizerStepper stepper(model->parameters(), OptimizerOptions());
  CheckpointManager checkpoints(dir, 2);
  for (int64_t step : {10, 20, 30}) checkpoints.Save(*model, stepper.adamw(), {step, "s" + std::to_string(step), ""});
  const std::vector<std::string> kept = checkpoints.List();
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(fs::path(kept[0]).filename(), "ckpt_00000020.pt");
  EXPECT_EQ(fs::path(checkpoints.Latest()).filename(), "ckpt_00000030.pt");
  EXPECT_EQ(ReadCheckpointState(checkpoints.Latest()).sampler_state, "s30");
}

TEST(Checkpoint, TruncatedOrForeignFilesAreInputErrors) {
  const std::string dir = TempDir("corrupt");
  ToyModel model(4, 0.0);
  OptimizerStepper stepper(model->parameters(), OptimizerOptions());
  const std::string good = CheckpointManager(dir, 3).Save(*model, stepper.adamw(), {1, "", ""});
  const std::string bytes = [&] {
    std::ifstream in(good, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const std::string torn = dir + "/torn.pt";
  std::ofstream(torn, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  EXPECT_THROW(ReadCheckpointState(torn), InputError);
  EXPECT_THROW(LoadCheckpoint(dir + "/missing.pt", *model, nullptr), InputError);
  ToyModel other(8, 0.0);  // different shapes
  EXPECT_THROW(LoadCheckpoint(good, *other, nullptr), InputError);
}

// ---------------------------------------------------------------- child processes

// Worker: writes checkpoints of a 16 MB model in a loop until killed.
TEST(DISABLED_TrainWorker, WriteCheckpointsForever) {
  const char* dir = std::getenv("RRR_TEST_CKPT_DIR");
  ASSERT_NE(dir, nullptr);
  torch::manual_seed(0);
  ToyModel model(1 << 20, 0.0);  // 4 * 2^20 + 2^20 + 2 * 2^20 + 2 floats: about 28 MB
  OptimizerStepper stepper(model->parameters(), OptimizerOptions());
  CheckpointManager checkpoints(dir, 2);
  for (int64_t step = 1;; ++step) checkpoints.Save(*model, stepper.adamw(), {step, std::to_string(step), ""});
}

TEST(Checkpoint, AProcessKilledMidWriteLeavesTheLastGoodCheckpoint) {
  const std::string dir = TempDir("killed");
  const pid_t pid = LaunchWorker("DISABLED_TrainWorker.WriteCheckpointsForever", {{"RRR_TEST_CKPT_DIR", dir}});
  // Wait for the first complete checkpoint, then kill at a moment that is very likely mid-write
  // (the worker does nothing but write).
  CheckpointManager checkpoints(dir, 2);
  for (int i = 0; i < 600 && checkpoints.Latest().empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_FALSE(checkpoints.Latest().empty()) << "worker wrote no checkpoint";
  std::this_thread::sleep_for(std::chrono::milliseconds(170));
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  const std::string latest = checkpoints.Latest();
  ToyModel model(1 << 20, 0.0);
  const TrainingState state = LoadCheckpoint(latest, *model, nullptr);
  EXPECT_EQ(state.sampler_state, std::to_string(state.step));
  EXPECT_EQ(fs::path(latest).filename().string(), [&] {
    char name[32];
    std::snprintf(name, sizeof(name), "ckpt_%08lld.pt", static_cast<long long>(state.step));
    return std::string(name);
  }());
  // Every file the manager lists is complete; leftovers of the killed write are never listed.
  for (const std::string& path : checkpoints.List()) EXPECT_NO_THROW(ReadCheckpointState(path)) << path;
}

// ---------------------------------------------------------------- data parallelism

// Worker: trains the toy problem for 5 steps on its rank's shard of each global batch of 8 and
// saves the final parameters to RRR_TEST_OUT.
TEST(DISABLED_TrainWorker, DataParallelToy) {
  torch::set_num_threads(1);
  const DistributedEnvironment env = DistributedEnvironment::FromEnvironment();
  DataParallel parallel(env, /*bucket_mb=*/0.0003, std::chrono::seconds(60));  // tiny buckets: several
  const ToyData data;
  torch::manual_seed(100 + env.rank);  // ranks start different; Broadcast makes them equal
  ToyModel model(16, 0.0);
  parallel.Broadcast(model->parameters());
  OptimizerOptions options;
  options.grad_clip_norm = 0.5;
  options.schedule.base_lr = 1e-2;
  OptimizerStepper stepper(model->parameters(), options,
                           [&](const std::vector<torch::Tensor>& g) { parallel.AverageGradients(g); });
  ToySampler sampler(3);
  for (int64_t step = 0; step < 5; ++step) {
    const torch::Tensor global = sampler.Next(8);  // same on every rank
    const std::vector<int64_t> mine = RankShard(8, env.rank, env.world_size);
    const torch::Tensor idx = global.index({torch::tensor(mine, torch::kLong)});
    stepper.Backward(torch::mse_loss(model->forward(data.x.index({idx})), data.y.index({idx})));
    stepper.Step(step);
  }
  if (parallel.is_main()) torch::save(model->parameters(), std::getenv("RRR_TEST_OUT"));
  parallel.Barrier();
}

TEST(DataParallel, TwoGlooProcessesWithHalfBatchesEqualOneProcessWithTheWholeBatch) {
  const std::string dir = TempDir("dp");
  const int port = FreePort();
  std::vector<pid_t> ranks;
  for (int rank = 0; rank < 2; ++rank) {
    ranks.push_back(LaunchWorker("DISABLED_TrainWorker.DataParallelToy", {{"RANK", std::to_string(rank)},
                                                                          {"WORLD_SIZE", "2"},
                                                                          {"LOCAL_RANK", std::to_string(rank)},
                                                                          {"MASTER_ADDR", "127.0.0.1"},
                                                                          {"MASTER_PORT", std::to_string(port)},
                                                                          {"RRR_TEST_OUT", dir + "/two.pt"}}));
  }
  const pid_t single = LaunchWorker("DISABLED_TrainWorker.DataParallelToy",
                                    {{"RANK", "0"}, {"WORLD_SIZE", "1"}, {"RRR_TEST_OUT", dir + "/one.pt"}});
  for (pid_t pid : ranks) EXPECT_EQ(WaitExit(pid), 0);
  EXPECT_EQ(WaitExit(single), 0);
  std::vector<torch::Tensor> one, two;
  torch::load(one, dir + "/one.pt");
  torch::load(two, dir + "/two.pt");
  ASSERT_EQ(one.size(), 4u);
  EXPECT_LT(MaxDifference(one, two), 1e-5);
  // Training moved the parameters (rank 0's initial values are seeded with 100).
  torch::manual_seed(100);
  ToyModel initial(16, 0.0);
  EXPECT_GT(MaxDifference(one, ParameterCopies(*initial)), 1e-3);
}

// Ranks on their devices and the back-end choice, without a GPU: the logic takes the visible device
// count and NCCL's availability as inputs.
TEST(DataParallel, ASingleProcessJoinsAGroupOfOneOnlyWhenAskedAndItsCollectivesKeepTheValues) {
  DistributedEnvironment alone;
  alone.master_port = FreePort();
  EXPECT_FALSE(DataParallel(alone).joined());
  DataParallel group(alone, 25.0, std::chrono::seconds(30), CollectiveBackend::kGloo, torch::Device(torch::kCPU),
                     /*join_when_alone=*/true);
  ASSERT_TRUE(group.joined());
  const torch::Tensor grad = torch::arange(6, torch::kFloat).reshape({2, 3});
  const torch::Tensor before = grad.clone();
  group.AverageGradients({grad});
  group.Broadcast({grad});
  EXPECT_TRUE(torch::equal(grad, before));
  EXPECT_DOUBLE_EQ(group.Mean(2.5), 2.5);
  group.Barrier();
}

TEST(DistributedDevices, EachCudaRankGetsItsLocalGpuAndBadRequestsAreClearErrors) {
  EXPECT_EQ(RankDevice("cpu", 3, 0), torch::Device(torch::kCPU));
  EXPECT_EQ(RankDevice("cuda", 0, 8), torch::Device(torch::kCUDA, 0));
  EXPECT_EQ(RankDevice("cuda", 5, 8), torch::Device(torch::kCUDA, 5));
  try {
    RankDevice("cuda", 4, 4);
    FAIL() << "LOCAL_RANK 4 of 4 GPUs accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "device");
    EXPECT_NE(std::string(e.what()).find("4 visible"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RankDevice("cuda", 0, 0), InputError);  // no GPU
  EXPECT_THROW(RankDevice("tpu", 0, 8), InputError);
  // The machine running the tests: cuda is refused exactly when no device is visible.
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(SelectRankDevice("cuda", 0), InputError);
  }
  EXPECT_EQ(SelectRankDevice("cpu", 1), torch::Device(torch::kCPU));
}

TEST(DistributedDevices, BackendAutoIsNcclOnCudaWhenBuiltInAndGlooOtherwise) {
  const torch::Device cpu(torch::kCPU), gpu(torch::kCUDA, 1);
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kAuto, gpu, true), CollectiveBackend::kNccl);
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kAuto, gpu, false), CollectiveBackend::kGloo);
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kAuto, cpu, true), CollectiveBackend::kGloo);
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kGloo, gpu, true), CollectiveBackend::kGloo);
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kNccl, gpu, true), CollectiveBackend::kNccl);
  for (const auto& [device, available] : {std::pair{cpu, true}, std::pair{gpu, false}}) {
    try {
      ResolveCollectiveBackend(BackendChoice::kNccl, device, available);
      FAIL() << "nccl accepted on " << device << " (available " << available << ")";
    } catch (const InputError& e) {
      EXPECT_EQ(e.location(), "distributed.backend");
    }
  }
  // This build: NCCL only with CUDA, and the default resolution follows it.
  if (NcclCompiledIn()) {
    EXPECT_TRUE(CudaCompiledIn());
  }
  EXPECT_EQ(ResolveCollectiveBackend(BackendChoice::kAuto, gpu),
            NcclCompiledIn() ? CollectiveBackend::kNccl : CollectiveBackend::kGloo);
  if (!NcclCompiledIn()) {
    try {
      ResolveCollectiveBackend(BackendChoice::kNccl, gpu);
      FAIL() << "nccl accepted by a build without it";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("no NCCL"), std::string::npos) << e.what();
    }
  }
}

TEST(DistributedEnvironment, ReadsTorchrunAndSlurmVariablesAndRejectsBadValues) {
  for (const char* v : {"RANK", "WORLD_SIZE", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT", "SLURM_PROCID",
                        "SLURM_NTASKS", "SLURM_LOCALID"}) {
    unsetenv(v);
  }
  DistributedEnvironment env = DistributedEnvironment::FromEnvironment();
  EXPECT_EQ(env.world_size, 1);
  EXPECT_FALSE(env.distributed());
  setenv("SLURM_PROCID", "3", 1);
  setenv("SLURM_NTASKS", "8", 1);
  setenv("SLURM_LOCALID", "1", 1);
  setenv("MASTER_ADDR", "node07", 1);
  setenv("MASTER_PORT", "29611", 1);
  env = DistributedEnvironment::FromEnvironment();
  EXPECT_EQ(env.rank, 3);
  EXPECT_EQ(env.world_size, 8);
  EXPECT_EQ(env.local_rank, 1);
  EXPECT_EQ(env.master_addr, "node07");
  EXPECT_EQ(env.master_port, 29611);
  setenv("RANK", "x1", 1);
  try {
    DistributedEnvironment::FromEnvironment();
    FAIL() << "malformed RANK accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.location(), "RANK");
  }
  setenv("RANK", "8", 1);
  EXPECT_THROW(DistributedEnvironment::FromEnvironment(), InputError);  // rank >= world size
  for (const char* v : {"RANK", "MASTER_ADDR", "MASTER_PORT", "SLURM_PROCID", "SLURM_NTASKS", "SLURM_LOCALID"}) {
    unsetenv(v);
  }
  EXPECT_EQ(RankShard(7, 1, 2), (std::vector<int64_t>{1, 3, 5}));
}

}  // namespace
}  // namespace rrr
