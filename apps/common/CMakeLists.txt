# What both apps use, one library per concern.
# canal_scene: the paper's canal (walls, gate, obstacle, beads, materials, time step) built through
# dem's public API from a plain parameter struct, and the mass balance. Depends on dem only.
add_library(canal_scene STATIC canal_scene.cpp)
target_include_directories(canal_scene PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(canal_scene PUBLIC dem)

# paper_rules: the paper's measurement rules (windows, steady phase, D_c, Cd by eq. 8, Fr by eq. 2,
# alpha). No deal.II; depends on dem only.
add_library(paper_rules STATIC paper_rules.cpp)
target_include_directories(paper_rules PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(paper_rules PUBLIC dem)

# inflow: a flow's inflow through a section, recorded and replayed (the sweep's short domain).
# Depends on dem only.
add_library(inflow STATIC inflow.cpp)
target_include_directories(inflow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(inflow PUBLIC dem)

# processes: the processes an app runs on (one, or MPI ranks with the DEM in slabs: dem/mpi).
add_library(processes STATIC processes.cpp)
target_include_directories(processes PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(processes PUBLIC dem)
if(AVAL_WITH_MPI)
  target_link_libraries(processes PRIVATE dem_mpi)
  target_compile_definitions(processes PRIVATE AVAL_WITH_MPI)
endif()

# results_io: the result files (CSV tables, the flat summary.json). Depends on dem only.
add_library(results_io STATIC results_io.cpp)
target_include_directories(results_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(results_io PUBLIC dem)

# vtk_output: ParaView files (particles, the obstacle box, a triangulated surface, .pvd series).
add_library(vtk_output STATIC vtk_output.cpp)
target_include_directories(vtk_output PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vtk_output PUBLIC dem VTK::IOXML VTK::CommonCore VTK::CommonDataModel)
# vtkZLibDataCompressor lives in IOCore, a dependency of IOXML (not among the top-level components)
if(TARGET VTK::IOCore)
  target_link_libraries(vtk_output PUBLIC VTK::IOCore)
endif()

# study_parameters: the canal study's entries in a deal.II ParameterHandler (ParameterHandler only).
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})
endif()
add_library(study_parameters STATIC study_parameters.cpp)
target_include_directories(study_parameters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(study_parameters SYSTEM PUBLIC ${DEAL_II_INCLUDE_DIRS})
target_compile_definitions(study_parameters PUBLIC ${DEAL_II_USER_DEFINITIONS})
target_link_libraries(study_parameters PUBLIC canal_scene ${DEAL_II_TARGET_RELEASE})

# build_info: the commit the apps were built from (apps_build::commit()), regenerated at every
# build by cmake/write_build_info.cmake and recompiled only when the commit changes.
set(BUILD_INFO_CPP ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp)
add_custom_target(build_info_source
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${BUILD_INFO_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/write_build_info.cmake
  BYPRODUCTS ${BUILD_INFO_CPP}
  COMMENT "build_info.cpp from git describe")
add_library(build_info STATIC ${BUILD_INFO_CPP})
add_dependencies(build_info build_info_source)
target_include_directories(build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
