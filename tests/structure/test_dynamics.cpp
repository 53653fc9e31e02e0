// Elastodynamics of the clamped aluminium post (0.05 x 1.0 x 0.05 m, Q2):
// - first bending frequency from free vibration (release from the static tip-load shape,
//   period from the downward zero crossings of the tip displacement) against Euler-Bernoulli
//   f1 = 1.8751^2 / (2 pi L^2) sqrt(E I / (rho A)), within 2 % (L/t = 20: the Timoshenko
//   correction, shear and rotary inertia, is about -0.3 % and is not applied);
// - Newmark average acceleration conserves E_kin + E_strain of undamped free vibration
//   (relative drift < 1e-6 over 1000 steps);
// - the energy audit external work = E_kin + E_strain + damping dissipation holds for a
//   suddenly applied load with Rayleigh damping (to round-off);
// - Rayleigh damping C = alpha M + beta K: the logarithmic decrement of the tip amplitude
//   equals 2 pi zeta / sqrt(1 - zeta^2), zeta = alpha / (2 omega) + beta omega / 2, within 5 %.
#include <structure/elastic_obstacle.h>

#include <gtest/gtest.h>

#include "aluminium_post.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace
{
  using structure::ElasticObstacle;
  using structure::Parameters;
  using structure_test::aluminium_post;

  double
  euler_bernoulli_f1(const Parameters &p)
  {
    const auto  &g = p.geometry;
    const double I = g.width * std::pow(g.thickness, 3) / 12.0, A = g.width * g.thickness;
    return 1.8751 * 1.8751 / (2.0 * M_PI * g.height * g.height) *
           std::sqrt(p.material.youngs_modulus * I / (p.material.density * A));
  }

  // Static tip load P along +x, then released at t = 0 from rest.
  void
  release_from_tip_load(ElasticObstacle &o, double P)
  {
    const auto          &g = o.parameters().geometry;
    dealii::Tensor<1, 3> t;
    t[0] = P / (g.thickness * g.width);
    o.add_surface_traction(structure::boundary::top, t);
    o.solve_static();
    o.clear_loads();
    o.restart_at_rest();
  }

  struct Signal
  {
    std::vector<double> t, x;
    std::vector<double>
    downward_crossings() const
    {
      std::vector<double> c;
      for (unsigned int i = 1; i < x.size(); ++i)
        if (x[i - 1] > 0.0 && x[i] <= 0.0)
          c.push_back(t[i - 1] + (t[i] - t[i - 1]) * x[i - 1] / (x[i - 1] - x[i]));
      return c;
    }
    double
    mean_period() const
    {
      const auto c = downward_crossings();
      return (c.back() - c.front()) / (c.size() - 1);
    }
    std::vector<double>
    positive_peaks() const
    {
      std::vector<double> p;
      for (unsigned int i = 1; i + 1 < x.size(); ++i)
        if (x[i] > 0.0 && x[i] >= x[i - 1] && x[i] > x[i + 1])
          p.push_back(x[i]);
      return p;
    }
  };

  Signal
  run(ElasticObstacle &o, double dt, unsigned int n_steps)
  {
    Signal s;
    s.t.push_back(o.time());
    s.x.push_back(o.tip_displacement()[0]);
    for (unsigned int n = 0; n < n_steps; ++n)
      {
        o.do_timestep(dt);
        s.t.push_back(o.time());
        s.x.push_back(o.tip_displacement()[0]);
      }
    return s;
  }
} // namespace

TEST(Dynamics, FirstBendingFrequencyMatchesBeamTheory)
{
  const Parameters prm = aluminium_post(0);
  ElasticObstacle  o(prm);
  o.setup();
  release_from_tip_load(o, 100.0);
  const double f_exact = euler_bernoulli_f1(prm);
  const double dt      = 1.0 / (f_exact * 200.0);
  const Signal s       = run(o, dt, 1000); // five periods
  const double f       = 1.0 / s.mean_period();
  std::printf("f1: computed %.4f Hz, Euler-Bernoulli %.4f Hz, error %.3f %% (%u dofs)\n", f,
              f_exact, 100 * (f - f_exact) / f_exact, o.n_dofs());
  EXPECT_NEAR(f, f_exact, 0.02 * f_exact);
}

TEST(Dynamics, TrapezoidalRuleConservesEnergyOfFreeVibration)
{
  Parameters prm   = aluminium_post(0);
  prm.rho_infinity = 1.0; // generalized-alpha at rho_inf = 1: no numerical damping
  ElasticObstacle  o(prm);
  o.setup();
  release_from_tip_load(o, 100.0);
  const double E0 = o.kinetic_energy() + o.strain_energy();
  const double dt = 1.0 / (euler_bernoulli_f1(prm) * 50.0);
  double       drift = 0.0;
  for (unsigned int n = 0; n < 1000; ++n)
    {
      o.do_timestep(dt);
      drift = std::max(drift, std::abs(o.kinetic_energy() + o.strain_energy() - E0) / E0);
    }
  std::printf("max relative energy drift over 1000 steps: %.3e\n", drift);
  EXPECT_LT(drift, 1e-6);
}

TEST(Dynamics, EnergyAuditWithLoadAndDamping)
{
  Parameters prm         = aluminium_post(0);
  prm.rayleigh_mass      = 5.0;
  prm.rayleigh_stiffness = 5e-5;
  prm.rho_infinity       = 1.0; // the trapezoidal rule's exact discrete energy balance
  ElasticObstacle o(prm);
  o.setup();
  const auto tip = structure::tip_point(prm.geometry);
  o.set_point_loads({{tip, dealii::Tensor<1, 3>({200.0, -50.0, 30.0})}});
  const double dt = 1e-4;
  for (unsigned int n = 0; n < 300; ++n)
    {
      if (n == 150)
        o.set_point_loads({{tip, dealii::Tensor<1, 3>({-80.0, 0.0, 10.0})}});
      o.do_timestep(dt);
    }
  const double stored = o.kinetic_energy() + o.strain_energy() + o.damping_dissipation();
  std::printf("audit: work %.9e J, E_kin + E_strain + D %.9e J (D = %.3e J)\n",
              o.external_work(), stored, o.damping_dissipation());
  EXPECT_GT(o.damping_dissipation(), 0.0);
  EXPECT_NEAR(o.external_work(), stored, 1e-9 * stored);
}

TEST(Dynamics, RayleighDampingGivesLogarithmicDecrement)
{
  Parameters        prm = aluminium_post(0);
  const double      omega_guess = 2 * M_PI * euler_bernoulli_f1(prm);
  // zeta = 0.01 from each term at the first bending frequency.
  prm.rayleigh_mass      = 0.02 * omega_guess;
  prm.rayleigh_stiffness = 0.02 / omega_guess;
  ElasticObstacle o(prm);
  o.setup();
  release_from_tip_load(o, 100.0);
  const double dt = 1.0 / (euler_bernoulli_f1(prm) * 200.0);
  const Signal s  = run(o, dt, 1200); // six periods
  // omega of the FE model from its damped period (1 - zeta^2 ~ 1 - 4e-4 ignored in omega).
  const double omega = 2 * M_PI / s.mean_period();
  const double zeta  = prm.rayleigh_mass / (2 * omega) + prm.rayleigh_stiffness * omega / 2;
  const double expected = 2 * M_PI * zeta / std::sqrt(1 - zeta * zeta);
  const auto   peaks    = s.positive_peaks();
  ASSERT_GE(peaks.size(), 4u);
  // Skip the first peak (higher modes die out fast under the stiffness term).
  const unsigned int n = peaks.size() - 2;
  const double       delta = std::log(peaks[1] / peaks.back()) / n;
  std::printf("log decrement: computed %.5f, 2 pi zeta / sqrt(1 - zeta^2) %.5f (zeta %.5f), "
              "error %.3f %%\n",
              delta, expected, zeta, 100 * (delta - expected) / expected);
  EXPECT_NEAR(delta, expected, 0.05 * expected);
}

// Checkpoint: a run resumed from save_state / load_state repeats the uninterrupted run exactly.
TEST(Checkpoint, SavedStateResumesIdentically)
{
  const Parameters prm = aluminium_post(0);
  ElasticObstacle  a(prm), b(prm);
  a.setup();
  b.setup();
  release_from_tip_load(a, 100.0);
  const double dt = 1e-4;
  for (int k = 0; k < 20; ++k)
    a.do_timestep(dt);
  std::stringstream state;
  a.save_state(state);
  for (int k = 0; k < 20; ++k)
    a.do_timestep(dt);
  b.load_state(state);
  for (int k = 0; k < 20; ++k)
    b.do_timestep(dt);
  for (unsigned int i = 0; i < a.displacement().size(); ++i)
    {
      EXPECT_EQ(a.displacement()[i], b.displacement()[i]) << "dof " << i;
      EXPECT_EQ(a.velocity()[i], b.velocity()[i]) << "dof " << i;
    }
  EXPECT_EQ(a.external_work(), b.external_work());
  EXPECT_EQ(a.tip_displacement(), b.tip_displacement());

  // a state of another mesh is refused
  ElasticObstacle c(aluminium_post(1));
  c.setup();
  std::stringstream again;
  a.save_state(again);
  EXPECT_THROW(c.load_state(again), std::invalid_argument);
}

// The trial step (ElasticObstacle::trial_displacement, the coupling's wall motion) leaves the
// state alone, and the step after it reuses its load-free right-hand side: the run with a trial
// step before every step is bitwise the run without, the trial under the step's own load is
// that step's displacement, and a state loaded in between (another state, the same h) is not
// stepped with the stale right-hand side.
TEST(Dynamics, TrialStepLeavesTheStepsUnchanged)
{
  Parameters prm         = aluminium_post(0);
  prm.rayleigh_mass      = 5.0;
  prm.rayleigh_stiffness = 5e-5;
  prm.rho_infinity       = 0.8;
  ElasticObstacle a(prm), b(prm);
  a.setup();
  b.setup();
  const auto   tip = structure::tip_point(prm.geometry);
  const double dt  = 1e-4;
  std::stringstream early;
  for (int k = 0; k < 40; ++k)
    {
      const dealii::Tensor<1, 3> f({200.0 * std::cos(0.3 * k), -50.0, 30.0 * std::sin(0.1 * k)});
      a.set_point_loads({{tip, f}});
      b.set_point_loads({{tip, f}});
      dealii::Vector<double> u_trial, u_other;
      a.trial_displacement(dt, b.load(), u_other);  // under the previous interval's load
      a.do_timestep(dt);
      b.do_timestep(dt);
      for (unsigned int i = 0; i < a.displacement().size(); ++i)
        {
          ASSERT_EQ(a.displacement()[i], b.displacement()[i]) << "step " << k << ", DoF " << i;
          ASSERT_EQ(a.velocity()[i], b.velocity()[i]) << "step " << k << ", DoF " << i;
        }
      // the trial under the load the next step will take is that step's displacement
      a.trial_displacement(dt, a.load(), u_trial);
      ElasticObstacle c(prm);
      c.setup();
      std::stringstream s;
      a.save_state(s);
      c.load_state(s);
      c.do_timestep(dt);
      for (unsigned int i = 0; i < u_trial.size(); ++i)
        ASSERT_EQ(u_trial[i], c.displacement()[i]) << "step " << k << ", DoF " << i;
      if (k == 10)
        b.save_state(early);
    }
  // a trial step from the state now, then another state loaded: its step must not reuse the
  // trial's right-hand side
  ElasticObstacle d(prm), e(prm);
  d.setup();
  e.setup();
  dealii::Vector<double> u_trial;
  d.load_state(early), early.clear(), early.seekg(0);
  e.load_state(early);
  std::stringstream later;
  a.save_state(later);
  d.trial_displacement(dt, d.load(), u_trial);
  d.load_state(later);
  d.do_timestep(dt);
  a.do_timestep(dt);
  for (unsigned int i = 0; i < a.displacement().size(); ++i)
    ASSERT_EQ(a.displacement()[i], d.displacement()[i]) << "DoF " << i;
}
