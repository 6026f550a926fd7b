# Benchmarks: programs that print figures, never run as tests.
find_package(benchmark REQUIRED)
add_executable(image_encode_bench image_encode_bench.cpp)
target_link_libraries(image_encode_bench PRIVATE specula_core benchmark::benchmark)

# Speed against error (issue 5): samplers x light sampling x spp and adaptive, on the scenes in
# scenes/; writes docs/bench/speed_vs_error.csv. See docs/bench/README.md.
add_executable(speed_vs_error speed_vs_error.cpp)
target_link_libraries(speed_vs_error PRIVATE specula_api)
target_compile_definitions(speed_vs_error PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Scaling tables (issue 8); the quick mode is a smoke test (label bench).
add_executable(scaling_bench scaling_bench.cpp)
target_link_libraries(scaling_bench PRIVATE specula_core)
add_test(NAME scaling_bench_quick COMMAND scaling_bench --quick)
set_tests_properties(scaling_bench_quick PROPERTIES LABELS bench TIMEOUT 60)

add_executable(embree_baseline embree_baseline.cpp)
target_link_libraries(embree_baseline PRIVATE specula_api)
target_compile_definitions(embree_baseline PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(light_sampler_bench light_sampler_bench.cpp)
target_link_libraries(light_sampler_bench PRIVATE specula_core benchmark::benchmark)

# Load (issue 7): many connections submitting, polling and canceling against a real server; the
# same run as the server test ServerLoad.*, with any settings. See README, "Reliability and security".
add_executable(load_test load_test.cpp ../server/load_client.cpp ../server/server_process.cpp)
target_link_libraries(load_test PRIVATE specula_api PkgConfig::HTTPLIB)
target_include_directories(load_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(load_test PRIVATE SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(load_test specula)

# Server overhead (issue 8, item 5): a real `specula serve` on loopback, via the tests/server
# fixture; the quick mode is a smoke test (label bench).
add_executable(server_overhead_bench server_overhead_bench.cpp ${PROJECT_SOURCE_DIR}/tests/server/server_process.cpp)
target_link_libraries(server_overhead_bench PRIVATE specula_core PkgConfig::HTTPLIB)
target_include_directories(server_overhead_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(server_overhead_bench PRIVATE SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(server_overhead_bench specula)
add_test(NAME server_overhead_bench_quick COMMAND server_overhead_bench --quick)
set_tests_properties(server_overhead_bench_quick PROPERTIES LABELS bench TIMEOUT 60)
