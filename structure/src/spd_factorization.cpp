// Sparse Cholesky through Eigen's CHOLMOD wrapper (spd_factorization.h).
#include <structure/spd_factorization.h>

#include <Eigen/CholmodSupport>
#include <Eigen/Sparse>

#include <stdexcept>
#include <string>
#include <vector>

namespace structure
{
  struct SpdFactorization::Impl
  {
    Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
    Eigen::VectorXd                                                       work;
    bool                                                                  ready = false;
  };

  SpdFactorization::SpdFactorization()
    : impl_(std::make_unique<Impl>())
  {}
  SpdFactorization::~SpdFactorization()                                = default;
  SpdFactorization::SpdFactorization(SpdFactorization &&) noexcept     = default;
  SpdFactorization &SpdFactorization::operator=(SpdFactorization &&) noexcept = default;

  void
  SpdFactorization::factorize(const dealii::SparseMatrix<double> &A, const char *what)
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
    impl_->llt.compute(S);
    impl_->ready = impl_->llt.info() == Eigen::Success;
    if (!impl_->ready)
      throw std::runtime_error(std::string("structure: the ") + what +
                               " is not symmetric positive definite (Cholesky failed)");
    impl_->work.resize(n);
  }

  void
  SpdFactorization::solve(dealii::Vector<double> &b) const
  {
    Eigen::Map<Eigen::VectorXd> x(b.begin(), Eigen::Index(b.size()));
    impl_->work = impl_->llt.solve(x);
    x           = impl_->work;
  }

  bool
  SpdFactorization::ready() const
  {
    return impl_->ready;
  }
} // namespace structure
