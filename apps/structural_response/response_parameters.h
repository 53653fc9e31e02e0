#pragma once
// The structural-response study's parameters: the drag study's canal, flow and measurement entries
// (apps/common/study_parameters.h, same presets, so the flows are identical) plus three sections of
// its own, all in one deal.II ParameterHandler with documented, range-checked entries:
//   Structure  the elastic plate: material (aluminium | steel | polycarbonate | custom E, nu, rho),
//              FE degree, refinement, Rayleigh damping (geometry: Obstacle/Height, Width,
//              Thickness, Distance from canal end; clamped at its base y = 0)
//   Coupling   sub-cycling n (0: coupling::choose_substeps), wall motion, when the coupling starts
//   Response   the flow window for alpha and Fr, the load bins of the quasi-static reference, the
//              rigid reference (none | run | file)
// Precedence: built-in defaults (= paper preset) < --preset < --prm < --set. The header keeps
// deal.II out (the handler lives in response_parameters.cpp).
#include <memory>
#include <ostream>
#include <string>

#include "canal_scene.h"
#include "coupling/coupled_solver.h"
#include "structure/parameters.h"

namespace structural_response {

enum class RigidReference { none, run, file, only };

struct ResponseParams {
  std::string preset = "paper";
  canal::CanalParams scene;      ///< obstacle geometry included (scene.obstacle: rigid runs only)
  // phases (drag_study's entries)
  double deposition_min_time = 0.1, deposition_max_time = 1.0, deposition_ke_ratio = 1e-4;
  double flow_time = 3.0;        ///< s after the gate opens
  /// Time/Deposit file: a settled deposit to start from (a drag_study or structural_response
  /// run's checkpoint/deposit.ckpt of the same canal and grains); empty: the case settles its tank
  std::string deposit_file;
  // measurements (drag_study's entries)
  double sample_interval = 1e-3, profile_interval = 1e-2, moving_average = 0.05;
  double steady_tolerance = 0.10;
  double window_grains = 8, profile_dy_grains = 0.5, phi_dy_grains = 0.1, profile_height = 0.1;
  // structure (geometry filled from the obstacle entries and the canal)
  std::string material_name = "aluminium";
  structure::Parameters structure;
  /// Structure/Damping ratio: zeta of the first bending mode, stiffness-proportional
  /// (structure.rayleigh_stiffness = 2 zeta / omega_1, set by set_plate_geometry)
  double damping_ratio = 0.005;
  /// Structure/Yield strength f_y (Pa) of the utilisation figures (the preset's when the entry
  /// is 0; 0 for a custom material without a value: no utilisation)
  double yield_strength = 240e6;
  // coupling
  int substeps = 0;              ///< 0: choose_substeps
  coupling::WallMotion motion = coupling::WallMotion::trial_step;
  int trial_load_order = 2;      ///< Coupling/Trial load: 0 held, 1 extrapolated, 2 quadratic
  double f_max = 0;              ///< Hz, for choose_substeps; 0: ignored
  double start_distance = 0.1;   ///< m: coupling on when a bead is this close upstream of the face
  bool record_loads = false;     ///< Coupling/Record loads: <case>/interface_loads.bin
  // response
  double window_ds_over_lo = 3.75;  ///< flow window for alpha and Fr, D_s / l_o
  double load_bin = 0.01;           ///< s, bins of the interface load (quasi-static reference)
  RigidReference rigid = RigidReference::none;
  std::string rigid_summary;        ///< drag_study summary.json (rigid = file)
  bool rigid_mesh = false;          ///< Response/Rigid obstacle = mesh (else box)
  double rigid_offset = 0;          ///< Response/Rigid offset (m along x), mesh only
  // output (drag_study's entries)
  double vtk_interval = 0.05, progress_seconds = 5;
  bool plots = true;
  double checkpoint_minutes = 10;   ///< Output/Checkpoint interval: wall minutes, 0: only the final
  /// Test hook, no parameter entry (0: off): a case stops as soon as the engine's step count
  /// reaches this value, writes its checkpoint and returns CaseResult::stopped without reduction
  /// (an interruption that --resume continues).
  long stop_at_step = 0;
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
/// f_y of a material preset (Pa): aluminium EN AW-6061 T6 240 MPa (EN 1999-1-1, 0.2 % proof
/// strength f_o), steel S235 235 MPa (EN 1993-1-1), polycarbonate 60 MPa (tensile yield); 0 for
/// custom.
double preset_yield_strength(const std::string& material_name);

/// face_x, base on the canal base y = 0, centred across the canal), and, when damping_ratio > 0,
/// its stiffness-proportional damping; call after changing r.scene or the material.
void set_plate_geometry(ResponseParams& r);

/// First bending frequency (rad/s) of a plate of thickness t and height h clamped at its base,
/// Euler-Bernoulli cantilever: omega_1 = 1.8751^2 sqrt(E t^2 / (12 rho)) / h^2 (the 4 x 4 cm x
/// 5 mm aluminium plate: 2.57 kHz; the FE model's first mode is within a few per cent).
double cantilever_first_frequency(double E, double rho, double t, double h);

/// Material preset by name (aluminium | steel | polycarbonate); throws dem::Error otherwise.
structure::Material material_preset(const std::string& name);

}  // namespace structural_response
