#pragma once
// The impulse audit (N s). Each half kick the engine books the impulses the particles receive
// from outside, so that at any step end
//   P + P_removed - P_initial - P_inserted = I_walls + I_gravity        (to rounding),
// where P = sum_i m_i v_i over the particles present, P_initial the sum at setup, P_inserted and
// P_removed the momenta of particles added after setup and of those taken out (outflow or the
// scene's removals), I_walls = sum over half kicks of dt/2 (-sum_w F_w) with F_w the force the
// particles exert on wall w at the evaluation that half kick uses, and I_gravity = sum over half
// kicks of dt/2 M g with M the mass integrated. Pair forces cancel in pairs (Newton's third law):
// the residual measures that and the rounding. Sleeping grains and fixed spheres are not
// integrated (their weight and loads are skipped), so the audit closes only in a run without
// them; Simulation::momentum_audit_exact() says whether that holds. Over several processes
// (dem/domain.h) each books what its own particles receive, and a particle that migrates counts
// as removed where it leaves and inserted where it arrives: the balance closes for the sum over
// the processes (the pairs across a boundary are booked once on each side, and the migrations
// cancel), not for one process alone.
#include "dem/types.h"

namespace dem {

struct MomentumLedger {
  Vec3 initial = Vec3::Zero();
  Vec3 inserted = Vec3::Zero();
  Vec3 removed = Vec3::Zero();
  Vec3 wall_impulse = Vec3::Zero();     ///< received from the walls
  Vec3 gravity_impulse = Vec3::Zero();  ///< received from gravity

  /// What the balance above leaves over, given the momentum P of the particles present (N s).
  Vec3 residual(const Vec3& p_now) const {
    return p_now + removed - initial - inserted - wall_impulse - gravity_impulse;
  }
  /// The size of the terms, to judge the residual against (N s).
  double scale(const Vec3& p_now) const {
    return p_now.norm() + removed.norm() + initial.norm() + inserted.norm() +
           wall_impulse.norm() + gravity_impulse.norm();
  }
};

}  // namespace dem
