// The structural-response study over its cases: the rigid reference (run or read from a
// drag_study summary), the coupled case, summary.json with the rigid comparison, the plots, and
// the design sweep over the plate's thickness or E. One case: response_case.h.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <regex>
#include <sstream>

#include "dem/measure.h"
#include "plot_script.h"
#include "response_case.h"
#include "results_io.h"
#include "text_format.h"

#ifndef STRUCTURAL_RESPONSE_PLOT_SCRIPT
#define STRUCTURAL_RESPONSE_PLOT_SCRIPT ""
#endif

namespace structural_response {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using apps_text::num;

}  // namespace

CaseResult run_case(const ResponseParams& p, const std::string& out, bool elastic,
                    const std::string& prm_text, bool resume) {
  return ResponseCase(p, out, elastic, prm_text, resume).run();
}

double read_summary_number(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  if (!in) throw dem::Error("cannot read summary '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::regex re("\"" + key + "\"\\s*:\\s*([-+0-9.eE]+|null)");
  std::smatch m;
  const std::string text = ss.str();
  if (!std::regex_search(text, m, re))
    throw dem::Error("summary '" + path + "' has no number '" + key + "'");
  return m[1] == "null" ? kNaN : std::stod(m[1]);
}

namespace {

struct RigidRef {
  double normal = kNaN, full = kNaN;  ///< steady normal and full forces (N), NaN when none
  double t0 = kNaN, t1 = kNaN;        ///< its steady window (flow time, s), NaN for a file
  std::string source = "none";
  bool stopped = false;               ///< the rigid case stopped (ResponseParams::stop_at_step)
};

// The elastic case against the rigid one. A run reference is compared over ITS steady window
// for both cases (a paired comparison: two windows picked from each run's own noise would add
// their difference to the answer, and the quick preset's surge is never steady); a file
// reference has only its number, compared with the elastic case's own window. Returns
// rigid_limit_force_rel_diff.
double set_rigid(drag::Summary& sum, const CaseResult& r, const RigidRef& rr) {
  double normal = r.steady_normal_force, full = r.steady_force;
  if (std::isfinite(rr.t0) && !r.t.empty()) {
    normal = dem::stats_over(r.t, r.fn, rr.t0, rr.t1).mean;
    full = dem::stats_over(r.t, r.fx, rr.t0, rr.t1).mean;
    sum.set("rigid_limit_window_t0_s", rr.t0);
    sum.set("rigid_limit_window_t1_s", rr.t1);
    sum.set("rigid_limit_elastic_normal_force_N", normal);
  }
  sum.set("rigid_reference", rr.source);
  sum.set("rigid_steady_normal_force_N", rr.normal);
  sum.set("rigid_steady_force_N", rr.full);
  const double rel = rr.normal != 0 ? (normal - rr.normal) / rr.normal : kNaN;
  sum.set("rigid_limit_force_rel_diff", rel);
  sum.set("rigid_limit_full_force_rel_diff",
          std::isfinite(rr.full) && rr.full != 0 ? (full - rr.full) / rr.full : kNaN);
  return rel;
}

// Under --resume every case continues from its checkpoint. The first case of a study or sweep
// must have one (run_case names the missing file); a later case without one was not reached
// before the interruption and starts from the beginning.
bool resume_case(bool resume, bool first, const std::string& dir) {
  if (!resume || first) return resume;
  if (fs::exists(dir + "/checkpoint/case.ckpt")) return true;
  std::cout << "[structural_response] --resume: no checkpoint in " << dir
            << " (not reached before the interruption): this case starts from the beginning"
            << std::endl;
  return false;
}

// With a rigid reference run and no Time/Deposit file, the later cases start from the rigid
// case's deposit: one deposition for the study, and the comparison paired on one packing.
ResponseParams shared_deposit(const ResponseParams& p, const std::string& out) {
  ResponseParams q = p;
  if (q.deposit_file.empty() && p.rigid == RigidReference::run)
    q.deposit_file = out + "/rigid_reference/checkpoint/deposit.ckpt";
  return q;
}

// The rigid reference; its run (Rigid reference = run) is the first case of a study or sweep.
RigidRef rigid_reference(const ResponseParams& p, const std::string& out,
                         const std::string& prm_text, bool resume) {
  RigidRef rr;
  if (p.rigid == RigidReference::run) {
    const std::string dir = out + "/rigid_reference";
    const CaseResult r = run_case(p, dir, false, prm_text, resume);
    rr.source = "run (rigid_reference/ in the output folder)";
    rr.stopped = r.stopped;
    if (r.stopped) return rr;
    drag::write_summary_json(dir + "/summary.json", r.summary);
    rr.normal = r.steady_normal_force, rr.full = r.steady_force;
    rr.t0 = r.steady_t0, rr.t1 = r.steady_t1;
  } else if (p.rigid == RigidReference::file) {
    rr.source = "file " + p.rigid_summary;
    rr.normal = read_summary_number(p.rigid_summary, "steady_force_N");
  }
  return rr;
}

void plots(const ResponseParams& p, const std::string& out) {
  if (p.plots) apps_plot::run_script("[structural_response]", STRUCTURAL_RESPONSE_PLOT_SCRIPT, out);
}

}  // namespace

std::string run_study(const ResponseParams& p, const std::string& out, const std::string& prm_text,
                      bool resume) {
  if (p.rigid == RigidReference::only) {
    const CaseResult r = run_case(p, out, false, prm_text, resume);
    if (r.stopped) return "";
    drag::write_summary_json(out + "/summary.json", r.summary);
    return out + "/summary.json";
  }
  const RigidRef rr = rigid_reference(p, out, prm_text, resume);
  if (rr.stopped) return "";
  CaseResult r = run_case(shared_deposit(p, out), out, true, prm_text,
                          resume_case(resume, p.rigid != RigidReference::run, out));
  if (r.stopped) return "";
  set_rigid(r.summary, r, rr);
  drag::write_summary_json(out + "/summary.json", r.summary);
  plots(p, out);
  return out + "/summary.json";
}

void run_sweep(const ResponseParams& p, const std::string& out, const std::string& prm_text,
               const std::string& what, const std::vector<double>& values, bool resume) {
  if (what != "thickness" && what != "E")
    throw dem::Error("--sweep '" + what + "' is unknown; allowed: thickness | E");
  if (values.empty()) throw dem::Error("--sweep needs --values v1,v2,...");
  if (p.rigid == RigidReference::only)
    throw dem::Error("--sweep with Response/Rigid reference = only: the rigid case has no plate "
                     "to sweep; allowed: none | run | file");
  std::vector<ResponseParams> cases;
  for (double v : values) {
    ResponseParams q = p;
    if (what == "thickness") {
      if (!(v > 0) || v >= q.scene.face_from_end)
        throw dem::Error("--values: thickness " + num(v) + " m must be in (0, Obstacle/Distance "
                         "from canal end = " + num(q.scene.face_from_end) + " m)");
      q.scene.thickness = v;
      set_plate_geometry(q);
    } else {
      q.structure.material.youngs_modulus = v;
      q.material_name = "custom";
      set_plate_geometry(q);  // the damping follows omega_1
    }
    try {
      structure::validate(q.structure);
    } catch (const std::invalid_argument& e) {
      throw dem::Error("--values " + num(v) + ": " + e.what());
    }
    cases.push_back(q);
  }
  fs::create_directories(out);
  const RigidRef rr = rigid_reference(p, out, prm_text, resume);
  if (rr.stopped) return;
  std::vector<std::vector<double>> col(12);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string dir = out + "/sweep/" + what + "_" + num(values[k], 6);
    const std::string text = prm_text + "\n# sweep: " + what + " = " + num(values[k], 10) + "\n";
    const bool first = k == 0 && p.rigid != RigidReference::run;
    CaseResult r = run_case(shared_deposit(cases[k], out), dir, true, text, resume_case(resume, first, dir));
    if (r.stopped) return;
    const double rel = set_rigid(r.summary, r, rr);
    drag::write_summary_json(dir + "/summary.json", r.summary);
    const double v[12] = {values[k], r.peak_von_mises, r.peak_location.x(), r.peak_location.y(),
                          r.peak_location.z(), r.max_deflection, r.peak_factor,
                          r.steady_force, r.steady_normal_force, r.peak_force, r.impulse,
                          rel};
    for (int q = 0; q < 12; ++q) col[q].push_back(v[q]);
    drag::write_columns_csv(out + "/sweep.csv",  // rewritten after every case
                            {what == "E" ? "E_Pa" : "thickness_m", "peak_von_mises_Pa",
                             "peak_x_m", "peak_y_m", "peak_z_m", "max_deflection_m",
                             "peak_factor", "steady_force_N", "steady_normal_force_N",
                             "peak_force_N", "impulse_x_N_s", "rigid_limit_force_rel_diff"},
                            col);
  }
  std::cout << "[structural_response] sweep over " << what << ": " << out << "/sweep.csv"
            << std::endl;
}

}  // namespace structural_response
