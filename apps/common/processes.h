#pragma once
// The processes an app runs on. Built with MPI (AVAL_WITH_MPI) and started by an MPI launcher
// (`mpiexec -n N app ...`, whose environment names the job), the app's DEM runs over the N ranks
// in slabs along the canal (x, dem/mpi/slab_domain.h), their bounds moved every 10 list builds
// to even the particle counts when they differ by more than 2 % (a decomposition that depends on
// the state alone: a run repeats bit for bit); otherwise it is one process and none of this
// costs anything. Rank 0 writes every file and console line; what the app measures it reads from
// the whole state gathered there (dem/gather.h).
#include <memory>

#include "dem/domain.h"
#include "dem/simulation.h"

namespace apps_procs {

/// MPI for the life of main (MPI_Init where launched by an MPI launcher, MPI_Finalize at the end).
class MpiRuntime {
 public:
  MpiRuntime(int& argc, char**& argv);
  ~MpiRuntime();
  MpiRuntime(const MpiRuntime&) = delete;
  MpiRuntime& operator=(const MpiRuntime&) = delete;
};

/// Number of processes (1 without a launcher or without MPI) and this one's rank.
int size();
int rank();
inline bool is_root() { return rank() == 0; }

/// The slabs for a simulation with these parameters over all processes (attach before its setup
/// with Simulation::set_domain), or null on one process.
std::shared_ptr<dem::Domain> slabs(const dem::SimulationParams& prm);

/// main's exit code: over several processes a failure on one stops all of them (MPI_Abort),
/// since the others would wait for it in their next collective call.
int finish(int rc);

/// Throws dem::Error naming `what` when the app runs on several processes (a mode that does not
/// run distributed).
void refuse_distributed(const std::string& what);

}  // namespace apps_procs
