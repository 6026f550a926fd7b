# The PostgreSQL layer of cluster mode (docs/cluster.md, "The database layer"): a small wrapper
# over libpq, versioned schema migrations and the cluster's schema. Its own library, so that the
# cluster tests link it without the rest of the server.
file(GLOB SPECULA_CLUSTER_DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(specula_cluster_db STATIC ${SPECULA_CLUSTER_DB_SOURCES})
target_include_directories(specula_cluster_db PUBLIC ${PROJECT_SOURCE_DIR})
# libpq from Debian's libpq-dev (scripts/install-deps.sh), found through pkg-config.
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)
target_link_libraries(specula_cluster_db PUBLIC PkgConfig::PQ Threads::Threads)
