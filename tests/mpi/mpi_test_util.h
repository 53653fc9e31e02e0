#pragma once
// What the MPI tests share: this rank, reductions over MPI_COMM_WORLD, and a main that ends the
// whole job when one rank throws (the others would wait for it in their next collective) and
// returns the worst rank's result.
#include <gtest/gtest.h>
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "dem/types.h"

namespace mpi_test {

inline int world_rank() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}
inline double max_all(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return v;
}
inline double sum_all(double v) {
  MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return v;
}
inline dem::Vec3 sum_all(dem::Vec3 v) {
  MPI_Allreduce(MPI_IN_PLACE, v.data(), 3, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  return v;
}

/// main's body: MPI and GoogleTest up, every test run, the worst rank's result returned.
inline int run_all_tests(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  ::testing::GTEST_FLAG(catch_exceptions) = false;
  std::set_terminate([] {
    std::string what = "unknown";
    if (auto e = std::current_exception()) try {
        std::rethrow_exception(e);
      } catch (const std::exception& x) {
        what = x.what();
      } catch (...) {
      }
    std::fprintf(stderr, "rank %d: uncaught exception (%s); aborting all ranks\n", world_rank(),
                 what.c_str());
    MPI_Abort(MPI_COMM_WORLD, 3);
    std::abort();
  });
  const int rc = RUN_ALL_TESTS();
  int worst = rc;
  MPI_Allreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return worst;
}

}  // namespace mpi_test
