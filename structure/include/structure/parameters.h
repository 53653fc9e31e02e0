// Parameters of the elastic obstacle: material (E, nu, rho in SI units), box geometry and its
// placement in the canal frame, discretization (Lagrange degree, global refinement), Rayleigh
// damping C = alpha M + beta K, the time integrator's rho_inf, and where output goes.
//
// Canal frame: x downstream (flow direction), y normal to the canal base (up), z across.
// The obstacle is the box
//   x_front <= x <= x_front + thickness,  base_y <= y <= base_y + height,
//   |z - z_centre| <= width / 2,
// turned by yaw_degrees about the vertical (y) axis through the centre of its upstream face
// (x_front, z_centre), so the upstream face centre stays at x = x_front for any yaw.
// The base face y = base_y is clamped (u = 0).
#pragma once

#include <string>

namespace structure
{
  /// Linear isotropic elastic material. Units: Pa, -, kg/m^3.
  struct Material
  {
    double youngs_modulus = 70.0e9;
    double poisson_ratio  = 0.33;
    double density        = 2700.0;

    static Material aluminium() { return {70.0e9, 0.33, 2700.0}; }
    static Material steel() { return {210.0e9, 0.30, 7850.0}; }
    static Material polycarbonate() { return {2.4e9, 0.37, 1200.0}; }
  };

  /// Box obstacle and its placement (m, degrees).
  struct Geometry
  {
    double thickness   = 0.05; ///< along x (flow direction)
    double height      = 1.0;  ///< along y (normal to the canal base)
    double width       = 0.05; ///< along z (across the canal)
    double x_front     = 0.0;  ///< x of the upstream face
    double base_y      = 0.0;  ///< y of the clamped base face
    double z_centre    = 0.0;  ///< z of the box centre
    double yaw_degrees = 0.0;  ///< rotation about +y through (x_front, z_centre)
  };

  struct Parameters
  {
    Material material;
    Geometry geometry;

    /// Degree of the Lagrange elements FE_Q^3 (1: trilinear Q1, 2: triquadratic Q2, 3).
    unsigned int fe_degree = 2;
    /// Global refinements of the near-cubic coarse mesh (0 .. max_refinement).
    unsigned int refinement = 0;
    static constexpr unsigned int max_refinement = 5;

    /// Rayleigh damping C = rayleigh_mass * M + rayleigh_stiffness * K; zeta(omega) =
    /// rayleigh_mass / (2 omega) + rayleigh_stiffness * omega / 2. Units: 1/s and s.
    double rayleigh_mass      = 0.0;
    double rayleigh_stiffness = 0.0;

    /// High-frequency spectral radius of the generalized-alpha step (generalized_alpha.h), in
    /// [0, 1]: 1 is the trapezoidal rule (no numerical damping, exact energy balance); 0.8
    /// leaves the resolved modes practically untouched (omega h = 0.17: 2e-5 of amplitude per
    /// period) and takes a fifth of an unresolved mode's amplitude every step.
    double rho_infinity = 0.8;

    /// A point load farther than this (m) from the exposed surface is rejected.
    double load_point_tolerance = 1.0e-3;

    /// Folder for the VTU/PVD series and the CSV history.
    std::string output_folder = "structure_output";
  };

  /// Throws std::invalid_argument naming the parameter, its value and what is allowed when
  /// E <= 0, nu outside (-1, 0.5), rho <= 0, a dimension <= 0, a degree outside 1..3, a
  /// refinement above max_refinement, negative damping or a non-positive tolerance.
  void
  validate(const Parameters &prm);
} // namespace structure
