# rrr_viewer: `rrr view`, a local web page for an output folder (docs/viewer.md). The page
# (web/index.html, web/viewer.js) is compiled in; three.js comes from its npm package, which
# scripts/setup.sh installs into tools/npm/ (RRR_THREE_DIR overrides it at run time).
find_package(PkgConfig REQUIRED)
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html RRR_VIEWER_INDEX_HTML)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js RRR_VIEWER_JS)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS web/index.html web/viewer.js)
configure_file(viewer_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp @ONLY)
rrr_add_library(rrr_viewer
  SOURCES viewer_server.cpp ${CMAKE_CURRENT_BINARY_DIR}/viewer_assets.cpp
  DEPS rrr_export rrr_io rrr_geometry rrr_core
  PRIVATE_DEPS PkgConfig::CPP_HTTPLIB nlohmann_json::nlohmann_json)
target_compile_definitions(rrr_viewer PRIVATE
  RRR_DEFAULT_THREE_DIR="${PROJECT_SOURCE_DIR}/tools/npm/node_modules/three")
