// The post every structure test loads: aluminium (E 70 GPa, nu 0.33, rho 2700 kg/m^3),
// 0.05 x 1.0 x 0.05 m (thickness along x, height along y, width along z; height/thickness = 20,
// a slender cantilever for the beam comparisons), clamped on its base y = 0, Q2 elements.
#pragma once

#include <structure/parameters.h>

namespace structure_test
{
  inline structure::Parameters
  aluminium_post(unsigned int refinement = 0)
  {
    structure::Parameters prm;
    prm.material           = structure::Material::aluminium();
    prm.geometry.thickness = 0.05;
    prm.geometry.height    = 1.0;
    prm.geometry.width     = 0.05;
    prm.fe_degree          = 2;
    prm.refinement         = refinement;
    return prm;
  }
} // namespace structure_test
