# dem/: the DEM engine. Depends on Eigen and OpenMP only (never on deal.II).
file(GLOB DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(dem STATIC ${DEM_SOURCES})
target_include_directories(dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
# sqrt without errno (the engine never reads errno): lets the batched contact loop run over SIMD lanes
target_compile_options(dem PRIVATE -fno-math-errno)
if(AVAL_WITH_MPI)
  add_subdirectory(mpi)
endif()
