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

# The HTTP layer: the server's own sources (all but main.cpp, with cluster mode's) compiled into the
# target, with the headers server/CMakeLists.txt generates (the OpenAPI document, the scene schema,
# the build info), and cluster mode's database library.
file(GLOB SPECULA_FUZZ_SERVER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/server/*.cpp
     ${PROJECT_SOURCE_DIR}/server/cluster/*.cpp)
list(FILTER SPECULA_FUZZ_SERVER_SOURCES EXCLUDE REGEX "/server/main\\.cpp$")
specula_fuzz_target(fuzz_http_request fuzz_http_request.cpp ${SPECULA_FUZZ_SERVER_SOURCES})
target_include_directories(fuzz_http_request PRIVATE ${PROJECT_BINARY_DIR}/server/generated)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(fuzz_http_request PRIVATE specula::httplib OpenSSL::Crypto specula_cluster_db)
