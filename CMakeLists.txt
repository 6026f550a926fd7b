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

# Reliability builds (scripts/sanitize.sh, scripts/fuzz.sh); both off by default. Only our code is
# instrumented: Embree, TBB, OpenImageIO, httplib and the rest are Debian's prebuilt libraries.
set(SPECULA_SANITIZE "" CACHE STRING "Instrument our code: address,undefined | thread (empty: none)")
option(SPECULA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies address,undefined)" OFF)
if(SPECULA_FUZZ AND NOT SPECULA_SANITIZE)
  set(SPECULA_SANITIZE "address,undefined")
endif()
if(SPECULA_SANITIZE)
  string(REPLACE "," ";" _specula_sanitizers "${SPECULA_SANITIZE}")
  foreach(_s IN LISTS _specula_sanitizers)
    if(NOT _s MATCHES "^(address|undefined|thread)$")
      message(FATAL_ERROR "SPECULA_SANITIZE: unknown sanitizer '${_s}' (use address,undefined or thread)")
    endif()
  endforeach()
  if("thread" IN_LIST _specula_sanitizers AND ("address" IN_LIST _specula_sanitizers OR SPECULA_FUZZ))
    message(FATAL_ERROR "SPECULA_SANITIZE: thread cannot be combined with address or SPECULA_FUZZ")
  endif()
  set(_specula_san_flags -fsanitize=${SPECULA_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  if("undefined" IN_LIST _specula_sanitizers AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    list(APPEND _specula_san_flags -fsanitize=float-cast-overflow)  # not part of GCC's "undefined"
  endif()
  add_compile_options(${_specula_san_flags})
  add_link_options(${_specula_san_flags})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's sanitizers make -Wmaybe-uninitialized misfire (in <regex>, <functional>); see its manual.
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
endif()
if(SPECULA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SPECULA_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # Coverage instrumentation for every library; only the fuzz targets link libFuzzer's main.
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Every dependency comes from Debian 12 packages (see scripts/install-deps.sh).
find_package(embree 3.13 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# Precompiled headers for the heavy third-party headers that most of our files include (JSON,
# GoogleTest, httplib). Measured: a test file under ASan -O1 compiles 17% faster (10.3 s against
# 12.4 s); in the -O2 build the optimiser dominates and the gain is within noise. .ci/run builds
# twice under sanitizers, so it keeps them. -DSPECULA_PCH=OFF builds without them.
option(SPECULA_PCH "Precompile the common third-party headers" ON)
function(specula_precompile target)
  if(SPECULA_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
# cpp-httplib 0.18 from Debian trixie's source package with Debian's patches, split into a header
# and its implementation (scripts/fetch-httplib.sh), compiled once here: bookworm's 0.11 reads
# request heads and chunked bodies without bound.
set(SPECULA_HTTPLIB_DIR /opt/specula/cpp-httplib CACHE PATH "Folder holding cpp-httplib 0.18's httplib.h and httplib.cc")
find_path(SPECULA_HTTPLIB_INCLUDE httplib.h PATHS ${SPECULA_HTTPLIB_DIR} NO_DEFAULT_PATH)
if(NOT SPECULA_HTTPLIB_INCLUDE OR NOT EXISTS ${SPECULA_HTTPLIB_INCLUDE}/httplib.cc)
  message(FATAL_ERROR "httplib.h and httplib.cc not in ${SPECULA_HTTPLIB_DIR}: run scripts/install-deps.sh")
endif()
file(STRINGS ${SPECULA_HTTPLIB_INCLUDE}/httplib.h HTTPLIB_VERSION_LINE REGEX "define CPPHTTPLIB_VERSION ")
if(NOT HTTPLIB_VERSION_LINE MATCHES "\"0\\.18\\.")
  message(FATAL_ERROR "${SPECULA_HTTPLIB_INCLUDE}/httplib.h is not cpp-httplib 0.18 (${HTTPLIB_VERSION_LINE})")
endif()
add_library(specula_httplib STATIC ${SPECULA_HTTPLIB_INCLUDE}/httplib.cc)
target_compile_options(specula_httplib PRIVATE -w)  # its own code, not held to our warnings
target_include_directories(specula_httplib SYSTEM PUBLIC ${SPECULA_HTTPLIB_INCLUDE})
target_link_libraries(specula_httplib PUBLIC Threads::Threads)
# The server bounds request heads itself (server/request_head.h), more tightly than these. A
# listen backlog of 5 (httplib's default) makes the 6th of a burst of connections wait for a SYN
# retry (1 s, then 3 s).
# poll(), not select(): select() cannot watch a descriptor >= 1024 (httplib then fails every read
# on it) and FD_SET of an invalid one is undefined behaviour.
# Sends never raise SIGPIPE (a client whose server answered early and closed, as for a 413, gets
# EPIPE instead of being killed).
target_compile_definitions(specula_httplib PUBLIC CPPHTTPLIB_REQUEST_URI_MAX_LENGTH=16384
                           CPPHTTPLIB_HEADER_MAX_LENGTH=16384 CPPHTTPLIB_HEADER_MAX_COUNT=128
                           CPPHTTPLIB_LISTEN_BACKLOG=1024 CPPHTTPLIB_SEND_FLAGS=MSG_NOSIGNAL
                           CPPHTTPLIB_USE_POLL)
add_library(specula::httplib ALIAS specula_httplib)
# OpenImageIO via pkg-config: Debian's CMake config for it names /usr/include/opencv4, which
# only exists when libopencv-dev is installed. Only the image I/O module links it (core/CMakeLists.txt).
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO>=2.4)
# libpng writes the PNGs (core/image/png_writer.cpp) without loading OpenImageIO.
find_package(PNG 1.6 REQUIRED)

add_subdirectory(core)
add_subdirectory(api)
add_subdirectory(server)
add_subdirectory(tools)
if(SPECULA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(SPECULA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
