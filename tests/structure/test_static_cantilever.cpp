// Static cantilever post (aluminium, 0.05 x 1.0 x 0.05 m, height/thickness = 20), clamped on its
// base, bent along x. The tip deflection (top of the upstream face centre) is compared with
// Timoshenko beam theory, bending plus shear, kappa = 10 (1 + nu) / (12 + 11 nu):
//   tip force P (uniform traction on the top face):  w = P L^3 / (3 E I) + P L / (kappa G A)
//   uniform pressure p on the upstream face, q = p b:  w = q L^4 / (8 E I) + q L^2 / (2 kappa G A)
// with I = b t^3 / 12, A = b t. Required: within 2 % on the finest mesh (Q2, refinement 2) and
// an error that decreases monotonically over refinements 0, 1, 2.
#include <structure/elastic_obstacle.h>
#include <structure/material.h>

#include <gtest/gtest.h>

#include "aluminium_post.h"

#include <cmath>
#include <cstdio>

namespace
{
  using structure::ElasticObstacle;
  using structure::Parameters;
  using structure_test::aluminium_post;

  struct Beam
  {
    double E, G, kappa, I, A, L, b;
    explicit Beam(const Parameters &p)
      : E(p.material.youngs_modulus)
      , G(structure::shear_modulus(E, p.material.poisson_ratio))
      , kappa(10.0 * (1.0 + p.material.poisson_ratio) / (12.0 + 11.0 * p.material.poisson_ratio))
      , I(p.geometry.width * std::pow(p.geometry.thickness, 3) / 12.0)
      , A(p.geometry.width * p.geometry.thickness)
      , L(p.geometry.height)
      , b(p.geometry.width)
    {}
    double tip_force(double P) const { return P * L * L * L / (3 * E * I) + P * L / (kappa * G * A); }
    double pressure(double p) const
    {
      const double q = p * b;
      return q * std::pow(L, 4) / (8 * E * I) + q * L * L / (2 * kappa * G * A);
    }
  };

  template <typename Load>
  std::vector<double>
  relative_errors(const char *label, const Load &apply, double (Beam::*analytic)(double) const,
                  double magnitude)
  {
    std::vector<double> errors;
    for (unsigned int r = 0; r <= 2; ++r)
      {
        const Parameters prm = aluminium_post(r);
        ElasticObstacle  obstacle(prm);
        obstacle.setup();
        apply(obstacle, magnitude);
        obstacle.solve_static();
        const double w     = obstacle.tip_displacement()[0];
        const double exact = (Beam(prm).*analytic)(magnitude);
        errors.push_back(std::abs(w - exact) / exact);
        std::printf("%s refinement %u (%u cells, %u dofs): tip %.6e m, Timoshenko %.6e m, "
                    "error %.3f %%\n",
                    label, r, obstacle.n_cells(), obstacle.n_dofs(), w, exact,
                    100 * errors.back());
      }
    return errors;
  }

  void
  expect_converged(const std::vector<double> &e)
  {
    EXPECT_LT(e.back(), 0.02);
    for (unsigned int i = 1; i < e.size(); ++i)
      EXPECT_LT(e[i], e[i - 1]) << "error did not decrease from refinement " << i - 1;
  }
} // namespace

TEST(StaticCantilever, TipLoadMatchesTimoshenko)
{
  const double P = 100.0; // N along +x
  const auto   e = relative_errors(
    "tip load", [](ElasticObstacle &o, double P) {
      const auto &g = o.parameters().geometry;
      dealii::Tensor<1, 3> t;
      t[0] = P / (g.thickness * g.width);
      o.add_surface_traction(structure::boundary::top, t);
    },
    &Beam::tip_force, P);
  expect_converged(e);
}

TEST(StaticCantilever, UniformPressureMatchesTimoshenko)
{
  const double p = 1.0e3; // Pa on the upstream face, pushing downstream
  const auto   e = relative_errors(
    "pressure", [](ElasticObstacle &o, double p) {
      o.add_surface_pressure(structure::boundary::upstream, p);
    },
    &Beam::pressure, p);
  expect_converged(e);
}
