// The sweep over the obstacle's height and shape (study_sweep.h).
#include "study_sweep.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "checkpoint_file.h"
#include "plot_script.h"
#include "study.h"
#include "text_format.h"

#ifndef DRAG_STUDY_PLOT_SCRIPT
#define DRAG_STUDY_PLOT_SCRIPT ""
#endif

namespace drag_study {

namespace fs = std::filesystem;
using apps_text::num;

namespace {

struct Case {
  std::string shape;
  double ratio = 0;
  std::string dir;
  std::vector<std::string> sets;  ///< the entries the case sets over the command line's
};

/// A number of a case's summary (NaN when absent or not a number).
double value(const drag::Summary& s, const std::string& key) {
  for (const auto& [k, v] : s.entries())
    if (k == key) {
      if (const double* d = std::get_if<double>(&v)) return *d;
      break;
    }
  return std::nan("");
}

std::string text_of(const drag::Summary& s, const std::string& key) {
  for (const auto& [k, v] : s.entries())
    if (k == key)
      if (const std::string* t = std::get_if<std::string>(&v)) return *t;
  return "";
}

/// summary.csv: one row per finished case (the columns of docs/drag-study.md, "Sweep").
void write_table(const std::string& path, const std::vector<Case>& cases,
                 const std::vector<drag::Summary>& done) {
  apps_ckpt::atomic_write(path, [&](const std::string& tmp) {
    std::ofstream f(tmp, std::ios::trunc);
    f << "shape,h_o_over_h_top,target_ratio,h_o_m,h_top_m,U_mean_m_s,phi_mean,F_N,F_se_N,Cd,"
         "Cd_ci95,Fr,D_c_over_lo,D_c_detected,tangential_over_normal_load,case,build_commit\n";
    f.precision(10);
    for (std::size_t k = 0; k < done.size(); ++k) {
      const drag::Summary& s = done[k];
      const double h_o = value(s, "h_o_m"), h_top = value(s, "h_top_m");
      const double F = value(s, "steady_force_N"), se = value(s, "steady_force_se_N");
      const double Cd = value(s, "Cd");
      // the load's 95 % interval (block-averaged standard error, normal quantile) carried to C_d,
      // which is proportional to F at the case's own h_top and U
      const double cd_ci = 1.96 * std::abs(Cd) * se / F;
      const double cols[] = {h_o / h_top,
                             cases[k].ratio,
                             h_o,
                             h_top,
                             value(s, "U_mean_m_s"),
                             value(s, "phi_mean"),
                             F,
                             se,
                             Cd,
                             cd_ci,
                             value(s, "Fr"),
                             value(s, "D_c_over_lo"),
                             value(s, "D_c_detected"),
                             value(s, "tangential_over_normal_load")};
      f << cases[k].shape;
      for (double v : cols) {
        f << ',';
        if (std::isfinite(v)) f << v;  // empty where not measurable
      }
      f << ',' << fs::path(cases[k].dir).filename().string() << ',' << text_of(s, "build_commit")
        << '\n';
    }
    f.close();
    if (!f) throw dem::Error("writing '" + tmp + "' failed (disk full?)");
  });
}

}  // namespace

std::string sweep_case_name(const std::string& shape, double ratio) {
  return shape + "_r" + num(ratio, 6);
}

std::string run_sweep(const std::function<void(canal::StudyParameters&)>& apply_sources,
                      const SweepSpec& spec, const std::string& out, bool resume) {
  if (spec.ratios.empty()) throw dem::Error("--ratios: at least one h_o / h_top is needed");
  for (double r : spec.ratios)
    if (!(r > 0) || !std::isfinite(r))
      throw dem::Error("--ratios: " + num(r) + " is not allowed; allowed: h_o / h_top > 0");
  if (!(spec.flow_depth > 0) || !std::isfinite(spec.flow_depth))
    throw dem::Error("--flow-depth = " + num(spec.flow_depth) +
                     " m is not allowed; allowed: the reference h_top (m) > 0");
  if (spec.shapes.empty()) throw dem::Error("--shapes: at least one shape is needed");
  std::map<std::string, int> seen;
  for (const auto& s : spec.shapes) {
    if (s != "frontal" && s != "45deg")
      throw dem::Error("--shapes: '" + s + "' is not allowed; allowed: frontal | 45deg");
    if (seen[s]++) throw dem::Error("--shapes: '" + s + "' is given twice");
  }
  // every case validated before anything runs (or is written)
  std::vector<Case> cases;
  std::string deposit;  // the deposit every case starts from
  bool replay = false;  // every case replays one recorded inflow (Time/Inflow file): no deposit
  for (const auto& shape : spec.shapes)
    for (double r : spec.ratios) {
      Case c;
      c.shape = shape;
      c.ratio = r;
      c.dir = out + "/" + sweep_case_name(shape, r);
      c.sets = {"Obstacle/Shape=" + shape, "Obstacle/Height=" + num(r * spec.flow_depth, 12)};
      canal::StudyParameters q;
      apply_sources(q);
      try {
        for (const auto& a : c.sets) q.set(a);
        const canal::StudyParams p = q.get();
        if (cases.empty()) {
          deposit = p.deposit_file;
          replay = !p.inflow_file.empty();
        }
      } catch (const std::exception& e) {
        throw dem::Error("sweep case " + sweep_case_name(shape, r) + " (h_o = " +
                         num(r * spec.flow_depth) + " m): " + e.what());
      }
      cases.push_back(c);
    }
  fs::create_directories(out);
  const std::string shared = deposit.empty() ? cases[0].dir + "/checkpoint/deposit.ckpt" : deposit;
  std::vector<drag::Summary> done;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    Case& c = cases[k];
    if (!replay && (k > 0 || !deposit.empty())) c.sets.push_back("Time/Deposit file=" + shared);
    canal::StudyParameters q;
    apply_sources(q);
    for (const auto& a : c.sets) q.set(a);
    const canal::StudyParams p = q.get();
    std::ostringstream text;
    q.print(text);
    const bool resume_case = resume && fs::exists(c.dir + "/checkpoint/study.ckpt");
    std::cout << "[drag_study] sweep case " << k + 1 << " of " << cases.size() << ": "
              << sweep_case_name(c.shape, c.ratio) << ", h_o = " << num(p.scene.h_o) << " m"
              << (resume_case ? " (resumed)" : "") << std::endl;
    DragStudy study(p, c.dir, text.str());
    study.run(resume_case);
    done.push_back(study.summary());
    write_table(out + "/summary.csv", cases, done);
  }
  // the plot, with the paper's values (scripts/plot_sweep.py)
  const fs::path script = fs::path(DRAG_STUDY_PLOT_SCRIPT).parent_path() / "plot_sweep.py";
  canal::StudyParameters q;
  apply_sources(q);
  if (q.get().plots) apps_plot::run_script("[drag_study]", script.string(), out, "summary.csv is complete");
  std::cout << "[drag_study] sweep: " << out << "/summary.csv" << std::endl;
  return out + "/summary.csv";
}

}  // namespace drag_study
