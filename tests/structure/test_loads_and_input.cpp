// Loads, surface and input checks of the elastic obstacle:
// - consistent nodal loads f_i = phi_i(x_p) . F_p of random point forces on a plate turned by
//   45 deg: their resultant force and moment equal those of the point forces (partition of
//   unity and linear reproduction of the Lagrange basis), to 1e-10 relative;
// - in a static solve the clamp reaction balances the applied load (R + sum F = 0);
// - the exposed triangle surface is closed up to the base (sum of outward area vectors equals
//   the base area times +y), oriented outward, and moves with the FE displacement;
// - the peak von Mises stress of the tip-loaded post lies at the clamp and equals the beam
//   bending stress P (L - y) |x - t/2| / I at that quadrature point within 10 % (the clamped
//   edge perturbs the beam field);
// - bad input throws std::invalid_argument naming the parameter;
// - output writes a VTU per call and a .pvd series with the times.
#include <structure/elastic_obstacle.h>

#include <gtest/gtest.h>

#include "aluminium_post.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace
{
  using dealii::Point;
  using dealii::Tensor;
  using structure::ElasticObstacle;
  using structure::Parameters;
  using structure::PointLoad;

  Parameters
  turned_plate()
  {
    Parameters prm;
    prm.material             = structure::Material::polycarbonate();
    prm.geometry.thickness   = 0.01;
    prm.geometry.height      = 0.08;
    prm.geometry.width       = 0.12;
    prm.geometry.x_front     = 0.3;
    prm.geometry.base_y      = 0.02;
    prm.geometry.z_centre    = -0.05;
    prm.geometry.yaw_degrees = 45.0;
    prm.fe_degree            = 2;
    prm.refinement           = 0;
    return prm;
  }

  // Random points on the exposed faces of the unrotated box, mapped to the canal frame.
  std::vector<PointLoad>
  random_loads(const structure::Geometry &g, unsigned int n)
  {
    std::mt19937                           rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0), f(-50.0, 50.0);
    std::vector<PointLoad>                 loads;
    for (unsigned int k = 0; k < n; ++k)
      {
        Point<3> p(g.x_front + u(rng) * g.thickness, g.base_y + u(rng) * g.height,
                   g.z_centre + (u(rng) - 0.5) * g.width);
        switch (k % 5)
          {
            case 0: p[0] = g.x_front; break;
            case 1: p[0] = g.x_front + g.thickness; break;
            case 2: p[1] = g.base_y + g.height; break;
            case 3: p[2] = g.z_centre - 0.5 * g.width; break;
            default: p[2] = g.z_centre + 0.5 * g.width; break;
          }
        loads.push_back({structure::to_canal_frame(g, p), Tensor<1, 3>({f(rng), f(rng), f(rng)})});
      }
    return loads;
  }

  std::array<double, 3>
  sub(const std::array<double, 3> &a, const std::array<double, 3> &b)
  {
    return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
  }

  std::array<double, 3>
  cross(const std::array<double, 3> &a, const std::array<double, 3> &b)
  {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
} // namespace

TEST(Loads, PointLoadResultantAndMomentAreExact)
{
  const Parameters prm = turned_plate();
  ElasticObstacle  o(prm);
  o.setup();
  const auto loads = random_loads(prm.geometry, 40);
  o.set_point_loads(loads);
  const Point<3> about(0.1, 0.0, 0.2);
  Tensor<1, 3>   F, M;
  double         scale_f = 0.0, scale_m = 0.0;
  for (const auto &l : loads)
    {
      F += l.force;
      M += cross_product_3d(l.point - about, l.force);
      scale_f += l.force.norm();
      scale_m += (l.point - about).norm() * l.force.norm();
    }
  const auto r = o.load_resultant(about);
  EXPECT_LT((r.force - F).norm(), 1e-10 * scale_f);
  EXPECT_LT((r.moment - M).norm(), 1e-10 * scale_m);
}

TEST(Loads, ClampReactionBalancesStaticLoad)
{
  const Parameters prm = turned_plate();
  ElasticObstacle  o(prm);
  o.setup();
  const auto loads = random_loads(prm.geometry, 25);
  o.set_point_loads(loads);
  o.add_surface_pressure(structure::boundary::upstream, 500.0);
  o.solve_static();
  const Tensor<1, 3> applied = o.load_resultant(Point<3>()).force;
  // Pressure p on the upstream face pushes along its inward normal, turned by the yaw.
  const Tensor<1, 3> pressure_force =
    500.0 * prm.geometry.height * prm.geometry.width *
    structure::rotate_direction(prm.geometry, Tensor<1, 3>({1.0, 0.0, 0.0}));
  Tensor<1, 3> point_force;
  for (const auto &l : loads)
    point_force += l.force;
  EXPECT_LT((applied - point_force - pressure_force).norm(), 1e-10 * applied.norm());
  EXPECT_LT((o.clamp_reaction() + applied).norm(), 1e-8 * applied.norm());
  // and the clamp's moment balances the loads' about the clamp centre (independent: the
  // assembled loads' moment at the DoF support points)
  const Tensor<1, 3> applied_moment = o.load_resultant(o.clamp_centre()).moment;
  EXPECT_LT((o.clamp_moment() + applied_moment).norm(), 1e-8 * applied_moment.norm());
  EXPECT_GT(applied_moment.norm(), 1.0);
}

TEST(Loads, PointOffTheSurfaceIsRejected)
{
  const Parameters prm = turned_plate();
  ElasticObstacle  o(prm);
  o.setup();
  const auto &g = prm.geometry;
  // The box centre (inside) and a point 1 cm in front of the upstream face.
  const Point<3> inside = structure::to_canal_frame(
    g, Point<3>(g.x_front + 0.5 * g.thickness, g.base_y + 0.5 * g.height, g.z_centre));
  const Point<3> in_front =
    structure::to_canal_frame(g, Point<3>(g.x_front - 0.01, g.base_y + 0.5 * g.height, g.z_centre));
  for (const auto &p : {inside, in_front})
    {
      try
        {
          o.set_point_loads({{p, Tensor<1, 3>({1.0, 0.0, 0.0})}});
          ADD_FAILURE() << "no exception";
        }
      catch (const std::invalid_argument &e)
        {
          EXPECT_NE(std::string(e.what()).find("load_point_tolerance"), std::string::npos)
            << e.what();
        }
    }
  // Within the tolerance is accepted (and projected onto the face).
  const Point<3> close = structure::to_canal_frame(
    g, Point<3>(g.x_front - 0.5 * prm.load_point_tolerance, g.base_y + 0.5 * g.height, g.z_centre));
  EXPECT_NO_THROW(o.set_point_loads({{close, Tensor<1, 3>({1.0, 0.0, 0.0})}}));
}

TEST(Surface, ClosedOutwardAndMovesWithTheSolid)
{
  const Parameters prm = turned_plate();
  ElasticObstacle  o(prm);
  o.setup();
  const auto                 &s = o.surface();
  const auto                 &g = prm.geometry;
  const Point<3>              c = structure::to_canal_frame(
    g, Point<3>(g.x_front + 0.5 * g.thickness, g.base_y + 0.5 * g.height, g.z_centre));
  std::array<double, 3> area_vector{0, 0, 0};
  double                area = 0.0;
  ASSERT_EQ(s.triangles.size(), s.triangle_face.size());
  for (const auto &t : s.triangles)
    {
      const auto &x0 = s.reference_positions[t[0]];
      const auto  n  = cross(sub(s.reference_positions[t[1]], x0), sub(s.reference_positions[t[2]], x0));
      const std::array<double, 3> centroid{
        (x0[0] + s.reference_positions[t[1]][0] + s.reference_positions[t[2]][0]) / 3 - c[0],
        (x0[1] + s.reference_positions[t[1]][1] + s.reference_positions[t[2]][1]) / 3 - c[1],
        (x0[2] + s.reference_positions[t[1]][2] + s.reference_positions[t[2]][2]) / 3 - c[2]};
      EXPECT_GT(n[0] * centroid[0] + n[1] * centroid[1] + n[2] * centroid[2], 0.0);
      for (unsigned int d = 0; d < 3; ++d)
        area_vector[d] += 0.5 * n[d];
      area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    }
  const double base = g.thickness * g.width;
  EXPECT_NEAR(area, base + 2 * (g.thickness + g.width) * g.height, 1e-12);
  EXPECT_NEAR(area_vector[0], 0.0, 1e-12);
  EXPECT_NEAR(area_vector[1], base, 1e-12);
  EXPECT_NEAR(area_vector[2], 0.0, 1e-12);

  o.set_point_loads(random_loads(g, 10));
  o.do_timestep(1e-4);
  for (unsigned int k = 0; k < s.positions.size(); k += 7)
    {
      const Point<3> X(s.reference_positions[k][0], s.reference_positions[k][1],
                       s.reference_positions[k][2]);
      const Tensor<1, 3> u = o.displacement_at(X);
      for (unsigned int d = 0; d < 3; ++d)
        EXPECT_NEAR(s.positions[k][d], X[d] + u[d], 1e-12);
    }
  EXPECT_LT((o.tip_displacement() - o.displacement_at(structure::tip_point(g))).norm(), 1e-14);
}

TEST(Stress, PeakVonMisesAtTheClampOfATipLoadedPost)
{
  const Parameters prm = structure_test::aluminium_post();
  ElasticObstacle o(prm);
  o.setup();
  const double P = 100.0;
  o.add_surface_traction(structure::boundary::top,
                         Tensor<1, 3>({P / (prm.geometry.thickness * prm.geometry.width), 0, 0}));
  o.solve_static();
  const auto   peak = o.peak_von_mises();
  const double I    = prm.geometry.width * std::pow(prm.geometry.thickness, 3) / 12;
  // Beam bending stress P (L - y) |x - t/2| / I at the quadrature point of the peak (the
  // outermost Gauss point lies inside the outer fibre, 0.775 t/2 from the axis for Q2 here).
  const auto  &X    = peak.location;
  const double beam = P * (prm.geometry.height - X[1]) *
                      std::abs(X[0] - 0.5 * prm.geometry.thickness) / I;
  std::printf("peak von Mises %.4e Pa at (%.4f, %.4f, %.4f); beam bending stress there "
              "%.4e Pa (%.2f %%)\n",
              peak.von_mises, X[0], X[1], X[2], beam, 100 * (peak.von_mises - beam) / beam);
  EXPECT_NEAR(peak.von_mises, beam, 0.1 * beam);
  EXPECT_LT(X[1], 0.1 * prm.geometry.height);
}

TEST(Output, WritesVtuSeriesAndHistory)
{
  Parameters prm = structure_test::aluminium_post();
  prm.output_folder = (std::filesystem::temp_directory_path() / "structure_output_test").string();
  std::filesystem::remove_all(prm.output_folder);
  ElasticObstacle o(prm);
  o.setup();
  o.set_point_loads({{structure::tip_point(prm.geometry), Tensor<1, 3>({10.0, 0, 0})}});
  for (unsigned int n = 0; n < 3; ++n)
    {
      o.do_timestep(2.5e-4);
      o.output_results(n, o.time());
      o.write_history_row(o.time());
    }
  namespace fs = std::filesystem;
  EXPECT_TRUE(fs::exists(fs::path(prm.output_folder) / "obstacle_000002.vtu"));
  std::ifstream      pvd(fs::path(prm.output_folder) / "obstacle.pvd");
  std::stringstream  text;
  text << pvd.rdbuf();
  EXPECT_NE(text.str().find("timestep=\"0.00075"), std::string::npos) << text.str();
  std::ifstream vtu(fs::path(prm.output_folder) / "obstacle_000001.vtu");
  std::stringstream v;
  v << vtu.rdbuf();
  for (const char *field : {"displacement", "velocity", "stress", "von_mises", "principal_stress_3"})
    EXPECT_NE(v.str().find(field), std::string::npos) << field;
  std::ifstream history(fs::path(prm.output_folder) / "history.csv");
  std::string   line;
  unsigned int  lines = 0;
  while (std::getline(history, line))
    ++lines;
  EXPECT_EQ(lines, 4u);
}

// Each bad value throws std::invalid_argument whose message names the parameter.
TEST(Input, BadParametersAreRejectedWithTheirName)
{
  struct Case
  {
    const char                     *name;
    std::function<void(Parameters &)> spoil;
  };
  const std::vector<Case> cases = {
    {"material.poisson_ratio", [](Parameters &p) { p.material.poisson_ratio = 0.5; }},
    {"material.poisson_ratio", [](Parameters &p) { p.material.poisson_ratio = -1.0; }},
    {"material.youngs_modulus", [](Parameters &p) { p.material.youngs_modulus = 0.0; }},
    {"material.density", [](Parameters &p) { p.material.density = -1.0; }},
    {"geometry.thickness", [](Parameters &p) { p.geometry.thickness = 0.0; }},
    {"geometry.height", [](Parameters &p) { p.geometry.height = -1.0; }},
    {"geometry.width", [](Parameters &p) { p.geometry.width = 0.0; }},
    {"refinement", [](Parameters &p) { p.refinement = 9; }},
    {"fe_degree", [](Parameters &p) { p.fe_degree = 0; }},
    {"rayleigh_mass", [](Parameters &p) { p.rayleigh_mass = -1.0; }},
    {"load_point_tolerance", [](Parameters &p) { p.load_point_tolerance = 0.0; }},
  };
  for (const auto &c : cases)
    {
      Parameters prm;
      c.spoil(prm);
      EXPECT_THROW(ElasticObstacle o(prm), std::invalid_argument) << c.name;
      try
        {
          structure::validate(prm);
          ADD_FAILURE() << c.name << " accepted";
        }
      catch (const std::invalid_argument &e)
        {
          const std::string msg = e.what();
          EXPECT_NE(msg.find(c.name), std::string::npos) << msg;
          EXPECT_NE(msg.find("must"), std::string::npos) << msg;
        }
    }
}

TEST(Input, NonPositiveTimeStepIsRejected)
{
  Parameters      prm;
  ElasticObstacle o(prm);
  o.setup();
  EXPECT_THROW(o.do_timestep(0.0), std::invalid_argument);
}
