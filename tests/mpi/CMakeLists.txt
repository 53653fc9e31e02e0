# The engine over 2 MPI ranks (dem/mpi/): each test runs under mpiexec -n 2 and compares the
# ranks' run with the same scene run alone on every rank (test_mpi_domains.cpp: slabs, and where
# Zoltan is found recursive coordinate bisection on 4 ranks; with deal.II the coupled obstacle,
# test_mpi_coupled.cpp).
add_executable(mpi_test_domains test_mpi_domains.cpp)
target_link_libraries(mpi_test_domains PRIVATE dem_mpi GTest::gtest)
set(MPI_SLAB_TESTS PeriodicChuteMatchesOneProcess ClosedBoxMatchesOneProcess
    BalanceMovesTheBoundToTheParticles CheckpointOfTwoRanksResumesOnOneProcessAndOnTwo
    ImpulseAuditClosesOverTheRanks InsertionAlikeAndOutflowMatchOneProcess RefusesWhatItCannotDo)
# one OpenMP thread a rank; root allowed (CI containers); shared memory only (no network
# transport probed); OpenMPI's known leaks not reported
set(MPI_TEST_ENV "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_btl_vader_single_copy_mechanism=none;ASAN_OPTIONS=detect_leaks=0")
# add_mpi_tests(<executable> <suite> <label> <ranks> <test>...): each test on <ranks> ranks
function(add_mpi_tests exe suite label ranks)
  foreach(t ${ARGN})
    add_test(NAME ${suite}.${t}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe
                     ${MPIEXEC_PREFLAGS} $<TARGET_FILE:${exe}> ${MPIEXEC_POSTFLAGS}
                     --gtest_filter=${suite}.${t})
    set_tests_properties(${suite}.${t} PROPERTIES LABELS "${label};mpi" PROCESSORS 2 TIMEOUT 300
      ENVIRONMENT "${MPI_TEST_ENV}")
  endforeach()
endfunction()
add_mpi_tests(mpi_test_domains MpiSlab dem 2 ${MPI_SLAB_TESTS})
if(AVAL_ZOLTAN_FOUND)
  add_mpi_tests(mpi_test_domains MpiRcb dem 4 ClosedBoxOnFourRanksMatchesOneProcess
                RecutsAsTheCountsDriftAndMatchesOneProcess RefusesAPeriodicDomain)
endif()

if(TARGET coupling)
  add_executable(mpi_test_coupled test_mpi_coupled.cpp)
  target_link_libraries(mpi_test_coupled PRIVATE coupling dem_mpi GTest::gtest)
  target_include_directories(mpi_test_coupled PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  add_mpi_tests(mpi_test_coupled MpiCoupled coupling 2 TrialStepPlateMatchesOneProcess
                SynchronousPlateMatchesOneProcess)
endif()
