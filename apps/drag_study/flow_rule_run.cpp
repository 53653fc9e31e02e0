// The flow-rule check over its layers (flow_rule.h): the spec's checks, the layers (one OpenMP
// thread each), theta_stop per layer, the fits, and the files (flow_rule.csv, h_stop.csv,
// summary.json, the plot).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <numeric>
#include <sstream>

#include "build_info.h"
#include "checkpoint_file.h"
#include "flow_rule_layer.h"
#include "plot_script.h"
#include "results_io.h"
#include "text_format.h"

#ifndef FLOW_RULE_PLOT_SCRIPT
#define FLOW_RULE_PLOT_SCRIPT ""
#endif

namespace drag_study {

namespace fs = std::filesystem;
using apps_text::num;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kBetaPouliquen = 0.136;  // Pouliquen 1999, glass beads; GDR MiDi 2004

const std::vector<std::string> kColumns = {
    "height_d", "angle_deg", "grains", "arrested", "steady", "u_m_s", "speed_m_s", "h_m", "h_s_m",
    "phi_core", "drift", "Fr", "Fr_g_cos_theta", "wall_s"};

[[noreturn]] void bad(const std::string& option, const std::string& value, const std::string& allowed) {
  throw dem::Error(option + " = " + value + " is not allowed; " + allowed);
}

std::string list(const std::vector<double>& v) {
  std::string s;
  for (std::size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + num(v[k], 10);
  return s;
}

std::string layer_dir(const std::string& out, double height_d) { return out + "/h" + num(height_d, 10); }

// What a resumed run must share with the run it continues.
std::string spec_text(const canal::CanalParams& p, const FlowRuleSpec& s) {
  std::ostringstream o;
  o.precision(17);
  o << "heights_d " << list(s.heights_d) << "\nangles_deg " << list(s.angles_deg) << "\nstage_time "
    << s.stage_time << "\nbox_d " << s.length_d << " " << s.width_d << "\narrest_speed " << s.arrest_speed
    << "\nradius " << p.radius << " scatter " << p.radius_scatter << " density " << p.density
    << " seed " << p.seed << " lattice " << p.lattice_spacing << " jitter " << p.jitter
    << "\ngrain_grain " << p.grain_grain.kn1 << " " << p.grain_grain.en << " " << p.grain_grain.ks1
    << " " << p.grain_grain.phi_deg << "\nlaw " << int(p.normal_law) << " local " << p.derive_from_local
    << " E " << p.E_grain << " nu " << p.nu_grain << "\ndt_fraction " << p.dt_fraction << " skin "
    << p.skin << "\n";
  return o.str();
}

struct Reduced {
  std::vector<ArrestResult> arrests;
  HstopFit hstop;
  LineFit rule;
  std::vector<double> x, fr;  ///< the fitted points
};

// theta_stop of each layer, the arrest law, and the flow rule; use_hs: h_s instead of h;
// use_cos: Fr with g cos theta.
Reduced reduce(const std::vector<std::vector<FlowStage>>& layers, double d, bool use_hs, bool use_cos) {
  Reduced r;
  std::vector<double> hb, tb;
  for (const auto& L : layers) {
    if (L.empty()) continue;
    ArrestResult a;
    a.height_d = L.front().height_d;
    if (!L.back().arrested) {
      a.status = "flowing at the last angle";
      a.h_d = (use_hs ? L.back().h_s : L.back().h) / d;
      a.theta_stop_deg = a.half_width_deg = kNaN;
    } else if (L.size() == 1) {
      a.status = "arrested at the first angle";
      a.h_d = (use_hs ? L.back().h_s : L.back().h) / d;
      a.theta_stop_deg = a.half_width_deg = kNaN;
    } else {
      const FlowStage& f = L[L.size() - 2];
      a.status = "bracketed";
      a.h_d = (use_hs ? f.h_s : f.h) / d;
      a.theta_stop_deg = 0.5 * (f.angle_deg + L.back().angle_deg);
      a.half_width_deg = 0.5 * std::abs(f.angle_deg - L.back().angle_deg);
      hb.push_back(a.h_d), tb.push_back(a.theta_stop_deg);
    }
    r.arrests.push_back(a);
  }
  r.hstop = fit_hstop(hb, tb);
  for (const auto& L : layers)
    for (const FlowStage& s : L) {
      if (!s.steady || !r.hstop.ok) continue;
      const double hs = hstop_d(r.hstop, s.angle_deg);
      if (!(hs > 0) || !std::isfinite(hs)) continue;
      const double h = use_hs ? s.h_s : s.h;
      const double fr = use_cos ? s.u / std::sqrt(9.81 * h * std::cos(s.angle_deg * M_PI / 180))
                                : s.u / std::sqrt(9.81 * h);
      r.x.push_back(h / d / hs), r.fr.push_back(fr);
    }
  r.rule = fit_flow_rule(r.x, r.fr);
  return r;
}

}  // namespace

void validate(const FlowRuleSpec& s) {
  if (s.heights_d.empty()) bad("--heights", "(empty)", "give at least one layer height");
  for (double h : s.heights_d)
    if (!(h >= 1 && h <= 200)) bad("--heights", num(h), "each height must be in [1, 200] mean diameters");
  if (s.angles_deg.empty()) bad("--angles", "(empty)", "give at least one angle");
  for (std::size_t k = 0; k < s.angles_deg.size(); ++k) {
    if (!(s.angles_deg[k] > 0 && s.angles_deg[k] < 60))
      bad("--angles", num(s.angles_deg[k]), "each angle must be in (0, 60) deg");
    if (k > 0 && !(s.angles_deg[k] < s.angles_deg[k - 1]))
      bad("--angles", list(s.angles_deg), "the angles must decrease strictly (the layer steps down)");
  }
  if (!(s.stage_time > 0 && s.stage_time <= 100))
    bad("--stage-time", num(s.stage_time), "it must be in (0, 100] s");
  if (!(s.length_d >= 4 && s.length_d <= 500) || !(s.width_d >= 4 && s.width_d <= 500))
    bad("--box", num(s.length_d) + "," + num(s.width_d), "length and width must be in [4, 500] mean diameters");
  if (!(s.arrest_speed > 0 && s.arrest_speed < 1))
    bad("arrest speed", num(s.arrest_speed), "it must be in (0, 1) x sqrt(g d)");
}

void write_stages_csv(const std::string& path, const std::vector<FlowStage>& v) {
  std::vector<std::vector<double>> c(kColumns.size());
  for (const FlowStage& s : v) {
    const double row[] = {s.height_d, s.angle_deg, double(s.grains), double(s.arrested), double(s.steady),
                          s.u, s.speed, s.h, s.h_s, s.phi_core, s.drift, s.fr, s.fr_cos, s.wall_s};
    for (std::size_t k = 0; k < kColumns.size(); ++k) c[k].push_back(row[k]);
  }
  apps_ckpt::atomic_write(path, [&](const std::string& tmp) { drag::write_columns_csv(tmp, kColumns, c); });
}

std::vector<FlowStage> read_stages_csv(const std::string& path) {
  std::vector<FlowStage> v;
  std::ifstream in(path);
  if (!in) return v;
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> x;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) x.push_back(item == "nan" ? kNaN : std::strtod(item.c_str(), nullptr));
    if (x.size() != kColumns.size())
      throw dem::Error("'" + path + "': a row has " + std::to_string(x.size()) + " fields, expected " +
                       std::to_string(kColumns.size()) + " (a file of another version?)");
    FlowStage s;
    s.height_d = x[0], s.angle_deg = x[1], s.grains = long(x[2]), s.arrested = x[3] != 0;
    s.steady = x[4] != 0, s.u = x[5], s.speed = x[6], s.h = x[7], s.h_s = x[8], s.phi_core = x[9];
    s.drift = x[10], s.fr = x[11], s.fr_cos = x[12], s.wall_s = x[13];
    v.push_back(s);
  }
  return v;
}

std::string run_flow_rule(const canal::CanalParams& p, const FlowRuleSpec& spec, const std::string& out,
                          bool resume) {
  validate(spec);
  fs::create_directories(out);
  const std::string text = spec_text(p, spec), spec_path = out + "/flow_rule_spec.txt";
  if (resume) {
    std::ifstream in(spec_path);
    if (!in) throw dem::Error("--resume: no '" + spec_path + "' (no flow-rule run to continue there)");
    std::stringstream ss;
    ss << in.rdbuf();
    if (ss.str() != text)
      throw dem::Error("--resume: the flow-rule run in '" + out + "' was started with other settings:\n" +
                       ss.str() + "this run has:\n" + text + "(use the same options, or another --output)");
  }
  apps_ckpt::write_text(spec_path, text);
  const double d = 2 * p.radius;
  // the tallest layers first (the longest), one thread each
  std::vector<std::size_t> order(spec.heights_d.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return spec.heights_d[a] > spec.heights_d[b]; });
  std::vector<std::vector<FlowStage>> layers(order.size());
  std::vector<std::exception_ptr> errors(order.size());
  std::mutex print;
  const auto wall0 = std::chrono::steady_clock::now();
  std::cout << "[flow_rule] " << spec.heights_d.size() << " layers (" << list(spec.heights_d)
            << " d) down " << list(spec.angles_deg) << " deg, " << num(spec.stage_time)
            << " s per stage, box " << num(spec.length_d) << " x " << num(spec.width_d) << " d; "
            << omp_get_max_threads() << " layers at once" << std::endl;
#pragma omp parallel for schedule(dynamic, 1)
  for (std::size_t q = 0; q < order.size(); ++q) {
    omp_set_num_threads(1);  // the engine's own loops run on this thread only
    const std::size_t i = order[q];
    try {
      const std::string dir = layer_dir(out, spec.heights_d[i]);
      std::vector<FlowStage> done = resume ? read_stages_csv(dir + "/stages.csv") : std::vector<FlowStage>{};
      for (std::size_t k = 0; k < done.size(); ++k)
        if (k >= spec.angles_deg.size() || done[k].angle_deg != spec.angles_deg[k])
          throw dem::Error("--resume: '" + dir + "/stages.csv' does not follow the angles " +
                           list(spec.angles_deg));
      layers[i] = run_layer(p, spec, spec.heights_d[i], dir, std::move(done), print);
    } catch (...) {
      errors[i] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  if (spec.stop_after_stages > 0) return "";

  std::vector<FlowStage> all;
  for (const auto& L : layers) all.insert(all.end(), L.begin(), L.end());
  write_stages_csv(out + "/flow_rule.csv", all);
  const Reduced r = reduce(layers, d, false, false), rs = reduce(layers, d, true, false),
                rc = reduce(layers, d, false, true);
  {
    std::vector<std::vector<double>> c(5);
    std::vector<std::string> status;
    for (const ArrestResult& a : r.arrests) {
      c[0].push_back(a.height_d), c[1].push_back(a.h_d), c[2].push_back(a.theta_stop_deg);
      c[3].push_back(a.half_width_deg);
      c[4].push_back(a.status == "bracketed" ? 0 : a.status == "arrested at the first angle" ? 1 : 2);
    }
    drag::write_columns_csv(out + "/h_stop.csv",
                            {"height_d", "h_over_d", "theta_stop_deg", "theta_stop_half_width_deg",
                             "status_0_bracketed_1_arrested_first_2_flowing_last"}, c);
  }
  double wall = 0;
  for (const FlowStage& s : all) wall += s.wall_s;
  drag::Summary sum;
  sum.set("check", "flow rule on a periodic rough incline (drag_study --flow-rule)");
  sum.set("build_commit", apps_build::commit());
  sum.set("heights_d", list(spec.heights_d));
  sum.set("angles_deg", list(spec.angles_deg));
  sum.set("stage_time_s", spec.stage_time);
  sum.set("box_length_d", spec.length_d);
  sum.set("box_width_d", spec.width_d);
  sum.set("mean_diameter_m", d);
  sum.set("stages", double(all.size()));
  sum.set("bracketed_layers", double(std::count_if(r.arrests.begin(), r.arrests.end(),
                                                   [](const ArrestResult& a) { return a.status == "bracketed"; })));
  sum.set("hstop_fit_ok", r.hstop.ok ? 1 : 0);
  sum.set("theta1_deg", r.hstop.ok ? r.hstop.theta1_deg : kNaN);
  sum.set("theta2_deg", r.hstop.ok ? r.hstop.theta2_deg : kNaN);
  sum.set("L_over_d", r.hstop.ok ? r.hstop.L_d : kNaN);
  sum.set("hstop_fit_rms_deg", r.hstop.ok ? r.hstop.rms_deg : kNaN);
  sum.set("flow_rule_points", double(r.rule.n));
  sum.set("beta", r.rule.beta);
  sum.set("beta_ci95", r.rule.beta_ci95);
  sum.set("gamma", r.rule.gamma);
  sum.set("gamma_ci95", r.rule.gamma_ci95);
  sum.set("beta_through_origin", r.rule.beta_origin);
  sum.set("beta_published", kBetaPouliquen);
  sum.set("beta_with_h_s", rs.rule.beta);
  sum.set("gamma_with_h_s", rs.rule.gamma);
  sum.set("beta_with_g_cos_theta", rc.rule.beta);
  sum.set("gamma_with_g_cos_theta", rc.rule.gamma);
  sum.set("theta1_deg_with_h_s", rs.hstop.ok ? rs.hstop.theta1_deg : kNaN);
  sum.set("theta2_deg_with_h_s", rs.hstop.ok ? rs.hstop.theta2_deg : kNaN);
  sum.set("stage_wall_time_s", wall);
  sum.set("wall_time_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  const std::string path = out + "/summary.json";
  drag::write_summary_json(path, sum);
  {
    std::vector<std::vector<double>> c{r.x, r.fr};
    drag::write_columns_csv(out + "/flow_rule_points.csv", {"h_over_hstop", "Fr"}, c);
  }
  std::cout << "[flow_rule] theta_1 " << num(r.hstop.theta1_deg) << " deg, theta_2 "
            << num(r.hstop.theta2_deg) << " deg, L " << num(r.hstop.L_d) << " d; beta " << num(r.rule.beta, 3)
            << " +- " << num(r.rule.beta_ci95, 2) << ", gamma " << num(r.rule.gamma, 3) << " +- "
            << num(r.rule.gamma_ci95, 2) << " over " << r.rule.n << " steady stages (published: beta "
            << kBetaPouliquen << ", gamma 0)" << std::endl;
  apps_plot::run_script("[flow_rule]", FLOW_RULE_PLOT_SCRIPT, out);
  return path;
}

}  // namespace drag_study
