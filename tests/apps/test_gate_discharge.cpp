// The tank's slot discharge (apps/common/canal_scene.h, open_gate) against Beverloo's law. Label
// "slow": about a minute in Release, left out of the sanitizer build's run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "canal_scene.h"

namespace {

// The slot's discharge: a settled deposit in a short tank on the canal's 43 deg slope, released
// through slots of several heights a. Returns the mass flow rate (kg/s) out of the tank, fitted
// over the part of the discharge between 85 % and 45 % of the deposit left, and the two halves'
// rates (the constancy check).
struct Discharge {
  double rate = 0, first_half = 0, second_half = 0;
};

canal::CanalParams discharge_scene(double slot) {
  canal::CanalParams p;
  p.tank_length = 0.10;
  p.flow_length = 0.03;
  p.face_from_end = 0.01;  // no obstacle; the entry must only lie in the flow zone
  p.width = 0.04;
  p.wall_height = 0.12;
  p.obstacle = false;
  p.l_o = p.h_o = p.thickness = 0.01;
  p.n_particles = 2000;  // a deposit about 10 d deep
  p.gate_opening = slot;
  p.gate_opening_time = 1e-3;
  p.dt_fraction = 0.2;
  return p;
}

double mass_in_tank(const dem::Simulation& sim, double x_gate) {
  double m = 0;
  const auto& P = sim.particles();
  for (std::size_t i = 0; i < P.size(); ++i)
    if (P.x[i].x() < x_gate) m += P.m[i];
  return m;
}

// least-squares slope of y(t)
double slope(const std::vector<double>& t, const std::vector<double>& y) {
  double st = 0, sy = 0, stt = 0, sty = 0;
  const double n = double(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) st += t[k], sy += y[k], stt += t[k] * t[k], sty += t[k] * y[k];
  return (n * sty - st * sy) / (n * stt - st * st);
}

Discharge discharge(double slot, const std::string& deposit) {
  const canal::CanalParams p = discharge_scene(slot);
  auto sc = canal::build_canal(p);
  auto& sim = *sc.sim;
  sim.load_checkpoint(deposit);
  const double x_gate = sc.geom.x_gate, m0 = mass_in_tank(sim, x_gate);
  canal::open_gate(sim, p, sc.geom);
  std::vector<double> t, m;
  const long every = std::max(1L, long(std::lround(1e-3 / sim.params().dt)));
  while (true) {
    sim.step();
    if (sim.step_count() % every) continue;
    const double left = mass_in_tank(sim, x_gate);
    if (left < 0.85 * m0) t.push_back(sim.time()), m.push_back(left);
    if (left < 0.45 * m0 || sim.time() > 2.0) break;
  }
  Discharge d;
  d.rate = -slope(t, m);
  const std::size_t h = t.size() / 2;
  d.first_half = -slope({t.begin(), t.begin() + h}, {m.begin(), m.begin() + h});
  d.second_half = -slope({t.begin() + h, t.end()}, {m.begin() + h, m.end()});
  return d;
}

}  // namespace

// Beverloo's law for a slot of height a across the width w: W = C Phi rho sqrt(g) w (a - k d)^(3/2),
// independent of the fill height (the deposit's weight goes to the walls and the base, not to
// the orifice, unlike a liquid's sqrt(h) outflow). Measured on the canal's tank (43 deg, a deposit
// about 10 d deep, slots 3-5 d): the rate is constant over the discharge (a liquid's would fall
// by 17 % between the two halves), W^(2/3) is linear in a within 5 % of W, its intercept gives
// k = 0.92 (the range reported for orifices and slots is about 1-3) and the scale C = 0.76 (order
// one; Beverloo et al. 1961: 0.58 for horizontal circular orifices). Over slots of 3-5 d a
// straight line W = c (a - k' d) fits these points as well: the test fixes the law's form, not its
// exponent, which needs a wider range of slots than a 10 d deep deposit allows.
TEST(GateSlot, DischargeFollowsABeverlooLaw) {
  const std::string deposit =
      (std::filesystem::temp_directory_path() / "test_gate_discharge_deposit.ckpt").string();
  {
    auto sc = canal::build_canal(discharge_scene(0.01));
    auto& sim = *sc.sim;
    sim.setup();
    sim.run(long(std::lround(0.15 / sim.params().dt)));  // settles against the closed gate
    sim.save_checkpoint(deposit);
  }
  const double d = 2 * 2.466e-3;
  // from 3 d: below it the slot clogs intermittently (2 d here: arches, no steady discharge),
  // where Beverloo's law does not hold
  const std::vector<double> slots = {3.0 * d, 3.5 * d, 4.0 * d, 5.0 * d};
  std::vector<double> w23;
  for (double a : slots) {
    const Discharge q = discharge(a, deposit);
    std::printf("slot a = %.2f d: W = %.4f kg/s (first half %.4f, second half %.4f, %+.1f %%)\n",
                a / d, q.rate, q.first_half, q.second_half,
                100 * (q.second_half / q.first_half - 1));
    EXPECT_GT(q.rate, 0) << a;
    EXPECT_NEAR(q.second_half / q.first_half, 1.0, 0.12) << "a = " << a / d << " d";
    w23.push_back(std::pow(q.rate, 2.0 / 3.0));
  }
  // W^(2/3) = s (a - k d): the line through the points
  const double s = slope(slots, w23);
  double ma = 0, mw = 0;
  for (std::size_t k = 0; k < slots.size(); ++k) ma += slots[k] / slots.size(), mw += w23[k] / slots.size();
  const double intercept = mw - s * ma, k_fit = -intercept / s / d;
  double worst = 0;
  for (std::size_t k = 0; k < slots.size(); ++k)
    worst = std::max(worst, std::abs(std::pow(s * (slots[k] - k_fit * d), 1.5) / std::pow(w23[k], 1.5) - 1));
  const canal::CanalParams p = discharge_scene(slots[0]);
  const double C = std::pow(s, 1.5) / (p.fill_solid_fraction * p.density * std::sqrt(9.81) * p.width);
  std::printf("Beverloo fit: k = %.2f, C = %.3f (Phi = %.3f), largest deviation of W from the law "
              "%.2f %%\n", k_fit, C, p.fill_solid_fraction, 100 * worst);
  EXPECT_GT(k_fit, 0.5);
  EXPECT_LT(k_fit, 3.0);
  EXPECT_GT(C, 0.3);
  EXPECT_LT(C, 1.5);
  EXPECT_LT(worst, 0.05);
}
