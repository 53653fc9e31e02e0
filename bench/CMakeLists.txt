# Benchmarks (not tests): each bench/*.cpp is one executable bench_<name>, linked to dem/ only
# (plus Boost.program_options for its command line).
if(NOT TARGET Boost::program_options)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
endif()
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(bench_${name} ${src})
  target_link_libraries(bench_${name} PRIVATE dem Boost::program_options)
endforeach()
# the chute over MPI ranks (--mpi-slabs)
if(AVAL_WITH_MPI)
  target_link_libraries(bench_chute PRIVATE dem_mpi)
  target_compile_definitions(bench_chute PRIVATE AVAL_WITH_MPI)
endif()

# The structure's step (deal.II): bench/structure/, built with the deal.II part of the project.
if(AVAL_WITH_DEALII)
  add_executable(bench_structure_step ${CMAKE_CURRENT_SOURCE_DIR}/structure/structure_step.cpp)
  target_link_libraries(bench_structure_step PRIVATE structure)
endif()
