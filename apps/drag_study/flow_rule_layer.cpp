// One layer of the flow-rule check (flow_rule.h): the periodic rough chute, its measurements,
// and its stages down the angles, each from the previous stage's checkpoint.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>

#include "checkpoint_file.h"
#include "flow_rule_layer.h"
#include "text_format.h"

namespace drag_study {

using apps_text::num;
using dem::Vec3;

namespace {
constexpr double kG = 9.81, kPhiStart = 0.58, kDeg = M_PI / 180;
}  // namespace

LayerGeometry layer_geometry(const canal::CanalParams& p, const FlowRuleSpec& s, double height_d) {
  LayerGeometry g;
  g.d = 2 * p.radius;
  g.Lx = s.length_d * g.d, g.Ly = s.width_d * g.d;
  g.zb = g.d;
  g.grains = std::lround(height_d * g.d * g.Lx * g.Ly * kPhiStart / (M_PI / 6 * g.d * g.d * g.d));
  const double Rmax = p.radius * (1 + p.radius_scatter), a = 2 * Rmax * p.lattice_spacing;
  g.nx = std::max(1, int(std::floor(g.Lx / a))), g.ny = std::max(1, int(std::floor(g.Ly / a)));
  g.nz = int((g.grains + long(g.nx) * g.ny - 1) / (long(g.nx) * g.ny));
  g.z0 = g.zb + Rmax + 0.05 * g.d;
  g.a = a;
  g.ztop = g.z0 + g.nz * a + 50 * g.d;
  return g;
}

std::unique_ptr<dem::Simulation> build_layer(const canal::CanalParams& p, const LayerGeometry& g,
                                             double angle_deg, std::uint64_t seed, bool grains) {
  dem::SimulationParams sp;
  sp.dt = 1e-6;  // replaced by dt_fraction x the critical step once the grains are known
  sp.gravity = kG * Vec3(std::sin(angle_deg * kDeg), 0, -std::cos(angle_deg * kDeg));
  sp.domain_lo = Vec3(0, 0, -g.d);
  sp.domain_hi = Vec3(g.Lx, g.Ly, g.ztop);
  sp.periodic = {true, true, false};
  sp.normal_law = p.normal_law;
  sp.skin = p.skin;
  auto sim = std::make_unique<dem::Simulation>(sp, canal::make_pairs(p), canal::make_materials(p));
  sim->walls().add(dem::Plane{Vec3::Zero(), Vec3::UnitZ()}, 0, "base plane");
  if (!grains) return sim;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto radius = [&] { return p.radius * (1 + p.radius_scatter * unit(rng)); };
  // the rough base: fixed grains on a square lattice of about 1.2 d, jittered by up to 0.1 d
  const int bx = std::max(1, int(std::lround(g.Lx / (1.2 * g.d)))),
            by = std::max(1, int(std::lround(g.Ly / (1.2 * g.d))));
  for (int j = 0; j < by; ++j)
    for (int i = 0; i < bx; ++i) {
      const double r = radius();
      Vec3 x((i + 0.5) * g.Lx / bx + 0.1 * g.d * unit(rng), (j + 0.5) * g.Ly / by + 0.1 * g.d * unit(rng),
             r * (1 + 1e-6));
      for (int k = 0; k < 2; ++k) x[k] -= (k ? g.Ly : g.Lx) * std::floor(x[k] / (k ? g.Ly : g.Lx));
      sim->add_fixed_particle(x, r, 0);
    }
  // the layer on a loose lattice above it, at rest
  const double hx = g.Lx / g.nx, hy = g.Ly / g.ny;
  const double amp = 0.5 * (std::min(hx, hy) - 2 * p.radius * (1 + p.radius_scatter)) * p.jitter;
  long placed = 0;
  for (int k = 0; k < g.nz && placed < g.grains; ++k)
    for (int j = 0; j < g.ny && placed < g.grains; ++j)
      for (int i = 0; i < g.nx && placed < g.grains; ++i, ++placed) {
        const Vec3 x((i + 0.5) * hx + amp * unit(rng), (j + 0.5) * hy + amp * unit(rng), g.z0 + k * g.a);
        sim->add_particle(x, Vec3::Zero(), radius(), 0);
      }
  return sim;
}

LayerSample measure_layer(const dem::Simulation& sim, const LayerGeometry& g) {
  const auto& P = sim.particles();
  LayerSample s;
  double m = 0, mu = 0, ms = 0;
  const double dz = 0.1 * g.d, area = g.Lx * g.Ly;
  std::vector<double> phi(std::size_t(std::ceil(g.ztop / dz)) + 1, 0.0);
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (P.motion[i] == dem::kFixed) continue;
    m += P.m[i], mu += P.m[i] * P.v[i].x(), ms += P.m[i] * P.v[i].norm();
    const double z = P.x[i].z(), r = P.r[i];
    const long k0 = std::max(0L, long(std::floor((z - r) / dz))),
               k1 = std::min(long(phi.size()) - 1, long(std::floor((z + r) / dz)));
    for (long k = k0; k <= k1; ++k) {
      const double zk = (k + 0.5) * dz, e = r * r - (zk - z) * (zk - z);
      if (e > 0) phi[std::size_t(k)] += M_PI * e / area;
    }
  }
  s.u = m > 0 ? mu / m : 0;
  s.speed = m > 0 ? ms / m : 0;
  const long kb = long(std::floor(g.zb / dz));  // slices with centres above z_b
  double integral = 0;
  for (std::size_t k = std::size_t(kb); k < phi.size(); ++k)
    if ((double(k) + 0.5) * dz > g.zb) integral += phi[k] * dz;
  double h = integral / kPhiStart, core = kPhiStart;
  for (int it = 0; it < 4; ++it) {
    double sum = 0;
    int n = 0;
    for (std::size_t k = 0; k < phi.size(); ++k) {
      const double zk = (double(k) + 0.5) * dz;
      if (zk >= g.zb + 0.25 * h && zk <= g.zb + 0.75 * h) sum += phi[k], ++n;
    }
    if (n == 0 || !(sum > 0)) break;
    core = sum / n;
    h = integral / core;
  }
  s.phi_core = core;
  s.h = h;
  // h_s: where phi first falls below phi_core / 2 above the layer's middle (linear between slices)
  s.h_s = h;
  for (std::size_t k = 1; k < phi.size(); ++k) {
    const double zk = (double(k) + 0.5) * dz;
    if (zk < g.zb + 0.5 * h) continue;
    if (phi[k] < 0.5 * core) {
      const double f = (phi[k - 1] - 0.5 * core) / (phi[k - 1] - phi[k]);
      s.h_s = zk - dz + f * dz - g.zb;
      break;
    }
  }
  return s;
}

namespace {

std::string layer_tag(double height_d) { return "[flow_rule h = " + num(height_d) + " d] "; }

}  // namespace

std::vector<FlowStage> run_layer(const canal::CanalParams& p, const FlowRuleSpec& s, double height_d,
                                 const std::string& dir, std::vector<FlowStage> done,
                                 std::mutex& print) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const LayerGeometry g = layer_geometry(p, s, height_d);
  const std::uint64_t seed = p.seed * 1000003ULL + std::uint64_t(std::llround(100 * height_d));
  const std::string tag = layer_tag(height_d);
  const double v_arrest = s.arrest_speed * std::sqrt(kG * g.d);
  int stages_run = 0;
  for (std::size_t k = done.size(); k < s.angles_deg.size(); ++k) {
    if (!done.empty() && done.back().arrested) break;
    if (s.stop_after_stages > 0 && stages_run >= s.stop_after_stages) break;
    const double angle = s.angles_deg[k];
    const auto wall0 = std::chrono::steady_clock::now();
    auto sim = build_layer(p, g, angle, seed, k == 0);
    if (k > 0) sim->load_checkpoint(dir + "/stage-" + std::to_string(k - 1) + ".ckpt");
    else sim->setup();
    const dem::TimeStepLimit lim = sim->time_step_limit();
    sim->set_dt(p.dt_fraction * lim.dt_critical);
    const double dt = sim->params().dt;
    const long n = std::max(4L, std::lround(s.stage_time / dt));
    const long every = std::max(1L, std::lround(0.01 / dt));
    FlowStage st;
    st.height_d = height_d, st.angle_deg = angle;
    double su = 0, sh = 0, shs = 0, sphi = 0, u3 = 0, u4 = 0;
    int ns = 0, n3 = 0, n4 = 0;
    auto last_print = wall0;
    for (long done_steps = 0; done_steps < n;) {
      const long next = std::min(n, (done_steps / every + 1) * every);
      sim->run(next - done_steps);
      done_steps = next;
      const LayerSample q = measure_layer(*sim, g);
      st.speed = q.speed;
      if (done_steps >= n / 4 && q.speed < v_arrest) {
        st.arrested = true;
        su = q.u, sh = q.h, shs = q.h_s, sphi = q.phi_core, ns = 1;
        break;
      }
      if (2 * done_steps >= n) {
        su += q.u, sh += q.h, shs += q.h_s, sphi += q.phi_core, ++ns;
        if (4 * done_steps >= 3 * n) u4 += q.u, ++n4;
        else u3 += q.u, ++n3;
      }
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_print).count() > 30) {
        last_print = now;
        const double w = std::chrono::duration<double>(now - wall0).count();
        std::lock_guard<std::mutex> lock(print);
        std::cout << tag << num(angle) << " deg: " << num(done_steps * dt, 3) << " of "
                  << num(s.stage_time) << " s, u = " << num(q.u) << " m/s, h = " << num(q.h / g.d)
                  << " d, " << std::lround(done_steps / w) << " steps/s, stage ETA "
                  << apps_text::hms((n - done_steps) * w / done_steps) << std::endl;
      }
    }
    st.grains = long(sim->particles().size());
    st.u = ns ? su / ns : 0, st.h = ns ? sh / ns : 0, st.h_s = ns ? shs / ns : 0;
    st.phi_core = ns ? sphi / ns : 0;
    const double uq3 = n3 ? u3 / n3 : 0, uq4 = n4 ? u4 / n4 : 0;
    st.drift = st.u != 0 ? (uq4 - uq3) / st.u : 0;
    st.steady = !st.arrested && n3 > 0 && n4 > 0 && std::abs(st.drift) < s.steady_drift;
    st.fr = st.h > 0 ? st.u / std::sqrt(kG * st.h) : 0;
    st.fr_cos = st.h > 0 ? st.u / std::sqrt(kG * st.h * std::cos(angle * kDeg)) : 0;
    const std::string ckpt = dir + "/stage-" + std::to_string(k) + ".ckpt";
    apps_ckpt::atomic_write(ckpt, [&](const std::string& tmp) { sim->save_checkpoint(tmp); });
    st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    done.push_back(st);
    write_stages_csv(dir + "/stages.csv", done);
    ++stages_run;
    std::lock_guard<std::mutex> lock(print);
    std::cout << tag << num(angle) << " deg: " << (st.arrested ? "arrested" : st.steady ? "steady" : "not steady")
              << ", u = " << num(st.u) << " m/s, h = " << num(st.h / g.d) << " d (h_s "
              << num(st.h_s / g.d) << " d), phi " << num(st.phi_core, 3) << ", Fr " << num(st.fr, 3)
              << ", drift " << num(100 * st.drift, 2) << " %, " << st.grains << " grains, "
              << num(st.wall_s, 3) << " s wall" << std::endl;
  }
  return done;
}

}  // namespace drag_study
