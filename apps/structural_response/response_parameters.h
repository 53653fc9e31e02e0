#pragma once
// The structural-response study's parameters: the drag study's canal, flow and measurement entries
// (apps/drag_study/parameters.h, same presets, so the flows are identical) plus three sections of
// its own, all in one deal.II ParameterHandler with documented, range-checked entries:
//   Structure  the elastic plate: material (aluminium | steel | polycarbonate | custom E, nu, rho),
//              FE degree, refinement, Rayleigh damping (geometry: Obstacle/Height, Width,
//              Thickness, Distance from canal end; clamped at its base y = 0)
//   Coupling   sub-cycling n (0: coupling::choose_substeps), wall motion, when the coupling starts
//   Response   the flow window for alpha and Fr, the load bins of the quasi-static reference, the
//              rigid reference (none | run | file)
// Precedence: built-in defaults (= paper preset) < --preset < --prm < --set. The header keeps
// deal.II out (the handler lives in parameters.cpp).
#include <memory>
#include <ostream>
#include <string>

#include "canal_scene.h"
#include "coupling/coupled_solver.h"
#include "structure/parameters.h"

namespace structural_response {

enum class RigidReference { none, run, file };

struct ResponseParams {
  std::string preset = "paper";
  canal::CanalParams scene;      ///< obstacle geometry included (scene.obstacle: rigid runs only)
  // phases (drag_study's entries)
  double deposition_min_time = 0.1, deposition_max_time = 1.0, deposition_ke_ratio = 1e-4;
  double flow_time = 3.0;        ///< s after the gate opens
  // measurements (drag_study's entries)
  double sample_interval = 1e-3, profile_interval = 1e-2, moving_average = 0.05;
  double steady_tolerance = 0.10;
  double window_grains = 8, profile_dy_grains = 0.5, phi_dy_grains = 0.1, profile_height = 0.1;
  // structure (geometry filled from the obstacle entries and the canal)
  std::string material_name = "aluminium";
  structure::Parameters structure;
  // coupling
  int substeps = 0;              ///< 0: choose_substeps
  coupling::WallMotion motion = coupling::WallMotion::predicted;
  double f_max = 0;              ///< Hz, for choose_substeps; 0: ignored
  double start_distance = 0.1;   ///< m: coupling on when a bead is this close upstream of the face
  // response
  double window_ds_over_lo = 3.75;  ///< flow window for alpha and Fr, D_s / l_o
  double load_bin = 0.01;           ///< s, bins of the interface load (quasi-static reference)
  RigidReference rigid = RigidReference::none;
  std::string rigid_summary;        ///< drag_study summary.json (rigid = file)
  // output (drag_study's entries)
  double vtk_interval = 0.05, progress_seconds = 5;
  bool plots = true;
};

class Parameters {
 public:
  Parameters();
  ~Parameters();
  /// "quick" or "paper" (the drag study's presets); throws dem::Error otherwise.
  void apply_preset(const std::string& name);
  /// Reads a .prm file; an unknown entry or a bad value is an error naming the entry.
  void parse_file(const std::string& path);
  /// "Section/Entry=value"; errors name the entry, the value and the allowed pattern.
  void set(const std::string& assignment);
  void print(std::ostream& out) const;
  /// The struct, validated and cross-checked (dem::Error naming the entries).
  ResponseParams get() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The plate's geometry from the obstacle entries and the canal (upstream face at the canal's
/// face_x, base on the canal base y = 0, centred across the canal); call after changing r.scene.
void set_plate_geometry(ResponseParams& r);

/// Material preset by name (aluminium | steel | polycarbonate); throws dem::Error otherwise.
structure::Material material_preset(const std::string& name);

}  // namespace structural_response
