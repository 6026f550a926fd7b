# libFuzzer targets (scripts/fuzz.sh). Configured only with -DSPECULA_FUZZ=ON and clang; the
# top-level CMakeLists.txt then instruments every library with address,undefined and
# fuzzer-no-link, and these executables link libFuzzer's main.
function(specula_fuzz_target name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE specula_api)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

specula_fuzz_target(fuzz_scene_loader fuzz_scene_loader.cpp)
specula_fuzz_target(fuzz_mesh_file fuzz_mesh_file.cpp)

# The HTTP layer: the server's own sources (all but main.cpp) compiled into the target, and the
# OpenAPI header generated as server/CMakeLists.txt generates it.
file(GLOB SPECULA_FUZZ_SERVER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/server/*.cpp)
list(FILTER SPECULA_FUZZ_SERVER_SOURCES EXCLUDE REGEX "/server/main\\.cpp$")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/api/openapi.yaml)
file(READ ${PROJECT_SOURCE_DIR}/api/openapi.yaml SPECULA_OPENAPI_YAML)
configure_file(${PROJECT_SOURCE_DIR}/server/openapi_yaml.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_openapi_yaml.h @ONLY)
specula_fuzz_target(fuzz_http_request fuzz_http_request.cpp ${SPECULA_FUZZ_SERVER_SOURCES})
target_include_directories(fuzz_http_request PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(fuzz_http_request PRIVATE PkgConfig::HTTPLIB)
