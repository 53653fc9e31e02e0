#include <structure/parameters.h>

#include <sstream>
#include <stdexcept>

namespace structure
{
  namespace
  {
    [[noreturn]] void
    reject(const char *name, double value, const char *allowed)
    {
      std::ostringstream msg;
      msg.precision(17);
      msg << "structure: parameter '" << name << "' = " << value << " is not allowed; "
          << allowed;
      throw std::invalid_argument(msg.str());
    }

    void
    require_positive(const char *name, double value)
    {
      if (!(value > 0.0))
        reject(name, value, "it must be > 0");
    }
  } // namespace

  void
  validate(const Parameters &prm)
  {
    require_positive("material.youngs_modulus", prm.material.youngs_modulus);
    const double nu = prm.material.poisson_ratio;
    if (!(nu > -1.0 && nu < 0.5))
      reject("material.poisson_ratio", nu, "it must satisfy -1 < nu < 0.5");
    require_positive("material.density", prm.material.density);

    require_positive("geometry.thickness", prm.geometry.thickness);
    require_positive("geometry.height", prm.geometry.height);
    require_positive("geometry.width", prm.geometry.width);

    if (prm.fe_degree < 1 || prm.fe_degree > 3)
      reject("fe_degree", prm.fe_degree, "it must be 1, 2 or 3");
    if (prm.refinement > Parameters::max_refinement)
      reject("refinement", prm.refinement, "it must be between 0 and 5");

    if (!(prm.rayleigh_mass >= 0.0))
      reject("rayleigh_mass", prm.rayleigh_mass, "it must be >= 0");
    if (!(prm.rayleigh_stiffness >= 0.0))
      reject("rayleigh_stiffness", prm.rayleigh_stiffness, "it must be >= 0");
    if (!(prm.rho_infinity >= 0.0 && prm.rho_infinity <= 1.0))
      reject("rho_infinity", prm.rho_infinity, "it must be between 0 and 1");
    require_positive("load_point_tolerance", prm.load_point_tolerance);
  }
} // namespace structure
