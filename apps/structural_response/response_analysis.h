#pragma once
// The structural designer's reductions of a coupled run (no files, no loop; LoadBins' contents
// go into the app's checkpoint through dem/binary_io.h):
//
//  * LoadBins: the interface load averaged per surface triangle in time bins of width b, one
//    coupling::LoadAverage per bin (per triangle: summed impulse J and its |J|-weighted mean
//    reference point), so that the steady phase, known only at the end, can be picked afterwards:
//    the bins [k0, k1) merge into F_t = sum J_t / sum duration at X_t = sum |J| X / sum |J|
//    (resultant force exact, moment exact where a triangle's loads are parallel).
//  * quasi_static_response: K u = f for those mean loads on a fresh obstacle (tip deflection,
//    clamp reaction, peak von Mises and where).
//  * dynamic amplification D = max_t |r(t)| / |r_static|, r the tip deflection (or the peak von
//    Mises stress): for a suddenly applied constant load on an undamped oscillator D = 2, for a
//    load ramped over a whole number of periods D = 1 (1 + |sin(w t_r/2)| / (w t_r/2)).
// Units: SI (N, m, s, Pa).
#include <vector>

#include "coupling/interface_load.h"
#include "dem/binary_io.h"
#include "dem/types.h"
#include "structure/parameters.h"

namespace structural_response {

/// A point force (N) at a reference point of the obstacle surface (m).
using LoadPoint = coupling::PointForce;

class LoadBins {
 public:
  explicit LoadBins(double bin_width) : width_(bin_width) {}
  /// Adds one coupling interval's impulses, the interval ending at time t (s, any origin), to the
  /// bin of the interval's midpoint.
  void add(const coupling::InterfaceImpulse& impulse, double interval, double t);
  /// Mean loads over the bins whose centre lies in [t0, t1]; empty if none.
  std::vector<LoadPoint> mean_loads(double t0, double t1) const;
  double duration(double t0, double t1) const;  ///< accumulated time of those bins (s)
  double bin_width() const { return width_; }
  /// Checkpoint of the bins (width, then per bin LoadAverage::save_state); load_state refuses
  /// another bin width (dem::Error naming the checkpoint).
  void save_state(dem::io::Writer& out) const;
  void load_state(dem::io::Reader& in);

 private:
  double width_;
  std::vector<coupling::LoadAverage> bins_;
};

struct StaticResponse {
  dem::Vec3 tip_displacement = dem::Vec3::Zero();  ///< m, at structure::tip_point
  dem::Vec3 clamp_reaction = dem::Vec3::Zero();    ///< N
  dem::Vec3 load = dem::Vec3::Zero();              ///< resultant of the loads (N)
  double peak_von_mises = 0;                       ///< Pa
  dem::Vec3 peak_location = dem::Vec3::Zero();     ///< m (reference configuration)
};

/// Static solve of a fresh obstacle built from prm under `loads` (validate(prm) errors propagate).
StaticResponse quasi_static_response(const structure::Parameters& prm,
                                     const std::vector<LoadPoint>& loads);

/// max |dynamic| / |static|; NaN when the static response is zero.
double peak_factor(double peak_dynamic, double static_response);

}  // namespace structural_response
