#pragma once
// Structure-side quantities the coupling's balances need, computed from structure/'s public API:
// the momentum int_Omega rho v dV (N s; equals e_d^T M v for the consistent mass matrix M, since
// the Lagrange basis sums to one and the quadrature integrates M exactly on affine cells), and the
// static stiffness of the obstacle at a surface point (N/m), the k_s of the series-spring model.
#include "dem/types.h"

namespace structure {
class ElasticObstacle;
struct Parameters;
}  // namespace structure

namespace coupling {

dem::Vec3 structure_momentum(const structure::ElasticObstacle& obstacle);

/// F / u . d for a unit point force along the unit direction d at the surface point x (static
/// solve on a fresh obstacle built from prm).
double point_stiffness(const structure::Parameters& prm, const dem::Vec3& x, const dem::Vec3& d);

}  // namespace coupling
