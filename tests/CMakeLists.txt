include(GoogleTest)

# One executable per test folder; every *.cpp in the folder is part of it.
function(specula_test_folder name folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(sources)
    add_executable(${name} ${sources})
    target_link_libraries(${name} PRIVATE specula_api GTest::gtest GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE
      SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      SPECULA_BINARY="$<TARGET_FILE:specula>")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${folder})
  endif()
endfunction()

specula_test_folder(unit_tests unit)
# Server pieces that know no HTTP (the /metrics histogram, /proc, the log lines), tested directly.
target_sources(unit_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/server/histogram.cpp ${PROJECT_SOURCE_DIR}/server/process_stats.cpp
  ${PROJECT_SOURCE_DIR}/server/log_line.cpp ${PROJECT_SOURCE_DIR}/server/access_log.cpp)
# Its own program: it replaces the global operator new to count allocations.
specula_test_folder(allocation_tests allocation)
specula_test_folder(accuracy_tests accuracy)
specula_test_folder(robustness_tests robustness)
specula_test_folder(cli_tests cli)
specula_test_folder(server_tests server)
# End to end: a real `specula serve` on loopback, talked to with httplib's client.
target_link_libraries(server_tests PRIVATE PkgConfig::HTTPLIB)
add_dependencies(server_tests specula)
add_subdirectory(bench)

# The hostile-input corpus (tests/server/hostile/): one server for the whole program, so it is one
# ctest, not one per case (gtest prints every case, its expected and received answer).
file(GLOB hostile_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/hostile/*.cpp)
add_executable(server_hostile_tests ${hostile_sources} server/server_process.cpp server/api_helpers.cpp)
target_link_libraries(server_hostile_tests PRIVATE specula_api PkgConfig::HTTPLIB GTest::gtest GTest::gtest_main)
target_include_directories(server_hostile_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(server_hostile_tests PRIVATE
  SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(server_hostile_tests specula)
add_test(NAME server_hostile_corpus COMMAND server_hostile_tests)
set_tests_properties(server_hostile_corpus PROPERTIES LABELS server TIMEOUT 300)
