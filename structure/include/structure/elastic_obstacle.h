// The obstacle as a linear elastic solid (deal.II, dim = 3, FE_Q(p)^3 on hexahedra):
//
//   rho u_tt - div sigma(u) = 0 in Omega,   sigma = C : sym(grad u)          (material.h)
//   u = 0 on the base face (clamped),  sigma n = t on the other faces,
//
// discretized as  M a + C v + K u = f  with
//   M_ij = int rho phi_i . phi_j,   K_ij = int sym(grad phi_i) : C : sym(grad phi_j),
//   C    = alpha M + beta K (Rayleigh, optional),
//   f_i  = sum_p phi_i(x_p) . F_p  (point forces, consistent nodal loads)
//        + int_{Gamma_b} phi_i . t  (uniform traction or pressure t = -p n on a face).
//
// Time integration: generalized-alpha (generalized_alpha.h) with the load F held constant over the
// step (f_{n+1-alpha_f} = F), the unknown a_{n+1}:
//   S a_{n+1} = F - M x - K y,
//   S = (1 - alpha_m) M + (1 - alpha_f) gamma h C + (1 - alpha_f) beta h^2 K,
//   x = alpha_m a_n + a_R v*,   y = u_n + (1 - alpha_f)(h v_n + (1/2 - beta) h^2 a_n) + b_R v*,
//   v* = v_n + (1 - alpha_f)(1 - gamma) h a_n   (C = a_R M + b_R K),
// then the Newmark updates of u and v. S is symmetric positive definite; it is factorized once
// per h (sparse Cholesky, spd_factorization.h) and a step costs two matrix-vector products, one
// right-hand side and one back-substitution (a third product when the plate is damped, for the
// dissipation). rho_inf = Parameters::rho_infinity; at rho_inf = 1 (trapezoidal rule) the
// discrete energy balance is exact,
//   (E_kin + E_strain)_{n+1} - (E_kin + E_strain)_n = F . du - h v_f . C v_f,
// (v_f = du / h there); for rho_inf < 1 the scheme also removes energy from the modes h does not
// resolve: external_work() - (E - E_0) - damping_dissipation() is that numerical dissipation.
// damping_dissipation() books h v_f . C v_f with v_f = v_{n+1-alpha_f}.
//
// Split step for a partitioned coupling (apply_load_change): when the load of a step, F_j, was
// evaluated with the surface at u_j and the next one, F_{j+1}, is evaluated (by the caller, e.g.
// the DEM) with the surface at u_{j+1}, do_timestep(dt) under F_j followed by
// apply_load_change(dt) under F_{j+1} corrects the velocity to
//   v_{j+1} = (2 du/dt - v_j) + dt/2 M^{-1} (F_{j+1} - F_j),
// which is exactly kick(F_j dt/2) - trapezoidal drift without load - kick(F_{j+1} dt/2): the
// structural analogue of velocity Verlet in the load (symplectic, no lag between where the
// surface is and where the load was evaluated; stable for dt omega_c < 2 with omega_c the
// contact stiffness on the surface's modal mass). The kick's kinetic-energy change is booked as
// external work, so the energy balance stays exact; the clamped rows' share of the kick's
// momentum is added to the clamp reaction of the step, so the impulse balance stays exact. The
// mass matrix (clamped) is factorized on first use: one more back-substitution per step. The
// split step is the trapezoidal rule's: it needs rho_infinity = 1 (std::invalid_argument
// otherwise).
//
// Static mode: K u = f (own factorization, made on first use).
//
// Clamp reaction: from the residual at the clamped DoFs at the alpha points,
// R = K u_f + C v_f + M a_m - F (in a static solve R = K u - f). It is the force the clamp exerts
// on the obstacle (N); in a static solve R = -(sum of applied loads). With scheme_momentum()
// the impulse balance of a step is exact: P_{n+1} - P_n = h (sum F + R).
//
// Point loads are given in the reference configuration; each is located on the nearest
// exposed boundary face (within load_point_tolerance, else std::invalid_argument).
#pragma once

#include <structure/generalized_alpha.h>
#include <structure/mesh.h>
#include <structure/modal_analysis.h>
#include <structure/parameters.h>
#include <structure/spd_factorization.h>
#include <structure/shared_pattern_products.h>
#include <structure/stress_recovery.h>
#include <structure/surface.h>

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q1.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/sparse_matrix.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>

#include <array>
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace structure
{
  /// A force (N) applied at a point (m) of the obstacle surface.
  struct PointLoad
  {
    dealii::Point<3>     point;
    dealii::Tensor<1, 3> force;
  };

  /// Resultant force (N) and moment (N m, about a given point) of a load set.
  struct LoadResultant
  {
    dealii::Tensor<1, 3> force;
    dealii::Tensor<1, 3> moment;
  };

  struct StressPeak
  {
    double           von_mises = 0.0; ///< Pa, largest over all quadrature points
    dealii::Point<3> location;        ///< reference position of that quadrature point
  };

  /// A linear functional on the FE field evaluated at one point: u_c(x_p) = sum_k w_k U_{dof_k}
  /// over the DoFs of component c. Its transpose gives the consistent nodal load of a force.
  struct PointStencil
  {
    std::vector<dealii::types::global_dof_index> dofs;
    std::vector<unsigned int>                    components;
    std::vector<double>                          weights;
    double distance = 0.0; ///< from the requested point to the surface (m)
  };

  class ElasticObstacle
  {
  public:
    /// Validates prm (std::invalid_argument on bad input); prm must outlive the solver.
    explicit ElasticObstacle(const Parameters &prm);

    /// Mesh, DoFs, M and K, surface numbering, tip stencil. State u = v = 0, t = 0.
    void setup();

    // Loads: held until changed; point loads and surface loads add up.
    void set_point_loads(const std::vector<PointLoad> &loads);
    void add_point_loads(const std::vector<PointLoad> &loads);
    /// Nodal loads f (N per DoF) in place of the point loads: for a load operator that is the
    /// transpose of a map from the nodal vector to the surface's motion (the coupling's
    /// transfer). Throws std::invalid_argument unless f has n_dofs() entries.
    void set_nodal_loads(const dealii::Vector<double> &f);
    /// Uniform traction t (Pa) on every face with boundary id b.
    void add_surface_traction(dealii::types::boundary_id b, const dealii::Tensor<1, 3> &t);
    /// Pressure p (Pa) on boundary id b: t = -p n (p > 0 pushes into the solid).
    void add_surface_pressure(dealii::types::boundary_id b, double p);
    void clear_loads();

    /// K u = f with the current loads; sets u, v = 0 (static equilibrium as initial state).
    void solve_static();
    /// One Newmark step of length dt with the current loads held constant over the step.
    void do_timestep(double dt);
    /// The displacement one do_timestep(dt) would give under the nodal load vector `load`
    /// (n_dofs() entries, clamped rows ignored), without changing the state (the coupling's
    /// trial-step wall motion: one more back-substitution).
    void trial_displacement(double dt, const dealii::Vector<double> &load,
                            dealii::Vector<double> &u_next);
    /// The nodal load vector of the last do_timestep (point, nodal and surface loads).
    const dealii::Vector<double> &load() const { return load_vector; }
    /// Second half of the split step (see above): assembles the current loads F_{j+1}, sets
    /// v += dt/2 M^{-1} (F_{j+1} - F_j) (F_j: the loads of the last do_timestep), books the
    /// kinetic-energy change as external work and the clamp's share of the kick in
    /// clamp_reaction() (as a mean force over dt).
    void apply_load_change(double dt);
    /// Sets v = a = 0 and the time to zero, keeps u (at rest: u in equilibrium with the loads,
    /// e.g. after solve_static); resets the work and dissipation counters and the stress
    /// envelope.
    void restart_at_rest();
    /// Checkpoint: writes / reads the dynamic state (u, v, loads, time, work and damping
    /// counters, clamp reaction, the .pvd records) so that a resumed run repeats the
    /// uninterrupted one. The object must have been set up with the same parameters; load_state
    /// refuses a state of another size.
    void save_state(std::ostream &out) const;
    void load_state(std::istream &in);

    // State and energies (J); the balance is external_work = E_kin + E_strain - E_0 + D.
    double time() const { return current_time; }
    double kinetic_energy() const;  ///< 1/2 v.M v
    double strain_energy() const;   ///< 1/2 u.K u
    double external_work() const { return work_external; }    ///< sum F.(u_{n+1}-u_n)
    double damping_dissipation() const { return work_damping; } ///< sum h v_f.C v_f
    /// The momentum the time integrator conserves, sum over the DoFs of component c of
    /// M (v - (alpha_f - 1/2) h a) (N s; h the last step's length): its change over a step is
    /// h (sum of the loads + clamp_reaction()) exactly. For rho_infinity = 1 it is int rho v.
    dealii::Tensor<1, 3> scheme_momentum() const;
    const GeneralizedAlpha &time_integrator() const { return scheme; }
    dealii::Tensor<1, 3> clamp_reaction() const { return reaction; }
    /// Moment of the clamp's reaction forces about clamp_centre() (N m): with the canal's axes
    /// (x downstream, y up, z across), -z is the base bending moment of a load along +x and y
    /// the torque.
    dealii::Tensor<1, 3> clamp_moment() const { return reaction_moment; }
    /// Centroid of the clamped DoFs' support points (the base face's centre, m).
    const dealii::Point<3> &clamp_centre() const { return clamp_centre_; }
    dealii::Tensor<1, 3> tip_displacement() const;
    dealii::Tensor<1, 3> displacement_at(const dealii::Point<3> &p) const;
    const SurfaceMesh   &surface() const { return surface_mesh; }

    /// Resultant of the assembled nodal load vector: sum_i f_i e_{c(i)} and
    /// sum_i x_i x f_i e_{c(i)} about `about` (x_i the DoF support points).
    LoadResultant load_resultant(const dealii::Point<3> &about) const;
    /// Largest von Mises stress over the Gauss points (inside the cells; see
    /// stress_recovery.h for the recovered, continuous field).
    StressPeak    peak_von_mises() const;

    /// The n lowest natural modes of the clamped obstacle (modal_analysis.h); throws
    /// std::invalid_argument for n = 0 or n above the free DoFs less two.
    std::vector<NaturalMode> natural_modes(unsigned int n, const ModalOptions &options = {}) const;
    /// a^T M b (M the consistent mass matrix; kg m^2 for displacement vectors).
    double mass_product(const dealii::Vector<double> &a, const dealii::Vector<double> &b) const;

    // Recovered stress (stress_recovery.h), from the current displacement.
    NodalStress recovered_stress() const;
    /// Recovered stress at p (reference configuration, Pa); std::invalid_argument outside.
    dealii::SymmetricTensor<2, 3> stress_at(const dealii::Point<3> &p) const;
    /// Hot-spot stress at the clamp (sigma_hs, stress_recovery.h).
    ClampStress clamp_stress() const;
    /// Nominal root bending stress of the upstream face, 6 M_b / (w t^2), M_b = clamp_moment()
    /// along the plate's width direction (tension > 0 for a load downstream; Pa).
    double nominal_root_stress() const;
    /// Folds the current recovered stress into the envelope (every coupling interval; a
    /// recovery costs one pass of nine scalar products and six back-substitutions) and returns
    /// the clamp stress.
    ClampStress update_stress_envelope();
    /// The same for a displacement u of this obstacle's DoFs at time t (s) instead of the
    /// current state: reads nothing of the state but its size and writes only the envelope, so
    /// it may run while the obstacle steps (the coupled interval's concurrent work, on a copy of
    /// the displacement taken before the step); std::invalid_argument for a size mismatch.
    ClampStress update_stress_envelope(const dealii::Vector<double> &u, double t);
    const StressEnvelope &stress_envelope() const { return envelope_; }
    const StressRecovery &stress_recovery() const { return recovery_; }

    /// VTU of u, v, sigma, von Mises, principal stresses (patch points), the recovered von
    /// Mises stress and the envelope fields (nodes of the recovered field) + the .pvd series
    /// (real times).
    void output_results(unsigned int step, double time);
    /// Appends t, tip u, clamp reaction, energies, work to <output_folder>/history.csv; the
    /// whole file is rewritten through a temporary file, so a kill never leaves half a row
    /// (meant for a row per output interval: the cost grows with the rows written).
    void write_history_row(double time);

    /// Consistent nodal loads of a point force are stencil weights times F; throws
    /// std::invalid_argument when the point is off the surface.
    PointStencil locate_on_surface(const dealii::Point<3> &p) const;

    const dealii::DoFHandler<3>  &dof_handler() const { return dof_handler_; }
    const dealii::Vector<double> &displacement() const { return displacement_; }
    const dealii::Vector<double> &velocity() const { return velocity_; }
    const dealii::Vector<double> &acceleration() const { return acceleration_; }
    unsigned int                  n_dofs() const { return dof_handler_.n_dofs(); }
    unsigned int                  n_cells() const { return triangulation.n_active_cells(); }
    const Parameters             &parameters() const { return prm; }

  private:
    void make_grid();
    void setup_system();
    void assemble_system();
    void setup_surface();
    void factorize_effective_matrix(double dt);
    /// du = u_{n+1} - u_n, v_{n+1}, a_{n+1} of a step of length h under load_vector
    void step_increments(double h, const dealii::Vector<double> &load,
                         dealii::Vector<double> &du, dealii::Vector<double> &v_new,
                         dealii::Vector<double> &a_new) const;
    /// load_free_rhs = -(K y + M x) of the current state at the step h (header), cached; with
    /// v_f also v_f . C v_f (returned; 0 without) from the same pass over K and M
    double compute_load_free_rhs(double h, const dealii::Vector<double> *v_f) const;
    void assemble_load_vector();
    void update_reaction(const dealii::Vector<double> &residual);
    void add_clamp_force(unsigned int k, double r); // r on clamped DoF k: reaction and moment
    void update_surface();
    void apply_clamp_to_matrix(dealii::SparseMatrix<double> &matrix) const;
    void zero_clamped(dealii::Vector<double> &v) const;

    const Parameters &prm;
    GeneralizedAlpha  scheme;

    dealii::Triangulation<3> triangulation;
    dealii::FESystem<3>      fe;
    dealii::DoFHandler<3>    dof_handler_;
    dealii::MappingQ1<3>     mapping;

    dealii::SparsityPattern      sparsity_pattern;
    dealii::SparseMatrix<double> mass_matrix;      // unconstrained
    dealii::SparseMatrix<double> stiffness_matrix; // unconstrained
    dealii::SparseMatrix<double> effective_matrix; // S, clamped rows/columns eliminated
    SharedPatternMatrices        stiffness_and_mass; // K, M entries for the fused products
    SpdFactorization             effective_solver;
    SpdFactorization             static_solver;    // K, clamped
    SpdFactorization             mass_solver;      // M, clamped
    double                       factorized_dt    = 0.0;
    std::array<dealii::Vector<double>, 3> mass_column_sums; // e_c^T M, c = 0, 1, 2
    std::vector<bool>            is_clamped;
    std::vector<dealii::types::global_dof_index> clamped_dofs;
    std::vector<unsigned int>    dof_component; // vector component (0, 1, 2) of each DoF

    dealii::Vector<double> displacement_;
    dealii::Vector<double> velocity_;
    dealii::Vector<double> acceleration_;
    dealii::Vector<double> point_load_vector;
    dealii::Vector<double> surface_load_vector;
    dealii::Vector<double> load_vector; // sum of the two

    struct ExposedFace
    {
      dealii::DoFHandler<3>::active_cell_iterator cell;
      unsigned int                                face_no;
      dealii::Point<3>                            lo, hi; // bounding box
    };
    std::vector<ExposedFace> exposed_faces;

    SurfaceMesh                                           surface_mesh;
    std::vector<std::array<dealii::types::global_dof_index, 3>> surface_vertex_dofs;
    PointStencil                                          tip_stencil;

    // The load-free part of the step's right-hand side, -(K y + M x) (the header's S a_{n+1} =
    // F - M x - K y), of the state numbered load_free_version at the step h: do_timestep computes
    // it for the state it leaves (with its damping audit, one pass over K and M), so the trial
    // step from that state and the next step at the same h are one back-substitution each and no
    // sparse products. state_version counts the state's changes.
    mutable dealii::Vector<double> load_free_rhs;
    mutable std::uint64_t          load_free_version = ~std::uint64_t(0);
    mutable double                 load_free_dt      = 0.0;
    std::uint64_t                  state_version     = 0;
    // compute_load_free_rhs' work vectors (y, x and the products), kept to spare an allocation
    // and a zero fill of each every step
    mutable std::array<dealii::Vector<double>, 6> rhs_work;

    double               current_time  = 0.0;
    double               last_dt       = 0.0;
    double               work_external = 0.0;
    double               work_damping  = 0.0;
    dealii::Tensor<1, 3> reaction;
    dealii::Tensor<1, 3> reaction_moment;
    dealii::Point<3>              clamp_centre_;
    std::vector<dealii::Tensor<1, 3>> clamped_lever; // support point - clamp_centre_, per clamped DoF

    StressRecovery recovery_;
    StressEnvelope envelope_;

    std::vector<std::pair<double, std::string>> pvd_records;
    std::string                                 history_text;  ///< history.csv so far
  };
} // namespace structure
