# Generators for the bundled scene assets (not part of the product).
add_executable(specula_make_assets make_assets.cpp)
target_link_libraries(specula_make_assets PRIVATE specula_core)
