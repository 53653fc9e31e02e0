// Stress recovery by L2 projection, the hot-spot read-outs and the stress envelope
// (stress_recovery.h).
#include <structure/material.h>
#include <structure/mesh.h>
#include <structure/stress_recovery.h>

#include <omp.h>

#include "binary_pod.h"

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

namespace structure
{
  using namespace dealii;

  namespace
  {
    // (row, column) of the six components of a symmetric tensor, in NodalStress order
    constexpr unsigned int component_index[6][2] = {{0, 0}, {1, 1}, {2, 2},
                                                    {0, 1}, {0, 2}, {1, 2}};
  } // namespace

  SymmetricTensor<2, 3>
  NodalStress::at(unsigned int i) const
  {
    SymmetricTensor<2, 3> t;
    for (unsigned int c = 0; c < 6; ++c)
      t[component_index[c][0]][component_index[c][1]] = s[c][i];
    return t;
  }

  SymmetricTensor<2, 3>
  StressProbe::evaluate(const NodalStress &stress) const
  {
    SymmetricTensor<2, 3> t;
    for (unsigned int c = 0; c < 6; ++c)
      t[component_index[c][0]][component_index[c][1]] = component(stress, c);
    return t;
  }

  double
  StressProbe::component(const NodalStress &stress, const unsigned int c) const
  {
    double v = 0.0;
    for (unsigned int k = 0; k < nodes.size(); ++k)
      v += weights[k] * stress.s[c][nodes[k]];
    return v;
  }

  void
  StressRecovery::setup(const DoFHandler<3> &vector_dofs, const MappingQ1<3> &mapping,
                        const SymmetricTensor<4, 3> &C, const Geometry &g)
  {
    mapping_ = &mapping;
    const FiniteElement<3> &vector_fe = vector_dofs.get_fe();
    fe = std::make_unique<FE_Q<3>>(vector_fe.degree);
    scalar_dofs.reinit(vector_dofs.get_triangulation());
    scalar_dofs.distribute_dofs(*fe);
    const unsigned int n_s = scalar_dofs.n_dofs();
    support.resize(n_s);
    DoFTools::map_dofs_to_support_points(mapping, scalar_dofs, support);

    {
      DynamicSparsityPattern dsp(n_s);
      DoFTools::make_sparsity_pattern(scalar_dofs, dsp);
      mass_pattern.copy_from(dsp);
    }
    // node_dof[3 j + k]: the vector DoF of component k at scalar node j (the vector element is
    // FE_Q(p)^3, so its shape function of component k and base index i sits at scalar node i)
    if (vector_fe.n_components() != 3 || vector_fe.n_dofs_per_cell() != 3 * fe->n_dofs_per_cell())
      throw std::invalid_argument("structure: StressRecovery::setup: the displacement element is "
                                  "not FE_Q(" + std::to_string(vector_fe.degree) + ")^3");
    const unsigned int ns = fe->n_dofs_per_cell(), nv = vector_fe.n_dofs_per_cell();
    node_dof.assign(3 * std::size_t(n_s), 0);
    {
      std::vector<types::global_dof_index> is(ns), iv(nv);
      auto cs = scalar_dofs.begin_active();
      for (const auto &cv : vector_dofs.active_cell_iterators())
        {
          cs->get_dof_indices(is);
          cv->get_dof_indices(iv);
          for (unsigned int i = 0; i < ns; ++i)
            for (unsigned int k = 0; k < 3; ++k)
              node_dof[3 * is[i] + k] = unsigned(iv[vector_fe.component_to_system_index(k, i)]);
          ++cs;
        }
    }
    // (C : grad u)_ab = sum_kl C_abkl du_k/dx_l (C has the minor symmetries, so C : sym(grad u)
    // = C : grad u)
    for (unsigned int c = 0; c < 6; ++c)
      for (unsigned int k = 0; k < 3; ++k)
        for (unsigned int l = 0; l < 3; ++l)
          stiffness[c][3 * k + l] = C[component_index[c][0]][component_index[c][1]][k][l];

    mass.reinit(mass_pattern);
    for (auto &G : gradient)
      G.reinit(mass_pattern);
    const QGauss<3> quadrature(vector_fe.degree + 1);
    FEValues<3>     fs(mapping, *fe, quadrature, update_values | update_gradients | update_JxW_values);
    FullMatrix<double> cell_mass(ns, ns);
    std::array<FullMatrix<double>, 3> cell_G;
    for (auto &m : cell_G)
      m.reinit(ns, ns);
    std::vector<types::global_dof_index> is(ns);
    for (const auto &cs : scalar_dofs.active_cell_iterators())
      {
        fs.reinit(cs);
        cell_mass = 0.0;
        for (auto &m : cell_G)
          m = 0.0;
        for (const unsigned int q : fs.quadrature_point_indices())
          {
            const double JxW = fs.JxW(q);
            for (unsigned int i = 0; i < ns; ++i)
              {
                const double phi_i = fs.shape_value(i, q) * JxW;
                for (unsigned int j = 0; j < ns; ++j)
                  {
                    cell_mass(i, j) += phi_i * fs.shape_value(j, q);
                    const Tensor<1, 3> grad_j = fs.shape_grad(j, q);
                    for (unsigned int l = 0; l < 3; ++l)
                      cell_G[l](i, j) += phi_i * grad_j[l];
                  }
              }
          }
        cs->get_dof_indices(is);
        mass.add(is, cell_mass);
        for (unsigned int l = 0; l < 3; ++l)
          gradient[l].add(is, cell_G[l]);
      }
    // simplicial: recover() solves the six components on several threads at once
    mass_solver.factorize(mass, "mass matrix of the stress recovery", SpdMethod::simplicial);
    gradient_operators.set({&gradient[0], &gradient[1], &gradient[2]});

    // hot-spot read-outs: upstream face (x = x_front), then downstream (x_front + t), n_across
    // points from one side to the other, at 0.4 t and 1.0 t above the clamp (unrotated box)
    probe_04t.clear();
    probe_10t.clear();
    clamp_line_points.clear();
    for (const double x : {g.x_front, g.x_front + g.thickness})
      for (unsigned int k = 0; k < n_across; ++k)
        {
          const double z = g.z_centre + (double(k) / (n_across - 1) - 0.5) * g.width;
          probe_04t.push_back(probe(to_canal_frame(g, Point<3>(x, g.base_y + 0.4 * g.thickness, z))));
          probe_10t.push_back(probe(to_canal_frame(g, Point<3>(x, g.base_y + 1.0 * g.thickness, z))));
          clamp_line_points.push_back(to_canal_frame(g, Point<3>(x, g.base_y, z)));
        }
  }

  void
  StressRecovery::recover(const Vector<double> &u, NodalStress &out) const
  {
    // the displacement by component on the scalar nodes, the nine moments g_kl = G_l u_k in one
    // pass over the scalar pattern, then B_c u = sum_kl C_c,kl g_kl
    const unsigned int n_s = scalar_dofs.n_dofs();
    std::array<std::vector<double>, 3> uk;
    std::array<std::vector<double>, 9> g;
    for (unsigned int k = 0; k < 3; ++k)
      {
        uk[k].resize(n_s);
        for (unsigned int j = 0; j < n_s; ++j)
          uk[k][j] = u[node_dof[3 * j + k]];
      }
    std::vector<SharedPatternMatrices::Product> products;
    for (unsigned int k = 0; k < 3; ++k)
      for (unsigned int l = 0; l < 3; ++l)
        {
          g[3 * k + l].resize(n_s);
          products.push_back({l, uk[k].data(), g[3 * k + l].data()});
        }
    gradient_operators.vmult(products);
    for (unsigned int c = 0; c < 6; ++c)
      {
        out.s[c].reinit(n_s, true);
        const double *a = stiffness[c].data();
        for (unsigned int i = 0; i < n_s; ++i)
          {
            double v = 0.0;
            for (unsigned int m = 0; m < 9; ++m)
              v += a[m] * g[m][i];
            out.s[c][i] = v;
          }
      }
    // the six solves in two independent halves of three interleaved right-hand sides (one pass
    // over the factor serves three; the same arithmetic on either thread): split over the OpenMP
    // threads unless the caller is already parallel
    dealii::Vector<double> *half[2][3] = {{&out.s[0], &out.s[1], &out.s[2]},
                                          {&out.s[3], &out.s[4], &out.s[5]}};
    if (omp_in_parallel())
      {
        // shared: a task's variables are otherwise firstprivate copies
#pragma omp taskloop grainsize(1) shared(half)
        for (int h = 0; h < 2; ++h)
          mass_solver.solve(half[h], 3);
      }
    else
      {
#pragma omp parallel for schedule(static) if (omp_get_max_threads() > 1)
        for (int h = 0; h < 2; ++h)
          mass_solver.solve(half[h], 3);
      }
  }

  StressProbe
  StressRecovery::probe(const Point<3> &p) const
  {
    std::pair<DoFHandler<3>::active_cell_iterator, Point<3>> found;
    bool                                                    inside = true;
    try
      {
        found  = GridTools::find_active_cell_around_point(*mapping_, scalar_dofs, p);
        inside = found.first.state() == IteratorState::valid &&
                 GeometryInfo<3>::is_inside_unit_cell(found.second, 1e-9);
      }
    catch (...)
      {
        inside = false;
      }
    if (!inside)
      throw std::invalid_argument("structure: stress probe: the point (" + std::to_string(p[0]) +
                                  ", " + std::to_string(p[1]) + ", " + std::to_string(p[2]) +
                                  ") m lies outside the obstacle");
    StressProbe pr;
    pr.nodes.resize(fe->n_dofs_per_cell());
    found.first->get_dof_indices(pr.nodes);
    const Point<3> ref = GeometryInfo<3>::project_to_unit_cell(found.second);
    for (unsigned int k = 0; k < pr.nodes.size(); ++k)
      pr.weights.push_back(fe->shape_value(k, ref));
    return pr;
  }

  ClampStress
  StressRecovery::clamp_stress(const NodalStress &stress) const
  {
    ClampStress cs;
    cs.hot_spot_line.resize(probe_04t.size());
    cs.sigma_04t.resize(probe_04t.size());
    cs.sigma_10t.resize(probe_04t.size());
    for (unsigned int k = 0; k < probe_04t.size(); ++k)
      {
        const double s04 = probe_04t[k].component(stress, 1); // sigma_yy
        const double s10 = probe_10t[k].component(stress, 1);
        const double hs  = 1.67 * s04 - 0.67 * s10;
        cs.hot_spot_line[k] = hs;
        cs.sigma_04t[k]     = s04;
        cs.sigma_10t[k]     = s10;
        if (std::abs(hs) >= std::abs(cs.hot_spot))
          {
            cs.hot_spot       = hs;
            cs.hot_spot_point = clamp_line_points[k];
          }
      }
    return cs;
  }

  void
  StressEnvelope::reset(unsigned int n_nodes, unsigned int n_read_outs)
  {
    max_von_mises.reinit(n_nodes);
    max_principal.reinit(n_nodes);
    min_principal.reinit(n_nodes);
    hot_spot_max.assign(n_read_outs, 0.0);
    hot_spot_min.assign(n_read_outs, 0.0);
    peak_von_mises = peak_time = 0.0;
    peak_location  = Point<3>();
    updates        = 0;
  }

  void
  StressEnvelope::update(const NodalStress &stress, const ClampStress &clamp, double t,
                         const std::vector<Point<3>> &support)
  {
    const bool first = updates == 0;
    for (unsigned int i = 0; i < max_von_mises.size(); ++i)
      {
        const SymmetricTensor<2, 3> sigma = stress.at(i);
        const double vm = von_mises_stress(sigma);
        const double s1 = largest_principal_stress(sigma);
        max_von_mises[i] = first ? vm : std::max(max_von_mises[i], vm);
        max_principal[i] = first ? s1 : std::max(max_principal[i], s1);
        min_principal[i] = first ? s1 : std::min(min_principal[i], s1);
        if (vm > peak_von_mises)
          {
            peak_von_mises = vm;
            peak_time      = t;
            peak_location  = support[i];
          }
      }
    for (unsigned int k = 0; k < hot_spot_max.size() && k < clamp.hot_spot_line.size(); ++k)
      {
        const double hs = clamp.hot_spot_line[k];
        hot_spot_max[k] = first ? hs : std::max(hot_spot_max[k], hs);
        hot_spot_min[k] = first ? hs : std::min(hot_spot_min[k], hs);
      }
    ++updates;
  }

  Vector<double>
  StressEnvelope::principal_range() const
  {
    Vector<double> r(max_principal);
    r -= min_principal;
    return r;
  }

  double
  StressEnvelope::hot_spot_peak() const
  {
    double p = 0.0;
    for (unsigned int k = 0; k < hot_spot_max.size(); ++k)
      p = std::max({p, std::abs(hot_spot_max[k]), std::abs(hot_spot_min[k])});
    return p;
  }

  double
  StressEnvelope::hot_spot_range() const
  {
    double r = 0.0;
    for (unsigned int k = 0; k < hot_spot_max.size(); ++k)
      r = std::max(r, hot_spot_max[k] - hot_spot_min[k]);
    return r;
  }

  namespace
  {
    constexpr const char *envelope_what = "the stress envelope";
  } // namespace

  void
  StressEnvelope::save(std::ostream &out) const
  {
    binary::write_pod(out, std::uint64_t(max_von_mises.size()));
    binary::write_pod(out, std::uint64_t(hot_spot_max.size()));
    for (const Vector<double> *v : {&max_von_mises, &max_principal, &min_principal})
      out.write(reinterpret_cast<const char *>(v->begin()),
                std::streamsize(sizeof(double) * v->size()));
    out.write(reinterpret_cast<const char *>(hot_spot_max.data()),
              std::streamsize(sizeof(double) * hot_spot_max.size()));
    out.write(reinterpret_cast<const char *>(hot_spot_min.data()),
              std::streamsize(sizeof(double) * hot_spot_min.size()));
    binary::write_pod(out, peak_von_mises);
    binary::write_pod(out, peak_time);
    for (unsigned int d = 0; d < 3; ++d)
      binary::write_pod(out, peak_location[d]);
    binary::write_pod(out, updates);
  }

  void
  StressEnvelope::load(std::istream &in, unsigned int n_nodes, unsigned int n_read_outs)
  {
    std::uint64_t n = 0, m = 0;
    binary::read_pod(in, n, envelope_what);
    binary::read_pod(in, m, envelope_what);
    if (n != n_nodes || m != n_read_outs)
      throw std::invalid_argument("structure: load_state: the stress envelope has " +
                                  std::to_string(n) + " nodes and " + std::to_string(m) +
                                  " hot-spot read-outs, this obstacle " + std::to_string(n_nodes) +
                                  " and " + std::to_string(n_read_outs));
    reset(n_nodes, n_read_outs);
    for (Vector<double> *v : {&max_von_mises, &max_principal, &min_principal})
      {
        in.read(reinterpret_cast<char *>(v->begin()), std::streamsize(sizeof(double) * n));
        if (!in)
          throw std::runtime_error("structure: load_state: the stress envelope is truncated");
      }
    for (std::vector<double> *v : {&hot_spot_max, &hot_spot_min})
      {
        in.read(reinterpret_cast<char *>(v->data()), std::streamsize(sizeof(double) * m));
        if (!in)
          throw std::runtime_error("structure: load_state: the stress envelope is truncated");
      }
    binary::read_pod(in, peak_von_mises, envelope_what);
    binary::read_pod(in, peak_time, envelope_what);
    for (unsigned int d = 0; d < 3; ++d)
      binary::read_pod(in, peak_location[d], envelope_what);
    binary::read_pod(in, updates, envelope_what);
  }
} // namespace structure
