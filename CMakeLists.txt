# Granular avalanche impact on protection structures: DEM (dem/), deal.II elastic obstacle
# (structure/), their coupling (coupling/) and the studies (apps/).
cmake_minimum_required(VERSION 3.18)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type (Release by default)" FORCE)
endif()

project(avalanche_impact LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(AVAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AVAL_WITH_DEALII "Build structure/, coupling/ and the apps (need deal.II, VTK, Boost)" ON)
option(AVAL_NATIVE "Optimise for the build machine (-march=native)" ON)

set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
if(AVAL_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

if(AVAL_SANITIZE)
  # -O1 keeps the sanitised physics tests fast enough for CI (as the sanitizer docs advise)
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(GTest REQUIRED)
# MPI (Debian's OpenMPI) for the engine over several processes (dem/mpi/): on where it is found
find_package(MPI COMPONENTS CXX QUIET)
option(AVAL_WITH_MPI "Build the DEM engine's MPI domain decomposition (dem/mpi/)" ${MPI_CXX_FOUND})
if(AVAL_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "AVAL_WITH_MPI=ON but no MPI was found (Debian: apt-get install libopenmpi-dev openmpi-bin)")
endif()
include(GoogleTest)
enable_testing()

add_subdirectory(dem)

if(AVAL_WITH_DEALII)
  find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II ${DEAL_II_DIR})
  find_package(VTK REQUIRED COMPONENTS IOXML CommonCore CommonDataModel)
  find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
  add_subdirectory(structure)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/coupling/CMakeLists.txt)
    add_subdirectory(coupling)
  endif()
  add_subdirectory(apps)
endif()

add_subdirectory(tests)
add_subdirectory(bench)
