# The one executable: `specula render | validate | serve | healthcheck`.
file(GLOB SPECULA_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(specula ${SPECULA_SERVER_SOURCES})
target_link_libraries(specula PRIVATE specula_api PkgConfig::HTTPLIB)

# api/openapi.yaml is the single description of the HTTP API; the server serves it at
# GET /v1/openapi.yaml from a header generated here (an edit of the file re-runs this step).
set(SPECULA_OPENAPI_FILE ${PROJECT_SOURCE_DIR}/api/openapi.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SPECULA_OPENAPI_FILE})
file(READ ${SPECULA_OPENAPI_FILE} SPECULA_OPENAPI_YAML)
configure_file(openapi_yaml.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_openapi_yaml.h @ONLY)

# api/scene.schema.json, the JSON Schema of the scene format, is served at GET /v1/scene.schema.json
# the same way.
set(SPECULA_SCENE_SCHEMA_FILE ${PROJECT_SOURCE_DIR}/api/scene.schema.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${SPECULA_SCENE_SCHEMA_FILE})
file(READ ${SPECULA_SCENE_SCHEMA_FILE} SPECULA_SCENE_SCHEMA_JSON)
configure_file(scene_schema_json.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_scene_schema_json.h @ONLY)
target_include_directories(specula PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
