# coupling/: the only place that knows both dem/ and structure/. The obstacle's exposed FE
# surface becomes a DEM triangle-mesh wall; contact impulses go back to the structure as
# consistent point loads; a staggered sub-cycled loop (CoupledSolver) advances both.
# Headers include no deal.II header (structure/surface.h is plain types); deal.II stays in src/.
add_library(coupling STATIC
  src/surface_wall.cpp
  src/interface_load.cpp
  src/coupled_solver.cpp
  src/balances.cpp
  src/load_recording.cpp)
target_include_directories(coupling PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(coupling PUBLIC dem structure)
