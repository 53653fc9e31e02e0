// Conservation laws and the energy ledger; time-step convergence of the integrator.
#include <gtest/gtest.h>

#include <random>

#include "test_util.h"

using namespace dem;
using namespace dem::testing;

namespace {
/// n beads on a jittered lattice in a cube of side L (centred on 0), random velocities.
void fill_gas(Simulation& sim, int per_side, double L, double vmax, unsigned seed, int mat = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double h = L / per_side;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int k = 0; k < per_side; ++k) {
        const Vec3 x = Vec3(-L / 2 + (i + 0.5) * h, -L / 2 + (j + 0.5) * h, -L / 2 + (k + 0.5) * h) +
                       0.1 * h * Vec3(u(rng), u(rng), u(rng));
        sim.add_particle(x, vmax * Vec3(u(rng), u(rng), u(rng)), kRadius * (1 + 0.02 * u(rng)), mat);
      }
}
void add_box_walls(WallSet& w, double L, int mat) {
  for (int k = 0; k < 3; ++k)
    for (int s : {-1, 1}) {
      Plane p;
      p.point = Vec3::Zero();
      p.point[k] = s * L / 2;
      p.normal = Vec3::Zero();
      p.normal[k] = -s;
      w.add(p, mat, "wall" + std::to_string(k) + (s > 0 ? "+" : "-"));
    }
}
}  // namespace

// A frictionless elastic (e_n = 1) gas in a box: kinetic + stored energy constant within 1e-4
// over 1e5 steps, at dt = 0.01 dt_c. (Each collision that starts inside a step errs with a random
// sign, about (dt/dt_c)^2: at 0.02 dt_c the excursion reaches 1.06e-4 in some builds.)
TEST(Conservation, ElasticGasKeepsEnergy) {
  const double L = 0.03;
  auto prm = basic_params(1e-9, Vec3::Zero(), 0.05);
  prm.track_energy = true;
  Simulation sim(prm, single_pair(25000, 1.0, 0, 0), single_material());
  add_box_walls(sim.walls(), L, 0);
  fill_gas(sim, 4, L, 0.5, 7);
  sim.set_dt(0.01 * sim.time_step_limit().dt_critical);
  sim.setup();
  const double e0 = sim.energy().mechanical();
  double worst = 0;
  long contacts_seen = 0;
  for (int s = 0; s < 100000; ++s) {
    sim.step();
    if (s % 100 == 0) {
      worst = std::max(worst, std::abs(sim.energy().mechanical() - e0) / e0);
      for (const auto& st : sim.pair_list().states()) contacts_seen += st.active();
    }
  }
  EXPECT_GT(contacts_seen, 50);  // the gas did collide
  EXPECT_LT(worst, 1e-4);
  RecordProperty("relative_energy_excursion", std::to_string(worst));
}

// Particle-particle collisions conserve linear momentum (Newton's third law, exactly per pair):
// a frictional, dissipative gas in a periodic box without walls or gravity.
TEST(Conservation, MomentumInParticleCollisions) {
  const double L = 0.03;
  auto prm = basic_params(1e-9, Vec3::Zero(), L / 2);
  prm.periodic = {true, true, true};
  Simulation sim(prm, paper_pairs(true), paper_materials());
  fill_gas(sim, 5, L, 1.0, 3);
  sim.set_dt(0.05 * sim.time_step_limit().dt_critical);
  sim.setup();
  auto momentum = [&] {
    Vec3 P = Vec3::Zero();
    for (std::size_t i = 0; i < sim.particles().size(); ++i)
      P += sim.particles().m[i] * sim.particles().v[i];
    return P;
  };
  double scale = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    scale += sim.particles().m[i] * sim.particles().v[i].norm();
  const Vec3 P0 = momentum();
  double ke0 = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    ke0 += 0.5 * sim.particles().m[i] * sim.particles().v[i].squaredNorm();
  sim.run(20000);
  double ke1 = 0;
  for (std::size_t i = 0; i < sim.particles().size(); ++i)
    ke1 += 0.5 * sim.particles().m[i] * sim.particles().v[i].squaredNorm();
  EXPECT_LT(ke1, 0.9 * ke0);  // collisions happened and dissipated
  EXPECT_LT((momentum() - P0).norm(), 1e-12 * scale);
}

// With dissipation on (Walton-Braun hysteresis or dashpot, Coulomb sliding, walls) the ledger
// closes: E_kin + E_grav + E_stored + losses stays constant while the gas loses most of its
// energy. The residual comes from contacts starting and ending inside a step: it is first order in
// dt, so halving dt halves it.
TEST(Conservation, EnergyBalanceClosesWithDissipation) {
  const double L = 0.03;
  for (NormalLawKind law : {NormalLawKind::WaltonBraun, NormalLawKind::LinearSpringDashpot}) {
    double drift[2], dissipated = 0;
    for (int r = 0; r < 2; ++r) {
      const double frac = r == 0 ? 0.02 : 0.01;
      auto prm = basic_params(1e-9, Vec3(0, 0, -9.81), 0.05);
      prm.track_energy = true;
      prm.normal_law = law;
      Simulation sim(prm, paper_pairs(true), paper_materials());
      add_box_walls(sim.walls(), L, 1);
      fill_gas(sim, 4, L, 0.5, 11);
      sim.set_dt(frac * sim.time_step_limit().dt_critical);
      sim.setup();
      const EnergyLedger e0 = sim.energy();
      const double T = 60000 * 0.01 * sim.time_step_limit().dt_critical;
      double worst = 0;
      while (sim.time() < T) {
        sim.step();
        worst = std::max(worst, std::abs(sim.energy().total() - e0.total()));
      }
      const EnergyLedger& e = sim.energy();
      EXPECT_GT(e.dissipated_normal, 0.3 * e0.kinetic());
      EXPECT_GT(e.dissipated_friction, 0.0);
      drift[r] = worst;
      dissipated = e.dissipated();
    }
    EXPECT_LT(drift[1], 2e-3 * dissipated) << "normal law " << int(law);  // 0.2 % at dt = 0.01 dt_c
    EXPECT_NEAR(drift[0] / drift[1], 2.0, 0.6) << "normal law " << int(law);
  }
}

// Velocity Verlet is second order: a bead resting on an elastic wall under gravity oscillates
// about its static overlap (never leaving the wall) against the analytic harmonic motion;
// halving dt divides the error by 4.
TEST(Integrator, SecondOrderTimeStepConvergence) {
  const double k = 964, m = sphere_mass(), w = std::sqrt(k / m), g = 9.81;
  const double deq = m * g / k;
  auto error = [&](double dt) {
    auto prm = basic_params(dt, Vec3(0, 0, -g), 0.1);
    Simulation sim(prm, single_pair(k, 1.0, 0, 0), single_material());
    sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 0, "base");
    const double d0 = 1.5 * deq, v0 = 0.5 * deq * w;  // amplitude 0.71 deq: stays in contact
    sim.add_particle(Vec3(0, 0, kRadius - d0), Vec3(0, 0, v0), kRadius, 0);
    sim.setup();
    const double T = 2e-3;
    const long n = std::lround(T / dt);
    sim.run(n);
    const double t = n * dt;
    const double delta = deq + (d0 - deq) * std::cos(w * t) - v0 / w * std::sin(w * t);
    return std::abs((kRadius - sim.particles().x[0][2]) - delta);
  };
  const double dt0 = 0.02 * 2 / w;
  const double e1 = error(dt0), e2 = error(dt0 / 2), e3 = error(dt0 / 4);
  EXPECT_NEAR(std::log2(e1 / e2), 2.0, 0.1);
  EXPECT_NEAR(std::log2(e2 / e3), 2.0, 0.1);
}
