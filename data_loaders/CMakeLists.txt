# rrr_data: the dataset layer -- common frame / sequence representation, dataset interface and
# registry, conversions, readers, synthetic scenes, clip sampling. No LibTorch here (images are
# cv::Mat). Depends on rrr_io, rrr_geometry, rrr_core.
rrr_add_library(rrr_data
  SOURCES
    frame.cpp
    sequence.cpp
    dataset.cpp
    registry.cpp
    builtin_datasets.cpp
    conversions.cpp
    synthetic_scene.cpp
    frame_folder.cpp
    data_check.cpp
    clip_sampler.cpp
    view_preprocess.cpp
    clip_shape.cpp
    clip_prefetcher.cpp
    eval_readers/eval_datasets.cpp
    eval_readers/tum_rgbd.cpp
    eval_readers/sintel.cpp
    eval_readers/kitti_depth.cpp
    eval_readers/scannet_test.cpp
    eval_readers/seven_scenes.cpp
    eval_readers/nrgbd.cpp
    eval_readers/colmap_scene.cpp
    eval_readers/eth3d.cpp
    eval_readers/robustnerf.cpp
    eval_readers/dl3dv_benchmark.cpp
  DEPS rrr_io rrr_geometry rrr_core opencv_core opencv_imgproc opencv_imgcodecs
  PRIVATE_DEPS hdf5::hdf5)
add_subdirectory(readers)  # training-set readers (data_loaders/readers/CMakeLists.txt)
