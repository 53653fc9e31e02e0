// Natural frequencies and mode shapes of the clamped obstacle:
//   K phi = omega^2 M phi  on the free DoFs (clamped DoFs of phi are 0),  phi^T M phi = 1,
// with the structure's own M and K (consistent mass, the FE stiffness).
//
// Method: subspace iteration with the shift-free inverse, p = max(2 n, n + 8) vectors
// (Bathe, Finite Element Procedures, sec. 11.6):
//   Y = K^{-1} M X                          (one sparse Cholesky of K, p back-substitutions),
//   K_r = Y^T K Y = Y^T (M X),  M_r = Y^T M Y,  K_r Q = M_r Q Lambda   (dense, Eigen),
//   X = Y Q,
// until the n lowest Ritz values change by less than `tolerance` relative (the i-th converges
// as (lambda_i / lambda_{p+1})^k). Each mode reports its residual |K phi - omega^2 M phi| /
// |K phi| and its effective modal masses m_d = (iota_d^T M phi)^2 (iota_d: unit translation
// along axis d of every DoF, the base moving with it), whose sum over all modes is the mass
// that moves relative to the base.
#pragma once

#include <deal.II/base/tensor.h>
#include <deal.II/lac/vector.h>

namespace structure
{
  struct NaturalMode
  {
    double                 omega        = 0.0; ///< rad/s
    double                 frequency_hz = 0.0; ///< omega / (2 pi)
    dealii::Vector<double> shape;              ///< M-normalized, on the obstacle's DoFs
    dealii::Tensor<1, 3>   effective_mass;     ///< kg, along x, y, z
    double                 residual = 0.0;     ///< |K phi - omega^2 M phi| / |K phi|
  };

  struct ModalOptions
  {
    double       tolerance      = 1e-12; ///< relative change of the Ritz values
    unsigned int max_iterations = 500;
  };
} // namespace structure
