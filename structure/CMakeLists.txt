# structure/: the obstacle as a deal.II linear elastic solid (elastodynamics, loads, surface,
# stresses in VTU/PVD). Knows nothing of dem/. Always links the release deal.II library (also
# in a Debug build of this project: the debug library is slow).
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  # The imported target carries deal.II's own link dependencies (TBB, UMFPACK, ...).
  include(${DEAL_II_TARGET_CONFIG})
endif()

add_library(structure STATIC
  src/parameters.cpp
  src/mesh.cpp
  src/elastic_obstacle.cpp
  src/spd_factorization.cpp
  src/shared_pattern_products.cpp
  src/loads.cpp
  src/modal_analysis.cpp
  src/stress_recovery.cpp
  src/output.cpp)
target_include_directories(structure PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(structure SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(structure PUBLIC ${DEAL_II_USER_DEFINITIONS})
target_link_libraries(structure PUBLIC ${DEAL_II_TARGET_RELEASE})
# Sparse Cholesky of the step's effective matrix: CHOLMOD (libsuitesparse-dev, a deal.II
# dependency) through Eigen's wrapper.
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
# OpenMP: the stress recovery's components and the coupled interval's concurrent tasks
target_link_libraries(structure PRIVATE Eigen3::Eigen ${CHOLMOD_LIBRARY} PUBLIC OpenMP::OpenMP_CXX)
set_target_properties(structure PROPERTIES POSITION_INDEPENDENT_CODE ON)
# the fused products equal deal.II's vmult, and the interleaved solves Eigen's one-at-a-time
# solve, bit for bit only without fused multiply-adds
set_source_files_properties(src/shared_pattern_products.cpp src/spd_factorization.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
