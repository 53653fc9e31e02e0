// apps_procs (processes.h): MPI started only where a launcher started the app.
#include "processes.h"

#include <cstdlib>

#ifdef AVAL_WITH_MPI
#include <mpi.h>

#include "dem/mpi/slab_domain.h"
#endif

namespace apps_procs {

namespace {
bool g_mpi = false;
int g_size = 1, g_rank = 0;

/// Whether an MPI launcher started this process (OpenMPI, MPICH / Hydra, PMIx, Slurm).
bool launched() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}
}  // namespace

MpiRuntime::MpiRuntime(int& argc, char**& argv) {
#ifdef AVAL_WITH_MPI
  if (!launched()) return;
  MPI_Init(&argc, &argv);
  g_mpi = true;
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
#else
  (void)argc, (void)argv;
#endif
}

MpiRuntime::~MpiRuntime() {
#ifdef AVAL_WITH_MPI
  if (g_mpi) MPI_Finalize();
#endif
}

int size() { return g_size; }
int rank() { return g_rank; }

std::shared_ptr<dem::Domain> slabs(const dem::SimulationParams& prm) {
#ifdef AVAL_WITH_MPI
  if (g_size > 1) {
    dem::mpi::SlabDomain::Balance b;
    b.cost = dem::mpi::SlabDomain::Balance::Cost::Particles;
    return dem::mpi::make_slabs(MPI_COMM_WORLD, prm, 0, b);
  }
#else
  (void)prm;
#endif
  return nullptr;
}

int finish(int rc) {
#ifdef AVAL_WITH_MPI
  if (rc != 0 && g_size > 1) MPI_Abort(MPI_COMM_WORLD, rc);
#endif
  return rc;
}

void refuse_distributed(const std::string& what) {
  if (g_size > 1)
    throw dem::Error(what + " runs on one process; this run has " + std::to_string(g_size) +
                     " (mpiexec -n " + std::to_string(g_size) + "); allowed: one process");
}

}  // namespace apps_procs
