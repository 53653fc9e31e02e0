// ElasticObstacle::natural_modes: subspace iteration (modal_analysis.h).
#include <structure/elastic_obstacle.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace structure
{
  using namespace dealii;

  std::vector<NaturalMode>
  ElasticObstacle::natural_modes(unsigned int n, const ModalOptions &options) const
  {
    const unsigned int n_free = n_dofs() - clamped_dofs.size();
    if (n == 0 || n + 2 > n_free)
      throw std::invalid_argument("structure: natural_modes: n = " + std::to_string(n) +
                                  " is not allowed; it must be in 1.." +
                                  std::to_string(n_free > 2 ? n_free - 2 : 0) +
                                  " (the free DoFs less two)");
    const unsigned int p = std::min(std::max(2 * n, n + 8), n_free - 1);

    SparseMatrix<double> K(sparsity_pattern);
    K.copy_from(stiffness_matrix);
    apply_clamp_to_matrix(K);
    SpdFactorization K_inverse;
    K_inverse.factorize(K, "clamped stiffness matrix (natural_modes)");

    // start: pseudo-random vectors (fixed seed: the result is reproducible)
    std::vector<Vector<double>> X(p, Vector<double>(n_dofs())), Y(p, Vector<double>(n_dofs())),
      MX(p, Vector<double>(n_dofs()));
    std::mt19937                           rng(12345);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    for (auto &x : X)
      {
        for (auto &e : x)
          e = uniform(rng);
        zero_clamped(x);
      }

    Eigen::VectorXd lambda_old = Eigen::VectorXd::Zero(p), lambda;
    Eigen::MatrixXd Q;
    bool            converged = false;
    for (unsigned int it = 0; it < options.max_iterations && !converged; ++it)
      {
        for (unsigned int k = 0; k < p; ++k)
          {
            mass_matrix.vmult(MX[k], X[k]);
            zero_clamped(MX[k]);
            Y[k] = MX[k];
            K_inverse.solve(Y[k]);
            zero_clamped(Y[k]);
          }
        Eigen::MatrixXd Kr(p, p), Mr(p, p);
        Vector<double>  MY(n_dofs());
        for (unsigned int k = 0; k < p; ++k)
          {
            mass_matrix.vmult(MY, Y[k]);
            for (unsigned int l = 0; l <= k; ++l)
              {
                Kr(k, l) = Kr(l, k) = 0.5 * (Y[l] * MX[k] + Y[k] * MX[l]);
                Mr(k, l) = Mr(l, k) = Y[l] * MY;
              }
          }
        Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> ritz(Kr, Mr);
        if (ritz.info() != Eigen::Success)
          throw std::runtime_error("structure: natural_modes: the Ritz problem failed");
        lambda = ritz.eigenvalues(); // ascending
        Q      = ritz.eigenvectors(); // Mr-orthonormal
        for (unsigned int k = 0; k < p; ++k)
          {
            X[k] = 0.0;
            for (unsigned int l = 0; l < p; ++l)
              X[k].add(Q(l, k), Y[l]);
          }
        converged = it > 0;
        for (unsigned int i = 0; i < n; ++i)
          converged = converged &&
                      std::abs(lambda[i] - lambda_old[i]) <= options.tolerance * std::abs(lambda[i]);
        lambda_old = lambda;
      }
    if (!converged)
      throw std::runtime_error("structure: natural_modes: the subspace iteration did not converge "
                               "in max_iterations = " + std::to_string(options.max_iterations) +
                               " (tolerance " + std::to_string(options.tolerance) + ")");

    std::vector<NaturalMode> modes(n);
    Vector<double>           Kphi(n_dofs()), Mphi(n_dofs());
    for (unsigned int i = 0; i < n; ++i)
      {
        NaturalMode &m = modes[i];
        m.shape        = X[i];
        const double norm = std::sqrt(mass_matrix.matrix_norm_square(m.shape));
        m.shape /= norm;
        stiffness_matrix.vmult(Kphi, m.shape);
        mass_matrix.vmult(Mphi, m.shape);
        const double w2 = (m.shape * Kphi); // Rayleigh quotient (phi^T M phi = 1)
        m.omega         = std::sqrt(std::max(w2, 0.0));
        m.frequency_hz  = m.omega / (2.0 * M_PI);
        Vector<double> r(Kphi);
        r.add(-w2, Mphi);
        zero_clamped(r);
        zero_clamped(Kphi);
        m.residual = r.l2_norm() / Kphi.l2_norm();
        for (unsigned int d = 0; d < 3; ++d)
          m.effective_mass[d] = std::pow(mass_column_sums[d] * m.shape, 2);
      }
    return modes;
  }

  double
  ElasticObstacle::mass_product(const Vector<double> &a, const Vector<double> &b) const
  {
    if (a.size() != n_dofs() || b.size() != n_dofs())
      throw std::invalid_argument("structure: mass_product: vectors of " + std::to_string(a.size()) +
                                  " and " + std::to_string(b.size()) + " entries, the obstacle has " +
                                  std::to_string(n_dofs()) + " DoFs");
    return mass_matrix.matrix_scalar_product(a, b);
  }
} // namespace structure
