// The MPI domains' shared exchanges (exchange.h).
#include "exchange.h"

namespace dem::mpi::detail {

void gather_bytes(MPI_Comm comm, const std::vector<char>& mine, std::vector<char>& on_root) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  long long n = (long long)mine.size();
  std::vector<long long> counts(rank == 0 ? size : 0);
  check(MPI_Gather(&n, 1, MPI_LONG_LONG, counts.data(), 1, MPI_LONG_LONG, 0, comm), "Gather");
  std::vector<int> c(size, 0), disp(size + 1, 0);
  if (rank == 0) {
    for (int r = 0; r < size; ++r) {
      if (counts[r] > (1LL << 30)) throw Error("gather: more than 1 GiB from one rank");
      c[r] = int(counts[r]);
      disp[r + 1] = disp[r] + c[r];
    }
    on_root.resize(std::size_t(disp[size]));
  } else {
    on_root.clear();
  }
  check(MPI_Gatherv(mine.data(), int(n), MPI_BYTE, on_root.data(), c.data(), disp.data(), MPI_BYTE,
                    0, comm),
        "Gatherv");
}

}  // namespace dem::mpi::detail
