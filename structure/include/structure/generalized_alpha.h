// Generalized-alpha time integration (Chung and Hulbert 1993, J. Appl. Mech. 60, 371) of
//   M a + C v + K u = f:
//
//   M a_{n+1-alpha_m} + C v_{n+1-alpha_f} + K u_{n+1-alpha_f} = f_{n+1-alpha_f},
//       x_{n+1-alpha} = (1 - alpha) x_{n+1} + alpha x_n,
//   u_{n+1} = u_n + h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
//   v_{n+1} = v_n + h ((1 - gamma) a_n + gamma a_{n+1}),
//
// in the one-parameter family of the high-frequency spectral radius rho_inf in [0, 1]:
//   alpha_m = (2 rho_inf - 1) / (rho_inf + 1),   alpha_f = rho_inf / (rho_inf + 1),
//   gamma = 1/2 - alpha_m + alpha_f,             beta = (1 - alpha_m + alpha_f)^2 / 4.
// Second order, unconditionally stable for linear systems; as omega h -> infinity all three
// eigenvalues of the amplification matrix tend to -rho_inf, so a mode that h does not resolve
// loses the factor rho_inf of its amplitude every step, while a resolved one (omega h << 1) is
// damped only at third order in omega h. rho_inf = 1 is the trapezoidal rule (Newmark
// beta = 1/4, gamma = 1/2, alpha_m = alpha_f = 1/2): no numerical damping, and its (u, v) do not
// depend on the stored acceleration.
//
// A load held constant over the step (the coupling's impulse average) is f_{n+1-alpha_f} = f.
// The momentum the scheme conserves is M (v - (alpha_f - 1/2) h a): its change over a step is
// h (f + clamp reaction) exactly (the equilibrium holds at the alpha points); for
// rho_inf = 1 it is M v.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

namespace structure
{
  struct GeneralizedAlpha
  {
    double rho_infinity = 1.0;
    double alpha_m = 0.5, alpha_f = 0.5, beta = 0.25, gamma = 0.5;

    /// Throws std::invalid_argument unless 0 <= rho_inf <= 1.
    static GeneralizedAlpha
    from_rho_infinity(double rho_inf)
    {
      if (!(rho_inf >= 0.0 && rho_inf <= 1.0))
        throw std::invalid_argument("structure: parameter 'rho_infinity' = " +
                                    std::to_string(rho_inf) +
                                    " is not allowed; it must be between 0 and 1");
      GeneralizedAlpha g;
      g.rho_infinity = rho_inf;
      g.alpha_m      = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
      g.alpha_f      = rho_inf / (rho_inf + 1.0);
      g.gamma        = 0.5 - g.alpha_m + g.alpha_f;
      const double s = 1.0 - g.alpha_m + g.alpha_f;
      g.beta         = 0.25 * s * s;
      return g;
    }

    /// One step of the scalar oscillator a + 2 zeta omega v + omega^2 u = f (unit mass) from
    /// (u, v, a) over h: the same algebra as ElasticObstacle::do_timestep with M = 1,
    /// C = 2 zeta omega, K = omega^2.
    std::array<double, 3>
    step(const std::array<double, 3> &s, double omega, double zeta, double h, double f) const
    {
      const double c = 2.0 * zeta * omega, k = omega * omega;
      const double u = s[0], v = s[1], a = s[2];
      const double vf = v + (1.0 - alpha_f) * (1.0 - gamma) * h * a;
      const double uf = u + (1.0 - alpha_f) * (h * v + (0.5 - beta) * h * h * a);
      const double lhs =
        (1.0 - alpha_m) + (1.0 - alpha_f) * gamma * h * c + (1.0 - alpha_f) * beta * h * h * k;
      const double a1 = (f - alpha_m * a - c * vf - k * uf) / lhs;
      return {u + h * v + h * h * ((0.5 - beta) * a + beta * a1),
              v + h * ((1.0 - gamma) * a + gamma * a1), a1};
    }
  };
} // namespace structure
