# GoogleTest suites of rrr_model; the parity fixtures are in tests/data/parity.
rrr_add_test(test_model_heads SOURCES heads_test.cpp DEPS rrr_model TIMEOUT 120)
rrr_add_test(test_model SOURCES network_parity_test.cpp streaming_test.cpp checkpoint_config_test.cpp
  DEPS rrr_model TIMEOUT 300)
