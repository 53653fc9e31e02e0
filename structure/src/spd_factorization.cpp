// Sparse Cholesky through Eigen's CHOLMOD wrapper and its simplicial LDL^T, whose factor is
// also kept in plain compressed columns for the solve of several interleaved right-hand sides
// (spd_factorization.h). Built with -ffp-contract=off (structure/CMakeLists.txt): the interleaved
// solve then equals Eigen's one-at-a-time solve bit for bit.
#include <structure/spd_factorization.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <stdexcept>
#include <string>
#include <vector>

namespace structure
{
  struct SpdFactorization::Impl
  {
    Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower>       ldlt;
    Eigen::VectorXd                                                       work;
    // the simplicial factor P A P^T = L D L^T in compressed columns (L's strict lower part),
    // 1 / D and the permutation, for the interleaved solve
    std::vector<int>    col_start, row;
    std::vector<double> value, inv_d;
    std::vector<int>    perm; // (P b)[perm[i]] = b[i]
    SpdMethod method = SpdMethod::supernodal;
    bool      ready  = false;

    void copy_factor();
    template <unsigned int M>
    void solve_interleaved(dealii::Vector<double> *const *b) const;
  };

  void
  SpdFactorization::Impl::copy_factor()
  {
    const auto &L = ldlt.matrixL().nestedExpression(); // column-major, compressed
    const auto  n = L.cols();
    col_start.assign(1, 0);
    row.clear();
    value.clear();
    for (Eigen::Index j = 0; j < n; ++j)
      {
        for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it)
          if (it.index() > j)
            {
              row.push_back(int(it.index()));
              value.push_back(it.value());
            }
        col_start.push_back(int(row.size()));
      }
    // as Eigen's solve: D^{-1} applied as a product with the diagonal's inverse
    inv_d.resize(std::size_t(n));
    for (Eigen::Index i = 0; i < n; ++i)
      inv_d[std::size_t(i)] = 1.0 / ldlt.vectorD()[i];
    perm.resize(std::size_t(n));
    const auto &P = ldlt.permutationP().indices();
    for (Eigen::Index i = 0; i < n; ++i)
      perm[std::size_t(i)] = P.size() ? int(P[i]) : int(i);
  }

  template <unsigned int M>
  void
  SpdFactorization::Impl::solve_interleaved(dealii::Vector<double> *const *b) const
  {
    const std::size_t   n = inv_d.size();
    std::vector<double> w(n * M); // w[M i + r]: unknown i of right-hand side r
    for (unsigned int r = 0; r < M; ++r)
      for (std::size_t i = 0; i < n; ++i)
        w[M * std::size_t(perm[i]) + r] = (*b[r])[i];
    // L y = P b, column by column (L unit lower)
    for (std::size_t j = 0; j < n; ++j)
      {
        const double *yj = &w[M * j];
        for (int p = col_start[j]; p < col_start[j + 1]; ++p)
          {
            double      *yi = &w[M * std::size_t(row[std::size_t(p)])];
            const double l  = value[std::size_t(p)];
            for (unsigned int r = 0; r < M; ++r)
              yi[r] -= yj[r] * l;
          }
      }
    for (std::size_t i = 0; i < n; ++i)
      for (unsigned int r = 0; r < M; ++r)
        w[M * i + r] *= inv_d[i];
    // L^T x = D^{-1} y, row by row from the last (the rows of L^T are the columns of L)
    for (std::size_t j = n; j-- > 0;)
      {
        double t[M];
        for (unsigned int r = 0; r < M; ++r)
          t[r] = w[M * j + r];
        for (int p = col_start[j]; p < col_start[j + 1]; ++p)
          {
            const double *xi = &w[M * std::size_t(row[std::size_t(p)])];
            const double  l  = value[std::size_t(p)];
            for (unsigned int r = 0; r < M; ++r)
              t[r] -= l * xi[r];
          }
        for (unsigned int r = 0; r < M; ++r)
          w[M * j + r] = t[r];
      }
    for (unsigned int r = 0; r < M; ++r)
      for (std::size_t i = 0; i < n; ++i)
        (*b[r])[i] = w[M * std::size_t(perm[i]) + r];
  }

  SpdFactorization::SpdFactorization()
    : impl_(std::make_unique<Impl>())
  {}
  SpdFactorization::~SpdFactorization()                                = default;
  SpdFactorization::SpdFactorization(SpdFactorization &&) noexcept     = default;
  SpdFactorization &SpdFactorization::operator=(SpdFactorization &&) noexcept = default;

  void
  SpdFactorization::factorize(const dealii::SparseMatrix<double> &A, const char *what,
                              SpdMethod method)
  {
    const auto n = Eigen::Index(A.m());
    std::vector<Eigen::Triplet<double>> lower;
    lower.reserve(A.n_nonzero_elements() / 2 + A.m());
    for (unsigned int i = 0; i < A.m(); ++i)
      for (auto it = A.begin(i); it != A.end(i); ++it)
        if (it->column() <= i && it->value() != 0.0)
          lower.emplace_back(Eigen::Index(i), Eigen::Index(it->column()), it->value());
    Eigen::SparseMatrix<double> S(n, n);
    S.setFromTriplets(lower.begin(), lower.end());
    impl_->method = method;
    if (method == SpdMethod::simplicial)
      {
        impl_->ldlt.compute(S);
        // LDL^T also factors indefinite matrices: positive definite means D > 0
        impl_->ready = impl_->ldlt.info() == Eigen::Success &&
                       (impl_->ldlt.vectorD().array() > 0.0).all();
        if (impl_->ready)
          impl_->copy_factor();
      }
    else
      {
        impl_->llt.compute(S);
        impl_->ready = impl_->llt.info() == Eigen::Success;
      }
    if (!impl_->ready)
      throw std::runtime_error(std::string("structure: the ") + what +
                               " is not symmetric positive definite (Cholesky failed)");
    impl_->work.resize(n);
  }

  void
  SpdFactorization::solve(dealii::Vector<double> &b) const
  {
    Eigen::Map<Eigen::VectorXd> x(b.begin(), Eigen::Index(b.size()));
    if (impl_->method == SpdMethod::simplicial)
      {
        const Eigen::VectorXd r = impl_->ldlt.solve(x); // no shared workspace
        x                       = r;
        return;
      }
    impl_->work = impl_->llt.solve(x);
    x           = impl_->work;
  }

  void
  SpdFactorization::solve(dealii::Vector<double> *const *b, unsigned int m) const
  {
    if (impl_->method != SpdMethod::simplicial)
      throw std::logic_error("SpdFactorization: the interleaved solve needs the simplicial method");
    const std::size_t n = impl_->inv_d.size();
    for (unsigned int r = 0; r < m; ++r)
      if (b[r]->size() != n)
        throw std::invalid_argument("SpdFactorization: right-hand side " + std::to_string(r) +
                                    " has " + std::to_string(b[r]->size()) +
                                    " entries, the matrix " + std::to_string(n) + " rows");
    switch (m)
      {
        case 1: impl_->solve_interleaved<1>(b); break;
        case 2: impl_->solve_interleaved<2>(b); break;
        case 3: impl_->solve_interleaved<3>(b); break;
        case 4: impl_->solve_interleaved<4>(b); break;
        case 5: impl_->solve_interleaved<5>(b); break;
        case 6: impl_->solve_interleaved<6>(b); break;
        case 7: impl_->solve_interleaved<7>(b); break;
        case 8: impl_->solve_interleaved<8>(b); break;
        default:
          throw std::invalid_argument("SpdFactorization: " + std::to_string(m) +
                                      " right-hand sides at once; allowed 1 to 8");
      }
  }

  bool
  SpdFactorization::ready() const
  {
    return impl_->ready;
  }
} // namespace structure
