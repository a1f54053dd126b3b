rrr_add_test(test_export SOURCES track_fusion_test.cpp exporters_test.cpp pictures_test.cpp gltf_scene_test.cpp
  DEPS rrr_export nlohmann_json::nlohmann_json)
# The glTF validator lives in the source tree's tools/npm/ (scripts/setup.sh).
target_compile_definitions(test_export PRIVATE RRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
