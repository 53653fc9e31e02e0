// Sparse Cholesky factorization A = L D L^T of a symmetric positive definite matrix, computed
// once (approximate minimum degree ordering), then one forward and one backward substitution per
// solve. The effective matrices of the structure's time step (M, K, C symmetric, clamped rows and
// columns eliminated with their diagonal kept) are of this kind; a general LU (UMFPACK) with its
// refinement steps costs about ten times more per solve on them.
// Backend: CHOLMOD (SuiteSparse) through Eigen's CholmodSupport; the header holds no Eigen or
// CHOLMOD type.
#pragma once

#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <memory>

namespace structure
{
  class SpdFactorization
  {
  public:
    SpdFactorization();
    ~SpdFactorization();
    SpdFactorization(SpdFactorization &&) noexcept;
    SpdFactorization &operator=(SpdFactorization &&) noexcept;

    /// Factorizes A (square, symmetric: its lower triangle is read). Throws std::runtime_error
    /// naming `what` when A is not positive definite.
    void factorize(const dealii::SparseMatrix<double> &A, const char *what);
    /// b <- A^{-1} b.
    void solve(dealii::Vector<double> &b) const;
    bool ready() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
} // namespace structure
