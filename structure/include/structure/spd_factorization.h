// Sparse Cholesky factorization A = L D L^T of a symmetric positive definite matrix, computed
// once (approximate minimum degree ordering), then one forward and one backward substitution per
// solve. The effective matrices of the structure's time step (M, K, C symmetric, clamped rows and
// columns eliminated with their diagonal kept) are of this kind; a general LU (UMFPACK) with its
// refinement steps costs about ten times more per solve on them.
// Backends: CHOLMOD's supernodal factor (SuiteSparse, through Eigen's CholmodSupport: BLAS-3
// factorization, BLAS-2 solves) for the structure's large matrices, and Eigen's simplicial LDL^T
// (no BLAS) for small ones whose solves may run on several threads at once. The header holds no
// Eigen or CHOLMOD type.
#pragma once

#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/vector.h>

#include <memory>

namespace structure
{
  /// supernodal: CHOLMOD; solve() uses one workspace, so one thread at a time.
  /// simplicial: Eigen's SimplicialLDLT; solve() is safe to call from several threads at once.
  enum class SpdMethod
  {
    supernodal,
    simplicial
  };

  class SpdFactorization
  {
  public:
    SpdFactorization();
    ~SpdFactorization();
    SpdFactorization(SpdFactorization &&) noexcept;
    SpdFactorization &operator=(SpdFactorization &&) noexcept;

    /// Factorizes A (square, symmetric: its lower triangle is read). Throws std::runtime_error
    /// naming `what` when A is not positive definite.
    void factorize(const dealii::SparseMatrix<double> &A, const char *what,
                   SpdMethod method = SpdMethod::supernodal);
    /// b <- A^{-1} b.
    void solve(dealii::Vector<double> &b) const;
    /// b[r] <- A^{-1} b[r] for r < m (1 <= m <= 8): the m right-hand sides interleaved, so that
    /// one pass over the factor serves all of them (the same arithmetic as m calls of solve()
    /// for each right-hand side). Simplicial only; safe from several threads at once.
    void solve(dealii::Vector<double> *const *b, unsigned int m) const;
    bool ready() const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
  };
} // namespace structure
