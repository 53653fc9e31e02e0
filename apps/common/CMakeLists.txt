# canal_scene: the paper's canal (walls, gate, obstacle, beads, materials, time step) built through
# dem's public API from a plain parameter struct, and the mass balance. Depends on dem only.
add_library(canal_scene STATIC canal_scene.cpp)
target_include_directories(canal_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(canal_scene PUBLIC dem)
