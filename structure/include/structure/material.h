// Isotropic linear elasticity (small strain):
//   eps = sym(grad u),  sigma = C : eps = lambda tr(eps) I + 2 mu eps,
//   lambda = E nu / ((1 + nu)(1 - 2 nu)),  mu = G = E / (2 (1 + nu))      [Pa]
// plus the stress invariants written to the output:
//   von Mises sigma_v = sqrt(3/2 s:s), s = sigma - tr(sigma)/3 I, and the principal stresses
//   sigma_1 >= sigma_2 >= sigma_3 (eigenvalues of sigma).
#pragma once

#include <deal.II/base/symmetric_tensor.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace structure
{
  inline double
  lame_lambda(double E, double nu)
  {
    return E * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
  }

  inline double
  shear_modulus(double E, double nu)
  {
    return E / (2.0 * (1.0 + nu));
  }

  /// C_ijkl = lambda delta_ij delta_kl + mu (delta_ik delta_jl + delta_il delta_jk).
  inline dealii::SymmetricTensor<4, 3>
  stress_strain_tensor(double lambda, double mu)
  {
    dealii::SymmetricTensor<4, 3> C;
    for (unsigned int i = 0; i < 3; ++i)
      for (unsigned int j = 0; j < 3; ++j)
        for (unsigned int k = 0; k < 3; ++k)
          for (unsigned int l = 0; l < 3; ++l)
            C[i][j][k][l] = (i == j && k == l ? lambda : 0.0) + (i == k && j == l ? mu : 0.0) +
                            (i == l && j == k ? mu : 0.0);
    return C;
  }

  inline double
  von_mises_stress(const dealii::SymmetricTensor<2, 3> &sigma)
  {
    const dealii::SymmetricTensor<2, 3> s = dealii::deviator(sigma);
    return std::sqrt(1.5 * (s * s));
  }

  /// Sorted from largest to smallest.
  inline std::array<double, 3>
  principal_stresses(const dealii::SymmetricTensor<2, 3> &sigma)
  {
    return dealii::eigenvalues(sigma);
  }

  /// The largest principal stress alone, in closed form (the trigonometric solution of the
  /// characteristic cubic, Smith 1961): with q = tr(sigma)/3, p = sqrt(|sigma - q I|^2 / 6) and
  /// r = det((sigma - q I)/p)/2,  sigma_1 = q + 2 p cos(acos(r)/3). About a third of
  /// principal_stresses()' cost; near a repeated root acos loses half the digits, so it agrees
  /// with the eigenvalue to about 1e-8 |sigma| there (to round-off elsewhere).
  inline double
  largest_principal_stress(const dealii::SymmetricTensor<2, 3> &s)
  {
    const double q  = (s[0][0] + s[1][1] + s[2][2]) / 3.0;
    const double a  = s[0][0] - q, b = s[1][1] - q, c = s[2][2] - q;
    const double p2 = a * a + b * b + c * c +
                      2.0 * (s[0][1] * s[0][1] + s[0][2] * s[0][2] + s[1][2] * s[1][2]);
    if (!(p2 > 0.0))
      return q; // isotropic
    const double p   = std::sqrt(p2 / 6.0);
    const double det = a * (b * c - s[1][2] * s[1][2]) - s[0][1] * (s[0][1] * c - s[1][2] * s[0][2]) +
                       s[0][2] * (s[0][1] * s[1][2] - b * s[0][2]);
    const double r = std::max(-1.0, std::min(1.0, det / (2.0 * p * p * p)));
    return q + 2.0 * p * std::cos(std::acos(r) / 3.0);
  }
} // namespace structure
