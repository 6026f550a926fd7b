cmake_minimum_required(VERSION 3.20)
project(specula VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPECULA_BUILD_TESTS "Build the tests" ON)
option(SPECULA_WERROR "Treat warnings as errors" OFF)

add_compile_options(-Wall -Wextra)
if(SPECULA_WERROR)
  add_compile_options(-Werror)
endif()

# Every dependency comes from Debian 12 packages (see scripts/install-deps.sh).
find_package(embree 3.13 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# OpenImageIO via pkg-config: Debian's CMake config for it names /usr/include/opencv4, which
# only exists when libopencv-dev is installed.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(tools)

if(SPECULA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
