# Runs the real `rrr` binary as a user would and checks its output and exit codes.
# The kill and resume tests spawn dozens of rrr processes; beside another test on 2 cores they take
# 3-6x their time alone (the train kill test: 47 s alone, past 300 s in a clean-clone CI run).
rrr_add_test(test_cli SOURCES cli_test.cpp cli_tools_test.cpp train_cli_test.cpp stop_signal_cli_test.cpp
  write_failure_cli_test.cpp kill_cli_test.cpp resume_cli_test.cpp export_cli_test.cpp live_cli_test.cpp view_cli_test.cpp DEPS rrr_model nlohmann_json::nlohmann_json
  TIMEOUT 900)
add_dependencies(test_cli rrr)
target_compile_definitions(test_cli PRIVATE RRR_PROGRAM="$<TARGET_FILE:rrr>" RRR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
