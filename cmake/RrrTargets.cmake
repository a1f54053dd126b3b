# Helpers that keep every library target and test suite declared the same way.

# rrr_add_library(NAME SOURCES ... DEPS ...): a static library whose headers are included
# as "rrr/<module>/<file>.h" (or "<folder>/<file>.h" for the top-level folders).
function(rrr_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
endfunction()

# rrr_links_torch(OUT TARGETS): OUT is true when one of TARGETS is rrr_model or links it (through
# the rrr targets' public dependencies), i.e. the program uses LibTorch's thread pools.
function(rrr_links_torch out targets)
  set(found FALSE)
  set(queue ${targets})
  set(seen "")
  while(queue AND NOT found)
    list(POP_FRONT queue t)
    if(t IN_LIST seen OR NOT TARGET ${t})
      continue()
    endif()
    list(APPEND seen ${t})
    if(t STREQUAL "rrr_model" OR t STREQUAL "rrr_geometry_torch")
      set(found TRUE)
    else()
      get_target_property(imported ${t} IMPORTED)
      if(NOT imported)
        get_target_property(deps ${t} INTERFACE_LINK_LIBRARIES)
        if(deps)
          list(APPEND queue ${deps})
        endif()
      endif()
    endif()
  endwhile()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

# rrr_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest,
# one ctest entry per test case. Tests find their data through RRR_TEST_DATA_DIR. Programs that use
# LibTorch start with one intra-op thread (tests/common/torch_test_threads.cpp).
function(rrr_add_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set(sources ${ARG_SOURCES})
  rrr_links_torch(torch_test "${ARG_DEPS}")
  if(torch_test)
    # One intra-op thread and OpenBLAS at one, whatever the LibTorch's default (see the file).
    list(APPEND sources ${PROJECT_SOURCE_DIR}/tests/common/torch_test_threads.cpp)
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  if(torch_test)
    target_link_libraries(${name} PRIVATE rrr_model)
  endif()
  target_compile_definitions(${name} PRIVATE
    RRR_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
    RRR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST PROPERTIES TIMEOUT ${ARG_TIMEOUT})
endfunction()
