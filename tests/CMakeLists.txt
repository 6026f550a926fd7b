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
# Server pieces that know no HTTP (the queue forecast, the /metrics histogram, /proc, the log
# lines), tested directly.
target_sources(unit_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/server/queue_forecast.cpp ${PROJECT_SOURCE_DIR}/server/body_digest.cpp
  ${PROJECT_SOURCE_DIR}/server/histogram.cpp ${PROJECT_SOURCE_DIR}/server/process_stats.cpp
  ${PROJECT_SOURCE_DIR}/server/log_line.cpp ${PROJECT_SOURCE_DIR}/server/access_log.cpp)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(unit_tests PRIVATE OpenSSL::Crypto)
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

# A folder of server tests run as one ctest (one gtest program with the server-process helpers).
function(specula_server_test_program name folder test)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/${folder}/*.cpp)
  add_executable(${name} ${sources} server/server_process.cpp server/api_helpers.cpp)
  target_link_libraries(${name} PRIVATE specula_api PkgConfig::HTTPLIB GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SPECULA_BINARY="$<TARGET_FILE:specula>")
  add_dependencies(${name} specula)
  add_test(NAME ${test} COMMAND ${name})
endfunction()

# The hostile-input corpus (tests/server/hostile/): one server for the whole program, so it is one
# ctest, not one per case (gtest prints every case, its expected and received answer).
specula_server_test_program(server_hostile_tests hostile server_hostile_corpus)
set_tests_properties(server_hostile_corpus PROPERTIES LABELS server TIMEOUT 300)

# Status promises against the clock (tests/server/timing/): run alone, another test's load would
# change a render's rate while it is being timed.
specula_server_test_program(server_timing_tests timing server_status_forecast)
set_tests_properties(server_status_forecast PROPERTIES LABELS server RUN_SERIAL TRUE TIMEOUT 600)

# The scene JSON Schema (api/scene.schema.json) against the loader: a Python test in a pinned venv
# (scripts/venv.sh, made by the fixture on first use), with a helper that loads many scenes in one
# process. See tests/schema/scene_schema_test.py.
add_executable(scene_validate_batch schema/scene_validate_batch.cpp)
target_link_libraries(scene_validate_batch PRIVATE specula_api)
add_dependencies(scene_validate_batch specula)
add_test(NAME scene_schema_venv COMMAND ${CMAKE_COMMAND} -E env BUILD_DIR=${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR}/scripts/venv.sh)
set_tests_properties(scene_schema_venv PROPERTIES FIXTURES_SETUP scene_schema_venv LABELS schema TIMEOUT 600)
add_test(NAME scene_schema COMMAND ${CMAKE_BINARY_DIR}/venv/bin/python
         ${CMAKE_CURRENT_SOURCE_DIR}/schema/scene_schema_test.py
         --specula $<TARGET_FILE:specula> --batch $<TARGET_FILE:scene_validate_batch>
         --source ${PROJECT_SOURCE_DIR})
set_tests_properties(scene_schema PROPERTIES FIXTURES_REQUIRED scene_schema_venv LABELS schema TIMEOUT 120)

# The API as standard tools read it (tests/contract/): openapi-spec-validator and schemathesis with
# all phases, against a real server with and without a token, from the same pinned venv. Alone:
# it drives the server as hard as it can.
add_test(NAME api_contract COMMAND ${CMAKE_BINARY_DIR}/venv/bin/python
         ${CMAKE_CURRENT_SOURCE_DIR}/contract/contract_test.py
         --specula $<TARGET_FILE:specula> --source ${PROJECT_SOURCE_DIR} --venv ${CMAKE_BINARY_DIR}/venv)
set_tests_properties(api_contract PROPERTIES FIXTURES_REQUIRED scene_schema_venv LABELS contract RUN_SERIAL TRUE
                     TIMEOUT 600)
