# dem/mpi/: the engine over several processes (MPI slabs and, where Zoltan is found, recursive
# coordinate bisection; dem/domain.h). Built where MPI is found (AVAL_WITH_MPI); the engine itself
# never needs MPI.
add_library(dem_mpi STATIC src/slab_domain.cpp src/exchange.cpp)
target_include_directories(dem_mpi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem_mpi PUBLIC dem MPI::MPI_CXX)

# Zoltan (Debian: libtrilinos-zoltan-dev, which deal.II's packages bring too) for RcbDomain
find_path(ZOLTAN_INCLUDE_DIR zoltan.h PATH_SUFFIXES trilinos)
find_library(ZOLTAN_LIBRARY trilinos_zoltan)
if(ZOLTAN_INCLUDE_DIR AND ZOLTAN_LIBRARY)
  target_sources(dem_mpi PRIVATE src/rcb_domain.cpp)
  target_include_directories(dem_mpi SYSTEM PRIVATE ${ZOLTAN_INCLUDE_DIR})
  target_link_libraries(dem_mpi PUBLIC ${ZOLTAN_LIBRARY})
  target_compile_definitions(dem_mpi PUBLIC AVAL_WITH_ZOLTAN)
  set(AVAL_ZOLTAN_FOUND TRUE CACHE INTERNAL "dem_mpi has RcbDomain (Zoltan)")
else()
  message(STATUS "Zoltan not found: dem_mpi without RcbDomain (Debian: libtrilinos-zoltan-dev)")
  set(AVAL_ZOLTAN_FOUND FALSE CACHE INTERNAL "dem_mpi has RcbDomain (Zoltan)")
endif()
