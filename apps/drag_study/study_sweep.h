#pragma once
// The drag study's sweep over the obstacle (Favier et al. 2009, fig. 9: C_d against h_o / h_top for
// the frontal and the 45 deg obstacle). Each case is a drag study of its own in
// <out>/<shape>_r<ratio>/ with Obstacle/Shape = shape and Obstacle/Height = ratio x the reference
// flow depth; all cases start from one settled deposit (Time/Deposit file, or the first case's
// checkpoint/deposit.ckpt when that is empty), the obstacle placed by the engine's explicit wall
// replacement (dem::Simulation::load_checkpoint(path, {"obstacle"})); or, with Time/Inflow file,
// every case replays that one recorded inflow into its short canal (no tank, no deposit). After
// every case
// <out>/summary.csv is rewritten (one row per finished case, h_o / h_top at the ratio measured in
// that case), and at the end scripts/plot_sweep.py draws <out>/cd_vs_ho_htop.png. With resume
// every case that has a checkpoint continues from it (a finished one goes straight to its
// reduction), the others start.
#include <functional>
#include <string>
#include <vector>

#include "study_parameters.h"

namespace drag_study {

struct SweepSpec {
  std::vector<double> ratios;       ///< target h_o / h_ref, > 0
  double flow_depth = 0;            ///< h_ref (m), the calibrated flow's h_top
  std::vector<std::string> shapes;  ///< "frontal" | "45deg"
};

/// The case folder name: "<shape>_r<ratio>" (e.g. frontal_r1.5).
std::string sweep_case_name(const std::string& shape, double ratio);

/// Runs the sweep. apply_sources applies the command line's parameter sources (preset, file,
/// --set) to a fresh parameter object; every case's parameters are validated before the first
/// case starts. Returns the path of summary.csv.
std::string run_sweep(const std::function<void(canal::StudyParameters&)>& apply_sources,
                      const SweepSpec& spec, const std::string& out, bool resume);

}  // namespace drag_study
