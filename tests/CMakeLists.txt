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
specula_test_folder(accuracy_tests accuracy)
specula_test_folder(robustness_tests robustness)
specula_test_folder(cli_tests cli)
specula_test_folder(server_tests server)
# End to end: a real `specula serve` on loopback, talked to with httplib's client.
target_link_libraries(server_tests PRIVATE PkgConfig::HTTPLIB)
add_dependencies(server_tests specula)
add_subdirectory(bench)
