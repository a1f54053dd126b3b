rrr_add_test(test_eval SOURCES trajectory_metrics_test.cpp DEPS rrr_eval rrr_io)
