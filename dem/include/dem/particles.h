#pragma once
// Spheres in typed structure-of-arrays storage.
// Each field is a contiguous array indexed by the storage index i in [0, size()). Storage order
// changes (spatial sorting, removal); the global id `id[i]` never does. Ghost copies for periodic
// boundaries live past size() (see NeighbourGrid) and are not part of this store's real particles.
#include <cstdint>
#include <vector>

#include "dem/big_array.h"
#include "dem/types.h"

namespace dem {

/// Values of ParticleStore::motion: how a sphere moves.
enum MotionState : std::uint8_t {
  kFree = 0,    ///< integrated every step
  kAsleep = 1,  ///< frozen until woken (SimulationParams::sleep_speed)
  kFixed = 2,   ///< fixed for good (Simulation::add_fixed_particle): never integrated, never
                ///< woken, infinitely heavy in contacts
  kHalo = 3,    ///< a copy of another process's particle (dem/domain.h): never integrated here,
                ///< its state refreshed from its owner each step
};

struct ParticleStore {
  // kinematics
  BigArray<Vec3> x;      ///< centre position (m)
  BigArray<Vec3> v;      ///< velocity (m/s)
  BigArray<Vec3> w;      ///< angular velocity (rad/s)
  // loads, rebuilt each step
  BigArray<Vec3> f;      ///< force (N)
  BigArray<Vec3> t;      ///< torque (N m)
  // properties
  BigArray<double> r;        ///< radius (m)
  BigArray<double> m;        ///< mass (kg)
  BigArray<double> inv_m;    ///< 1/m (1/kg)
  BigArray<double> inv_I;    ///< 1/I with I = 2/5 m r^2 for a solid sphere (1/(kg m^2))
  BigArray<int> material;    ///< index into the MaterialTable
  BigArray<ParticleId> id;   ///< global stable id
  BigArray<int> contacts;    ///< particle-particle contacts, filled by Simulation::update_contact_counts()
  // sleeping and fixed spheres (all kFree unless sleeping is on or a fixed sphere was added)
  BigArray<std::uint8_t> motion;     ///< a MotionState
  BigArray<std::int32_t> slow_steps; ///< consecutive steps below the sleep speed

  std::size_t size() const { return x.size(); }
  /// True when a sphere is kFixed.
  bool any_fixed() const;
  bool empty() const { return x.empty(); }

  /// Appends one sphere of density rho (kg/m^3); returns its storage index.
  std::size_t add(ParticleId pid, const Vec3& pos, const Vec3& vel, double radius, double rho,
                  int mat);
  /// Removes the particles whose keep[i] is false, preserving the order of the others.
  void compact(const std::vector<char>& keep);
  /// Reorders every field so that new index k holds old index perm[k].
  void permute(const std::vector<std::size_t>& perm);
  void reserve(std::size_t n);
  void clear();
};

}  // namespace dem
