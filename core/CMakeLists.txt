# librender: everything about turning a scene into pixels. Knows no JSON and no HTTP.
file(GLOB_RECURSE SPECULA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# The image I/O module is its own shared object (below), not part of the library.
list(FILTER SPECULA_CORE_SOURCES EXCLUDE REGEX "/image/module/")
add_library(specula_core STATIC ${SPECULA_CORE_SOURCES})
target_include_directories(specula_core PUBLIC ${PROJECT_SOURCE_DIR})
# No OpenImageIO here: PNG is written with libpng; decoding and EXR go through libspecula_imageio.so,
# loaded on first use (core/image/imageio_module.h).
target_link_libraries(specula_core
  PUBLIC embree TBB::tbb Threads::Threads ${CMAKE_DL_LIBS}
  PRIVATE tinyobjloader::tinyobjloader PNG::PNG)
# sqrt without the errno branch (results are unchanged: IEEE sqrt either way); it is on every ray.
target_compile_options(specula_core PRIVATE -fno-math-errno)

# libspecula_imageio.so: OpenImageIO behind the C ABI of core/image/imageio_abi.h. It goes next to
# the `specula` executable (build/server/), where the loader looks first; the programs elsewhere in
# the build tree (tests, benches, tools) find it by the build-tree path compiled into the loader.
# It is a target of this tree, so sanitizer and fuzz builds instrument it like everything else.
# One exception: GCC 12's LeakSanitizer crashes at exit ("Tracer caught signal 11") in a process that
# dlopen'ed OpenImageIO's ~260 libraries, while it has no trouble with them loaded at start-up
# (clang's, in the fuzz build, has neither problem). GCC ASan builds therefore link the module into
# everything that links the core; the loader's dlopen then finds it already loaded, and the tests
# that check that it is not loaded at start-up skip themselves (SPECULA_IMAGEIO_PRELOADED).
set(_specula_imageio_type MODULE)
if(SPECULA_SANITIZE MATCHES "address" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(_specula_imageio_type SHARED)
endif()
add_library(specula_imageio ${_specula_imageio_type} image/module/specula_imageio.cpp)
target_include_directories(specula_imageio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(specula_imageio PRIVATE PkgConfig::OIIO)
set_target_properties(specula_imageio PROPERTIES
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/server)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_imageio_build_path.h
     CONTENT "#pragma once\n#define SPECULA_IMAGEIO_BUILD_PATH \"$<TARGET_FILE:specula_imageio>\"\n")
set_source_files_properties(image/imageio_module.cpp PROPERTIES
  INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Whatever links the core can load the module: building either builds both.
add_dependencies(specula_core specula_imageio)
if(_specula_imageio_type STREQUAL "SHARED")
  target_link_libraries(specula_core PUBLIC specula_imageio)
endif()
if(_specula_imageio_type STREQUAL "SHARED")
  set(SPECULA_IMAGEIO_PRELOADED ON PARENT_SCOPE)  # read by tests/CMakeLists.txt
endif()
