// data_loaders/readers/training_datasets: the list of training-set readers.
#include "data_loaders/readers/training_datasets.h"

#include "data_loaders/readers/co3d.h"
#include "data_loaders/readers/dynamic_replica.h"
#include "data_loaders/readers/hypersim.h"
#include "data_loaders/readers/scannet.h"
#include "data_loaders/readers/tartanair.h"

namespace rrr {

void RegisterTrainingDatasets(DatasetRegistry& registry) {
  RegisterHyperSim(registry);
  RegisterTartanAir(registry);
  RegisterScanNet(registry);
  RegisterCo3dV2(registry);
  RegisterDynamicReplica(registry);
}

}  // namespace rrr
