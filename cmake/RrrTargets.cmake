# Helpers that keep every library target and test suite declared the same way.

# rrr_add_library(NAME SOURCES ... DEPS ...): a static library whose headers are included
# as "rrr/<module>/<file>.h" (or "<folder>/<file>.h" for the top-level folders).
function(rrr_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# rrr_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest,
# one ctest entry per test case. Tests find their data through RRR_TEST_DATA_DIR.
function(rrr_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    RRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    RRR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()
