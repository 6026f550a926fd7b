# The one executable: `specula render | validate | serve | healthcheck`.
file(GLOB SPECULA_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(specula ${SPECULA_SERVER_SOURCES})
target_link_libraries(specula PRIVATE specula_api PkgConfig::HTTPLIB)
