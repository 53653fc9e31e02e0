// Setup, assembly and the two solves (static, Newmark step) of ElasticObstacle.
#include <structure/elastic_obstacle.h>

#include "binary_pod.h"

#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <structure/material.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace structure
{
  using namespace dealii;

  namespace
  {
    const Parameters &
    validated(const Parameters &prm)
    {
      validate(prm);
      return prm;
    }
  } // namespace

  ElasticObstacle::ElasticObstacle(const Parameters &parameters)
    : prm(validated(parameters))
    , scheme(GeneralizedAlpha::from_rho_infinity(prm.rho_infinity))
    , fe(FE_Q<3>(prm.fe_degree), 3)
    , dof_handler_(triangulation)
  {}

  void
  ElasticObstacle::setup()
  {
    make_grid();
    setup_system();
    assemble_system();
    stiffness_and_mass.set({&stiffness_matrix, &mass_matrix});
    setup_surface();
    const double E = prm.material.youngs_modulus, nu = prm.material.poisson_ratio;
    recovery_.setup(dof_handler_, mapping, stress_strain_tensor(lame_lambda(E, nu), shear_modulus(E, nu)),
                    prm.geometry);
    envelope_.reset(recovery_.n_nodes(), recovery_.n_read_outs());
  }

  void
  ElasticObstacle::make_grid()
  {
    triangulation.clear();
    make_obstacle_mesh(prm.geometry, prm.refinement, triangulation);
  }

  void
  ElasticObstacle::setup_system()
  {
    dof_handler_.distribute_dofs(fe);

    const IndexSet clamped =
      DoFTools::extract_boundary_dofs(dof_handler_, ComponentMask(), {boundary::base});
    is_clamped.assign(dof_handler_.n_dofs(), false);
    clamped_dofs.clear();
    for (const auto i : clamped)
      {
        is_clamped[i] = true;
        clamped_dofs.push_back(i);
      }

    dof_component.assign(dof_handler_.n_dofs(), 0);
    std::vector<types::global_dof_index> dof_indices(fe.n_dofs_per_cell());
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        cell->get_dof_indices(dof_indices);
        for (unsigned int k = 0; k < dof_indices.size(); ++k)
          dof_component[dof_indices[k]] = fe.system_to_component_index(k).first;
      }

    // lever arms of the clamped DoFs about the centroid of their support points (the base
    // face's centre), for the clamp moment
    {
      std::vector<Point<3>> support(dof_handler_.n_dofs());
      DoFTools::map_dofs_to_support_points(mapping, dof_handler_, support);
      Point<3> c;
      for (const auto i : clamped_dofs)
        c += support[i];
      clamp_centre_ = clamped_dofs.empty() ? c : Point<3>(c / double(clamped_dofs.size()));
      clamped_lever.clear();
      for (const auto i : clamped_dofs)
        clamped_lever.push_back(support[i] - clamp_centre_);
    }

    // Unconstrained pattern: the clamped rows are needed for the reaction.
    DynamicSparsityPattern dsp(dof_handler_.n_dofs());
    DoFTools::make_sparsity_pattern(dof_handler_, dsp);
    sparsity_pattern.copy_from(dsp);

    mass_matrix.reinit(sparsity_pattern);
    stiffness_matrix.reinit(sparsity_pattern);
    effective_matrix.reinit(sparsity_pattern);
    factorized_dt    = 0.0;
    effective_solver = SpdFactorization();
    static_solver    = SpdFactorization();
    mass_solver      = SpdFactorization();

    for (auto *v : {&displacement_, &velocity_, &acceleration_, &point_load_vector,
                    &surface_load_vector, &load_vector})
      v->reinit(dof_handler_.n_dofs());
    ++state_version;
    current_time  = 0.0;
    last_dt       = 0.0;
    work_external = 0.0;
    work_damping  = 0.0;
    reaction      = Tensor<1, 3>();
    reaction_moment = Tensor<1, 3>();
  }

  void
  ElasticObstacle::assemble_system()
  {
    const double E = prm.material.youngs_modulus, nu = prm.material.poisson_ratio;
    const SymmetricTensor<4, 3> C =
      stress_strain_tensor(lame_lambda(E, nu), shear_modulus(E, nu));
    const double rho = prm.material.density;

    const QGauss<3> quadrature(fe.degree + 1);
    FEValues<3>     fe_values(mapping, fe, quadrature,
                          update_values | update_gradients | update_JxW_values);
    const FEValuesExtractors::Vector u(0);

    const unsigned int dofs_per_cell = fe.n_dofs_per_cell();
    FullMatrix<double> cell_mass(dofs_per_cell, dofs_per_cell);
    FullMatrix<double> cell_stiffness(dofs_per_cell, dofs_per_cell);
    std::vector<types::global_dof_index> dof_indices(dofs_per_cell);
    std::vector<SymmetricTensor<2, 3>>   eps(dofs_per_cell);
    std::vector<Tensor<1, 3>>            phi(dofs_per_cell);

    mass_matrix      = 0.0;
    stiffness_matrix = 0.0;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        fe_values.reinit(cell);
        cell_mass      = 0.0;
        cell_stiffness = 0.0;
        for (const unsigned int q : fe_values.quadrature_point_indices())
          {
            for (unsigned int k = 0; k < dofs_per_cell; ++k)
              {
                eps[k] = fe_values[u].symmetric_gradient(k, q);
                phi[k] = fe_values[u].value(k, q);
              }
            const double JxW = fe_values.JxW(q);
            for (unsigned int i = 0; i < dofs_per_cell; ++i)
              {
                const SymmetricTensor<2, 3> C_eps_i = C * eps[i];
                for (unsigned int j = 0; j <= i; ++j)
                  {
                    cell_stiffness(i, j) += (C_eps_i * eps[j]) * JxW;
                    cell_mass(i, j) += rho * (phi[i] * phi[j]) * JxW;
                  }
              }
          }
        for (unsigned int i = 0; i < dofs_per_cell; ++i)
          for (unsigned int j = 0; j < i; ++j)
            {
              cell_stiffness(j, i) = cell_stiffness(i, j);
              cell_mass(j, i)      = cell_mass(i, j);
            }
        cell->get_dof_indices(dof_indices);
        stiffness_matrix.add(dof_indices, cell_stiffness);
        mass_matrix.add(dof_indices, cell_mass);
      }

    // e_c^T M (M symmetric: row sums over the DoFs of component c), for scheme_momentum()
    for (unsigned int c = 0; c < 3; ++c)
      mass_column_sums[c].reinit(dof_handler_.n_dofs());
    for (unsigned int i = 0; i < mass_matrix.m(); ++i)
      for (auto it = mass_matrix.begin(i); it != mass_matrix.end(i); ++it)
        mass_column_sums[dof_component[i]][it->column()] += it->value();
  }

  // Homogeneous Dirichlet rows/columns: zeroed, diagonal kept, so the clamped DoFs solve to 0
  // when their right-hand side entries are zeroed.
  void
  ElasticObstacle::apply_clamp_to_matrix(SparseMatrix<double> &A) const
  {
    for (unsigned int i = 0; i < A.m(); ++i)
      for (auto it = A.begin(i); it != A.end(i); ++it)
        if ((is_clamped[i] || is_clamped[it->column()]) && it->column() != i)
          it->value() = 0.0;
  }

  void
  ElasticObstacle::zero_clamped(Vector<double> &v) const
  {
    for (unsigned int i = 0; i < v.size(); ++i)
      if (is_clamped[i])
        v[i] = 0.0;
  }

  void
  ElasticObstacle::factorize_effective_matrix(double h)
  {
    // S = (1 - alpha_m) M + (1 - alpha_f) gamma h C + (1 - alpha_f) beta h^2 K,
    // C = a_R M + b_R K
    const double af = scheme.alpha_f, am = scheme.alpha_m;
    const double cm = (1.0 - am) + (1.0 - af) * scheme.gamma * h * prm.rayleigh_mass;
    const double ck = (1.0 - af) * (scheme.gamma * h * prm.rayleigh_stiffness + scheme.beta * h * h);
    effective_matrix.copy_from(mass_matrix);
    effective_matrix *= cm;
    effective_matrix.add(ck, stiffness_matrix);
    apply_clamp_to_matrix(effective_matrix);
    effective_solver.factorize(effective_matrix, "effective matrix of the time step");
    factorized_dt = h;
  }

  void
  ElasticObstacle::add_clamp_force(unsigned int k, double r)
  {
    Tensor<1, 3> f;
    f[dof_component[clamped_dofs[k]]] = r;
    reaction += f;
    reaction_moment += cross_product_3d(clamped_lever[k], f);
  }

  void
  ElasticObstacle::update_reaction(const Vector<double> &residual)
  {
    reaction        = Tensor<1, 3>();
    reaction_moment = Tensor<1, 3>();
    for (unsigned int k = 0; k < clamped_dofs.size(); ++k)
      add_clamp_force(k, residual[clamped_dofs[k]]);
  }

  void
  ElasticObstacle::solve_static()
  {
    assemble_load_vector();
    if (!static_solver.ready())
      {
        SparseMatrix<double> K(sparsity_pattern);
        K.copy_from(stiffness_matrix);
        apply_clamp_to_matrix(K);
        static_solver.factorize(K, "clamped stiffness matrix");
      }
    Vector<double> rhs(load_vector);
    zero_clamped(rhs);
    static_solver.solve(rhs);
    displacement_ = rhs;
    velocity_     = 0.0;
    acceleration_ = 0.0;
    ++state_version;

    // R = K u - f at the clamped DoFs.
    Vector<double> residual(displacement_.size());
    stiffness_matrix.vmult(residual, displacement_);
    residual -= load_vector;
    update_reaction(residual);
    update_surface();
  }

  void
  ElasticObstacle::restart_at_rest()
  {
    velocity_      = 0.0;
    acceleration_  = 0.0;
    ++state_version;
    current_time  = 0.0;
    work_external = 0.0;
    work_damping  = 0.0;
    envelope_.reset(recovery_.n_nodes(), recovery_.n_read_outs());
  }

  namespace
  {
    constexpr char state_magic[8] = {'E', 'L', 'O', 'B', 'S', 'T', '0', '3'};
    using binary::read_pod;
    using binary::write_pod;
  } // namespace

  void
  ElasticObstacle::save_state(std::ostream &out) const
  {
    out.write(state_magic, sizeof(state_magic));
    const std::uint64_t n = displacement_.size();
    write_pod(out, n);
    for (const dealii::Vector<double> *v : {&displacement_, &velocity_, &acceleration_,
                                            &point_load_vector, &surface_load_vector,
                                            &load_vector})
      out.write(reinterpret_cast<const char *>(v->begin()), std::streamsize(sizeof(double) * n));
    write_pod(out, scheme.rho_infinity);
    write_pod(out, last_dt);
    write_pod(out, current_time);
    write_pod(out, work_external);
    write_pod(out, work_damping);
    for (unsigned int d = 0; d < 3; ++d)
      write_pod(out, reaction[d]);
    for (unsigned int d = 0; d < 3; ++d)
      write_pod(out, reaction_moment[d]);
    const std::uint64_t np = pvd_records.size();
    write_pod(out, np);
    for (const auto &r : pvd_records)
      {
        write_pod(out, r.first);
        const std::uint64_t len = r.second.size();
        write_pod(out, len);
        out.write(r.second.data(), std::streamsize(len));
      }
    envelope_.save(out);
    if (!out)
      throw std::runtime_error("structure: save_state: writing the state failed");
  }

  void
  ElasticObstacle::load_state(std::istream &in)
  {
    char magic[sizeof(state_magic)] = {};
    in.read(magic, sizeof(magic));
    if (!in || std::string(magic, sizeof(magic)) != std::string(state_magic, sizeof(state_magic)))
      throw std::invalid_argument("structure: load_state: not a structure state of this format "
                                  "(expected the tag ELOBST03: u, v, a of the generalized-alpha "
                                  "step and the stress envelope)");
    std::uint64_t n = 0;
    read_pod(in, n);
    if (n != displacement_.size())
      throw std::invalid_argument("structure: load_state: the state has " + std::to_string(n) +
                                  " DoFs, this obstacle " +
                                  std::to_string(displacement_.size()) +
                                  " (set up the same geometry, degree and refinement first)");
    for (dealii::Vector<double> *v : {&displacement_, &velocity_, &acceleration_,
                                      &point_load_vector, &surface_load_vector, &load_vector})
      {
        in.read(reinterpret_cast<char *>(v->begin()), std::streamsize(sizeof(double) * n));
        if (!in)
          throw std::runtime_error("structure: load_state: the state is truncated");
      }
    double rho_inf = 0.0;
    read_pod(in, rho_inf);
    if (rho_inf != scheme.rho_infinity)
      throw std::invalid_argument("structure: load_state: the state was written with rho_infinity "
                                  "= " + std::to_string(rho_inf) + ", this obstacle has " +
                                  std::to_string(scheme.rho_infinity) +
                                  " (set up the same time integrator first)");
    read_pod(in, last_dt);
    read_pod(in, current_time);
    read_pod(in, work_external);
    read_pod(in, work_damping);
    for (unsigned int d = 0; d < 3; ++d)
      read_pod(in, reaction[d]);
    for (unsigned int d = 0; d < 3; ++d)
      read_pod(in, reaction_moment[d]);
    std::uint64_t np = 0;
    read_pod(in, np);
    if (np > (1u << 24))
      throw std::runtime_error("structure: load_state: the state is corrupt");
    pvd_records.resize(np);
    for (auto &r : pvd_records)
      {
        read_pod(in, r.first);
        std::uint64_t len = 0;
        read_pod(in, len);
        if (len > 4096)
          throw std::runtime_error("structure: load_state: the state is corrupt");
        r.second.resize(len);
        in.read(r.second.data(), std::streamsize(len));
      }
    envelope_.load(in, recovery_.n_nodes(), recovery_.n_read_outs());
    ++state_version;
    update_surface();
  }

  double
  ElasticObstacle::compute_load_free_rhs(double h, const Vector<double> *v_f) const
  {
    const double am = scheme.alpha_m, af = scheme.alpha_f, be = scheme.beta, ga = scheme.gamma;
    const double aR = prm.rayleigh_mass, bR = prm.rayleigh_stiffness;
    const unsigned int n = displacement_.size();
    // y = u + (1 - af) h v + (1 - af)(1/2 - be) h^2 a + b_R v*,  x = am a + a_R v*,
    // v* = v + (1 - af)(1 - ga) h a
    for (auto &w : rhs_work)
      w.reinit(n, true); // no zero fill: every entry written below
    Vector<double> &y = rhs_work[0], &x = rhs_work[1], &Ky = rhs_work[2], &Mx = rhs_work[3],
                   &Kv = rhs_work[4], &Mv = rhs_work[5];
    const double cv = (1.0 - af) * (1.0 - ga) * h, cu1 = (1.0 - af) * h,
                 cu2 = (1.0 - af) * (0.5 - be) * h * h;
    for (unsigned int i = 0; i < n; ++i)
      {
        const double u = displacement_[i], v = velocity_[i], a = acceleration_[i];
        const double v_star = v + cv * a;
        y[i] = u + cu1 * v + cu2 * a + bR * v_star;
        x[i] = am * a + aR * v_star;
      }
    // one pass over the shared pattern: K y, M x and, for the damping audit, K v_f, M v_f
    std::vector<SharedPatternMatrices::Product> products = {{0, y.begin(), Ky.begin()},
                                                            {1, x.begin(), Mx.begin()}};
    if (v_f && bR > 0.0)
      products.push_back({0, v_f->begin(), Kv.begin()});
    if (v_f && aR > 0.0)
      products.push_back({1, v_f->begin(), Mv.begin()});
    stiffness_and_mass.vmult(products);
    load_free_rhs.reinit(n, true);
    for (unsigned int i = 0; i < n; ++i)
      load_free_rhs[i] = -Ky[i] - Mx[i];
    load_free_version = state_version;
    load_free_dt      = h;
    // v_f . C v_f, each quadratic form summed row by row as SparseMatrix::matrix_norm_square does
    double damping = 0.0;
    if (v_f && (aR > 0.0 || bR > 0.0))
      {
        double vMv = 0.0, vKv = 0.0;
        for (unsigned int i = 0; i < n; ++i)
          {
            if (aR > 0.0)
              vMv += (*v_f)[i] * Mv[i];
            if (bR > 0.0)
              vKv += (*v_f)[i] * Kv[i];
          }
        damping = (aR > 0.0 ? aR * vMv : 0.0) + (bR > 0.0 ? bR * vKv : 0.0);
      }
    return damping;
  }

  void
  ElasticObstacle::step_increments(double h, const Vector<double> &load, Vector<double> &du,
                                   Vector<double> &v_new, Vector<double> &a_new) const
  {
    const double be = scheme.beta, ga = scheme.gamma;

    // S a_{n+1} = F - M x - K y (header); -(K y + M x) kept for the next call at this state and h
    if (load_free_version != state_version || load_free_dt != h)
      compute_load_free_rhs(h, nullptr);
    a_new = load_free_rhs;
    a_new += load;
    zero_clamped(a_new);
    effective_solver.solve(a_new);

    // Newmark updates: du = h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1}),
    // v_{n+1} = v_n + h ((1 - gamma) a_n + gamma a_{n+1})
    du = velocity_;
    du *= h;
    du.add((0.5 - be) * h * h, acceleration_, be * h * h, a_new);
    v_new = velocity_;
    v_new.add((1.0 - ga) * h, acceleration_, ga * h, a_new);
  }

  void
  ElasticObstacle::trial_displacement(double h, const Vector<double> &load,
                                      Vector<double> &u_next)
  {
    if (!(h > 0.0))
      throw std::invalid_argument("structure: trial_displacement(dt): dt = " + std::to_string(h) +
                                  " is not allowed; it must be > 0");
    if (load.size() != displacement_.size())
      throw std::invalid_argument("structure: trial_displacement: the load has " +
                                  std::to_string(load.size()) + " entries, the obstacle " +
                                  std::to_string(displacement_.size()) + " DoFs");
    if (std::abs(h - factorized_dt) > 1e-12 * h)
      factorize_effective_matrix(h);
    const unsigned int n = displacement_.size();
    Vector<double>     v_new(n), a_new(n);
    u_next.reinit(n);
    step_increments(h, load, u_next, v_new, a_new);
    u_next += displacement_;
  }

  void
  ElasticObstacle::do_timestep(double h)
  {
    if (!(h > 0.0))
      throw std::invalid_argument("structure: do_timestep(dt): dt = " + std::to_string(h) +
                                  " is not allowed; it must be > 0");
    if (std::abs(h - factorized_dt) > 1e-12 * h)
      factorize_effective_matrix(h);
    assemble_load_vector();

    const double am = scheme.alpha_m, af = scheme.alpha_f;
    const double aR = prm.rayleigh_mass, bR = prm.rayleigh_stiffness;
    const unsigned int n = displacement_.size();
    Vector<double>     du(n), v_new(n), a_new(n);
    step_increments(h, load_vector, du, v_new, a_new);

    // the alpha points: u_f = u_n + (1 - alpha_f) du, v_f, a_m
    Vector<double> v_f(velocity_);
    v_f.sadd(af, 1.0 - af, v_new);
    Vector<double> u_part(displacement_); // u_f + b_R v_f
    u_part.add(1.0 - af, du, bR, v_f);
    Vector<double> m_part(acceleration_); // a_m + a_R v_f
    m_part.sadd(am, 1.0 - am, a_new);
    m_part.add(aR, v_f);
    // clamp reaction R = K u_f + C v_f + M a_m - F, needed only in the clamped rows
    reaction        = Tensor<1, 3>();
    reaction_moment = Tensor<1, 3>();
    for (unsigned int k = 0; k < clamped_dofs.size(); ++k)
      {
        const auto i = clamped_dofs[k];
        // row i of K u_part + M m_part in one pass over the shared pattern (0: K, 1: M)
        const double r = stiffness_and_mass.row_sum(unsigned(i), 0, u_part.begin(), 1, m_part.begin()) -
                         load_vector[i];
        add_clamp_force(k, r);
      }

    // energy audit: external work F . du (dissipation h v_f . C v_f below)
    work_external += load_vector * du;

    displacement_ += du;
    velocity_     = v_new;
    acceleration_ = a_new;
    ++state_version;
    // the next step's load-free right-hand side at this h (the trial step and the next step
    // reuse it) in the same pass over K and M as the damping audit's K v_f, M v_f
    work_damping += h * compute_load_free_rhs(h, &v_f);
    last_dt       = h;
    current_time += h;
    update_surface();
  }

  void
  ElasticObstacle::apply_load_change(double dt)
  {
    if (!(dt > 0.0))
      throw std::invalid_argument("structure: apply_load_change(dt): dt = " + std::to_string(dt) +
                                  " is not allowed; it must be > 0");
    if (scheme.rho_infinity != 1.0)
      throw std::invalid_argument(
        "structure: apply_load_change (the split step of the synchronous coupling) is the "
        "trapezoidal rule's; parameter 'rho_infinity' = " + std::to_string(scheme.rho_infinity) +
        " is not allowed with it; it must be 1");
    if (!mass_solver.ready())
      {
        SparseMatrix<double> clamped_mass(sparsity_pattern);
        clamped_mass.copy_from(mass_matrix);
        apply_clamp_to_matrix(clamped_mass);
        mass_solver.factorize(clamped_mass, "clamped mass matrix");
      }
    const Vector<double> previous(load_vector); // F_j
    assemble_load_vector();                     // F_{j+1}
    Vector<double> half_kick(load_vector);      // dt/2 (F_{j+1} - F_j)
    half_kick -= previous;
    half_kick *= 0.5 * dt;
    Vector<double> delta(half_kick);
    zero_clamped(delta);
    mass_solver.solve(delta); // dv = M^{-1} dt/2 dF on the free DoFs, 0 on the clamped ones

    // kinetic-energy change 1/2 (v + dv).M (v + dv) - 1/2 v.M v = v.M dv + 1/2 dv.M dv, and the
    // momentum of the kick, int rho dv = sum of (M dv) over all rows: the free rows receive the
    // load's half kick, the clamped rows' share (M dv - dt/2 dF there) comes from the clamp
    Vector<double> Mdv(delta.size());
    mass_matrix.vmult(Mdv, delta);
    work_external += (velocity_ * Mdv) + 0.5 * (delta * Mdv);
    velocity_ += delta;
    ++state_version;
    for (unsigned int k = 0; k < clamped_dofs.size(); ++k)
      add_clamp_force(k, (Mdv[clamped_dofs[k]] - half_kick[clamped_dofs[k]]) / dt);
    update_surface();
  }

  Tensor<1, 3>
  ElasticObstacle::scheme_momentum() const
  {
    Tensor<1, 3> P;
    const double lag = (scheme.alpha_f - 0.5) * last_dt;
    for (unsigned int c = 0; c < 3; ++c)
      P[c] = mass_column_sums[c] * velocity_ - lag * (mass_column_sums[c] * acceleration_);
    return P;
  }

  double
  ElasticObstacle::kinetic_energy() const
  {
    return 0.5 * mass_matrix.matrix_norm_square(velocity_);
  }

  double
  ElasticObstacle::strain_energy() const
  {
    return 0.5 * stiffness_matrix.matrix_norm_square(displacement_);
  }
} // namespace structure
