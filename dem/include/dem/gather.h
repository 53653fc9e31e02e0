#pragma once
// The scene as one process holds it, brought to the root of a domain over several processes
// (dem/domain.h) for what reads the whole state at once: measurements, result files, VTK.
// Reading it never changes the simulation (its contact counts excepted, which it refreshes).
//
//   particles      every process's owned particles [0, owned_count()) in rank order, with their
//                  loads and contact counts (Simulation::update_contact_counts)
//   contacts[k]    the recorded contacts of wall k (Wall::record_contacts), every process's share
//   wall_force[k], wall_contacts[k]   the sums over the processes of wall k's load and contacts
//   removed, inserted                 Simulation::removed_count(), inserted_count() summed
//
// The particles and contacts are on the root only (empty elsewhere); the sums on every process.
#include <vector>

#include "dem/domain.h"
#include "dem/momentum.h"
#include "dem/particles.h"
#include "dem/walls.h"

namespace dem {

class Simulation;

struct GatheredState {
  ParticleStore particles;
  std::vector<std::vector<WallContactRecord>> contacts;
  std::vector<Vec3> wall_force;
  std::vector<int> wall_contacts;
  std::size_t removed = 0, inserted = 0;
};

/// Collective over the domain's processes: fills `out` as above. Before the first list build
/// after set_domain or loading a checkpoint every process holds the whole scene: the root's is
/// taken. Particles added alike since the last build are nobody's yet and not gathered.
void gather_state(Simulation& sim, Domain& domain, GatheredState& out);

/// The impulse audit (dem/momentum.h) over all processes: every term of every process's ledger
/// summed, and in `p_now` the momentum of all owned particles. Collective; the same on every process.
MomentumLedger sum_momentum(const Simulation& sim, Domain& domain, Vec3& p_now);

/// sum over the processes of one number (the same on every process). Collective.
double sum_over(Domain& domain, double v);

}  // namespace dem
