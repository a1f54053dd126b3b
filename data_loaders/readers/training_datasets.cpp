// data_loaders/readers/training_datasets: the list of training-set readers.
#include "data_loaders/readers/training_datasets.h"

#include "data_loaders/readers/hypersim.h"

namespace rrr {

void RegisterTrainingDatasets(DatasetRegistry& registry) {
  RegisterHyperSim(registry);
}

}  // namespace rrr
