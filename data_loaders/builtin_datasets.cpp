// data_loaders/builtin_datasets: the list of readers in the built-in registry. Each reader
// exposes one `void RegisterXxx(DatasetRegistry&)`; add one line per reader here.
#include "data_loaders/eval_readers/eval_datasets.h"
#include "data_loaders/frame_folder.h"
#include "data_loaders/registry.h"
#include "data_loaders/synthetic_scene.h"
#include "data_loaders/readers/training_datasets.h"

namespace rrr {

void RegisterBuiltinDatasets(DatasetRegistry& registry) {
  RegisterTrainingDatasets(registry);  // data_loaders/readers/*
  RegisterSyntheticDataset(registry);
  RegisterFrameFolderDataset(registry);
  RegisterEvaluationDatasets(registry);  // data_loaders/eval_readers/*
}

}  // namespace rrr
