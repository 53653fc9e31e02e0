#pragma once
// The particular rules of Favier et al. 2009 (J. Stat. Mech. P06012) on top of dem/measure.h:
// where the measurement windows sit, which part of a history is "steady", where the obstacle's
// influence zone starts (D_c), and the dimensionless numbers Cd (eq. 8), Fr (eq. 2) and the
// designers' pressure coefficient alpha. SI units throughout.
//
// Canal frame: x along the slope pointing downstream, y normal to the base (base at y = 0), z
// across the width (walls at z = 0 and z = W). Distances D_s are measured upstream from the
// obstacle's upstream face at x = x_face, so a window at D_s is centred on x = x_face - D_s.
#include <cstddef>
#include <optional>
#include <vector>

#include "dem/measure.h"

namespace drag {

// ---------------------------------------------------------------------------------------------
// Measurement windows (paper sec. 2 and 4)

/// The paper's camera positions D_s / l_o = 2.5, 5, 7.5, 10, 12.5.
std::vector<double> paper_ds_over_lo();

/// A measurement window at distance ds (m) upstream of the obstacle's face.
struct MeasurementWindow {
  double ds_over_lo = 0;  ///< D_s / l_o
  double ds = 0;          ///< D_s (m)
  dem::Window window;
};

/// Square window of side `side` (m) in the (x, z) plane centred on x = x_face - ds, z = z_centre.
/// The paper's window is "about 8 x 8 grains": side = 8 mean diameters (8 * 2 * 2.466 mm = 39 mm).
MeasurementWindow window_at(double ds, double l_o, double x_face, double z_centre, double side);

/// The windows at ds_over_lo[i] * l_o upstream of x_face, centred on z_centre (centre line W/2).
std::vector<MeasurementWindow> measurement_windows(const std::vector<double>& ds_over_lo,
                                                   double l_o, double x_face, double z_centre,
                                                   double side);

// ---------------------------------------------------------------------------------------------
// Steady phase of a history (paper sec. 2 and 4: "the central part ... nearly constant during
// three fifths of the history")

struct SteadyPhaseOptions {
  double smoothing_window = 0.0;  ///< moving-average window (s) applied before the test; 0: none
  double tolerance = 0.10;        ///< allowed |avg - median| / |median| inside the steady phase
  double active_fraction = 0.2;   ///< the flow is "active" where avg >= this fraction of max(avg)
  double min_fraction = 0.3;      ///< shortest accepted steady phase, as a fraction of the active
                                  ///< duration; shorter runs fall back to the central 3/5
};

struct SteadyPhase {
  double t0 = 0, t1 = 0;         ///< the steady interval (s)
  double level = 0;              ///< median of the smoothed signal over [t0, t1]
  bool fallback = false;         ///< true when the central 3/5 of the active flow was used
};

/// Steady phase of a signal y(t) (a thickness or a load history):
///  1. smooth y with the centred moving average (dem::moving_average);
///  2. active flow: from the first to the last sample where avg >= active_fraction * max(avg);
///  3. level = median of avg over the active flow; the steady phase is the longest run of
///     consecutive samples with |avg - level| <= tolerance * |level|; the level is then
///     re-estimated as the median over that run and step 3 repeated (twice at most), which removes
///     the bias of long ramps on the first median;
///  4. if the run lasts less than min_fraction of the active duration, the phase is the central
///     3/5 of the active flow ([t_a + D/5, t_b - D/5], the paper's proportion), fallback = true.
/// NaN samples (no grain in the window yet) count as 0. Throws dem::Error for fewer than 3
/// samples, mismatched sizes or a signal never positive.
SteadyPhase detect_steady_phase(const std::vector<double>& t, const std::vector<double>& y,
                                const SteadyPhaseOptions& opt = {});

/// The paper's proportion read literally: the central 3/5 of the active flow of y(t) (steps 1, 2
/// and 4 of detect_steady_phase, without the search for a run near a level): each thickness
/// window's own plateau. level = median of the smoothed signal over it; fallback = false.
SteadyPhase central_three_fifths(const std::vector<double>& t, const std::vector<double>& y,
                                 const SteadyPhaseOptions& opt = {});

/// Mean of a time series and its standard error allowing for autocorrelation, by block averaging
/// (Flyvbjerg and Petersen 1989): the series is cut into blocks of 1, 2, 4, ... samples; at each
/// level the standard error is std(block means) / sqrt(n_blocks - 1); it grows with the block
/// length until the blocks are longer than the correlation time, then levels off. se is the
/// largest value over the levels that keep at least min_blocks blocks (a conservative plateau
/// reading); se_naive is level 0's (the error if the samples were independent). NaN samples are
/// skipped. Throws dem::Error for fewer than 2 * min_blocks finite samples.
struct BlockError {
  double mean = 0, se = 0, se_naive = 0;
  std::size_t n = 0;           ///< finite samples
  std::size_t block_size = 1;  ///< samples per block at the level that gave se
};
BlockError block_average(const std::vector<double>& y, std::size_t min_blocks = 8);

// ---------------------------------------------------------------------------------------------
// Influence zone (paper sec. 5.1, D_c = 3.75 l_o)

struct InfluenceZoneOptions {
  double drop = 0.05;              ///< relative velocity drop that marks the influence zone
  double plateau_from = 0.5;       ///< the undisturbed flow is read from the points whose
                                   ///< distance is >= plateau_from * the largest distance
  /// true: the undisturbed velocity is a robust (Theil-Sen) line u_ref(d) = a + b d through those
  /// far points, extrapolated towards the obstacle (the flow still accelerates down the slope, so a
  /// flat plateau from the far, slower points would place D_c too close); false: a flat plateau,
  /// the median of the far points.
  bool follow_trend = true;
};

/// Upstream border D_c (in the units of `distance`, m) of the obstacle's influence zone, from the
/// centre-line velocity u(d) at distances d upstream of the obstacle:
///  the undisturbed velocity U(d) comes from the far points (d >= plateau_from * d_max): their
///  Theil-Sen line (follow_trend) or their median; threshold u*(d) = (1-drop) U(d);
///  walking from the obstacle outward (increasing d), D_c is where u first climbs back above u*,
///  linearly interpolated between the last point below and the first point at or above it.
///  Dips of the far flow below u* are thus ignored. Empty if the nearest point is already at or
///  above u* (no slowing measured) or if u never climbs back above u* (no plateau).
/// The points need not be sorted. Throws dem::Error for fewer than 3 points or mismatched sizes.
std::optional<double> detect_influence_zone(const std::vector<double>& distance,
                                            const std::vector<double>& velocity,
                                            const InfluenceZoneOptions& opt = {});

/// The paper's rule for D_c (sec. 5.1, fig. 7): "the flow starts to slow down in the central part
/// of the [basal lateral velocity profiles] when D_s/l_o < 3.75". The central part of a basal
/// lateral profile u_x(z) is the band in front of the obstacle, |z - z_centre| < l_o / 2; its
/// flanks are the rest of the width minus wall_margin at each wall (where the walls slow the
/// flow whatever the obstacle does). The shape index of a profile is
///   S = mean u_x over the central bins / mean u_x over the flank bins
/// (bins weighted by their grain counts). Upstream of the influence zone S keeps the value of the
/// undisturbed flow, S_ref (the profiles far upstream, e.g. D_s >= 7.5 l_o); the obstacle lowers S
/// as the windows near it.
double basal_shape_index(const dem::BinnedProfile& p, double z_centre, double l_o, double width,
                         double wall_margin);

/// D_c from the shape indices S(d) at distances d (m) upstream and the undisturbed S_ref: walking
/// from the farthest window toward the obstacle, the first window where S < (1 - drop) S_ref
/// marks the slowing; D_c is interpolated linearly between it and the window before it (the
/// last one at or above the threshold). Empty when no window is below the threshold (no slowing
/// measured) or the farthest one already is (the zone reaches past the windows). Points need not
/// be sorted; NaN points are skipped. Throws dem::Error for fewer than 2 finite points,
/// mismatched sizes or S_ref <= 0.
std::optional<double> influence_zone_from_shape(const std::vector<double>& distance,
                                                const std::vector<double>& shape, double s_ref,
                                                double drop);

// ---------------------------------------------------------------------------------------------
// Dimensionless numbers

/// Reference height of eq. (8): h_ref = min(h_top, h_o) (m).
double reference_height(double h_top, double h_o);

/// Drag coefficient, eq. (8): Cd = F_d / (0.5 rho_glass <Phi> <U_x>^2 A), A = l_o h_ref.
/// F_d (N), rho_glass (kg/m^3), <Phi> (-), <U_x> (m/s), l_o and h_ref (m). Throws dem::Error on a
/// non-positive denominator.
double drag_coefficient(double force, double rho_glass, double phi_mean, double ux_mean,
                        double l_o, double h_ref);

/// Gravity component normal to a base inclined slope_deg from horizontal: g cos(slope) (m/s^2).
double normal_gravity(double g = 9.81, double slope_deg = 43.0);

/// Froude number, eq. (2): Fr = U_x / sqrt(g h_f), "where g is the gravity constant" (the
/// paper's words): g = 9.81 m/s^2 by default. U_x (m/s), h_f (m). The hydraulic convention for
/// flows on slopes uses the normal component instead: pass g = normal_gravity(9.81, slope), which
/// raises Fr by 1/sqrt(cos slope) (17 % at 43 deg).
double froude_number(double ux, double h_f, double g = 9.81);

/// Designers' pressure coefficient alpha = F / (rho v^2 h w) (dimensionless), with rho the flow's
/// bulk density (rho_glass <Phi>, kg/m^3), v its velocity (m/s), h the loaded height and w the
/// obstacle width (m). With h = h_ref and w = l_o it equals Cd / 2.
double pressure_coefficient(double force, double rho, double v, double h, double w);

/// Full-scale empirical law of Thibert et al. 2008 (paper ref. [2]): Cd = 10.8 Fr^-1.3,
/// for 0.8 < Fr < 6 (1.18 at Fr = 5.5).
double thibert_drag_coefficient(double froude);

}  // namespace drag
