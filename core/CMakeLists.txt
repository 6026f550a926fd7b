# librender: everything about turning a scene into pixels. Knows no JSON and no HTTP.
file(GLOB_RECURSE SPECULA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(specula_core STATIC ${SPECULA_CORE_SOURCES})
target_include_directories(specula_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(specula_core
  PUBLIC embree PkgConfig::OIIO TBB::tbb Threads::Threads
  PRIVATE tinyobjloader::tinyobjloader)
# sqrt without the errno branch (results are unchanged: IEEE sqrt either way); it is on every ray.
target_compile_options(specula_core PRIVATE -fno-math-errno)
