// data_loaders/eval_readers/eval_datasets: registers the readers of the evaluation datasets
// (one file pair per dataset in this folder) with a DatasetRegistry.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

void RegisterEvaluationDatasets(DatasetRegistry& registry);

}  // namespace rrr
