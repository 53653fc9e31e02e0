#pragma once
// The structural-response study: the drag study's canal flow (same scene, same presets, same
// deposition rule) against the elastic plate of structure/, coupled by coupling::CoupledSolver.
//
//   1. deposition behind the closed gate with the plain DEM scene (no obstacle wall: no grain can
//      reach it), gate opened when KE < ratio * sum(m) |g| d_mean (as drag_study);
//   2. flow: plain DEM steps until the first bead is Coupling/Start distance upstream of the
//      plate's face, then coupled intervals (n DEM steps + one Newmark step of H = n dt);
//   3. reduction: steady phase of the contact force (drag::detect_steady_phase), alpha(Fr) at the
//      flow window, peaks, impulse, quasi-static reference (static solve under the steady-phase
//      mean interface load) and the dynamic amplification.
// A rigid case (dem::Box of the plate's geometry, same loop without the structure) is the rigid
// reference. Files: see docs/structural-response.md, "The app".
//
// Checkpoints (every Output/Checkpoint interval wall minutes and once after the loop), per case in
// <case out>/checkpoint/: engine-<step>.ckpt (dem::Simulation), structure-<step>.ckpt (the plate's
// ElasticObstacle::save_state, elastic case only), case.ckpt (parameter text, step, coupler flag,
// coupler state, load bins, the case's samples, peaks and schedules). With resume a case continues
// from them (same parameter text; bitwise identical to an uninterrupted run at the same thread
// count); a finished case goes straight to its reduction.
#include <string>
#include <vector>

#include "response_parameters.h"
#include "results_io.h"

namespace structural_response {

struct CaseResult {
  drag::Summary summary;
  double steady_force = 0;         ///< steady mean x force of all contacts (N)
  double steady_normal_force = 0;  ///< same, normal parts only (drag_study's load)
  double peak_von_mises = 0, max_deflection = 0, peak_factor = 0, peak_force = 0;
  double impulse = 0;              ///< x impulse of the contacts over the flow (N s)
  double steady_t0 = 0, steady_t1 = 0;  ///< the steady window (flow time, s)
  /// the sampled contact force (full and normal x parts) at flow times t, for a comparison over
  /// another case's window
  std::vector<double> t, fx, fn;
  dem::Vec3 peak_location = dem::Vec3::Zero();
  /// ResponseParams::stop_at_step reached: checkpoint written, nothing reduced, the rest is unset
  bool stopped = false;
};

/// One case into `out` (parameters.prm, CSV histories, VTK series, checkpoint/, no summary.json:
/// the caller adds the rigid comparison and writes it). elastic = false: the rigid box reference.
/// resume: continue from out/checkpoint (dem::Error naming the file when there is none, or when
/// the parameter text differs from the checkpoint's).
CaseResult run_case(const ResponseParams& p, const std::string& out, bool elastic,
                    const std::string& prm_text, bool resume = false);

/// Rigid reference (if asked), the coupled case, summary.json, plots. Returns the summary path
/// ("" when a case stopped at ResponseParams::stop_at_step). resume: the first case continues
/// from its checkpoint (it must have one), a later one too if it has one, else it starts afresh
/// (the interruption came before it).
std::string run_study(const ResponseParams& p, const std::string& out, const std::string& prm_text,
                      bool resume = false);

/// The coupled case for each value of `what` ("thickness", m, or "E", Pa); sweep.csv in out.
/// resume as run_study; a stopped case ends the sweep there.
void run_sweep(const ResponseParams& p, const std::string& out, const std::string& prm_text,
               const std::string& what, const std::vector<double>& values, bool resume = false);

/// One-way replay of a recorded interface load history (Coupling/Record loads) on the plate of
/// `p` (response_replay.cpp): `stride` recorded intervals per structure step; parameters.prm,
/// replay_history.csv, structure/ (VTU series) and summary.json in `out`, a checkpoint in
/// out/checkpoint every Output/Checkpoint interval and at the end. Returns the summary's path
/// ("" when stopped at ResponseParams::stop_at_step, the test hook); dem::Error naming the file
/// when the recording cannot be read. resume: continue from out/checkpoint (the same physics
/// entries, recording and stride, or dem::Error saying what differs).
std::string run_replay(const ResponseParams& p, const std::string& recording, unsigned stride,
                       const std::string& out, const std::string& prm_text, bool resume = false);

/// The plate's entries of a summary: material, damping, integrator, E, nu, rho, thickness, degree,
/// refinement, natural frequencies (Hz) and the first mode's damping ratio.
void set_plate_summary(drag::Summary& sum, const ResponseParams& p, const structure::Parameters& sp,
                       const std::vector<double>& modes_hz);

/// A number from a flat summary.json (drag_study's or ours); throws dem::Error naming the file.
double read_summary_number(const std::string& path, const std::string& key);

}  // namespace structural_response
