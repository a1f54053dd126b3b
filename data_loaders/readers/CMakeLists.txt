# The training-set readers (data_loaders/readers/) and conversions_extra, compiled into rrr_data.
# gzip (CO3D / Dynamic Replica .jgz annotations) uses zlib, which HDF5's library list already
# links (HDF5_C_LIBRARY_z, found by find_package(HDF5) in cmake/RrrDependencies.cmake).
target_sources(rrr_data PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/../conversions_extra.cpp
  reader_util.cpp
  training_datasets.cpp
  hypersim.cpp
  tartanair.cpp
  scannet.cpp
  pytorch3d_annotations.cpp
  co3d.cpp
  dynamic_replica.cpp
  vkitti2.cpp
  arkitscenes.cpp
  wildrgbd.cpp
  spring.cpp
  mvs_synth.cpp
  omniworld.cpp
  mapfree.cpp
  dl3dv.cpp
  ase.cpp
  scannetpp.cpp)
target_link_libraries(rrr_data PRIVATE nlohmann_json::nlohmann_json ${HDF5_C_LIBRARY_z})
