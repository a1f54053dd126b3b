rrr_add_test(test_io SOURCES trajectory_io_test.cpp DEPS rrr_io)
