# Benchmarks: programs that print figures, never run as tests.
find_package(benchmark REQUIRED)
add_executable(image_encode_bench image_encode_bench.cpp)
target_link_libraries(image_encode_bench PRIVATE specula_core benchmark::benchmark)

# Speed against error: samplers x light sampling x spp and adaptive, on the scenes in
# scenes/; writes docs/bench/speed_vs_error.csv. See docs/bench/README.md.
add_executable(speed_vs_error speed_vs_error.cpp)
target_link_libraries(speed_vs_error PRIVATE specula_api)
target_compile_definitions(speed_vs_error PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Scaling tables (docs/performance.md, "Scaling"); the quick mode is a smoke test (label bench).
add_executable(scaling_bench scaling_bench.cpp)
target_link_libraries(scaling_bench PRIVATE specula_core)
add_test(NAME scaling_bench_quick COMMAND scaling_bench --quick)
set_tests_properties(scaling_bench_quick PROPERTIES LABELS bench TIMEOUT 60)

add_executable(embree_baseline embree_baseline.cpp)
target_link_libraries(embree_baseline PRIVATE specula_api)
target_compile_definitions(embree_baseline PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The same for soft shadows (docs/performance.md, "Soft shadows" under "Against bare Embree"): spheres,
# rectangles and an area light, with glass and a mirror in the second scene.
add_executable(embree_soft_shadow_baseline embree_soft_shadow_baseline.cpp)
target_link_libraries(embree_soft_shadow_baseline PRIVATE specula_api)
target_compile_definitions(embree_soft_shadow_baseline PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(light_sampler_bench light_sampler_bench.cpp)
target_link_libraries(light_sampler_bench PRIVATE specula_core benchmark::benchmark)

# Load (docs/reliability.md, "Load"): many connections submitting, polling and canceling against a real server; the
# same run as the server test ServerLoad.*, with any settings.
add_executable(load_test load_test.cpp ../server/load_client.cpp ../server/server_process.cpp)
target_link_libraries(load_test PRIVATE specula_api specula::httplib)
target_include_directories(load_test PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(load_test PRIVATE SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(load_test specula)

# Server overhead (docs/performance.md, "Server overhead"): a real `specula serve` on loopback, via the tests/server
# fixture; the quick mode is a smoke test (label bench).
add_executable(server_overhead_bench server_overhead_bench.cpp ${PROJECT_SOURCE_DIR}/tests/server/server_process.cpp)
target_link_libraries(server_overhead_bench PRIVATE specula_core specula::httplib)
target_include_directories(server_overhead_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(server_overhead_bench PRIVATE SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(server_overhead_bench specula)
add_test(NAME server_overhead_bench_quick COMMAND server_overhead_bench --quick)
set_tests_properties(server_overhead_bench_quick PROPERTIES LABELS bench TIMEOUT 60)

# Cluster mode's costs (docs/cluster.md, "Measured"): replicas on a throwaway PostgreSQL against one node.
add_executable(cluster_bench cluster_bench.cpp ../server/server_process.cpp ../support/temp_postgres.cpp)
target_link_libraries(cluster_bench PRIVATE specula_cluster_db specula::httplib)
target_include_directories(cluster_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR})
target_compile_definitions(cluster_bench PRIVATE SPECULA_BINARY="$<TARGET_FILE:specula>" SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(cluster_bench specula)
