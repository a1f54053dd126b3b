# GoogleTest suites, one folder per source module. Test data lives in tests/data/.
add_subdirectory(core)
add_subdirectory(geometry)
add_subdirectory(io)
add_subdirectory(data_loaders)
add_subdirectory(train)
add_subdirectory(eval)
add_subdirectory(cli)
