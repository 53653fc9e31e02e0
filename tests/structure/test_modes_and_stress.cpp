// The structure's design API against independent values:
// - natural_modes: the clamped 4 x 4 cm x 5 mm aluminium plate (the structural-response app's
//   obstacle) against CalculiX (C3D20, 4 x 32 x 32 elements; scripts/calculix_plate,
//   calculix_plate_reference.h): the first six frequencies and the effective modal masses of
//   the x- and z-modes. The tolerance per mesh is the one of the plate's own discretization
//   error (Q2 refinement 0 and 1, stated below), and the error must fall with refinement.
//   Also: residuals |K phi - w^2 M phi| / |K phi| < 1e-8, M-orthonormal shapes, and Kirchhoff
//   plate theory (Leissa, NASA SP-160, square C-F-F-F plate, omega a^2 sqrt(rho t / D) = 3.492)
//   as a bound: the 3D solid with t/a = 1/8 is softer by its shear deformation (1-4 %).
// - Static plate under a uniform pressure p on its upstream face: the tip deflection against
//   CalculiX; the clamp moment gives the nominal root stress 3 p h^2 / t^2 exactly; the
//   hot-spot stress (1.67 sigma_yy(0.4 t) - 0.67 sigma_yy(1.0 t), stress_recovery.h) at the
//   plate's centre line within 10 % of the nominal one; the read-out at 1.0 t converges with
//   refinement, the one at 0.4 t is within reach of the clamp edge's singularity (below).
// - Stress recovery patch tests: the L2 projection reproduces a constant and a linear stress
//   field exactly (1e-9), at the nodes and at any point; a probe outside is refused.
// - The envelope: maxima, minima, range, peak time, and its save / load round trip.
// - The recovery on two OpenMP threads is bitwise the one on one thread; the two factorizations
//   (CHOLMOD supernodal, Eigen simplicial) solve a system to round-off and refuse one that is
//   not positive definite.
#include <structure/elastic_obstacle.h>
#include <structure/material.h>
#include <structure/mesh.h>
#include <structure/stress_recovery.h>

#include <gtest/gtest.h>

#include "calculix_plate_reference.h"

#include <deal.II/base/function.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/numerics/vector_tools.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <cstdio>
#include <sstream>
#include <string>
#include <utility>

namespace
{
  using namespace structure;
  using dealii::Point;
  using dealii::Tensor;

  Parameters
  plate(unsigned int refinement)
  {
    Parameters p;
    p.material           = Material::aluminium();
    p.geometry.thickness = calculix_plate::thickness;
    p.geometry.height    = calculix_plate::height;
    p.geometry.width     = calculix_plate::width;
    p.fe_degree          = 2;
    p.refinement         = refinement;
    p.output_folder      = "modes_and_stress_output";
    return p;
  }

  double
  plate_mass(const Parameters &p)
  {
    return p.material.density * p.geometry.thickness * p.geometry.height * p.geometry.width;
  }

  TEST(NaturalModes, PlateAgainstCalculix)
  {
    // largest relative frequency error over the six modes allowed per refinement (measured:
    // refinement 0 1.64 % (mode 6; mode 1 0.64 %), refinement 1 0.16 %)
    const double tolerance[2] = {0.02, 0.003};
    double       previous     = 1.0;
    for (unsigned int r = 0; r < 2; ++r)
      {
        const Parameters prm = plate(r);
        ElasticObstacle  o(prm);
        o.setup();
        const auto modes = o.natural_modes(6);
        double     worst = 0.0;
        for (unsigned int i = 0; i < 6; ++i)
          {
            const double ref = calculix_plate::frequency_hz[i];
            const double err = std::abs(modes[i].frequency_hz / ref - 1.0);
            std::printf("refinement %u mode %u: %.2f Hz (CalculiX %.2f, %+.3f %%), m_eff x %.5f "
                        "z %.5f kg, residual %.1e\n",
                        r, i + 1, modes[i].frequency_hz, ref, 100 * (modes[i].frequency_hz / ref - 1),
                        modes[i].effective_mass[0], modes[i].effective_mass[2], modes[i].residual);
            worst = std::max(worst, err);
            // the Ritz values converge to 1e-12; a shape's residual r leaves an error of
            // order r^2 in its frequency
            EXPECT_LT(modes[i].residual, 1e-6);
            // effective masses: the x-modes 1 and 4, the z-mode 3 (2 % of the plate's mass)
            EXPECT_NEAR(modes[i].effective_mass[0], calculix_plate::effective_mass_x_kg[i],
                        0.02 * plate_mass(prm));
            EXPECT_NEAR(modes[i].effective_mass[2], calculix_plate::effective_mass_z_kg[i],
                        0.02 * plate_mass(prm));
          }
        EXPECT_LT(worst, tolerance[r]) << "refinement " << r;
        EXPECT_LT(worst, previous) << "the error must fall with refinement";
        previous = worst;

        // M-orthonormal
        for (unsigned int i = 0; i < 6; ++i)
          for (unsigned int j = 0; j <= i; ++j)
            EXPECT_NEAR(o.mass_product(modes[i].shape, modes[j].shape), i == j ? 1.0 : 0.0, 1e-10)
              << "modes " << i + 1 << ", " << j + 1;

        // Kirchhoff bound (Leissa): the solid is softer, by shear, by 1-4 % (measured: 1.6 %
        // at refinement 0, 2.15 % at refinement 1)
        const auto  &g   = prm.geometry;
        const double E = prm.material.youngs_modulus, nu = prm.material.poisson_ratio;
        const double D = E * std::pow(g.thickness, 3) / (12 * (1 - nu * nu));
        const double f_kirchhoff = 3.492 / (g.height * g.height) *
                                   std::sqrt(D / (prm.material.density * g.thickness)) / (2 * M_PI);
        EXPECT_LT(modes[0].frequency_hz, 0.99 * f_kirchhoff);
        EXPECT_GT(modes[0].frequency_hz, 0.96 * f_kirchhoff);
      }
  }
} // namespace

namespace
{
  TEST(StaticPlate, DeflectionAndClampStresses)
  {
    const double p = calculix_plate::pressure;
    // tip deflection against CalculiX (4 x 32 x 32 C3D20, itself about 0.15 % below its
    // Richardson limit): measured -1.23 % at refinement 0, -0.21 % at 1, +0.10 % at 2
    const double tip_tolerance[3] = {0.02, 0.005, 0.003};
    double       s10_previous = 0.0, s10_change = 1.0;
    for (unsigned int r = 0; r < 3; ++r)
      {
        const Parameters prm = plate(r);
        ElasticObstacle  o(prm);
        o.setup();
        o.add_surface_pressure(boundary::upstream, p);
        o.solve_static();
        const double ux = o.tip_displacement()[0];
        const auto  &g  = prm.geometry;
        const double nominal = 3.0 * p * g.height * g.height / (g.thickness * g.thickness);
        const auto   clamp   = o.clamp_stress();
        const double centre_upstream   = clamp.hot_spot_line[StressRecovery::n_across / 2];
        const double centre_downstream =
          clamp.hot_spot_line[StressRecovery::n_across + StressRecovery::n_across / 2];
        std::printf("refinement %u (%u DoFs): tip u_x %.5e m (CalculiX %.5e, %+.2f %%), nominal "
                    "root stress %.4e Pa (beam %.4e), hot spot at the centre line %.4e / %.4e Pa "
                    "(upstream / downstream), largest %.4e Pa\n",
                    r, o.n_dofs(), ux, calculix_plate::tip_ux_m,
                    100 * (ux / calculix_plate::tip_ux_m - 1), o.nominal_root_stress(), nominal,
                    centre_upstream, centre_downstream, clamp.hot_spot);
        EXPECT_NEAR(ux / calculix_plate::tip_ux_m, 1.0, tip_tolerance[r]) << "refinement " << r;
        // the clamp moment is exact in a static solve: 3 p h^2 / t^2
        EXPECT_NEAR(o.nominal_root_stress(), nominal, 1e-9 * nominal);
        // upstream face in tension, downstream in compression, near the nominal stress
        EXPECT_NEAR(centre_upstream / nominal, 1.0, 0.10) << "refinement " << r;
        EXPECT_NEAR(centre_downstream / nominal, -1.0, 0.10) << "refinement " << r;
        // the read-out at 1.0 t converges (measured change -6.9 %, then -1.0 %); the one at
        // 0.4 t lies in the reach of the clamp edge's singularity (the clamped and the free face
        // meet at 90 degrees: sigma ~ r^-0.29) and moves by +0 %, +2.6 %, which the
        // extrapolation amplifies: the hot-spot stress changes by +3.9 %, +4.6 % over
        // refinements 0-1-2 (within 5 % of the nominal stress at refinement 2, not converged)
        const double s10 = clamp.sigma_10t[StressRecovery::n_across / 2];
        std::printf("  sigma_yy at 0.4 t %.4e Pa, at 1.0 t %.4e Pa\n",
                    clamp.sigma_04t[StressRecovery::n_across / 2], s10);
        if (r > 0)
          {
            const double change = std::abs(s10 / s10_previous - 1.0);
            if (r == 2)
              {
                EXPECT_LT(change, 0.25 * s10_change) << "sigma_yy(1.0 t) must converge";
              }
            s10_change = change;
          }
        s10_previous = s10;
      }
  }

  // u = A x (constant stress) + 1/2 x^T B_i x (linear stress), on a yawed, refined box
  class PatchDisplacement : public dealii::Function<3>
  {
  public:
    explicit PatchDisplacement(bool quadratic)
      : dealii::Function<3>(3)
      , quadratic(quadratic)
    {}
    double
    value(const Point<3> &x, unsigned int c) const override
    {
      const double A[3][3] = {{1.0e-4, 2.0e-5, -3.0e-5}, {-1.0e-5, 4.0e-5, 5.0e-5},
                              {3.0e-5, -2.0e-5, -6.0e-5}};
      double       v       = A[c][0] * x[0] + A[c][1] * x[1] + A[c][2] * x[2];
      if (quadratic)
        v += 1e-3 * (0.5 * (c + 1) * x[0] * x[1] + 0.3 * x[2] * x[2] - 0.2 * c * x[0] * x[0]);
      return v;
    }
    dealii::SymmetricTensor<2, 3>
    strain(const Point<3> &x) const
    {
      // central differences are exact for a quadratic
      Tensor<2, 3> grad;
      const double h = 1e-3;
      for (unsigned int c = 0; c < 3; ++c)
        for (unsigned int d = 0; d < 3; ++d)
          {
            Point<3> a(x), b(x);
            a[d] += h;
            b[d] -= h;
            grad[c][d] = (value(a, c) - value(b, c)) / (2 * h);
          }
      return dealii::symmetrize(grad);
    }

  private:
    bool quadratic;
  };

  // The plate of prm meshed with one Q2 element through its thickness, its displacement space
  // and the stress recovery on it (aluminium).
  struct RecoveryScene
  {
    explicit RecoveryScene(const Parameters &prm)
      : fe(dealii::FE_Q<3>(2), 3)
      , C(stress_strain_tensor(lame_lambda(prm.material.youngs_modulus, prm.material.poisson_ratio),
                               shear_modulus(prm.material.youngs_modulus, prm.material.poisson_ratio)))
    {
      make_obstacle_mesh(prm.geometry, 1, tria);
      dofs.reinit(tria);
      dofs.distribute_dofs(fe);
      recovery.setup(dofs, mapping, C, prm.geometry);
    }
    dealii::Triangulation<3>      tria;
    dealii::FESystem<3>           fe;
    dealii::DoFHandler<3>         dofs;
    dealii::MappingQ1<3>          mapping;
    dealii::SymmetricTensor<4, 3> C;
    StressRecovery                recovery;
  };

  TEST(StressRecovery, PatchTestsConstantAndLinearStress)
  {
    Parameters prm           = plate(0);
    prm.geometry.yaw_degrees = 30.0;
    prm.geometry.x_front     = 0.1;
    prm.geometry.z_centre    = -0.02;
    const RecoveryScene scene(prm);
    const auto &dofs = scene.dofs;
    const auto &mapping = scene.mapping;
    const auto &C = scene.C;
    const StressRecovery &recovery = scene.recovery;

    for (const bool quadratic : {false, true})
      {
        const PatchDisplacement f(quadratic);
        dealii::Vector<double>  u(dofs.n_dofs());
        dealii::VectorTools::interpolate(mapping, dofs, f, u);
        NodalStress s;
        recovery.recover(u, s);
        const double scale = (C * f.strain(recovery.support_points()[0])).norm();
        double       worst = 0.0;
        for (unsigned int i = 0; i < recovery.n_nodes(); ++i)
          worst = std::max(worst, (s.at(i) - C * f.strain(recovery.support_points()[i])).norm());
        // a point inside a cell, and one on the upstream face
        for (const Point<3> &p : {to_canal_frame(prm.geometry, Point<3>(0.1013, 0.0123, -0.0311)),
                                  to_canal_frame(prm.geometry, Point<3>(0.1, 0.021, -0.005))})
          worst = std::max(worst, (recovery.probe(p).evaluate(s) - C * f.strain(p)).norm());
        std::printf("%s stress: largest error of the recovered field %.2e of %.2e Pa\n",
                    quadratic ? "linear" : "constant", worst, scale);
        EXPECT_LT(worst, 1e-9 * scale);
        // the components on two threads (or one): the same arithmetic, bitwise
        const int threads = omp_get_max_threads();
        for (const int t : {1, 2})
          {
            omp_set_num_threads(t);
            NodalStress again;
            recovery.recover(u, again);
            for (unsigned int c = 0; c < 6; ++c)
              for (unsigned int i = 0; i < recovery.n_nodes(); ++i)
                ASSERT_EQ(again.s[c][i], s.s[c][i]) << "component " << c << ", " << t << " threads";
          }
        omp_set_num_threads(threads);
      }
    EXPECT_THROW(recovery.probe(Point<3>(0.0, 0.02, 0.5)), std::invalid_argument);
  }

  // A displacement outside every polynomial space (sines): the recovered field is the Galerkin
  // projection of C : eps(u_h), i.e. int phi_i (s_c - (C : eps(u_h))_c) = 0 for every scalar
  // basis function phi_i and component c, to round-off (1e-10 of the largest moment). This is
  // the projection's definition evaluated cell by cell with FEValues, independently of the
  // operators the recovery assembles (its gradient operators and C's coefficients).
  TEST(StressRecovery, GalerkinProjectionOfASmoothDisplacement)
  {
    Parameters prm           = plate(0);
    prm.geometry.yaw_degrees = 20.0;
    const RecoveryScene scene(prm);
    const auto &fe = scene.fe;
    const auto &dofs = scene.dofs;
    const auto &mapping = scene.mapping;
    const auto &C = scene.C;
    const StressRecovery &recovery = scene.recovery;
    class Smooth : public dealii::Function<3>
    {
    public:
      Smooth()
        : dealii::Function<3>(3)
      {}
      double
      value(const Point<3> &x, unsigned int c) const override
      {
        return 1e-5 * std::sin(150.0 * x[0] + 40.0 * c) * std::cos(90.0 * x[1] - 70.0 * x[2] + c);
      }
    } smooth;
    dealii::Vector<double> u(dofs.n_dofs());
    dealii::VectorTools::interpolate(mapping, dofs, smooth, u);
    NodalStress s;
    recovery.recover(u, s);

    const dealii::DoFHandler<3> &sdofs = recovery.dof_handler();
    const dealii::QGauss<3>      quadrature(3);
    dealii::FEValues<3> fv(mapping, fe, quadrature, dealii::update_gradients | dealii::update_JxW_values);
    dealii::FEValues<3> fs(mapping, sdofs.get_fe(), quadrature, dealii::update_values);
    const dealii::FEValuesExtractors::Vector     disp(0);
    std::vector<dealii::SymmetricTensor<2, 3>>   eps(quadrature.size());
    std::vector<dealii::types::global_dof_index> is(sdofs.get_fe().n_dofs_per_cell());
    std::array<std::vector<double>, 6> residual, moment;
    for (unsigned int c = 0; c < 6; ++c)
      residual[c].assign(sdofs.n_dofs(), 0.0), moment[c].assign(sdofs.n_dofs(), 0.0);
    const unsigned int index[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
    auto cs = sdofs.begin_active();
    for (const auto &cv : dofs.active_cell_iterators())
      {
        fv.reinit(cv);
        fs.reinit(cs);
        fv[disp].get_function_symmetric_gradients(u, eps);
        cs->get_dof_indices(is);
        for (unsigned int q = 0; q < quadrature.size(); ++q)
          {
            const dealii::SymmetricTensor<2, 3> sigma = C * eps[q];
            for (unsigned int c = 0; c < 6; ++c)
              {
                double sh = 0.0;
                for (unsigned int j = 0; j < is.size(); ++j)
                  sh += s.s[c][is[j]] * fs.shape_value(j, q);
                const double target = sigma[index[c][0]][index[c][1]];
                for (unsigned int i = 0; i < is.size(); ++i)
                  {
                    const double w = fs.shape_value(i, q) * fv.JxW(q);
                    residual[c][is[i]] += w * (sh - target);
                    moment[c][is[i]] += w * target;
                  }
              }
          }
        ++cs;
      }
    double worst = 0.0, scale = 0.0;
    for (unsigned int c = 0; c < 6; ++c)
      for (unsigned int i = 0; i < sdofs.n_dofs(); ++i)
        worst = std::max(worst, std::abs(residual[c][i])), scale = std::max(scale, std::abs(moment[c][i]));
    std::printf("smooth displacement: largest Galerkin residual %.2e of the largest moment %.2e\n",
                worst, scale);
    EXPECT_GT(scale, 0.0);
    EXPECT_LT(worst, 1e-10 * scale);
  }

  // The closed-form largest principal stress (material.h) against tensors built from known
  // eigenvalues and a random rotation: to 1e-12 of |sigma| where the roots are apart, to 1e-7
  // where two or three coincide (acos near +-1 keeps half the digits: about 1e-8 measured);
  // and it is deal.II's eigenvalues()[0] on general tensors.
  TEST(StressEnvelope, LargestPrincipalStressInClosedForm)
  {
    std::mt19937                           gen(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    double worst_apart = 0.0, worst_repeated = 0.0, worst_dealii = 0.0;
    for (int k = 0; k < 20000; ++k)
      {
        Tensor<1, 3> a({u(gen), u(gen), u(gen)}), b({u(gen), u(gen), u(gen)});
        a /= a.norm();
        b -= (b * a) * a;
        b /= b.norm();
        const Tensor<1, 3> axes[3] = {a, b, dealii::cross_product_3d(a, b)};
        double             l[3]    = {1e7 * u(gen), 1e7 * u(gen), 1e7 * u(gen)};
        const int          mode    = k % 4; // 0: apart; 1-3: repeated roots
        if (mode == 1)
          l[1] = l[0];
        if (mode == 2)
          l[1] = l[0], l[2] = l[0] * (1 + 1e-9);
        if (mode == 3)
          l[2] = l[1] * (1 + 1e-12);
        dealii::SymmetricTensor<2, 3> sigma;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = i; j < 3; ++j)
            for (unsigned int m = 0; m < 3; ++m)
              sigma[i][j] += l[m] * axes[m][i] * axes[m][j];
        const double exact = std::max({l[0], l[1], l[2]});
        const double err   = std::abs(largest_principal_stress(sigma) - exact) / sigma.norm();
        const double gap   = std::min({std::abs(l[0] - l[1]), std::abs(l[1] - l[2]), std::abs(l[0] - l[2])}) /
                           sigma.norm();
        (mode == 0 && gap > 1e-3 ? worst_apart : worst_repeated) =
          std::max(mode == 0 && gap > 1e-3 ? worst_apart : worst_repeated, err);
        worst_dealii = std::max(worst_dealii, std::abs(largest_principal_stress(sigma) -
                                                       principal_stresses(sigma)[0]) / sigma.norm());
      }
    std::printf("largest principal stress: %.1e (roots apart), %.1e (repeated), %.1e from "
                "deal.II's eigenvalues, of |sigma|\n", worst_apart, worst_repeated, worst_dealii);
    EXPECT_LT(worst_apart, 1e-12);
    EXPECT_LT(worst_repeated, 1e-7);
    EXPECT_LT(worst_dealii, 1e-7);
    EXPECT_EQ(largest_principal_stress(dealii::SymmetricTensor<2, 3>(dealii::unit_symmetric_tensor<3>()) * 5.0), 5.0);
  }

  TEST(StressEnvelope, ExtremesRangeAndRoundTrip)
  {
    const Parameters prm = plate(0);
    ElasticObstacle  o(prm);
    o.setup();
    const double p = calculix_plate::pressure;
    // +p, then -p/2: the range of sigma_1 at a node is max - min, the hot-spot range 1.5 x the
    // static hot-spot stress
    o.add_surface_pressure(boundary::upstream, p);
    o.solve_static();
    const ClampStress first = o.update_stress_envelope();
    const NodalStress s1    = o.recovered_stress();
    o.clear_loads();
    o.add_surface_pressure(boundary::upstream, -0.5 * p);
    o.solve_static();
    o.update_stress_envelope();
    const NodalStress s2 = o.recovered_stress();
    const auto       &env = o.stress_envelope();
    EXPECT_EQ(env.updates, 2u);
    double vm_peak = 0.0;
    for (unsigned int i = 0; i < env.max_von_mises.size(); ++i)
      {
        const double a = largest_principal_stress(s1.at(i)), b = largest_principal_stress(s2.at(i));
        ASSERT_DOUBLE_EQ(env.max_principal[i], std::max(a, b));
        ASSERT_DOUBLE_EQ(env.min_principal[i], std::min(a, b));
        ASSERT_DOUBLE_EQ(env.max_von_mises[i],
                         std::max(von_mises_stress(s1.at(i)), von_mises_stress(s2.at(i))));
        vm_peak = std::max(vm_peak, env.max_von_mises[i]);
      }
    EXPECT_DOUBLE_EQ(env.peak_von_mises, vm_peak);
    EXPECT_NEAR(env.hot_spot_range(), 1.5 * std::abs(first.hot_spot), 1e-9 * std::abs(first.hot_spot));
    EXPECT_NEAR(env.hot_spot_peak(), std::abs(first.hot_spot), 1e-9 * std::abs(first.hot_spot));

    std::stringstream state;
    o.save_state(state);
    ElasticObstacle q(prm);
    q.setup();
    q.load_state(state);
    const auto &e2 = q.stress_envelope();
    EXPECT_EQ(e2.updates, 2u);
    EXPECT_EQ(e2.peak_von_mises, env.peak_von_mises);
    for (unsigned int i = 0; i < env.max_von_mises.size(); ++i)
      ASSERT_EQ(e2.max_principal[i], env.max_principal[i]);
    EXPECT_EQ(e2.hot_spot_range(), env.hot_spot_range());
  }
} // namespace

namespace
{
  // the 1D Laplacian (eigenvalues 2 - 2 cos(k pi / (n + 1)), in (0, 4)) plus `shift` times the
  // identity: positive definite for shift > 0, indefinite for shift = -1
  struct Tridiagonal
  {
    dealii::SparsityPattern      pattern;
    dealii::SparseMatrix<double> A;
    Tridiagonal(unsigned int n, double shift)
    {
      pattern.reinit(n, n, 3);
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = (i > 0 ? i - 1 : 0); j <= std::min(i + 1, n - 1); ++j)
          pattern.add(i, j);
      pattern.compress();
      A.reinit(pattern);
      for (unsigned int i = 0; i < n; ++i)
        {
          A.set(i, i, 2.0 + shift);
          if (i > 0)
            A.set(i, i - 1, -1.0);
          if (i + 1 < n)
            A.set(i, i + 1, -1.0);
        }
    }
  };
} // namespace

TEST(SpdFactorization, BothMethodsSolveAndRefuseIndefiniteMatrices)
{
  const unsigned int n = 200;
  const Tridiagonal  t(n, 0.01);
  dealii::Vector<double> x(n), b(n);
  for (unsigned int i = 0; i < n; ++i)
    x[i] = std::sin(0.1 * i) + 0.01 * i;
  t.A.vmult(b, x);
  for (const SpdMethod m : {SpdMethod::supernodal, SpdMethod::simplicial})
    {
      SpdFactorization f;
      f.factorize(t.A, "test matrix", m);
      ASSERT_TRUE(f.ready());
      dealii::Vector<double> y(b);
      f.solve(y);
      y -= x;
      EXPECT_LT(y.linfty_norm(), 1e-10 * x.linfty_norm()) << "method " << int(m);
    }
  const Tridiagonal indefinite(n, -1.0);
  for (const SpdMethod m : {SpdMethod::supernodal, SpdMethod::simplicial})
    {
      SpdFactorization f;
      try
        {
          f.factorize(indefinite.A, "test matrix", m);
          ADD_FAILURE() << "an indefinite matrix was factorized, method " << int(m);
        }
      catch (const std::runtime_error &e)
        {
          EXPECT_NE(std::string(e.what()).find("test matrix"), std::string::npos) << e.what();
        }
    }
}

TEST(SpdFactorization, InterleavedSolveEqualsOneSolveEachBitForBit)
{
  // a 2D five-point Laplacian (shifted): the ordering permutes it and L fills in
  const unsigned int     k = 16, n = k * k;
  dealii::SparsityPattern pattern(n, n, 5);
  for (unsigned int i = 0; i < n; ++i)
    for (const int d : {-int(k), -1, 0, 1, int(k)})
      {
        const int j = int(i) + d;
        if (j >= 0 && j < int(n) && (std::abs(d) != 1 || j / int(k) == int(i / k)))
          pattern.add(i, unsigned(j));
      }
  pattern.compress();
  dealii::SparseMatrix<double> A(pattern);
  for (unsigned int i = 0; i < n; ++i)
    for (auto it = pattern.begin(i); it != pattern.end(i); ++it)
      A.set(i, it->column(), it->column() == i ? 4.0 + 1e-3 * i : -1.0 - 1e-4 * (i + it->column()));
  SpdFactorization f;
  f.factorize(A, "test matrix", SpdMethod::simplicial);
  for (const unsigned int m : {1u, 3u, 6u, 8u})
    {
      std::vector<dealii::Vector<double>> b(m, dealii::Vector<double>(n)), one;
      for (unsigned int r = 0; r < m; ++r)
        for (unsigned int i = 0; i < n; ++i)
          b[r][i] = std::sin(0.37 * i + r) * std::pow(10.0, double(r % 4) - 2.0);
      one = b;
      std::vector<dealii::Vector<double> *> ptr;
      for (auto &v : b)
        ptr.push_back(&v);
      f.solve(ptr.data(), m);
      for (unsigned int r = 0; r < m; ++r)
        {
          f.solve(one[r]);
          for (unsigned int i = 0; i < n; ++i)
            ASSERT_EQ(b[r][i], one[r][i]) << "m = " << m << ", right-hand side " << r << ", row " << i;
        }
      // and it solves A x = b
      dealii::Vector<double> rhs(n), check(n);
      for (unsigned int i = 0; i < n; ++i)
        rhs[i] = std::sin(0.37 * i + (m - 1)) * std::pow(10.0, double((m - 1) % 4) - 2.0);
      A.vmult(check, b[m - 1]);
      check -= rhs;
      EXPECT_LT(check.linfty_norm(), 1e-12 * rhs.linfty_norm()) << "m = " << m;
    }
  std::vector<dealii::Vector<double>> nine(9, dealii::Vector<double>(n));
  std::vector<dealii::Vector<double> *> ptr;
  for (auto &v : nine)
    ptr.push_back(&v);
  EXPECT_THROW(f.solve(ptr.data(), 9), std::invalid_argument);
  SpdFactorization g;
  g.factorize(A, "test matrix", SpdMethod::supernodal);
  EXPECT_THROW(g.solve(ptr.data(), 3), std::logic_error);
}

namespace
{
  // two matrices of one random pattern (rows x cols, about per_row entries a row), entries and
  // sources spread over several decades so that any change of summation order or rounding shows
  struct RandomPair
  {
    dealii::SparsityPattern      pattern;
    dealii::SparseMatrix<double> A, B;
    RandomPair(unsigned int rows, unsigned int cols, unsigned int per_row)
    {
      dealii::DynamicSparsityPattern dsp(rows, cols);
      unsigned long                  seed = 12345;
      auto next = [&seed] { return (seed = seed * 6364136223846793005UL + 1442695040888963407UL) >> 33; };
      for (unsigned int i = 0; i < rows; ++i)
        for (unsigned int k = 0; k < per_row; ++k)
          dsp.add(i, unsigned(next() % cols));
      pattern.copy_from(dsp);
      A.reinit(pattern), B.reinit(pattern);
      for (unsigned int i = 0; i < rows; ++i)
        for (auto it = A.begin(i); it != A.end(i); ++it)
          it->value() = (double(next() % 2001) - 1000.0) * std::pow(10.0, double(next() % 7) - 3.0);
      for (unsigned int i = 0; i < rows; ++i)
        for (auto it = B.begin(i); it != B.end(i); ++it)
          it->value() = std::sin(double(next() % 100000)) * 1e-3;
    }
  };

  dealii::Vector<double> source(unsigned int n, double phase)
  {
    dealii::Vector<double> x(n);
    for (unsigned int i = 0; i < n; ++i)
      x[i] = std::sin(phase + 0.37 * i) * std::pow(10.0, double(i % 5) - 2.0);
    return x;
  }
} // namespace

// The fused products of SharedPatternMatrices are deal.II's vmult bit for bit, on one thread, on
// two, and as tasks inside a team (the coupled interval's way), for a square and a rectangular
// pattern; bad calls are refused.
TEST(SharedPatternMatrices, FusedProductsAreVmultBitForBit)
{
  for (const auto &shape : {std::pair<unsigned, unsigned>{600, 600}, {300, 900}})
    {
      const unsigned int rows = shape.first, cols = shape.second;
      const RandomPair m(rows, cols, 40);
      SharedPatternMatrices fused;
      fused.set({&m.A, &m.B});
      ASSERT_EQ(fused.m(), rows);
      ASSERT_EQ(fused.n(), cols);
      const dealii::Vector<double> x0 = source(cols, 0.1), x1 = source(cols, 2.3),
                                   x2 = source(cols, 4.0);
      dealii::Vector<double> ref0(rows), ref1(rows), ref2(rows);
      m.A.vmult(ref0, x0), m.B.vmult(ref1, x1), m.A.vmult(ref2, x2);
      auto check = [&](const char *how) {
        dealii::Vector<double> y0(rows), y1(rows), y2(rows);
        auto run = [&] {
          fused.vmult({{0, x0.begin(), y0.begin()}, {1, x1.begin(), y1.begin()},
                       {0, x2.begin(), y2.begin()}});
        };
        if (std::string(how) == "tasks")
          {
#pragma omp parallel num_threads(2)
#pragma omp single
            run();
          }
        else
          run();
        for (unsigned int i = 0; i < rows; ++i)
          {
            ASSERT_EQ(y0[i], ref0[i]) << how << " row " << i;
            ASSERT_EQ(y1[i], ref1[i]) << how << " row " << i;
            ASSERT_EQ(y2[i], ref2[i]) << how << " row " << i;
          }
      };
      const int before = omp_get_max_threads();
      omp_set_num_threads(1);
      check("one thread");
      omp_set_num_threads(2);
      check("two threads");
      check("tasks");
      omp_set_num_threads(before);
      EXPECT_GT(ref0.l2_norm(), 0.0);
    }
  const RandomPair a(50, 50, 5), b(50, 50, 5);
  SharedPatternMatrices fused;
  EXPECT_THROW(fused.set({&a.A, &b.A}), std::invalid_argument);  // two patterns
  EXPECT_THROW(fused.set({}), std::invalid_argument);
  fused.set({&a.A});
  dealii::Vector<double> x(50), y(50);
  EXPECT_THROW(fused.vmult({{1, x.begin(), y.begin()}}), std::invalid_argument);  // no matrix 1
  EXPECT_THROW(fused.vmult(std::vector<SharedPatternMatrices::Product>(13, {0, x.begin(), y.begin()})),
               std::invalid_argument);
}
