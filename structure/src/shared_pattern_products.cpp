// One pass over a shared sparsity pattern for several products (shared_pattern_products.h).
// Built with -ffp-contract=off (structure/CMakeLists.txt): a fused multiply-add would round
// differently from deal.II's vmult.
#include <structure/shared_pattern_products.h>

#include <omp.h>

#include <stdexcept>
#include <string>

namespace structure
{
  void
  SharedPatternMatrices::set(const std::vector<const dealii::SparseMatrix<double> *> &matrices)
  {
    if (matrices.empty())
      throw std::invalid_argument("structure: SharedPatternMatrices::set: no matrix given");
    const dealii::SparsityPattern &pattern = matrices[0]->get_sparsity_pattern();
    for (const auto *A : matrices)
      if (&A->get_sparsity_pattern() != &pattern)
        throw std::invalid_argument("structure: SharedPatternMatrices::set: the matrices do not "
                                    "share one sparsity pattern");
    n_rows = matrices[0]->m(), n_cols = matrices[0]->n();
    n_mat  = unsigned(matrices.size());
    row_start.assign(n_rows + 1, 0);
    column.clear();
    value.clear();
    column.reserve(pattern.n_nonzero_elements());
    value.reserve(pattern.n_nonzero_elements() * n_mat);
    for (unsigned int i = 0; i < n_rows; ++i)
      {
        // the pattern's order (diagonal first for square patterns), as vmult reads it
        std::vector<dealii::SparseMatrix<double>::const_iterator> it, end;
        for (const auto *A : matrices)
          it.push_back(A->begin(i)), end.push_back(A->end(i));
        for (; it[0] != end[0];)
          {
            column.push_back(unsigned(it[0]->column()));
            for (unsigned int k = 0; k < n_mat; ++k)
              {
                value.push_back(it[k]->value());
                ++it[k];
              }
          }
        row_start[i + 1] = column.size();
      }
  }

  namespace
  {
    template <unsigned int P>
    void
    rows(const std::size_t *row_start, const unsigned int *column, const double *value,
         unsigned int n_mat, const SharedPatternMatrices::Product *prod, unsigned int r0,
         unsigned int r1)
    {
      const double *x[P];
      unsigned int  k[P];
      for (unsigned int p = 0; p < P; ++p)
        x[p] = prod[p].x, k[p] = prod[p].matrix;
      for (unsigned int i = r0; i < r1; ++i)
        {
          double s[P] = {};
          for (std::size_t j = row_start[i]; j < row_start[i + 1]; ++j)
            {
              const unsigned int c = column[j];
              const double      *a = value + j * n_mat;
              for (unsigned int p = 0; p < P; ++p)
                s[p] += a[k[p]] * x[p][c];
            }
          for (unsigned int p = 0; p < P; ++p)
            prod[p].y[i] = s[p];
        }
    }

    using RowsFn = void (*)(const std::size_t *, const unsigned int *, const double *,
                            unsigned int, const SharedPatternMatrices::Product *, unsigned int,
                            unsigned int);
    constexpr RowsFn rows_of[13] = {nullptr, rows<1>, rows<2>, rows<3>,  rows<4>,  rows<5>, rows<6>,
                                    rows<7>, rows<8>, rows<9>, rows<10>, rows<11>, rows<12>};
  } // namespace

  void
  SharedPatternMatrices::vmult(const std::vector<Product> &products) const
  {
    const unsigned int P = unsigned(products.size());
    if (P == 0 || P > 12)
      throw std::invalid_argument("structure: SharedPatternMatrices::vmult: " +
                                  std::to_string(P) + " products; allowed: 1 to 12");
    for (const auto &p : products)
      if (p.matrix >= n_mat)
        throw std::invalid_argument("structure: SharedPatternMatrices::vmult: matrix " +
                                    std::to_string(p.matrix) + " of " + std::to_string(n_mat));
    const RowsFn f = rows_of[P];
    if (omp_in_parallel())
      {
        // inside a team (the coupled interval's concurrent work): row blocks as tasks, which
        // the team's other thread takes when its own work is done (a barrier, a taskwait)
        constexpr unsigned int blocks = 4;
#pragma omp taskloop grainsize(1) shared(products)
        for (unsigned int b = 0; b < blocks; ++b)
          f(row_start.data(), column.data(), value.data(), n_mat, products.data(),
            unsigned(std::size_t(n_rows) * b / blocks),
            unsigned(std::size_t(n_rows) * (b + 1) / blocks));
        return;
      }
#pragma omp parallel if (omp_get_max_threads() > 1)
    {
      const unsigned int t = unsigned(omp_get_thread_num()), nt = unsigned(omp_get_num_threads());
      const unsigned int r0 = unsigned(std::size_t(n_rows) * t / nt);
      const unsigned int r1 = unsigned(std::size_t(n_rows) * (t + 1) / nt);
      f(row_start.data(), column.data(), value.data(), n_mat, products.data(), r0, r1);
    }
  }
} // namespace structure
