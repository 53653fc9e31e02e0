# The engine over 2 MPI ranks (dem/mpi/): each test runs under mpiexec -n 2 and compares the
# ranks' run with the same scene run alone on every rank (test_mpi_slab.cpp).
add_executable(mpi_test_slab test_mpi_slab.cpp)
target_link_libraries(mpi_test_slab PRIVATE dem_mpi GTest::gtest)
set(MPI_SLAB_TESTS PeriodicChuteMatchesOneProcess ClosedBoxMatchesOneProcess
    BalanceMovesTheBoundToTheParticles CheckpointOfTwoRanksResumesOnOneProcessAndOnTwo
    ImpulseAuditClosesOverTheRanks InsertionAlikeAndOutflowMatchOneProcess RefusesWhatItCannotDo)
foreach(t ${MPI_SLAB_TESTS})
  add_test(NAME MpiSlab.${t}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 --oversubscribe
                   ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_test_slab> ${MPIEXEC_POSTFLAGS}
                   --gtest_filter=MpiSlab.${t})
  # one OpenMP thread a rank; root allowed (CI containers); shared memory only (no network
  # transport probed); OpenMPI's known leaks not reported
  set_tests_properties(MpiSlab.${t} PROPERTIES LABELS "dem;mpi" PROCESSORS 2 TIMEOUT 300
    ENVIRONMENT "OMP_NUM_THREADS=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl=self,vader;OMPI_MCA_btl_vader_single_copy_mechanism=none;ASAN_OPTIONS=detect_leaks=0")
endforeach()
