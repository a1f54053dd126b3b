// data_loaders/readers/training_datasets: the list of training-set readers.
#include "data_loaders/readers/training_datasets.h"

#include "data_loaders/readers/arkitscenes.h"
#include "data_loaders/readers/ase.h"
#include "data_loaders/readers/co3d.h"
#include "data_loaders/readers/dl3dv.h"
#include "data_loaders/readers/dynamic_replica.h"
#include "data_loaders/readers/hypersim.h"
#include "data_loaders/readers/mapfree.h"
#include "data_loaders/readers/mvs_synth.h"
#include "data_loaders/readers/omniworld.h"
#include "data_loaders/readers/scannet.h"
#include "data_loaders/readers/scannetpp.h"
#include "data_loaders/readers/spring.h"
#include "data_loaders/readers/tartanair.h"
#include "data_loaders/readers/vkitti2.h"
#include "data_loaders/readers/wildrgbd.h"

namespace rrr {

void RegisterTrainingDatasets(DatasetRegistry& registry) {
  RegisterHyperSim(registry);
  RegisterTartanAir(registry);
  RegisterScanNet(registry);
  RegisterCo3dV2(registry);
  RegisterDynamicReplica(registry);
  RegisterVirtualKitti2(registry);
  RegisterArkitScenes(registry);
  RegisterWildRgbd(registry);
  RegisterSpring(registry);
  RegisterMvsSynth(registry);
  RegisterOmniWorldGame(registry);
  RegisterMapFree(registry);
  RegisterDl3dv(registry);
  RegisterAse(registry);
  RegisterScanNetPP(registry);
}

}  // namespace rrr
