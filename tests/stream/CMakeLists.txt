rrr_add_test(test_stream
  SOURCES pose_aggregation_test.cpp keyframe_bank_test.cpp outlier_gate_test.cpp stream_backend_test.cpp
    official_policy_test.cpp stream_options_test.cpp
  DEPS rrr_stream nlohmann_json::nlohmann_json)
# The simulator's must-show numbers need the trajectory evaluator (eval sits above stream; tests may use it).
rrr_add_test(test_stream_simulator SOURCES stream_simulator_test.cpp DEPS rrr_stream rrr_eval rrr_io TIMEOUT 600)
