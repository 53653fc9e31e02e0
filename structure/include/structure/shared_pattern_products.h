// Sparse products y_p = A_{m(p)} x_p, p = 0..P-1, over matrices that share one sparsity pattern
// (the plate's stiffness K and mass M; the stress recovery's three gradient operators G_l): one pass over
// the pattern for all P products, so the column indices and the source entries are read once per
// pass instead of once per product, the rows split over the OpenMP threads in contiguous blocks
// when called outside a parallel region, or cut into row blocks run as tasks of the enclosing
// team inside one. Every row's sum is formed in the pattern's column order
// from zero, y_i = sum_j a_ij x_j, exactly as dealii::SparseMatrix::vmult forms it (this file is
// compiled without floating-point contraction), so each y_p equals vmult's bit for bit at any
// thread count.
#pragma once

#include <deal.II/lac/sparse_matrix.h>

#include <cstddef>
#include <vector>

namespace structure
{
  class SharedPatternMatrices
  {
  public:
    /// One product: y = A_matrix x (x with n() entries, y with m()).
    struct Product
    {
      unsigned int  matrix;
      const double *x;
      double       *y;
    };

    /// Copies the matrices' entries, interleaved entry by entry. Throws std::invalid_argument
    /// when they do not share one sparsity pattern object or when the list is empty.
    void set(const std::vector<const dealii::SparseMatrix<double> *> &matrices);
    /// The P products in one pass (P <= 12; std::invalid_argument otherwise or for a matrix index
    /// out of range).
    void vmult(const std::vector<Product> &products) const;

    /// One row of A_a x_a + A_b x_b: sum_j (a_ij x_a,j + b_ij x_b,j) over the row's entries
    /// in the pattern's order (for a few rows, e.g. the clamp's reaction rows).
    double row_sum(unsigned int i, unsigned int a, const double *x_a, unsigned int b,
                   const double *x_b) const
    {
      double s = 0.0;
      for (std::size_t j = row_start[i]; j < row_start[i + 1]; ++j)
        {
          const double *v = value.data() + j * n_mat;
          s += v[a] * x_a[column[j]] + v[b] * x_b[column[j]];
        }
      return s;
    }

    unsigned int m() const { return n_rows; }
    unsigned int n() const { return n_cols; }
    unsigned int n_matrices() const { return n_mat; }

  private:
    unsigned int              n_rows = 0, n_cols = 0, n_mat = 0;
    std::vector<std::size_t>  row_start;
    std::vector<unsigned int> column;
    std::vector<double>       value; // value[j * n_mat + k]: entry j of matrix k
  };
} // namespace structure
