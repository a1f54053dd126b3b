// data_loaders/eval_readers/eval_datasets: the evaluation-dataset readers of the registry.
#include "data_loaders/eval_readers/eval_datasets.h"

#include "data_loaders/eval_readers/kitti_depth.h"
#include "data_loaders/eval_readers/nrgbd.h"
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
}

}  // namespace rrr
