// data_loaders/eval_readers/eval_datasets: the evaluation-dataset readers of the registry.
#include "data_loaders/eval_readers/eval_datasets.h"

#include "data_loaders/eval_readers/dl3dv_benchmark.h"
#include "data_loaders/eval_readers/eth3d.h"
#include "data_loaders/eval_readers/kitti_depth.h"
#include "data_loaders/eval_readers/nrgbd.h"
#include "data_loaders/eval_readers/robustnerf.h"
#include "data_loaders/eval_readers/scannet_test.h"
#include "data_loaders/eval_readers/seven_scenes.h"
#include "data_loaders/eval_readers/sintel.h"
#include "data_loaders/eval_readers/tum_rgbd.h"

namespace rrr {

void RegisterEvaluationDatasets(DatasetRegistry& registry) {
  RegisterTumRgbd(registry);
  RegisterBonn(registry);
  RegisterSintel(registry);
  RegisterKittiDepth(registry);
  RegisterScanNetTest(registry);
  RegisterSevenScenes(registry);
  RegisterNrgbd(registry);
  RegisterEth3d(registry);
  RegisterDl3dvBenchmark(registry);
  RegisterRobustNerf(registry);
}

}  // namespace rrr
