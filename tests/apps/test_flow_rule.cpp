// The flow-rule check (apps/drag_study/flow_rule.h): its fits against known laws, its layer
// measurement on a packing of known solid fraction, a thin layer that flows steeply and arrests
// below its friction, and a run interrupted after one stage that resumes to the uninterrupted
// run's stages bitwise.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <sstream>

#include "flow_rule.h"
#include "flow_rule_layer.h"

namespace {

using namespace drag_study;
using dem::Vec3;

constexpr double kDeg = M_PI / 180;

double theta_stop(double h, double t1, double t2, double L) {
  const double a = std::tan(t1 * kDeg), b = std::tan(t2 * kDeg);
  return std::atan(a + (b - a) / (1 + h / L)) / kDeg;
}

TEST(FlowRuleFit, HstopLawRecoversItsParameters) {
  std::vector<double> h{2.5, 4, 6, 9, 14, 22}, th;
  for (double x : h) th.push_back(theta_stop(x, 20.5, 31.0, 3.2));
  const HstopFit f = fit_hstop(h, th);
  ASSERT_TRUE(f.ok);
  EXPECT_NEAR(f.theta1_deg, 20.5, 1e-3);
  EXPECT_NEAR(f.theta2_deg, 31.0, 1e-3);
  EXPECT_NEAR(f.L_d, 3.2, 3.2e-3);
  EXPECT_LT(f.rms_deg, 1e-4);
  // h_stop is the law's inverse: at theta_stop(h) it gives h back
  EXPECT_NEAR(hstop_d(f, theta_stop(7.0, 20.5, 31.0, 3.2)), 7.0, 1e-2);
  EXPECT_TRUE(std::isinf(hstop_d(f, 20.0)));
  EXPECT_EQ(hstop_d(f, 32.0), 0.0);
}

TEST(FlowRuleFit, HstopNeedsThreeLayers) {
  EXPECT_FALSE(fit_hstop({4, 8}, {26, 23}).ok);
  // angles that rise with h have no arrest law (theta_2 < theta_1)
  EXPECT_FALSE(fit_hstop({4, 8, 16}, {20, 23, 26}).ok);
  // three arrests on a straight line in h leave L undetermined (its best value runs to the end)
  EXPECT_FALSE(fit_hstop({4, 8, 16}, {24.5, 23.5, 20.5}).ok);
}

TEST(FlowRuleFit, LineRecoversSlopeAndInterceptWithAnHonestInterval) {
  std::vector<double> x, y;
  for (int k = 0; k < 12; ++k) x.push_back(1.5 + 0.5 * k), y.push_back(0.136 * x.back() - 0.05);
  LineFit f = fit_flow_rule(x, y);
  EXPECT_NEAR(f.beta, 0.136, 1e-12);
  EXPECT_NEAR(f.gamma, 0.05, 1e-12);
  EXPECT_LT(f.beta_ci95, 1e-9);
  // with noise of known size the 95 % intervals cover the truth in most of 200 trials
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.02);
  int covered = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> yn = y;
    for (double& v : yn) v += noise(rng);
    f = fit_flow_rule(x, yn);
    covered += std::abs(f.beta - 0.136) < f.beta_ci95;
  }
  EXPECT_GE(covered, 180);  // 95 % expected: binomial 2.5 % quantile is 184
  EXPECT_LE(covered, 198);
}

canal::CanalParams glass() {
  canal::CanalParams p;  // the paper's grains and Table 1's grain-grain pair
  p.dt_fraction = 0.2;
  return p;
}

TEST(FlowRuleLayer, MeasuresAPackingOfKnownSolidFraction) {
  // a simple cubic stack of touching spheres (phi = pi / 6) of 8 layers above z_b, all moving at
  // 0.3 m/s along x, over a fixed base that must not count
  const canal::CanalParams p = glass();
  FlowRuleSpec s;
  s.length_d = s.width_d = 6;
  const LayerGeometry g = layer_geometry(p, s, 8);
  auto sim = build_layer(p, g, 25, 1, false);
  const double R = 0.5 * g.d;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      sim->add_fixed_particle(Vec3((i + 0.5) * g.d, (j + 0.5) * g.d, R), R, 0);
      for (int k = 0; k < 8; ++k)
        sim->add_particle(Vec3((i + 0.5) * g.d, (j + 0.5) * g.d, g.zb + R + k * g.d), Vec3(0.3, 0, 0), R, 0);
    }
  const LayerSample q = measure_layer(*sim, g);
  EXPECT_NEAR(q.u, 0.3, 1e-12);
  EXPECT_NEAR(q.phi_core, M_PI / 6, 0.02 * M_PI / 6);
  EXPECT_NEAR(q.h, 8 * g.d, 0.01 * 8 * g.d);
}

TEST(FlowRuleLayer, ThinLayerFlowsSteeplyAndArrestsBelowItsFriction) {
  // 4 d of the paper's beads: at 40 deg (tan 40 = 0.84 > tan 30, the grains' friction) the
  // layer accelerates down the slope; then at 12 deg it comes to rest
  const canal::CanalParams p = glass();
  FlowRuleSpec s;
  s.heights_d = {4};
  s.angles_deg = {40, 12};
  s.stage_time = 0.4;
  s.length_d = s.width_d = 6;
  const std::string dir = (std::filesystem::temp_directory_path() / "aval_flow_rule_thin").string();
  std::filesystem::remove_all(dir);
  std::mutex print;
  const auto st = run_layer(p, s, 4, dir, {}, print);
  ASSERT_EQ(st.size(), 2u);
  EXPECT_FALSE(st[0].arrested);
  EXPECT_GT(st[0].u, 0.2);
  EXPECT_TRUE(st[1].arrested);
  EXPECT_LT(st[1].speed, 1e-3 * std::sqrt(9.81 * 2 * p.radius));
  EXPECT_NEAR(st[1].h / (2 * p.radius), 4, 1.0);
  EXPECT_GT(st[1].phi_core, 0.5);
  EXPECT_LT(st[1].phi_core, 0.66);
  std::filesystem::remove_all(dir);
}

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(FlowRuleRun, ResumedAfterOneStageGivesTheUninterruptedStages) {
  const canal::CanalParams p = glass();
  FlowRuleSpec s;
  s.heights_d = {3, 5};
  s.angles_deg = {34, 30, 26};
  s.stage_time = 0.1;
  s.length_d = s.width_d = 5;
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string a = (tmp / "aval_flow_rule_a").string(), b = (tmp / "aval_flow_rule_b").string();
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  const std::string summary = run_flow_rule(p, s, a, false);
  EXPECT_FALSE(summary.empty());
  FlowRuleSpec stop = s;
  stop.stop_after_stages = 1;
  EXPECT_EQ(run_flow_rule(p, stop, b, false), "");
  EXPECT_EQ(read_stages_csv(b + "/h3/stages.csv").size(), 1u);
  run_flow_rule(p, s, b, true);
  for (const char* layer : {"/h3/stages.csv", "/h5/stages.csv"}) {
    const std::string ta = text_of(a + layer), tb = text_of(b + layer);
    ASSERT_FALSE(ta.empty());
    // the wall-time column differs; everything before it must be the same
    auto strip = [](const std::string& t) {
      std::stringstream in(t), out;
      std::string line;
      while (std::getline(in, line)) out << line.substr(0, line.rfind(',')) << "\n";
      return out.str();
    };
    EXPECT_EQ(strip(ta), strip(tb)) << layer;
  }
  // resuming with other settings is refused, naming them
  FlowRuleSpec other = s;
  other.stage_time = 0.2;
  EXPECT_THROW(run_flow_rule(p, other, b, true), dem::Error);
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
}

TEST(FlowRuleSpec, BadOptionsAreNamed) {
  FlowRuleSpec s;
  s.heights_d = {4};
  s.angles_deg = {25, 26};
  try {
    validate(s);
    FAIL() << "increasing angles accepted";
  } catch (const dem::Error& e) {
    EXPECT_NE(std::string(e.what()).find("--angles"), std::string::npos) << e.what();
  }
  s.angles_deg = {25};
  s.heights_d = {0.5};
  EXPECT_THROW(validate(s), dem::Error);
}

}  // namespace
