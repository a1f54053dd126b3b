// data_loaders/readers/training_datasets: registers the readers of the paper's 15 training
// datasets (one file pair per dataset in this folder) with a DatasetRegistry.
#pragma once

#include "data_loaders/registry.h"

namespace rrr {

// Calls the Register function of every training-set reader in data_loaders/readers/.
void RegisterTrainingDatasets(DatasetRegistry& registry);

}  // namespace rrr
