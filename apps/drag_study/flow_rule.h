#pragma once
// An independent check of the flow model (drag_study --flow-rule): steady uniform flows of the
// study's grains (Grains section; Contact/Grain-grain, Table 1 of the paper) down a periodic
// rough incline, compared with the flow rule measured for glass beads:
//
//   h_stop(theta) = L (tan theta_2 - tan theta) / (tan theta - tan theta_1)   (arrest thickness)
//   Fr = u / sqrt(g h) = beta h / h_stop(theta) - gamma,   beta = 0.136, gamma = 0
//
// (Pouliquen 1999, Phys. Fluids 11, 542; GDR MiDi 2004), with u the depth-averaged velocity and
// h the flowing thickness. Fr is also reported with g cos(theta) (Forterre & Pouliquen 2003).
//
// The chute: x along the slope, z normal to it, x and y periodic (length x width in mean
// diameters), a base plane at z = 0 under one layer of fixed grains of the same size on a square
// lattice of 1.2 d spacing jittered by up to 0.1 d (holes narrower than a grain); gravity
// g (sin theta, 0, -cos theta). The layer's grains start on a loose lattice above the base.
//
// The protocol (Silbert et al. 2003, Phys. Fluids 15, 1): for each layer height the angle steps
// down through --angles; each stage runs for the stage time from the previous stage's end
// (checkpointed, so a run resumes at the first unfinished stage) and is measured over its
// second half; a layer stops at the first stage where its mass-weighted mean speed falls below
// the arrest speed, and theta_stop(h) is the middle of that angle and the previous one (half the
// step is its uncertainty). Measured per stage:
//   u      = sum m v_x / sum m over the layer's grains;
//   phi(z) = solid fraction in slices of 0.1 d (exact sphere sections), phi_core its mean over
//            [z_b + h/4, z_b + 3h/4], z_b = d the top of the base grains;
//   h      = int_{z_b} phi dz / phi_core (the headline), and h_s, the height above z_b where phi
//            first falls below phi_core / 2 (the sensitivity of the answer to that choice);
//   steady when |u(4th quarter) - u(3rd quarter)| < steady drift x u.
// Fits: theta_1, theta_2, L by least squares in tan theta_stop over the layers whose arrest was
// bracketed (for fixed L the model is linear in tan theta_1, tan theta_2: L by a 1-D search);
// then beta, gamma by linear regression of Fr on h / h_stop over the steady stages with
// theta_1 < theta < theta_2, with 95 % intervals (Student's t, n - 2 degrees of freedom).
#include <string>
#include <vector>

#include "canal_scene.h"

namespace drag_study {

struct FlowRuleSpec {
  std::vector<double> heights_d;    ///< layer heights (mean diameters) at solid fraction 0.58
  std::vector<double> angles_deg;   ///< stage angles, strictly decreasing, in (0, 60)
  double stage_time = 2.0;          ///< s per stage
  double length_d = 20, width_d = 10;  ///< periodic box along x and y (mean diameters)
  double arrest_speed = 1e-3;       ///< arrested below this x sqrt(g d) (mass-weighted mean speed)
  double steady_drift = 0.05;       ///< steady when the quarters' relative drift is below this
  int stop_after_stages = 0;        ///< test hook: stop every layer after this many stages (0: off)
};

/// Checks the spec; throws dem::Error naming the option, the value and what is allowed.
void validate(const FlowRuleSpec& s);

/// One stage of one layer.
struct FlowStage {
  double height_d = 0, angle_deg = 0;
  long grains = 0;
  bool arrested = false, steady = false;
  double u = 0;          ///< m/s, mean over the stage's second half
  double speed = 0;      ///< mass-weighted mean |v| at the stage's end (m/s)
  double h = 0, h_s = 0; ///< m
  double phi_core = 0;
  double drift = 0;      ///< (u_q4 - u_q3) / u
  double fr = 0, fr_cos = 0;  ///< u / sqrt(g h), u / sqrt(g h cos theta)
  double wall_s = 0;     ///< wall time of the stage (s)
};

/// theta_stop of one layer: bracketed when it flowed at one angle and arrested at the next.
struct ArrestResult {
  double height_d = 0;
  double h_d = 0;            ///< the measured h of its last flowing stage (mean diameters)
  double theta_stop_deg = 0, half_width_deg = 0;
  std::string status;        ///< "bracketed", "arrested at the first angle", "flowing at the last angle"
};

/// tan theta_stop(h) = tan theta_1 + (tan theta_2 - tan theta_1) / (1 + h / L), the inverse of
/// h_stop(theta) above.
struct HstopFit {
  /// at least three bracketed layers, L inside (0.01, 1000) d (not at an end of the search: the
  /// data fix it), 0 < theta_1 < theta_2
  bool ok = false;
  double theta1_deg = 0, theta2_deg = 0, L_d = 0;
  double rms_deg = 0;        ///< residual of theta_stop (deg)
};
HstopFit fit_hstop(const std::vector<double>& h_d, const std::vector<double>& theta_stop_deg);
/// h_stop(theta) in mean diameters: +inf at or below theta_1, 0 at or above theta_2.
double hstop_d(const HstopFit& f, double theta_deg);

/// Fr = beta x - gamma by least squares, with 95 % half-widths (Student's t, n - 2 dof);
/// beta_origin: the fit through the origin (gamma = 0).
struct LineFit {
  int n = 0;
  double beta = 0, gamma = 0, beta_ci95 = 0, gamma_ci95 = 0, beta_origin = 0;
};
LineFit fit_flow_rule(const std::vector<double>& x, const std::vector<double>& fr);

/// Runs the check into `out` (flow_rule.csv, h_stop.csv, summary.json, flow_rule.png; per layer
/// h<height>/ with its stage checkpoints). Layers run concurrently, one thread each, as many at
/// once as OpenMP threads. Returns the path of summary.json ("" when stopped by the test hook).
std::string run_flow_rule(const canal::CanalParams& grains, const FlowRuleSpec& spec,
                          const std::string& out, bool resume);

}  // namespace drag_study
