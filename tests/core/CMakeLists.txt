rrr_add_test(test_core SOURCES error_test.cpp options_test.cpp file_util_test.cpp stop_signal_test.cpp DEPS rrr_core)
