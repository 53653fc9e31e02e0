// The generalized-alpha integrator (structure/generalized_alpha.h) against analytic values:
// - the Chung-Hulbert parameters: second-order condition gamma = 1/2 - alpha_m + alpha_f, and
//   rho_inf = 1 is the trapezoidal rule (1/2, 1/2, 1/4, 1/2);
// - the spectral radius of the scalar step's amplification matrix (built column by column from
//   GeneralizedAlpha::step) tends to rho_inf as omega h -> infinity (all eigenvalues -> -rho_inf),
//   for rho_inf = 0, 0.5, 0.8, 1, within 1e-3 at omega h = 1e5;
// - at rho_inf = 1 the eigenvalues lie on the unit circle and the period is the trapezoidal
//   rule's T_h / T = (omega h / 2) / atan(omega h / 2), to 1e-10;
// - for rho_inf < 1 the scheme is second order: the period error falls by 4 (3.6 - 4.4) and the
//   numerical damping ratio by 8 (7 - 9, third order) when omega h is halved;
// - the FE plate follows the scalar scheme: a post in free vibration in its first mode, stepped
//   at omega_1 h = 0.5 with rho_inf = 0.6, loses energy per step as |lambda(omega_1 h)|^2 of the
//   scalar step (log decrement within 5 %) and oscillates at the scalar step's period (0.5 %);
//   omega_1 is the FE model's own, measured with the trapezoidal rule at omega h = 0.03.
#include <structure/elastic_obstacle.h>
#include <structure/generalized_alpha.h>

#include <gtest/gtest.h>

#include "aluminium_post.h"

#include <Eigen/Dense>

#include <cmath>
#include <complex>
#include <cstdio>

namespace
{
  using structure::ElasticObstacle;
  using structure::GeneralizedAlpha;
  using structure::Parameters;

  // eigenvalues of the amplification matrix of (u, h v, h^2 a) for omega = 1, step h
  Eigen::Vector3cd
  amplification_eigenvalues(const GeneralizedAlpha &g, double Omega, double zeta = 0.0)
  {
    Eigen::Matrix3d A;
    for (int c = 0; c < 3; ++c)
      {
        std::array<double, 3> s = {0.0, 0.0, 0.0};
        const double          scale[3] = {1.0, Omega, Omega * Omega};
        s[c]                           = 1.0 / scale[c];
        const auto n                   = g.step(s, 1.0, zeta, Omega, 0.0);
        for (int r = 0; r < 3; ++r)
          A(r, c) = n[r] * scale[r];
      }
    return Eigen::EigenSolver<Eigen::Matrix3d>(A).eigenvalues();
  }

  // the principal (oscillating) eigenvalue: largest imaginary part
  std::complex<double>
  principal(const Eigen::Vector3cd &l)
  {
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (l[i].imag() > l[k].imag())
        k = i;
    return l[k];
  }

  struct Accuracy
  {
    double period_ratio, damping_ratio; // T_h / T, numerical zeta
  };
  Accuracy
  accuracy(const GeneralizedAlpha &g, double Omega)
  {
    const std::complex<double> l = principal(amplification_eigenvalues(g, Omega));
    const double               phase = std::arg(l), decay = std::log(std::abs(l));
    return {Omega / phase, -decay / std::hypot(decay, phase)};
  }
} // namespace

TEST(GeneralizedAlpha, ChungHulbertParameters)
{
  for (const double r : {0.0, 0.3, 0.6, 0.8, 1.0})
    {
      const auto g = GeneralizedAlpha::from_rho_infinity(r);
      EXPECT_NEAR(g.gamma, 0.5 - g.alpha_m + g.alpha_f, 1e-15);
      EXPECT_LE(g.alpha_m, g.alpha_f);
      EXPECT_LE(g.alpha_f, 0.5);
    }
  const auto t = GeneralizedAlpha::from_rho_infinity(1.0);
  EXPECT_DOUBLE_EQ(t.alpha_m, 0.5);
  EXPECT_DOUBLE_EQ(t.alpha_f, 0.5);
  EXPECT_DOUBLE_EQ(t.beta, 0.25);
  EXPECT_DOUBLE_EQ(t.gamma, 0.5);
  EXPECT_THROW(GeneralizedAlpha::from_rho_infinity(1.1), std::invalid_argument);
  EXPECT_THROW(GeneralizedAlpha::from_rho_infinity(-0.1), std::invalid_argument);
}

TEST(GeneralizedAlpha, SpectralRadiusTendsToRhoInfinity)
{
  for (const double r : {0.0, 0.5, 0.8, 1.0})
    {
      const auto   g = GeneralizedAlpha::from_rho_infinity(r);
      const auto   l = amplification_eigenvalues(g, 1e5);
      const double radius = l.cwiseAbs().maxCoeff();
      std::printf("rho_inf %.1f: spectral radius at omega h = 1e5: %.6f\n", r, radius);
      EXPECT_NEAR(radius, r, 1e-3);
      // and no mode grows at any omega h
      for (const double Omega : {0.01, 0.1, 0.5, 1.0, 2.0, 5.0, 20.0, 100.0})
        EXPECT_LE(amplification_eigenvalues(g, Omega).cwiseAbs().maxCoeff(), 1.0 + 1e-12);
    }
}

TEST(GeneralizedAlpha, TrapezoidalLimitHasTheAnalyticPeriodAndNoDamping)
{
  const auto g = GeneralizedAlpha::from_rho_infinity(1.0);
  for (const double Omega : {0.05, 0.17, 0.5, 1.0, 3.0})
    {
      const Accuracy a = accuracy(g, Omega);
      EXPECT_NEAR(a.period_ratio, 0.5 * Omega / std::atan(0.5 * Omega), 1e-10);
      EXPECT_NEAR(a.damping_ratio, 0.0, 1e-10);
    }
}

TEST(GeneralizedAlpha, SecondOrderPeriodAndThirdOrderDamping)
{
  for (const double r : {0.6, 0.8})
    {
      const auto     g  = GeneralizedAlpha::from_rho_infinity(r);
      const Accuracy a1 = accuracy(g, 0.1), a2 = accuracy(g, 0.05);
      const Accuracy a17 = accuracy(g, 0.17);
      const double   period_order = (a1.period_ratio - 1.0) / (a2.period_ratio - 1.0);
      const double   damping_order = a1.damping_ratio / a2.damping_ratio;
      std::printf("rho_inf %.1f: at omega h = 0.17 period error %.3e, numerical zeta %.3e; "
                  "halving omega h divides them by %.2f and %.2f\n",
                  r, a17.period_ratio - 1.0, a17.damping_ratio, period_order, damping_order);
      EXPECT_GT(period_order, 3.6);
      EXPECT_LT(period_order, 4.4);
      EXPECT_GT(damping_order, 7.0);
      EXPECT_LT(damping_order, 9.0);
    }
}

TEST(GeneralizedAlpha, PlateFollowsTheScalarScheme)
{
  Parameters prm = structure_test::aluminium_post(0);
  // release from the static tip-load shape (nearly the first mode)
  auto released = [&](double rho_inf) {
    prm.rho_infinity = rho_inf;
    auto o           = std::make_unique<ElasticObstacle>(prm);
    o->setup();
    dealii::Tensor<1, 3> t;
    t[0] = 100.0 / (prm.geometry.thickness * prm.geometry.width);
    o->add_surface_traction(structure::boundary::top, t);
    o->solve_static();
    o->clear_loads();
    o->restart_at_rest();
    return o;
  };
  auto period = [](ElasticObstacle &o, double h, unsigned int steps, unsigned int skip) {
    std::vector<double> crossings;
    double              x_prev = 0.0, t_prev = 0.0;
    for (unsigned int n = 0; n < steps; ++n)
      {
        o.do_timestep(h);
        const double x = o.tip_displacement()[0];
        if (n > skip && x_prev > 0.0 && x <= 0.0)
          crossings.push_back(t_prev + h * x_prev / (x_prev - x));
        x_prev = x, t_prev = o.time();
      }
    return (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  };

  // the FE model's omega_1: trapezoidal rule at a fine step, its own period error removed
  const double f_guess = 37.0; // Hz, about Euler-Bernoulli's for the post
  const double h_fine  = 0.03 / (2 * M_PI * f_guess);
  auto         ref     = released(1.0);
  const double T_fine  = period(*ref, h_fine, unsigned(12 * 2 * M_PI / 0.03), 0);
  const double w_h     = 2 * M_PI / T_fine; // omega_1 as the trapezoidal rule sees it
  const double w1      = 2.0 / h_fine * std::tan(0.5 * w_h * h_fine);

  const double rho = 0.6, Omega = 0.5, h = Omega / w1;
  const auto   g   = GeneralizedAlpha::from_rho_infinity(rho);
  const std::complex<double> lambda = principal(amplification_eigenvalues(g, Omega));
  const double               T_scalar = 2 * M_PI * h / std::arg(lambda);

  auto         o    = released(rho);
  const unsigned skip = 40, span = 300;
  for (unsigned int n = 0; n < skip; ++n) // the higher modes (omega h >= 3) die out first
    o->do_timestep(h);
  const double E0 = o->kinetic_energy() + o->strain_energy();
  for (unsigned int n = 0; n < span; ++n)
    o->do_timestep(h);
  const double E1            = o->kinetic_energy() + o->strain_energy();
  const double decay_fe      = std::log(E1 / E0) / span;
  const double decay_scalar  = 2.0 * std::log(std::abs(lambda));
  auto         o2            = released(rho);
  const double T_fe          = period(*o2, h, skip + span, skip);
  std::printf("plate, rho_inf %.1f, omega_1 h = %.2f (omega_1 = %.2f rad/s): energy decay per "
              "step %.4e (scalar scheme %.4e), period %.6e s (scalar scheme %.6e s)\n",
              rho, Omega, w1, decay_fe, decay_scalar, T_fe, T_scalar);
  EXPECT_NEAR(decay_fe, decay_scalar, 0.05 * std::abs(decay_scalar));
  EXPECT_NEAR(T_fe, T_scalar, 0.005 * T_scalar);
}
