// train/checkpoint: see checkpoint.h.
#include "train/checkpoint.h"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <regex>
#include <sstream>
#include <type_traits>

#include <ATen/CPUGeneratorImpl.h>
#include <torch/torch.h>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "rrr/core/log.h"
#include "rrr/model/torch_compat.h"

namespace rrr {
namespace {

namespace fs = std::filesystem;
constexpr const char* kFormat = "rrr-train-checkpoint-v2";
constexpr const char* kLatest = "latest";

std::string CheckpointName(int64_t step) {
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt_%08lld.pt", static_cast<long long>(step));
  return name;
}

torch::serialize::InputArchive OpenArchive(const std::string& path) {
  if (!fs::is_regular_file(path)) throw InputError(path, "", "checkpoint file not found");
  torch::serialize::InputArchive archive;
  bool tagged = false;
  try {
    archive.load_from(path, torch::Device(torch::kCPU));
    c10::IValue format;
    archive.read("format", format);
    tagged = format.isString() && format.toStringRef() == kFormat;
  } catch (const c10::Error&) {
    tagged = false;
  }
  if (!tagged) {
    throw InputError(path, "", "not a complete rrr training checkpoint (torn, corrupt or another format)",
                     std::string("a file written by `rrr train` (") + kFormat + ")");
  }
  return archive;
}

// The model's parameters then buffers, by dotted name, in module order.
std::vector<std::pair<std::string, torch::Tensor>> ModelTensors(torch::nn::Module& model) {
  std::vector<std::pair<std::string, torch::Tensor>> tensors;
  for (auto& item : model.named_parameters(/*recurse=*/true)) tensors.emplace_back(item.key(), item.value());
  for (auto& item : model.named_buffers(/*recurse=*/true)) tensors.emplace_back(item.key(), item.value());
  return tensors;
}

// Tensors are stored under numbered keys with their names in a list, so that loading can check
// every name and shape (LibTorch's Module::load would silently take tensors of another shape).
void WriteModelTensors(torch::nn::Module& model, torch::serialize::OutputArchive& archive) {
  c10::List<std::string> names;
  const auto tensors = ModelTensors(model);
  for (size_t k = 0; k < tensors.size(); ++k) {
    names.push_back(tensors[k].first);
    archive.write("model_" + std::to_string(k), tensors[k].second.detach(), /*is_buffer=*/true);
  }
  archive.write("model_names", c10::IValue(names));
}

void ReadModelTensors(torch::serialize::InputArchive& archive, torch::nn::Module& model, const std::string& path) {
  c10::IValue value;
  archive.read("model_names", value);
  std::vector<std::string> names;
  for (const c10::IValue& name : value.toListRef()) names.push_back(name.toStringRef());
  const auto tensors = ModelTensors(model);
  if (names.size() != tensors.size()) {
    throw InputError(
        path, "model",
        "holds " + std::to_string(names.size()) + " tensors, the model has " + std::to_string(tensors.size()),
        "a checkpoint of the same model configuration");
  }
  torch::NoGradGuard no_grad;
  for (size_t k = 0; k < tensors.size(); ++k) {
    torch::Tensor stored;
    archive.read("model_" + std::to_string(k), stored, /*is_buffer=*/true);
    const torch::Tensor& target = tensors[k].second;
    if (names[k] != tensors[k].first || stored.sizes() != target.sizes() ||
        stored.scalar_type() != target.scalar_type()) {
      std::ostringstream problem;
      problem << "tensor " << k << " is '" << names[k] << "' " << stored.sizes() << " " << stored.scalar_type()
              << ", the model has '" << tensors[k].first << "' " << target.sizes() << " " << target.scalar_type();
      throw InputError(path, "model", problem.str(), "a checkpoint of the same model configuration");
    }
    target.copy_(stored);  // in place: the optimiser keeps referring to the same tensors
  }
}

TrainingState ReadState(torch::serialize::InputArchive& archive) {
  TrainingState state;
  c10::IValue value;
  archive.read("step", value);
  state.step = value.toInt();
  archive.read("sampler_state", value);
  state.sampler_state = value.toStringRef();
  archive.read("options_yaml", value);
  state.options_yaml = value.toStringRef();
  return state;
}

// AdamW's per-parameter state (step count, first and second moments), stored by position in the
// optimiser's parameter list. LibTorch's own optimiser archive keys the state by tensor address and
// fills a parameter without saved state with a null entry that its step() then dereferences; an
// explicit list avoids both and lets loading check every shape.
// The optimiser's state-map key of a parameter (its type differs between LibTorch versions).
template <typename Optimizer>
auto StateKey(Optimizer& optimizer, const torch::Tensor& p) {
  using Key = typename std::decay_t<decltype(optimizer.state())>::key_type;
  return torch_compat::OptimizerStateKey<Key>(p.unsafeGetTensorImpl());
}

void WriteAdamWState(torch::optim::AdamW& optimizer, torch::serialize::OutputArchive& archive) {
  int64_t k = 0;
  for (auto& group : optimizer.param_groups()) {
    for (auto& p : group.params()) {
      const auto it = optimizer.state().find(StateKey(optimizer, p));
      const bool present = it != optimizer.state().end() && it->second != nullptr;
      const std::string key = "adamw_" + std::to_string(k);
      archive.write(key + "_present", c10::IValue(present));
      if (present) {
        const auto& state = static_cast<const torch::optim::AdamWParamState&>(*it->second);
        archive.write(key + "_step", c10::IValue(state.step()));
        archive.write(key + "_exp_avg", state.exp_avg(), /*is_buffer=*/true);
        archive.write(key + "_exp_avg_sq", state.exp_avg_sq(), /*is_buffer=*/true);
      }
      ++k;
    }
  }
  archive.write("adamw_count", c10::IValue(k));
}

void ReadAdamWState(torch::serialize::InputArchive& archive, torch::optim::AdamW& optimizer, const std::string& path) {
  c10::IValue value;
  archive.read("adamw_count", value);
  std::vector<torch::Tensor> params;
  for (auto& group : optimizer.param_groups()) {
    for (auto& p : group.params()) params.push_back(p);
  }
  if (value.toInt() != static_cast<int64_t>(params.size())) {
    throw InputError(path, "optimizer",
                     "holds the state of " + std::to_string(value.toInt()) + " parameters, the run trains " +
                         std::to_string(params.size()),
                     "a checkpoint of the same model and trainable set");
  }
  optimizer.state().clear();
  for (size_t k = 0; k < params.size(); ++k) {
    const std::string key = "adamw_" + std::to_string(k);
    archive.read(key + "_present", value);
    if (!value.toBool()) continue;
    auto state = std::make_unique<torch::optim::AdamWParamState>();
    archive.read(key + "_step", value);
    state->step(value.toInt());
    torch::Tensor exp_avg, exp_avg_sq;
    archive.read(key + "_exp_avg", exp_avg, /*is_buffer=*/true);
    archive.read(key + "_exp_avg_sq", exp_avg_sq, /*is_buffer=*/true);
    if (exp_avg.sizes() != params[k].sizes() || exp_avg_sq.sizes() != params[k].sizes()) {
      std::ostringstream problem;
      problem << "optimiser state " << k << " has shape " << exp_avg.sizes() << ", the parameter " << params[k].sizes();
      throw InputError(path, "optimizer", problem.str(), "a checkpoint of the same model and trainable set");
    }
    state->exp_avg(exp_avg.to(params[k].options()));
    state->exp_avg_sq(exp_avg_sq.to(params[k].options()));
    optimizer.state()[StateKey(optimizer, params[k])] = std::move(state);
  }
}

}  // namespace

void CheckpointOptions::Check() const {
  RequireOption(every >= 1, "every", "must be at least 1", ">= 1");
  RequireOption(keep_last >= 1, "keep_last", "must be at least 1", ">= 1");
}

CheckpointManager::CheckpointManager(std::string directory, int keep_last)
    : directory_(std::move(directory)), keep_last_(keep_last) {
  RRR_CHECK(keep_last_ >= 1) << "keep_last must be >= 1";
  CreateDirectories(directory_);
}

std::string CheckpointManager::Save(torch::nn::Module& model, torch::optim::AdamW& optimizer,
                                    const TrainingState& state) const {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kFormat)));
  archive.write("step", c10::IValue(state.step));
  archive.write("sampler_state", c10::IValue(state.sampler_state));
  archive.write("options_yaml", c10::IValue(state.options_yaml));
  WriteModelTensors(model, archive);
  WriteAdamWState(optimizer, archive);
  {
    auto generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    archive.write("rng_cpu", generator.get_state(), /*is_buffer=*/true);
  }

  const std::string path = (fs::path(directory_) / CheckpointName(state.step)).string();
  AtomicFileWriter writer(path);
  // The callback must not throw: LibTorch's zip writer would then check its position in its
  // destructor during the unwinding and abort the process (a full disk crashed `rrr train`; found by
  // CliWriteFailures.TrainOnAFullDiskNamesTheCheckpointAndKeepsThePreviousOne). The first failure
  // is kept, the rest of the archive is dropped, and the failure is rethrown once LibTorch is done.
  std::exception_ptr failure;
  archive.save_to([&writer, &failure](const void* data, size_t size) {
    if (!failure) {
      try {
        writer.Write(data, size);
      } catch (...) {
        failure = std::current_exception();
      }
    }
    return size;
  });
  if (failure) std::rethrow_exception(failure);  // the writer's destructor removes the temporary
  writer.Commit();
  // The pointer moves only once the checkpoint itself is complete and renamed into place.
  WriteFileAtomic((fs::path(directory_) / kLatest).string(), CheckpointName(state.step) + "\n");

  const std::vector<std::string> all = List();
  for (size_t k = 0; k + keep_last_ < all.size(); ++k) {
    if (all[k] != path) fs::remove(all[k]);
  }
  return path;
}

std::vector<std::string> CheckpointManager::List() const {
  static const std::regex pattern(R"(^ckpt_(\d{8})\.pt$)");
  std::vector<std::string> names;
  if (!fs::is_directory(directory_)) return names;
  for (const auto& entry : fs::directory_iterator(directory_)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_regular_file() && std::regex_match(name, pattern)) names.push_back(name);
  }
  std::sort(names.begin(), names.end());  // zero-padded steps sort as numbers
  for (auto& n : names) n = (fs::path(directory_) / n).string();
  return names;
}

std::string CheckpointManager::Latest() const {
  const fs::path pointer = fs::path(directory_) / kLatest;
  if (fs::is_regular_file(pointer)) {
    std::string name = ReadFileToString(pointer.string());
    while (!name.empty() && (name.back() == '\n' || name.back() == '\r')) name.pop_back();
    const fs::path path = fs::path(directory_) / name;
    if (!name.empty() && name.find('/') == std::string::npos && fs::is_regular_file(path)) return path.string();
    RRR_LOG(kWarning) << pointer.string() << " names a missing checkpoint '" << name << "'; using the newest file";
  }
  const std::vector<std::string> all = List();
  return all.empty() ? std::string() : all.back();
}

TrainingState LoadCheckpoint(const std::string& path, torch::nn::Module& model, torch::optim::AdamW* optimizer) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  TrainingState state = ReadState(archive);
  try {
    ReadModelTensors(archive, model, path);
    if (optimizer != nullptr) ReadAdamWState(archive, *optimizer, path);
    torch::Tensor rng;
    archive.read("rng_cpu", rng, /*is_buffer=*/true);
    auto generator = at::detail::getDefaultCPUGenerator();
    std::lock_guard<std::mutex> lock(generator.mutex());
    generator.set_state(rng);
  } catch (const c10::Error& e) {
    throw InputError(path, "",
                     std::string("checkpoint does not fit this model or optimiser: ") + e.what_without_backtrace(),
                     "a checkpoint of the same model configuration");
  }
  return state;
}

TrainingState ReadCheckpointState(const std::string& path) {
  torch::serialize::InputArchive archive = OpenArchive(path);
  return ReadState(archive);
}

}  // namespace rrr
