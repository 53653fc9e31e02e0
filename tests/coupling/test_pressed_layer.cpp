// Long dense contact, the situation of the canal run: a layer of 25 beads (5 x 5 lanes at
// 7.5 mm) pressed against the aluminium plate's upstream face by a body force along +x
// (g_x = 800 m/s^2: 0.13 N a bead, 3.1 N in all, the quick canal's steady load) for several
// periods of the plate's first bending mode (2.6 kHz). The contacts act on the plate as 25 springs
// of k2 = 1e5 N/m for the whole run, and the beads' settling bounces excite every mode of the mesh.
//
// Measured (docs/structural-response.md, "Interface stability"): the plate energy stays bounded in
// every scheme, damped or not: undamped, the synchronous scheme's plate energy peaks at 11.3 x
// the static strain energy in the first ms and at 11.1 x in the third (the beads' settling
// bounces, never damped); with 2 % stiffness-proportional damping of the first mode it decays
// towards the static value (10.7 x, then 5.8 x). The layer's lanes lie on the edges and diagonals
// of the plate face's triangulation: a contact counted in both triangles of a shared edge (two
// springs in parallel) fed a growth of the undamped plate energy; one contact per smooth patch
// (dem/src/wall_contacts.cpp) keeps it bounded.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

constexpr double kDt = 2e-6, kG = 800;
constexpr long kSteps = 1500;  // 3 ms

struct PressedRun {
  std::vector<double> energy;  // plate E_kin + E_strain every interval (J)
  double static_energy = 0, mismatch = 0, work = 0, impulse_residual = 0;
  double energy_residual = 0;  // W_FE - (E_kin + E_strain - E_0 + D): round-off
};

PressedRun pressed(WallMotion motion, double beta, double rho_infinity) {
  Block b;
  b.rayleigh_stiffness = beta;
  b.rho_infinity = rho_infinity;
  CouplingParams cp;
  cp.motion = motion;
  CoupledRun r(b, kDt, cp, false, {kG, 0, 0});
  const auto ys = lanes(5, b.height / 2, 0.0075), zs = lanes(5, 0.0, 0.0075);
  std::vector<structure::PointLoad> loads;
  const double m = dem::testing::sphere_mass();
  for (double y : ys)
    for (double z : zs) {
      r.sim->add_particle({-kRadius - 1e-6, y, z}, {0, 0, 0}, kRadius, 0);
      loads.push_back({dealii::Point<3>(0, y, z), dealii::Tensor<1, 3>({m * kG, 0, 0})});
    }
  PressedRun out;
  {  // static strain energy of the plate under the layer's weight
    structure::ElasticObstacle st(r.prm);
    st.setup();
    st.set_point_loads(loads);
    st.solve_static();
    out.static_energy = st.strain_energy();
  }
  while (r.sim->step_count() < kSteps) {
    r.solver->advance();
    out.energy.push_back(r.obstacle->kinetic_energy() + r.obstacle->strain_energy());
  }
  const CouplingBalance bal = r.solver->balance();
  out.mismatch = bal.staggering_mismatch();
  out.work = bal.structure_work;
  out.energy_residual = bal.structure_residual();
  out.impulse_residual = bal.impulse_residual().norm() / bal.contact_impulse.norm();
  return out;
}

double max_over(const std::vector<double>& v, std::size_t from, std::size_t to) {
  return *std::max_element(v.begin() + long(from), v.begin() + long(to));
}

// stiffness-proportional damping b = 2 zeta / omega_1, omega_1 the Euler-Bernoulli cantilever
// estimate of the plate (what apps/structural_response does with Structure/Damping ratio)
double beta_for(double zeta) {
  const Block b;
  const double w1 = 1.8751 * 1.8751 * std::sqrt(b.E * b.thickness * b.thickness / (12 * b.rho)) /
                    (b.height * b.height);
  return 2 * zeta / w1;
}

struct Thirds {
  double first, last;
};
Thirds report(const char* what, const PressedRun& r) {
  const std::size_t n = r.energy.size();
  const Thirds t{max_over(r.energy, 0, n / 3), max_over(r.energy, 2 * n / 3, n)};
  std::printf("%s: plate energy max %.3e J (first third), %.3e J (last third) = %.2f x / %.2f x "
              "the static strain energy %.3e J; W_FE = %.3e J, staggering mismatch %.3e J; "
              "impulse residual %.1e\n",
              what, t.first, t.last, t.first / r.static_energy, t.last / r.static_energy,
              r.static_energy, r.work, r.mismatch, r.impulse_residual);
  return t;
}

TEST(PressedLayer, DampedSynchronousSchemeKeepsThePlateEnergyBounded) {
  const PressedRun r = pressed(WallMotion::synchronous, beta_for(0.02), 1.0);
  const Thirds t = report("synchronous, zeta_1 = 2 %", r);
  EXPECT_LT(r.impulse_residual, 1e-9);
  EXPECT_LT(std::abs(r.energy_residual), 1e-9 * std::abs(r.work));
  EXPECT_LT(t.last, 8 * r.static_energy);  // sudden load on an oscillator: <= 4 x; bounces: more
  EXPECT_LT(t.last, t.first);              // decays
}

TEST(PressedLayer, DampedLaggedSchemeKeepsThePlateEnergyBounded) {
  const PressedRun r = pressed(WallMotion::lagged, beta_for(0.02), 1.0);
  const Thirds t = report("lagged, zeta_1 = 2 %", r);
  EXPECT_LT(r.impulse_residual, 1e-9);
  EXPECT_LT(std::abs(r.energy_residual), 1e-9 * std::abs(r.work));
  EXPECT_LT(t.last, 8 * r.static_energy);
  EXPECT_LT(t.last, t.first);
}

TEST(PressedLayer, UndampedSynchronousSchemeStaysBounded) {
  // the same run undamped: no growth (an elastic plate under elastic contacts gains no energy),
  // and bounded as the damped runs are
  const PressedRun r = pressed(WallMotion::synchronous, 0.0, 1.0);
  const Thirds t = report("synchronous, undamped", r);
  EXPECT_LT(r.impulse_residual, 1e-9);
  EXPECT_LT(std::abs(r.energy_residual), 1e-9 * std::abs(r.work));
  EXPECT_LT(t.last, 1.1 * t.first);
  EXPECT_LT(t.last, 16 * r.static_energy);
}

TEST(PressedLayer, DefaultSchemeUndampedKeepsThePlateEnergyBounded) {
  // the defaults of CouplingParams, structure::Parameters and apps/structural_response without
  // physical damping: trial-step wall, generalized-alpha rho_inf = 0.8, zeta = 0. No growth (the
  // layer's bounces on the plate keep its energy near 11 x the static value; an interface
  // instability grows it, as the doubled shared-edge contacts once did from 21 x to 101 x)
  const PressedRun r = pressed(WallMotion::trial_step, 0.0, 0.8);
  const Thirds t = report("trial step, rho_inf = 0.8, undamped", r);
  EXPECT_LT(r.impulse_residual, 1e-9);
  EXPECT_GT(r.energy_residual, 0.0);  // the integrator removes energy, never adds it
  // measured 2.1e-5 (the linear load extrapolation's 7e-5 fails)
  EXPECT_LT(std::abs(r.mismatch), 5e-5 * r.work);
  EXPECT_LT(t.last, 1.1 * t.first);
  EXPECT_LT(t.last, 16 * r.static_energy);
}

}  // namespace
