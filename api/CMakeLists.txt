# The scene format (docs/scene-format.md) <-> core::SceneDesc, and the job documents.
file(GLOB SPECULA_API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(specula_api STATIC ${SPECULA_API_SOURCES})
target_include_directories(specula_api PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(specula_api PUBLIC specula_core nlohmann_json::nlohmann_json)
specula_precompile(specula_api <nlohmann/json.hpp>)
