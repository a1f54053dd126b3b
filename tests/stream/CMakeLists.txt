rrr_add_test(test_stream
  SOURCES pose_aggregation_test.cpp keyframe_bank_test.cpp outlier_gate_test.cpp stream_backend_test.cpp
    official_policy_test.cpp stream_options_test.cpp
  DEPS rrr_stream nlohmann_json::nlohmann_json)
