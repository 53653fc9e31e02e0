// Recovered (continuous) stress of the obstacle, its time envelope and the design stresses.
//
// Recovery by L2 projection onto the displacement's own scalar Lagrange space V_h (FE_Q(p)):
//   find s_c in V_h:  int phi_i s_c = int phi_i (C : sym(grad u_h))_c   for every phi_i,
// i.e. M_s s_c = B_c u for the six components c of the symmetric tensor. M_s (the scalar mass
// matrix, symmetric positive definite) is factorized once. With one material tensor C,
//   (B_c u)_i = sum_kl C_c,kl (G_l u_k)_i,   (G_l)_ij = int phi_i dphi_j/dx_l,
// u_k the displacement's component k on the scalar nodes: three scalar operators on M_s's
// pattern (a sixth of the bytes of the six vector-valued B_c), so a recovery costs one pass of
// nine scalar products, the combination with C, and six back-substitutions (two passes over
// M_s's factor, three right-hand sides interleaved in each). The projection reproduces
// any stress field in V_h exactly (constant and linear stresses: the patch tests), is
// continuous, and is evaluated anywhere (nodes, the VTU, a point), unlike the Gauss-point
// values, which lie inside the cells (with one Q2 element through a plate's thickness, the
// outer Gauss points are 0.775 t/2 from the mid-plane, 22 % below the outer fibre).
//
// Envelope over time (update() every coupling interval): per node of V_h the largest von Mises
// stress, the largest and smallest first principal stress sigma_1 (their difference is the
// stress range of the envelope field), and the largest nodal von Mises value with its time.
//
// Design stresses at the clamp (the canal frame's y is the plate's span, the clamp at y =
// base_y; the yaw is about y, so sigma_yy is the bending stress normal to the clamp line for
// any yaw):
//   hot-spot stress (linear surface extrapolation to the clamp line, IIW fatigue practice,
//   type "a" read-out points at 0.4 t and 1.0 t from the weld toe):
//     sigma_hs = 1.67 sigma_yy(0.4 t) - 0.67 sigma_yy(1.0 t),
//   read on the upstream and the downstream face at n_across points across the width (its
//   edges included); the design value is the one of largest magnitude;
//   nominal root stress (beam theory): sigma_nom = 6 M_b / (w t^2), M_b the base bending
//   moment about the plate's width direction.
#pragma once

#include <structure/parameters.h>
#include <structure/shared_pattern_products.h>
#include <structure/spd_factorization.h>

#include <deal.II/base/point.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <iosfwd>
#include <memory>
#include <vector>

namespace structure
{
  /// Nodal values of the recovered stress: component c of the symmetric tensor (00, 11, 22,
  /// 01, 02, 12) at node i of the scalar space is s[c][i] (Pa).
  struct NodalStress
  {
    std::array<dealii::Vector<double>, 6> s;
    dealii::SymmetricTensor<2, 3> at(unsigned int i) const;
  };

  /// The recovered stress at a point: sum_k w_k s[c][node_k].
  struct StressProbe
  {
    std::vector<dealii::types::global_dof_index> nodes;
    std::vector<double>                          weights;
    dealii::SymmetricTensor<2, 3> evaluate(const NodalStress &stress) const;
    /// One component c (the order of NodalStress::s) only.
    double component(const NodalStress &stress, unsigned int c) const;
  };

  /// Hot-spot and nominal stresses at the clamp (header); Pa, signed (tension > 0).
  struct ClampStress
  {
    double           hot_spot = 0.0;  ///< the read-out of largest magnitude
    dealii::Point<3> hot_spot_point;  ///< its position on the clamp line
    std::vector<double> hot_spot_line; ///< every read-out: upstream face, then downstream
    std::vector<double> sigma_04t, sigma_10t; ///< sigma_yy at 0.4 t and 1.0 t, same order
  };

  class StressRecovery
  {
  public:
    static constexpr unsigned int n_across = 9; ///< hot-spot read-outs across the width

    /// Builds V_h (FE_Q of the vector space's degree) on the vector DoFHandler's mesh, M_s, B_c
    /// and the hot-spot probes of the plate geometry.
    void setup(const dealii::DoFHandler<3> &vector_dofs, const dealii::MappingQ1<3> &mapping,
               const dealii::SymmetricTensor<4, 3> &C, const Geometry &geometry);

    /// Nodal stress of the displacement u (vector DoFs): the nine products G_l u_k in one pass,
    /// B_c u from them, then the six solves; on the OpenMP threads (rows, then components) when called outside
    /// a parallel region, as tasks of the enclosing team inside one.
    void recover(const dealii::Vector<double> &u, NodalStress &out) const;
    /// Probe of the recovered field at p (reference configuration); std::invalid_argument when
    /// p lies outside the obstacle.
    StressProbe probe(const dealii::Point<3> &p) const;
    ClampStress clamp_stress(const NodalStress &stress) const;

    const dealii::DoFHandler<3>         &dof_handler() const { return scalar_dofs; }
    unsigned int                         n_nodes() const { return scalar_dofs.n_dofs(); }
    const std::vector<dealii::Point<3>> &support_points() const { return support; }
    unsigned int n_read_outs() const { return 2 * n_across; }

  private:
    std::unique_ptr<dealii::FE_Q<3>> fe;
    dealii::DoFHandler<3>        scalar_dofs;
    const dealii::MappingQ1<3>  *mapping_ = nullptr;
    dealii::SparsityPattern      mass_pattern;
    dealii::SparseMatrix<double> mass;
    std::array<dealii::SparseMatrix<double>, 3> gradient; // G_l
    SharedPatternMatrices        gradient_operators;       // G_l's entries, one pass for all nine
    std::vector<unsigned int>    node_dof;                 // [3 j + k]: vector DoF of component k at node j
    std::array<std::array<double, 9>, 6> stiffness{};      // C_c,kl at [c][3 k + l]
    SpdFactorization             mass_solver;
    std::vector<StressProbe>     probe_04t, probe_10t; // upstream face, then downstream
    std::vector<dealii::Point<3>> clamp_line_points;
    std::vector<dealii::Point<3>> support; // nodes of V_h
  };

  /// Time envelope of the recovered stress (header), per node of the scalar space.
  struct StressEnvelope
  {
    dealii::Vector<double> max_von_mises, max_principal, min_principal;
    double                 peak_von_mises   = 0.0; ///< largest nodal von Mises (Pa)
    double                 peak_time        = 0.0; ///< s
    dealii::Point<3>       peak_location;
    std::vector<double>    hot_spot_max, hot_spot_min; ///< per read-out (ClampStress::hot_spot_line)
    unsigned int           updates          = 0;

    void reset(unsigned int n_nodes, unsigned int n_read_outs);
    /// Folds the stress at time t in (support: the nodes' reference positions).
    void update(const NodalStress &stress, const ClampStress &clamp, double t,
                const std::vector<dealii::Point<3>> &support);
    /// max_principal - min_principal per node (Pa).
    dealii::Vector<double> principal_range() const;
    /// Largest hot-spot stress magnitude seen at any read-out, and the largest range max - min
    /// of one read-out (Pa).
    double hot_spot_peak() const;
    double hot_spot_range() const;

    void save(std::ostream &out) const;
    void load(std::istream &in, unsigned int n_nodes, unsigned int n_read_outs);
  };
} // namespace structure
