// The time-step bound comes from the stiffest dense packing, not from a binary contact. A
// face-centred cubic lattice of 108 beads, periodic, compressed so that each bead touches its 12
// neighbours (overlap 2e-3 d), elastic (e_n = 1) with shear springs of Table 1(b)'s ratio
// (k_s = 0.21 k_n, friction high enough never to slide), vibrating with random velocities and
// spins. Velocity Verlet is symplectic for the normal springs: the energy oscillates by
// O((omega dt)^2) about a constant and must not drift; past the lattice's stability limit it grows
// without bound.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {

struct LatticeRun {
  double drift_over_total = 0;  // |mean dE (last window) - mean dE (first window)| / E
  double swing_over_vib = 0;    // largest |dE| / the vibration energy
  double growth = 0;            // largest |dE| of the last window / that of the first
  bool stopped = false;         // the engine stopped the run (a guard fired)
};

/// Runs the lattice for `steps` at `fraction` of the critical step (the bound raised to 1 so that
/// fractions past the default can be tried).
LatticeRun run_lattice(double fraction, long steps) {
  const double r = kRadius, eps = 1e-3;
  const double a = 2 * r * (1 - eps) * std::sqrt(2.0);  // cubic cell of nearest distance d(1-eps)
  const int n = 3;
  SimulationParams prm;
  prm.gravity = Vec3::Zero();
  prm.domain_lo = Vec3::Zero();
  prm.domain_hi = Vec3::Constant(n * a);
  prm.periodic = {true, true, true};
  prm.track_energy = true;
  prm.max_dt_fraction = 1.0;
  prm.dt = 1e-9;
  PairTable t(1);
  t.set(0, 0, make_pair_params(25000, 1.0, 25000 * 0.21, 89));
  Simulation sim(prm, t, single_material());
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (const Vec3& b : basis)
          sim.add_particle((Vec3(i, j, k) + b + Vec3::Constant(0.25)) * a,
                           0.005 * Vec3(g(rng), g(rng), g(rng)), r, 0);
  for (auto& w : sim.particles_mutable().w) w = 0.005 / r * Vec3(g(rng), g(rng), g(rng));
  sim.set_dt(fraction * sim.time_step_limit().dt_critical);
  LatticeRun out;
  try {
    sim.setup();
    const double e_static = double(sim.particles().size()) * 6 * 0.5 * 25000 *
                            std::pow(2 * r * eps, 2);  // 6 contacts a bead, F^2 / 2k each
    const double e_total = sim.energy().kinetic() + sim.energy().stored;
    const double e_vib = e_total - e_static;
    const double e0 = sim.energy().total();
    const long window = 2000;  // tens of periods of the lattice's modes
    double first = 0, last = 0, swing_first = 0, swing_last = 0;
    long n_first = 0, n_last = 0;
    for (long s = 0; s < steps; s += 10) {
      sim.run(10);
      const double d = sim.energy().total() - e0;
      out.swing_over_vib = std::max(out.swing_over_vib, std::abs(d) / e_vib);
      if (s < window) {
        first += d;
        ++n_first;
        swing_first = std::max(swing_first, std::abs(d));
      }
      if (s >= steps - window) {
        last += d;
        ++n_last;
        swing_last = std::max(swing_last, std::abs(d));
      }
    }
    out.drift_over_total = std::abs(last / n_last - first / n_first) / e_total;
    out.growth = swing_last / swing_first;
  } catch (const Error&) {
    out.stopped = true;
  }
  return out;
}

}  // namespace

// At the bound the lattice keeps its energy over 1e5 steps: the mean drifts by less than 1e-4 of
// its energy (measured 1.8e-5), the swing stays that of the first window (measured 1.09 x), and
// stays below 10 % of the vibration energy (measured 7.3 %).
TEST(StepBound, DenseLatticeKeepsItsEnergyAtTheBound) {
  const double bound = SimulationParams{}.max_dt_fraction;
  const LatticeRun r = run_lattice(bound, 100000);
  ASSERT_FALSE(r.stopped);
  EXPECT_LT(r.drift_over_total, 1e-4);
  EXPECT_LT(r.growth, 1.25);
  EXPECT_LT(r.swing_over_vib, 0.1);
}

// The old bound, 0.5 x critical, let the same lattice run unstable: its energy grows by orders of
// magnitude (or a guard stops it) within 2e4 steps; at 0.4 its swing is already half its
// vibration energy.
TEST(StepBound, DenseLatticeIsUnstableAtTheOldBound) {
  const LatticeRun r = run_lattice(0.5, 20000);
  EXPECT_TRUE(r.stopped || r.swing_over_vib > 100) << r.swing_over_vib;
  const LatticeRun q = run_lattice(0.4, 20000);
  EXPECT_GT(q.swing_over_vib, 0.3);
}
