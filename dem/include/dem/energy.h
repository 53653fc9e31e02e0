#pragma once
// The energy ledger (J). With tracking on, the engine books every term each step so that
//   E_kin,t + E_kin,r + E_grav + E_stored + D_normal + D_friction + D_switch + E_removed
//     - W_walls - E_inserted = constant   (to the integrator's error, O(dt^2)),
// where E_grav = -sum m g.x, E_stored is the elastic energy held in the contacts
// (Walton-Braun: F_n^2 / (2 k2), the recoverable part; tangential springs |F_s|^2 / (2 k_s)),
// D_* are losses (normal hysteresis or dashpot, Coulomb sliding, and the stored tangential energy
// changed when k_s switches between k_s^1 and k_s^2), W_walls the work of moving walls on the
// particles, and E_removed / E_inserted the energy of particles taken out / put in.
namespace dem {

struct EnergyLedger {
  double kinetic_translation = 0;
  double kinetic_rotation = 0;
  double gravity = 0;
  double stored = 0;
  double dissipated_normal = 0;
  double dissipated_friction = 0;
  double stiffness_switch = 0;
  double wall_work = 0;
  double removed = 0;
  double inserted = 0;

  double kinetic() const { return kinetic_translation + kinetic_rotation; }
  double mechanical() const { return kinetic() + gravity + stored; }
  double dissipated() const { return dissipated_normal + dissipated_friction + stiffness_switch; }
  /// The conserved sum; its drift over a run measures the balance error.
  double total() const { return mechanical() + dissipated() + removed - wall_work - inserted; }
};

}  // namespace dem
