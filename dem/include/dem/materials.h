#pragma once
// Materials and the pair table: per-pair contact parameters, precomputed once at setup.
//
// Two ways to fill a pair (SPEC section 1):
//  * as given (Table 1(b) of Favier et al. 2009): k_n^1, e_n, k_s^1, phi;
//  * derived from the local parameters (E, nu) and a radius R by eqs (4) and (6):
//      k^A = E^A R,  k_n^1 = 2 k^A k^B / (k^A + k^B)                               (4)
//      k_s^1 = 2 (nu^A k^A)(nu^B k^B) / (nu^A k^A + nu^B k^B)                         (6)
// Derived constants of the Walton-Braun law, eq. (5): k_n^2 = k_n^1 / e_n^2, and
// k_s^2 = k_s^1 k_n^2 / k_n^1 (the unloading branch keeps the ratio k_s/k_n).
// Units: N/m for stiffnesses, dimensionless e_n and mu = tan(phi).
#include <string>
#include <vector>

#include "dem/types.h"

namespace dem {

/// A material's local parameters (Table 1(a)): E is the paper's local stiffness parameter
/// (N/m^2), not a Young's modulus of the bulk; nu its Poisson coefficient.
struct Material {
  std::string name;
  double density = 2500.0;  ///< kg/m^3 (used for particles only)
  double E = 1e7;           ///< N/m^2
  double nu = 0.21;
};

struct PairParams {
  double kn1 = 0;  ///< loading normal stiffness k_n^1 (N/m)
  double en = 1;   ///< normal restitution coefficient, in (0, 1]
  double ks1 = 0;  ///< tangential stiffness on the loading branch (N/m)
  double mu = 0;   ///< friction coefficient tan(phi)
  // derived once
  double kn2 = 0;           ///< unloading/reloading stiffness k_n^1 / e_n^2 (N/m)
  double ks2 = 0;           ///< tangential stiffness on the unloading branch (N/m)
  double plastic_ratio = 0; ///< 1 - k1/k2: delta_0 = delta_max * plastic_ratio
  double damping_ratio = 0; ///< zeta of the linear spring-dashpot: -ln e / sqrt(pi^2 + ln^2 e)
};

/// Validates and completes a pair from the table values; phi in degrees, in [0, 90).
PairParams make_pair_params(double kn1, double en, double ks1, double phi_deg,
                            const std::string& what = "pair");
/// Eqs (4) and (6) from two materials' local parameters and the mean radius R (m).
PairParams derive_pair_params(const Material& a, const Material& b, double R, double en,
                              double phi_deg, const std::string& what = "pair");

/// Symmetric table of pair parameters over material indices [0, n).
class PairTable {
 public:
  explicit PairTable(int n_materials = 0);
  int size() const { return n_; }
  void set(int a, int b, const PairParams& p);
  const PairParams& operator()(int a, int b) const { return table_[a * n_ + b]; }
  bool is_set(int a, int b) const { return set_[a * n_ + b]; }
  /// Largest stiffness over all pairs that involve material a (for the time-step check):
  /// k_n^2 (the stiffest branch) when `hysteretic`, else k_n^1; same for k_s.
  double max_normal_stiffness(int a, bool hysteretic) const;
  double max_tangential_stiffness(int a, bool hysteretic) const;
  const PairParams* data() const { return table_.data(); }

 private:
  int n_ = 0;
  std::vector<PairParams> table_;
  std::vector<char> set_;
};

}  // namespace dem
