// Structure momentum and point stiffness (balances.h).
#include "coupling/balances.h"

#include <structure/elastic_obstacle.h>

#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>

namespace coupling {

dem::Vec3 structure_momentum(const structure::ElasticObstacle& obstacle) {
  using namespace dealii;
  const auto& dh = obstacle.dof_handler();
  const auto& fe = dh.get_fe();
  const double rho = obstacle.parameters().material.density;
  const QGauss<3> quadrature(fe.degree + 1);
  FEValues<3> fv(fe, quadrature, update_values | update_JxW_values);
  std::vector<Vector<double>> v(quadrature.size(), Vector<double>(3));
  dem::Vec3 p = dem::Vec3::Zero();
  for (const auto& cell : dh.active_cell_iterators()) {
    fv.reinit(cell);
    fv.get_function_values(obstacle.velocity(), v);
    for (unsigned q = 0; q < quadrature.size(); ++q)
      for (unsigned d = 0; d < 3; ++d) p[d] += rho * v[q][d] * fv.JxW(q);
  }
  return p;
}

double point_stiffness(const structure::Parameters& prm, const dem::Vec3& x, const dem::Vec3& d) {
  structure::ElasticObstacle ob(prm);
  ob.setup();
  const dealii::Point<3> p(x[0], x[1], x[2]);
  dealii::Tensor<1, 3> f;
  for (unsigned k = 0; k < 3; ++k) f[k] = d[k];
  ob.set_point_loads({{p, f}});
  ob.solve_static();
  const auto u = ob.displacement_at(p);
  double ud = 0;
  for (unsigned k = 0; k < 3; ++k) ud += u[k] * d[k];
  return 1.0 / ud;
}

}  // namespace coupling
