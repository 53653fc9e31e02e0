#pragma once
// Result files of the drag study: small CSV tables (one header line, comma separated, numbers in
// SI units with 10 significant digits, "nan" where a bin held no grain) and a flat summary.json.
// scripts/plot_drag_study.py reads exactly these files and columns:
//
//   force_history.csv      t_s, F_raw_N, F_avg_N                     (paper fig. 3(a), 6 right)
//   thickness.csv          ds_over_lo, ds_m, h_top_m, h_top_std_m      (fig. 6 bottom left)
//   thickness_history.csv  t_s, then one column h_m_ds<r> per window   (steady-phase check)
//   velocity_profiles.csv  kind, ds_over_lo, y_m, ux_m_s, uy_m_s, uz_m_s, ux_std_m_s, grains
//                          kind = "wall" (lateral wall, fig. 6 top) or "centre" (fig. 8 left)
//   basal_profiles.csv     ds_over_lo, z_m, z_over_lo, ux_m_s, ux_std_m_s, grains    (fig. 7)
//   solid_fraction.csv     ds_over_lo, y_m, phi, phi_std                (fig. 8 right)
//   summary.json           flat {"key": number | string}; NaN and infinities are written as null
//
// Profiles are time averages (dem::ProfileAverage, dem::SliceProfileAverage): y_m / z_m is the bin
// centre (velocity) or the slice altitude (solid fraction); grains is the number of grain visits
// of the bin over all samples. Every writer throws dem::Error naming the path if it cannot write.
#include <string>
#include <type_traits>
#include <utility>
#include <variant>
#include <vector>

#include "dem/measure.h"

namespace drag {

/// Columns of equal length under a header; the generic writer behind the tables below.
void write_columns_csv(const std::string& path, const std::vector<std::string>& header,
                       const std::vector<std::vector<double>>& columns);

/// force_history.csv: the obstacle's normal load, raw and moving-averaged (N), vs time (s).
void write_force_history_csv(const std::string& path, const std::vector<double>& t,
                             const std::vector<double>& raw, const std::vector<double>& avg);

/// One row of thickness.csv: steady-phase flow thickness h_top at a window (m).
struct ThicknessRow {
  double ds_over_lo = 0, ds = 0, h_top = 0, h_top_std = 0;
  double h_top_se = 0;       ///< block-averaged standard error of h_top (m)
  double t0 = 0, t1 = 0;     ///< the window's own plateau (s after the gate)
};
void write_thickness_csv(const std::string& path, const std::vector<ThicknessRow>& rows);

/// thickness_history.csv: h[i][j] is the thickness at window i (D_s/l_o = ds_over_lo[i]) at t[j].
void write_thickness_history_csv(const std::string& path, const std::vector<double>& t,
                                 const std::vector<double>& ds_over_lo,
                                 const std::vector<std::vector<double>>& h);

/// A time-averaged velocity profile and where it was taken.
struct VelocityProfileRecord {
  std::string kind;             ///< "wall", "centre" or "basal"
  double ds_over_lo = 0;
  dem::BinnedProfile mean;      ///< dem::ProfileAverage::mean()
  std::vector<dem::Vec3> stddev;  ///< dem::ProfileAverage::stddev()
};
/// velocity_profiles.csv, one block of rows per record (profiles along y).
void write_velocity_profiles_csv(const std::string& path,
                                 const std::vector<VelocityProfileRecord>& records);
/// basal_profiles.csv (profiles along z; z_over_lo = z / l_o, z from the wall at z = 0).
void write_basal_profiles_csv(const std::string& path, double l_o,
                              const std::vector<VelocityProfileRecord>& records);

/// A time-averaged solid-fraction profile and where it was taken.
struct SolidFractionRecord {
  double ds_over_lo = 0;
  dem::SliceProfile mean;       ///< dem::SliceProfileAverage::mean()
  std::vector<double> stddev;   ///< dem::SliceProfileAverage::stddev()
};
void write_solid_fraction_csv(const std::string& path,
                              const std::vector<SolidFractionRecord>& records);

/// Flat key -> number | string, in insertion order; set() on an existing key replaces its value.
class Summary {
 public:
  using Value = std::variant<double, std::string>;
  template <class T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
  void set(const std::string& key, T value) {
    put(key, static_cast<double>(value));
  }
  void set(const std::string& key, const std::string& value);
  void set(const std::string& key, const char* value) { set(key, std::string(value)); }
  const std::vector<std::pair<std::string, Value>>& entries() const { return entries_; }

 private:
  void put(const std::string& key, Value v);
  std::vector<std::pair<std::string, Value>> entries_;
};

/// The summary as one JSON object, one key per line (strings escaped, non-finite numbers null).
std::string to_json(const Summary& s);
void write_summary_json(const std::string& path, const Summary& s);

}  // namespace drag
