# The one executable: `specula render | validate | serve | healthcheck`.
# Cluster mode's service and piece workers (server/cluster/) are part of it; its database layer
# (server/cluster/db/) is a library of its own, which the cluster tests link without the server.
file(GLOB SPECULA_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/cluster/*.cpp)
add_executable(specula ${SPECULA_SERVER_SOURCES})
# libcrypto (OpenSSL, already loaded by httplib): SHA-256 of request bodies (server/body_digest.h).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(specula PRIVATE specula_api specula::httplib OpenSSL::Crypto specula_cluster_db)
specula_precompile(specula <nlohmann/json.hpp> <httplib.h>)
add_subdirectory(cluster/db)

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

# The web page at / (server/ui/): its files compiled in the same way, one header each.
foreach(ui_file index.html app.js app.css)
  set(ui_source ${CMAKE_CURRENT_SOURCE_DIR}/ui/${ui_file})
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ui_source})
  file(READ ${ui_source} SPECULA_EMBEDDED_TEXT)
  string(MAKE_C_IDENTIFIER ${ui_file} ui_id)
  string(REPLACE "_" ";" ui_words ${ui_id})
  set(SPECULA_EMBEDDED_SYMBOL kSpeculaUi)
  foreach(word ${ui_words})
    string(SUBSTRING ${word} 0 1 first)
    string(SUBSTRING ${word} 1 -1 rest)
    string(TOUPPER ${first} first)
    string(APPEND SPECULA_EMBEDDED_SYMBOL ${first}${rest})
  endforeach()
  configure_file(embedded_text.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_ui_${ui_id}.h @ONLY)
endforeach()

# specula_build_info in /metrics: the version above and the commit, read at configure time
# (-DSPECULA_COMMIT=... names it where there is no .git, e.g. a Docker build context).
if(NOT SPECULA_COMMIT)
  find_package(Git QUIET)
  if(GIT_FOUND)
    execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                    OUTPUT_VARIABLE SPECULA_COMMIT RESULT_VARIABLE _specula_git_rc
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(NOT _specula_git_rc EQUAL 0)
      set(SPECULA_COMMIT "")
    else()
      # A commit or checkout appends to logs/HEAD: configure again, so the commit stays current.
      execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --absolute-git-dir WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                      OUTPUT_VARIABLE _specula_git_dir OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
      if(EXISTS "${_specula_git_dir}/logs/HEAD")
        set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${_specula_git_dir}/logs/HEAD")
      endif()
    endif()
  endif()
  if(NOT SPECULA_COMMIT)
    set(SPECULA_COMMIT unknown)
  endif()
endif()
configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/specula_build_info.h @ONLY)
