# GoogleTest suites of rrr_model; the parity fixtures are in tests/data/parity.
rrr_add_test(test_model_heads SOURCES heads_test.cpp DEPS rrr_model TIMEOUT 120)
