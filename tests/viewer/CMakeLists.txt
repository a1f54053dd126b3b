rrr_add_test(test_viewer SOURCES viewer_test.cpp DEPS rrr_viewer rrr_export nlohmann_json::nlohmann_json)
