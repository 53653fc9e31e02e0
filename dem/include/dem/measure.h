#pragma once
// Measurements on the DEM state: windows, velocity and solid-fraction profiles, the highest grain
// in contact, force histories and their smoothing. Every function reads the state (const
// ParticleStore&) and never changes it. SI units (m, m/s, N, s).
//
// Frame: any Cartesian frame whose y axis is the "altitude" (normal to a base at y = 0) and whose
// (x, z) plane is the base plane. In the canal scenes x points downstream and z across the width.
//
// Selection rule used throughout: a sphere belongs to a window, a bin or a slab when its CENTRE
// lies in it (half-open intervals [lo, hi)). In particular the solid fraction by slicing counts the
// whole cut disc of every sphere whose centre is in the window and nothing of the spheres whose
// centre is outside: on average the two edge errors cancel, and the rule makes a lattice whose
// cells tile the window exact.
#include <cstddef>
#include <optional>
#include <vector>

#include "dem/particles.h"
#include "dem/types.h"

namespace dem {

// ---------------------------------------------------------------------------------------------
// Windows and selection

/// A box window in the (x, z) plane, unbounded in y: x in [x_min, x_max), z in [z_min, z_max) (m).
struct Window {
  double x_min = 0, x_max = 0, z_min = 0, z_max = 0;

  double area() const { return (x_max - x_min) * (z_max - z_min); }  ///< (m^2)
  bool contains(const Vec3& p) const {
    return p.x() >= x_min && p.x() < x_max && p.z() >= z_min && p.z() < z_max;
  }
};

/// The window of sides lx (along x) and lz (along z) centred on (x_c, z_c). Throws dem::Error if a
/// side is not positive.
Window centred_window(double x_c, double z_c, double lx, double lz);

/// Storage indices of the particles whose centre lies in the window, in storage order.
std::vector<std::size_t> select_in_window(const ParticleStore& p, const Window& win);

/// Highest grain in contact (paper sec. 4, flow thickness h_top): max over the particles of the
/// window with contacts[i] >= min_contacts of (y_centre + r) (m). Grains in saltation above the
/// free surface have no contact and are ignored. Empty when no particle qualifies. contacts[] is
/// the number of particle-particle contacts (Simulation::update_contact_counts, see particles.h):
/// a grain touching only a wall does not count, as the paper's rule asks.
std::optional<double> highest_grain_in_contact(const ParticleStore& p, const Window& win,
                                               int min_contacts = 1);

// ---------------------------------------------------------------------------------------------
// Binned velocity profiles (mean velocity of the grains whose centre is in each bin)

/// Mean velocity per bin along one axis: bin k covers [origin + k width, origin + (k+1) width).
/// mean[k] is the arithmetic mean of the velocity vectors (m/s) of the count[k] grains of bin k;
/// NaN when count[k] == 0.
struct BinnedProfile {
  double origin = 0, width = 0;
  std::vector<Vec3> mean;
  std::vector<std::size_t> count;

  std::size_t size() const { return mean.size(); }
  double centre(std::size_t k) const { return origin + (static_cast<double>(k) + 0.5) * width; }
};

/// Velocity profile along y in a window (paper sec. 5.2, central profile U_x(y)): n_bins bins of
/// width dy from y = 0 up. Grains with y_centre outside [0, n_bins dy) are not counted.
BinnedProfile velocity_profile(const ParticleStore& p, const Window& win, double dy,
                               std::size_t n_bins);

/// Lateral-wall velocity profile along y (paper sec. 4): grains with x in [x_min, x_max) and
/// |z - z_wall| < d_out (the paper takes d_out = 0.8 mean diameter), bins of width dy from y = 0.
BinnedProfile wall_velocity_profile(const ParticleStore& p, double x_min, double x_max,
                                    double z_wall, double d_out, double dy, std::size_t n_bins);

/// Basal lateral velocity profile (paper fig. 7): mean velocity vs z of the lowest layer, i.e. the
/// grains with x in [x_min, x_max) and y_centre < y_max, in n_bins bins of width dz from z_min.
/// The paper plots mean[k].x(), the downstream component.
BinnedProfile basal_lateral_profile(const ParticleStore& p, double x_min, double x_max,
                                    double y_max, double z_min, double dz, std::size_t n_bins);

/// Height average of a profile from y = origin to y = h (m/s): the mean of the non-empty bins
/// weighted by the length of their overlap with [origin, h]; NaN if no non-empty bin overlaps.
/// Used for <U_x> of eq. (8).
Vec3 height_average(const BinnedProfile& prof, double h);

// ---------------------------------------------------------------------------------------------
// Solid fraction by slicing (paper sec. 5.2)

/// Solid fraction sampled at the altitudes y_k = k dy, k = 0 .. size()-1 (dimensionless).
struct SliceProfile {
  double dy = 0;
  std::vector<double> phi;

  std::size_t size() const { return phi.size(); }
  double y(std::size_t k) const { return static_cast<double>(k) * dy; }
};

/// Solid fraction of the plane y = y_k over the window: sum over the spheres whose centre is in
/// the window of the disc area pi (r^2 - (y_k - y_c)^2) they cut from the plane, divided by the
/// window's area; at n_levels altitudes y_k = k dy.
SliceProfile solid_fraction_profile(const ParticleStore& p, const Window& win, double dy,
                                    std::size_t n_levels);

/// Exact mean solid fraction of the slab y in [y_lo, y_hi] over the window: volume of the spheres
/// (centre in the window) between the two planes, divided by area * (y_hi - y_lo). Equals the
/// height average of the slice profile in the limit dy -> 0.
double solid_fraction_in_slab(const ParticleStore& p, const Window& win, double y_lo, double y_hi);

/// Mean of a sampled profile from y = 0 to y = h (trapezoidal rule, linear interpolation at h):
/// <Phi> of eq. (8). Throws dem::Error if h is outside (0, (size()-1) dy].
double height_average(const SliceProfile& prof, double h);

// ---------------------------------------------------------------------------------------------
// Time averages

/// Mean and standard deviation of a stream of numbers (Welford's update; population std).
struct RunningStats {
  std::size_t n = 0;
  double mean = 0, m2 = 0;

  void add(double value);
  double variance() const { return n > 0 ? m2 / static_cast<double>(n) : 0.0; }
  double stddev() const;
};

/// Time average of solid-fraction profiles: per altitude, the mean and standard deviation over the
/// samples (each sample counts once).
class SliceProfileAverage {
 public:
  /// Adds one sample; every sample must have the same dy and size (throws dem::Error otherwise).
  void add(const SliceProfile& sample);
  std::size_t samples() const { return samples_; }
  SliceProfile mean() const;
  std::vector<double> stddev() const;

 private:
  double dy_ = 0;
  std::size_t samples_ = 0;
  std::vector<RunningStats> stats_;
};

/// Time average of binned velocity profiles. In each bin the samples are weighted by their grain
/// count, so that the mean is the mean over all grain visits of the bin (a bin that held 1 grain
/// in one sample and 20 in another is not dominated by the lone grain); the standard deviation is
/// the count-weighted spread of the per-sample bin means around it (temporal fluctuation, m/s).
/// Empty bins of a sample contribute nothing.
class ProfileAverage {
 public:
  /// Adds one sample; all samples must have the same origin, width and size (dem::Error otherwise).
  void add(const BinnedProfile& sample);
  std::size_t samples() const { return samples_; }
  /// mean per bin (NaN where never visited); count[k] is the total of grain visits.
  BinnedProfile mean() const;
  /// per-component standard deviation of the sample means per bin (NaN where never visited).
  std::vector<Vec3> stddev() const;

 private:
  double origin_ = 0, width_ = 0;
  std::size_t samples_ = 0;
  std::vector<std::size_t> visits_;
  std::vector<Vec3> mean_, m2_;
};

// ---------------------------------------------------------------------------------------------
// Force histories (paper sec. 2 and 4, obstacle load)

/// A sampled force history: force f[j] (N) at time t[j] (s), times non-decreasing.
struct ForceHistory {
  std::vector<double> t;
  std::vector<Vec3> f;

  void add(double time, const Vec3& force);
  std::size_t size() const { return t.size(); }
  /// f[j] . direction for every sample (N), e.g. the normal load on a face of normal n.
  std::vector<double> component(const Vec3& direction) const;
};

/// Centred moving average over a time window (the smoothing of the experiments, paper fig. 3(a)):
/// out[j] is the arithmetic mean of the samples with |t_i - t[j]| <= window / 2. Near the ends of
/// the record the window is truncated to the samples available (no padding). window <= 0 returns
/// the signal. Throws dem::Error if t and y differ in size.
std::vector<double> moving_average(const std::vector<double>& t, const std::vector<double>& y,
                                   double window);
/// The same on each component of a force history (N).
std::vector<Vec3> moving_average(const ForceHistory& h, double window);

/// Sample mean and population standard deviation of y over the samples with t in [t0, t1].
struct SeriesStats {
  double mean = 0, stddev = 0;
  std::size_t n = 0;
};
SeriesStats stats_over(const std::vector<double>& t, const std::vector<double>& y, double t0,
                       double t1);

/// Relative scatter of a raw signal around its moving average over [t0, t1] (paper fig. 3(a):
/// "about 15 %"): rms(y - avg) / |mean(avg)|, dimensionless. NaN when no sample or mean(avg) == 0.
double relative_scatter(const std::vector<double>& t, const std::vector<double>& y,
                        const std::vector<double>& avg, double t0, double t1);

}  // namespace dem
