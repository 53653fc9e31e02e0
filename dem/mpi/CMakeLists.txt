# dem/mpi/: the engine over several processes (MPI slabs, dem/domain.h). Built where MPI is found
# (AVAL_WITH_MPI); the engine itself never needs MPI.
add_library(dem_mpi STATIC src/slab_domain.cpp)
target_include_directories(dem_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_mpi PUBLIC dem MPI::MPI_CXX)
