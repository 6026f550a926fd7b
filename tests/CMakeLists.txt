include(GoogleTest)

# How ctest runs a test program: by default one ctest per gtest case (gtest_discover_tests), so a
# failure names its case. The sanitizer builds set SPECULA_TEST_SHARDS=N: N ctests per program, each
# running a 1/N shard of its cases in one process (gtest's own sharding). Under ASan a process start
# (loading Embree, TBB and OpenImageIO with the slow unwinder) costs about 1.5 s, and there are 370
# cases; N shards keep ctest's parallelism.
set(SPECULA_TEST_SHARDS 0 CACHE STRING "0: one ctest per gtest case; N: N shard ctests per test program")
function(specula_register_gtests name label)
  if(SPECULA_TEST_SHARDS GREATER 0)
    math(EXPR last "${SPECULA_TEST_SHARDS} - 1")
    foreach(shard RANGE ${last})
      add_test(NAME ${name}_shard${shard} COMMAND ${CMAKE_COMMAND} -E env GTEST_TOTAL_SHARDS=${SPECULA_TEST_SHARDS}
               GTEST_SHARD_INDEX=${shard} $<TARGET_FILE:${name}> --gtest_brief=1)
      set_tests_properties(${name}_shard${shard} PROPERTIES LABELS ${label})
    endforeach()
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
  endif()
endfunction()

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
    specula_precompile(${name} <gtest/gtest.h> <nlohmann/json.hpp>)
    specula_register_gtests(${name} ${folder})
  endif()
endfunction()

specula_test_folder(unit_tests unit)
# Server pieces that know no HTTP (the queue forecast, the /metrics histogram, /proc, the log
# lines), tested directly.
target_sources(unit_tests PRIVATE
  ${PROJECT_SOURCE_DIR}/server/queue_forecast.cpp ${PROJECT_SOURCE_DIR}/server/body_digest.cpp
  ${PROJECT_SOURCE_DIR}/server/histogram.cpp ${PROJECT_SOURCE_DIR}/server/process_stats.cpp
  ${PROJECT_SOURCE_DIR}/server/log_line.cpp ${PROJECT_SOURCE_DIR}/server/access_log.cpp
  ${PROJECT_SOURCE_DIR}/server/request_head.cpp ${PROJECT_SOURCE_DIR}/server/connection_pool.cpp)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(unit_tests PRIVATE OpenSSL::Crypto specula::httplib)
# Its own program: it replaces the global operator new to count allocations.
specula_test_folder(allocation_tests allocation)
specula_test_folder(accuracy_tests accuracy)
specula_test_folder(robustness_tests robustness)
specula_test_folder(cli_tests cli)
# The GCC ASan build links the image I/O module at start-up (core/CMakeLists.txt): the tests that
# check that it is not loaded then skip themselves.
if(SPECULA_IMAGEIO_PRELOADED)
  target_compile_definitions(cli_tests PRIVATE SPECULA_IMAGEIO_PRELOADED=1)
endif()
specula_test_folder(server_tests server)
# End to end: a real `specula serve` on loopback, talked to with httplib's client.
target_link_libraries(server_tests PRIVATE specula::httplib)
specula_precompile(server_tests <httplib.h>)
add_dependencies(server_tests specula)
add_subdirectory(bench)

# The TSan build's threaded unit and accuracy tests (scripts/sanitize.sh tsan) as one small program:
# the film and the tile scheduler on several threads, without building every unit and accuracy test
# under TSan. Only in that build; elsewhere these files run as part of unit_tests and accuracy_tests.
if(SPECULA_SANITIZE STREQUAL "thread")
  add_executable(threading_tests unit/film_test.cpp unit/render_threads_test.cpp
                 accuracy/renderer_control_test.cpp accuracy/determinism_test.cpp)
  target_link_libraries(threading_tests PRIVATE specula_api GTest::gtest GTest::gtest_main)
  target_include_directories(threading_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  specula_register_gtests(threading_tests threading)
endif()

# The PostgreSQL layer of cluster mode (tests/cluster/, server/cluster/; docs/cluster.md). The
# suites named *DbTest each start a throwaway PostgreSQL (tests/support/temp_postgres.h) once for
# all their tests, so they run in one process, as one ctest; the tests that need no server are
# discovered one by one, like every other folder's.
file(GLOB cluster_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cluster/*.cpp)
add_executable(cluster_tests ${cluster_sources} support/temp_postgres.cpp)
target_link_libraries(cluster_tests PRIVATE specula_cluster_db GTest::gtest GTest::gtest_main)
specula_precompile(cluster_tests <gtest/gtest.h>)
target_include_directories(cluster_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
gtest_discover_tests(cluster_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-*DbTest.*" PROPERTIES LABELS cluster)
add_test(NAME cluster_postgres COMMAND cluster_tests --gtest_filter=*DbTest.*)
# Skipped, not passed, when its tests skip (no PostgreSQL here, and CI not set).
set_tests_properties(cluster_postgres PROPERTIES LABELS cluster TIMEOUT 300 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# Cluster mode end to end (tests/cluster/replicas/): replicas of `specula serve --cluster` on a
# throwaway PostgreSQL, against one-node renders. One program, one ctest (one PostgreSQL for all), run
# alone: its leases and stop deadlines are for replicas that share two cores with nothing else.
file(GLOB cluster_replica_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cluster/replicas/*.cpp)
add_executable(cluster_replica_tests ${cluster_replica_sources} cluster/postgres_suite.cpp support/temp_postgres.cpp
               server/server_process.cpp server/api_helpers.cpp)
target_link_libraries(cluster_replica_tests PRIVATE specula_api specula_cluster_db specula::httplib GTest::gtest
                      GTest::gtest_main)
target_include_directories(cluster_replica_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
specula_precompile(cluster_replica_tests <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h>)
target_compile_definitions(cluster_replica_tests PRIVATE SPECULA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SPECULA_BINARY="$<TARGET_FILE:specula>")
add_dependencies(cluster_replica_tests specula)
add_test(NAME cluster_replicas COMMAND cluster_replica_tests)
set_tests_properties(cluster_replicas PROPERTIES LABELS cluster RUN_SERIAL TRUE TIMEOUT 900 SKIP_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# A folder of server tests run as one ctest (one gtest program with the server-process helpers).
function(specula_server_test_program name folder test)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/server/${folder}/*.cpp)
  add_executable(${name} ${sources} server/server_process.cpp server/api_helpers.cpp)
  target_link_libraries(${name} PRIVATE specula_api specula::httplib GTest::gtest GTest::gtest_main)
  specula_precompile(${name} <gtest/gtest.h> <nlohmann/json.hpp> <httplib.h>)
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
# Run alone: under ASan, beside other tests on two cores, its 300k-vertex case once took longer
# than the client's read timeout (94 s; 17 s alone).
set_tests_properties(server_hostile_corpus PROPERTIES LABELS server TIMEOUT 300 RUN_SERIAL ON)

# The HTTP edge (tests/server/hostile/edge/): bounded heads and bodies, deadlines per phase, 64
# trickling clients, pipelining; each case with its latency and memory bound. Run alone: the
# latency bounds are for a server that shares two cores with nothing else.
specula_server_test_program(server_edge_tests hostile/edge server_edge_bounds)
set_tests_properties(server_edge_bounds PROPERTIES LABELS server RUN_SERIAL TRUE TIMEOUT 300)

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

# The docs (tests/docs/): every relative link in README.md and docs/ resolves, every docs/ page a
# comment names exists (with the section it names), nothing cites files outside the repository.
# Plain Python on the source tree, no venv and no build: `ctest -L docs`.
find_package(Python3 QUIET COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME docs_links COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py
           --source ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs_links PROPERTIES LABELS docs TIMEOUT 60)
endif()

# The API as standard tools read it (tests/contract/): openapi-spec-validator and schemathesis with
# all phases, against a real server with and without a token, from the same pinned venv. Alone:
# it drives the server as hard as it can.
add_test(NAME api_contract COMMAND ${CMAKE_BINARY_DIR}/venv/bin/python
         ${CMAKE_CURRENT_SOURCE_DIR}/contract/contract_test.py
         --specula $<TARGET_FILE:specula> --source ${PROJECT_SOURCE_DIR} --venv ${CMAKE_BINARY_DIR}/venv)
set_tests_properties(api_contract PROPERTIES FIXTURES_REQUIRED scene_schema_venv LABELS contract RUN_SERIAL TRUE
                     TIMEOUT 600)

# The production front (deploy/nginx/specula.conf): `nginx -t`, then requests through nginx to a
# real server, on loopback. Skipped (77) without nginx unless CI is set.
add_test(NAME nginx_front COMMAND ${PROJECT_SOURCE_DIR}/tests/deploy/nginx_front_test.sh $<TARGET_FILE:specula>
         ${PROJECT_SOURCE_DIR})
set_tests_properties(nginx_front PROPERTIES LABELS deploy SKIP_RETURN_CODE 77 TIMEOUT 120)

# Cluster mode's deployment files (deploy/kubernetes/, deploy/cluster/): the manifests against the
# Kubernetes schemas in strict mode, offline, and what a replica needs of them and of the compose file.
add_test(NAME cluster_manifests COMMAND ${CMAKE_BINARY_DIR}/venv/bin/python
         ${PROJECT_SOURCE_DIR}/tests/deploy/cluster_manifests_test.py ${CMAKE_BINARY_DIR}/venv/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(cluster_manifests PROPERTIES FIXTURES_REQUIRED scene_schema_venv LABELS deploy TIMEOUT 120)

# The Python client (clients/python): pytest against real `specula serve` processes, auth off and on,
# in its own pinned venv (build/venv-client from clients/python/requirements-test.txt, made by the
# fixture, which also installs the client from a copy of its source every run). See its README.
add_test(NAME client_venv COMMAND ${CMAKE_COMMAND} -E env BUILD_DIR=${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR}/clients/python/tests/venv.sh)
set_tests_properties(client_venv PROPERTIES FIXTURES_SETUP client_venv LABELS client TIMEOUT 600)
add_test(NAME client_python COMMAND ${CMAKE_COMMAND} -E env SPECULA_BINARY=$<TARGET_FILE:specula>
         SPECULA_CLIENT_INSTALLED=1 PYTHONDONTWRITEBYTECODE=1
         ${CMAKE_BINARY_DIR}/venv-client/bin/python -m pytest -p no:cacheprovider -q -rfE
         ${PROJECT_SOURCE_DIR}/clients/python/tests)
set_tests_properties(client_python PROPERTIES FIXTURES_REQUIRED client_venv LABELS client TIMEOUT 120
                     WORKING_DIRECTORY ${CMAKE_BINARY_DIR})

# The web page at / in a real browser (tests/browser/): Debian's chromium driven by Selenium from
# the pinned venv, against real servers with and without a token; screenshots in
# build/browser-screenshots/. Skipped (77) without chromium unless CI is set.
add_test(NAME browser_page COMMAND ${CMAKE_BINARY_DIR}/venv/bin/python ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_test.py
         --specula $<TARGET_FILE:specula> --source ${PROJECT_SOURCE_DIR} --screenshots ${CMAKE_BINARY_DIR}/browser-screenshots)
set_tests_properties(browser_page PROPERTIES FIXTURES_REQUIRED scene_schema_venv LABELS browser SKIP_RETURN_CODE 77
                     TIMEOUT 300)
