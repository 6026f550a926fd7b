# Benchmarks: programs that print figures, never run as tests.
find_package(benchmark REQUIRED)
add_executable(image_encode_bench image_encode_bench.cpp)
target_link_libraries(image_encode_bench PRIVATE specula_core benchmark::benchmark)
