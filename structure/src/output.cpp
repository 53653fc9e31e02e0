// Output of ElasticObstacle: VTU per output step with u, v, the stress tensor, von Mises and
// principal stresses (DataPostprocessor on grad u), the .pvd series with real times, the CSV
// history, and the peak von Mises stress over all quadrature points.
#include <structure/elastic_obstacle.h>
#include <structure/material.h>
#include <structure/mesh.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/data_postprocessor.h>

#include <filesystem>
#include <stdexcept>
#include <iomanip>
#include <sstream>

namespace structure
{
  using namespace dealii;

  namespace
  {
    // sigma = C : sym(grad u) at the patch points, then its invariants.
    class StressPostprocessor : public DataPostprocessor<3>
    {
    public:
      explicit StressPostprocessor(const SymmetricTensor<4, 3> &C)
        : C(C)
      {}

      void
      evaluate_vector_field(const DataPostprocessorInputs::Vector<3> &inputs,
                            std::vector<Vector<double>> &computed) const override
      {
        for (unsigned int p = 0; p < inputs.solution_gradients.size(); ++p)
          {
            Tensor<2, 3> grad;
            for (unsigned int d = 0; d < 3; ++d)
              grad[d] = inputs.solution_gradients[p][d];
            const SymmetricTensor<2, 3> sigma = C * symmetrize(grad);
            for (unsigned int i = 0; i < 3; ++i)
              for (unsigned int j = 0; j < 3; ++j)
                computed[p][3 * i + j] = sigma[i][j];
            computed[p][9]        = von_mises_stress(sigma);
            const auto principal = principal_stresses(sigma);
            for (unsigned int k = 0; k < 3; ++k)
              computed[p][10 + k] = principal[k];
          }
      }

      std::vector<std::string>
      get_names() const override
      {
        std::vector<std::string> names(9, "stress");
        for (const char *n : {"von_mises", "principal_stress_1", "principal_stress_2",
                              "principal_stress_3"})
          names.emplace_back(n);
        return names;
      }

      std::vector<DataComponentInterpretation::DataComponentInterpretation>
      get_data_component_interpretation() const override
      {
        std::vector<DataComponentInterpretation::DataComponentInterpretation> i(
          9, DataComponentInterpretation::component_is_part_of_tensor);
        i.resize(13, DataComponentInterpretation::component_is_scalar);
        return i;
      }

      UpdateFlags
      get_needed_update_flags() const override
      {
        return update_gradients;
      }

    private:
      const SymmetricTensor<4, 3> C;
    };

    SymmetricTensor<4, 3>
    elasticity_of(const Material &m)
    {
      return stress_strain_tensor(lame_lambda(m.youngs_modulus, m.poisson_ratio),
                                  shear_modulus(m.youngs_modulus, m.poisson_ratio));
    }
  } // namespace

  void
  ElasticObstacle::output_results(unsigned int step, double time)
  {
    std::filesystem::create_directories(prm.output_folder);
    const StressPostprocessor stress(elasticity_of(prm.material));
    const std::vector<DataComponentInterpretation::DataComponentInterpretation> vector3(
      3, DataComponentInterpretation::component_is_part_of_vector);

    DataOut<3> data_out;
    data_out.attach_dof_handler(dof_handler_);
    data_out.add_data_vector(displacement_, std::vector<std::string>(3, "displacement"),
                             DataOut<3>::type_dof_data, vector3);
    data_out.add_data_vector(velocity_, std::vector<std::string>(3, "velocity"),
                             DataOut<3>::type_dof_data, vector3);
    data_out.add_data_vector(displacement_, stress);
    // the recovered (continuous) von Mises stress and the envelope, on the nodes of the
    // recovered field
    const NodalStress nodal = recovered_stress();
    Vector<double>    recovered_vm(recovery_.n_nodes());
    for (unsigned int i = 0; i < recovered_vm.size(); ++i)
      recovered_vm[i] = von_mises_stress(nodal.at(i));
    const Vector<double> range = envelope_.principal_range();
    const auto          &nodes = recovery_.dof_handler();
    data_out.add_data_vector(nodes, recovered_vm, "recovered_von_mises");
    data_out.add_data_vector(nodes, nodal.s[1], "recovered_stress_yy");
    data_out.add_data_vector(nodes, envelope_.max_von_mises, "envelope_max_von_mises");
    data_out.add_data_vector(nodes, envelope_.max_principal, "envelope_max_principal");
    data_out.add_data_vector(nodes, range, "envelope_principal_range");
    data_out.build_patches(mapping, fe.degree);
    data_out.set_flags(DataOutBase::VtkFlags(time, step));

    std::ostringstream name;
    name << "obstacle_" << std::setw(6) << std::setfill('0') << step << ".vtu";
    // each file is written to a temporary name and renamed: a run killed meanwhile never
    // leaves a half-written VTU or series behind
    const std::filesystem::path dir(prm.output_folder);
    {
      std::ofstream vtu(dir / (name.str() + ".tmp"));
      data_out.write_vtu(vtu);
      AssertThrow(vtu, ExcMessage("cannot write " + (dir / name.str()).string()));
    }
    std::filesystem::rename(dir / (name.str() + ".tmp"), dir / name.str());

    pvd_records.emplace_back(time, name.str());
    {
      std::ofstream pvd(dir / "obstacle.pvd.tmp");
      DataOutBase::write_pvd_record(pvd, pvd_records);
      AssertThrow(pvd, ExcMessage("cannot write " + (dir / "obstacle.pvd").string()));
    }
    std::filesystem::rename(dir / "obstacle.pvd.tmp", dir / "obstacle.pvd");
  }

  void
  ElasticObstacle::write_history_row(double time)
  {
    if (history_text.empty())
      history_text = "time_s,tip_ux_m,tip_uy_m,tip_uz_m,reaction_x_N,reaction_y_N,"
                     "reaction_z_N,kinetic_J,strain_J,damping_dissipation_J,"
                     "external_work_J\n";
    const Tensor<1, 3> u = tip_displacement();
    std::ostringstream row;
    row << std::setprecision(12) << time << ',' << u[0] << ',' << u[1] << ',' << u[2] << ','
        << reaction[0] << ',' << reaction[1] << ',' << reaction[2] << ',' << kinetic_energy()
        << ',' << strain_energy() << ',' << work_damping << ',' << work_external << '\n';
    history_text += row.str();
    const std::filesystem::path dir(prm.output_folder);
    std::filesystem::create_directories(dir);
    {
      std::ofstream out(dir / "history.csv.tmp", std::ios::trunc);
      out << history_text;
      out.close();
      AssertThrow(out, ExcMessage("cannot write " + (dir / "history.csv").string()));
    }
    std::filesystem::rename(dir / "history.csv.tmp", dir / "history.csv");
  }

  NodalStress
  ElasticObstacle::recovered_stress() const
  {
    NodalStress s;
    recovery_.recover(displacement_, s);
    return s;
  }

  SymmetricTensor<2, 3>
  ElasticObstacle::stress_at(const Point<3> &p) const
  {
    return recovery_.probe(p).evaluate(recovered_stress());
  }

  ClampStress
  ElasticObstacle::clamp_stress() const
  {
    return recovery_.clamp_stress(recovered_stress());
  }

  double
  ElasticObstacle::nominal_root_stress() const
  {
    const Geometry    &g = prm.geometry;
    const Tensor<1, 3> across = rotate_direction(g, Tensor<1, 3>({0.0, 0.0, 1.0}));
    return 6.0 * (reaction_moment * across) / (g.width * g.thickness * g.thickness);
  }

  ClampStress
  ElasticObstacle::update_stress_envelope()
  {
    return update_stress_envelope(displacement_, current_time);
  }

  ClampStress
  ElasticObstacle::update_stress_envelope(const Vector<double> &u, double t)
  {
    if (u.size() != displacement_.size())
      throw std::invalid_argument("structure: update_stress_envelope: the displacement has " +
                                  std::to_string(u.size()) + " entries, the obstacle " +
                                  std::to_string(displacement_.size()) + " DoFs");
    NodalStress s;
    recovery_.recover(u, s);
    const ClampStress clamp = recovery_.clamp_stress(s);
    envelope_.update(s, clamp, t, recovery_.support_points());
    return clamp;
  }

  StressPeak
  ElasticObstacle::peak_von_mises() const
  {
    const SymmetricTensor<4, 3> C = elasticity_of(prm.material);
    const QGauss<3>             quadrature(fe.degree + 1);
    FEValues<3> fe_values(mapping, fe, quadrature, update_gradients | update_quadrature_points);
    const FEValuesExtractors::Vector   u(0);
    std::vector<SymmetricTensor<2, 3>> eps(quadrature.size());
    StressPeak                         peak;
    for (const auto &cell : dof_handler_.active_cell_iterators())
      {
        fe_values.reinit(cell);
        fe_values[u].get_function_symmetric_gradients(displacement_, eps);
        for (const unsigned int q : fe_values.quadrature_point_indices())
          {
            const double s = von_mises_stress(C * eps[q]);
            if (s > peak.von_mises)
              {
                peak.von_mises = s;
                peak.location  = fe_values.quadrature_point(q);
              }
          }
      }
    return peak;
  }
} // namespace structure
