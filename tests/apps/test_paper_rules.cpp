// The drag study's paper rules (apps/common/paper_rules.h): Cd by eq. (8) and Fr by eq. (2) against
// hand-computed values, D_c on synthetic velocity-vs-distance curves with a known knee, the steady
// phase of a synthetic ramp-plateau-decay history, the window positions, and the result writers.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "paper_rules.h"
#include "results_io.h"

namespace {

constexpr double kLo = 0.04;  // obstacle width l_o (m)

// Hand computation: 0.5 * 2500 * 0.55 * 3^2 * 0.04 * 0.03 = 7.425 N, Cd = 15 / 7.425.
TEST(DragCoefficient, Eq8HandComputed) {
  const double h_ref = drag::reference_height(0.03, 0.04);
  EXPECT_DOUBLE_EQ(h_ref, 0.03);
  EXPECT_DOUBLE_EQ(drag::reference_height(0.05, 0.04), 0.04);  // emerged vs immersed
  EXPECT_NEAR(drag::drag_coefficient(15.0, 2500.0, 0.55, 3.0, kLo, h_ref), 2.0202020202020,
              1e-12);
  EXPECT_THROW(drag::drag_coefficient(15.0, 2500.0, 0.55, 0.0, kLo, h_ref), dem::Error);
  // alpha with rho = rho_glass <Phi>, v = <U_x>, h = h_ref, w = l_o is Cd / 2
  EXPECT_NEAR(drag::pressure_coefficient(15.0, 2500.0 * 0.55, 3.0, h_ref, kLo),
              2.0202020202020 / 2, 1e-12);
}

// eq. (2): Fr = 3 / sqrt(9.81 x 0.03) = 5.530013; with g_n = 9.81 cos 43 deg = 7.174579812884
// m/s^2 instead, 3 / sqrt(g_n 0.03) = 6.466397408638.
TEST(Froude, Eq2WithTheGravityConstant) {
  EXPECT_NEAR(drag::normal_gravity(), 7.174579812884, 1e-11);
  // eq. (2) with the gravity constant (the paper's definition), and the slope-normal variant
  EXPECT_NEAR(drag::froude_number(3.0, 0.03), 3.0 / std::sqrt(9.81 * 0.03), 1e-12);
  EXPECT_NEAR(drag::froude_number(3.0, 0.03), 5.530013, 1e-6);
  EXPECT_NEAR(drag::froude_number(3.0, 0.03, drag::normal_gravity()), 6.466397408638, 1e-11);
  EXPECT_THROW(drag::froude_number(3.0, 0.0), dem::Error);
  EXPECT_NEAR(drag::thibert_drag_coefficient(5.5), 1.18, 0.005);  // paper sec. 5.3
}

// Windows at D_s/l_o = 2.5 .. 12.5 upstream of the face, 8 x 8 grain diameters, on the centre line.
TEST(Windows, PaperPositions) {
  const double x_face = 1.9, z_c = 0.1, side = 8 * 2 * 2.466e-3;
  const auto ds = drag::paper_ds_over_lo();
  ASSERT_EQ(ds.size(), 5u);
  const auto wins = drag::measurement_windows(ds, kLo, x_face, z_c, side);
  for (std::size_t i = 0; i < wins.size(); ++i) {
    const double xc = x_face - 2.5 * (i + 1) * kLo;
    EXPECT_DOUBLE_EQ(wins[i].ds_over_lo, 2.5 * (i + 1));
    EXPECT_NEAR(wins[i].ds, 2.5 * (i + 1) * kLo, 1e-15);
    EXPECT_NEAR(0.5 * (wins[i].window.x_min + wins[i].window.x_max), xc, 1e-14);
    EXPECT_NEAR(wins[i].window.x_max - wins[i].window.x_min, side, 1e-14);
    EXPECT_NEAR(wins[i].window.z_min, z_c - side / 2, 1e-15);
    EXPECT_NEAR(wins[i].window.z_max, z_c + side / 2, 1e-15);
  }
  EXPECT_NEAR(wins[0].window.x_max, 1.8 + side / 2, 1e-14);  // 2.5 l_o = 0.1 m upstream
}

// u(d) = U (1 - exp(-d / lambda)) with lambda = 3.75 l_o / ln 20 drops by exactly 5 % at
// d = 3.75 l_o. Sampled every l_o / 4 to 15 l_o, unsorted. The curve is convex, so the linear
// interpolation between samples errs by less than 0.05 l_o.
TEST(InfluenceZone, KnownKneeOnSmoothCurve) {
  const double U = 3.2, lambda = 3.75 * kLo / std::log(20.0);
  std::vector<double> d, u;
  for (int i = 60; i >= 1; --i) {  // unsorted on purpose
    d.push_back(0.25 * kLo * i);
    u.push_back(U * (1 - std::exp(-d.back() / lambda)));
  }
  const auto dc = drag::detect_influence_zone(d, u);
  ASSERT_TRUE(dc.has_value());
  EXPECT_NEAR(*dc / kLo, 3.75, 0.05);
}

// Plateau U beyond 4 l_o, linear slowing of 20 % per l_o below: the 5 % drop is at 3.75 l_o.
// With 1 % Gaussian noise on every point (a time-averaged window), the plateau median and the two
// points around the crossing each move it by about 0.05 l_o: tolerance 0.15 l_o.
TEST(InfluenceZone, KnownKneeWithNoise) {
  std::mt19937 gen(11);
  std::normal_distribution<double> noise(0.0, 0.01);
  const double U = 3.0;
  std::vector<double> d, u;
  for (int i = 1; i <= 60; ++i) {
    d.push_back(0.25 * kLo * i);
    const double x = d.back() / kLo;
    u.push_back(U * std::max(0.2, x >= 4 ? 1.0 : 1 - 0.2 * (4 - x)) * (1 + noise(gen)));
  }
  const auto dc = drag::detect_influence_zone(d, u);
  ASSERT_TRUE(dc.has_value());
  EXPECT_NEAR(*dc / kLo, 3.75, 0.15);
}

// The paper's five windows: a 10 % slowing at 2.5 l_o, plateau beyond. The 5 % crossing is
// midway, D_c = 3.75 l_o exactly (1e-12); a far dip (9 % at 10 l_o) does not move it.
TEST(InfluenceZone, PaperWindowsAndFarDipIgnored) {
  const std::vector<double> d{2.5 * kLo, 5 * kLo, 7.5 * kLo, 10 * kLo, 12.5 * kLo};
  const std::vector<double> u{2.7, 3.0, 3.0, 3.0, 3.0};
  EXPECT_NEAR(*drag::detect_influence_zone(d, u) / kLo, 3.75, 1e-12);
  const std::vector<double> dip{2.7, 3.0, 3.0, 2.73, 3.0};
  EXPECT_NEAR(*drag::detect_influence_zone(d, dip) / kLo, 3.75, 1e-12);
  // no slowing at the nearest window: nothing to report
  EXPECT_FALSE(drag::detect_influence_zone(d, {2.95, 3.0, 3.0, 3.0, 3.0}).has_value());
  EXPECT_THROW(drag::detect_influence_zone({1.0, 2.0}, {1.0, 1.0}), dem::Error);
}

// A flow that still accelerates down the slope (the free velocity grows by 8 % of its far value
// per l_o towards the obstacle) slowed by the obstacle by 20 % per l_o below 4 l_o, so 5 % below
// the free flow at 3.75 l_o. Following the far trend finds it (0.05 l_o); a flat plateau from the
// far, slower points puts it much closer to the obstacle.
TEST(InfluenceZone, AcceleratingFlowFollowsTheTrend) {
  std::vector<double> d, u;
  for (int i = 1; i <= 60; ++i) {
    const double x = 0.25 * i;  // d / l_o
    d.push_back(x * kLo);
    u.push_back(2.0 * (1 + 0.04 * (15 - x)) * (x >= 4 ? 1.0 : 1 - 0.2 * (4 - x)));
  }
  const auto dc = drag::detect_influence_zone(d, u);
  ASSERT_TRUE(dc.has_value());
  EXPECT_NEAR(*dc / kLo, 3.75, 0.05);
  drag::InfluenceZoneOptions flat;
  flat.follow_trend = false;
  const auto dflat = drag::detect_influence_zone(d, u, flat);
  ASSERT_TRUE(dflat.has_value());
  EXPECT_LT(*dflat / kLo, 3.0);
}

// Ramp 0 -> 15 over [0, 1] s, plateau 15 N +- 15 % Gaussian noise on [1, 6] s, decay to 0 over
// [6, 8] s, zero to 9 s, 1 kHz. With a 0.2 s average (noise 1 %), the 10 % band is crossed at
// t = 0.9 s on the ramp and at 6.2 s on the decay: tolerance 0.1 s; level 15 +- 0.2 N.
TEST(SteadyPhase, RampPlateauDecay) {
  std::mt19937 gen(3);
  std::normal_distribution<double> noise(0.0, 2.25);
  std::vector<double> t, y;
  for (int j = 0; j <= 9000; ++j) {
    const double tj = 1e-3 * j;
    double v = 0.0;
    if (tj < 1.0) v = 15.0 * tj;
    else if (tj < 6.0) v = 15.0 + noise(gen);
    else if (tj < 8.0) v = 15.0 * (8.0 - tj) / 2.0;
    t.push_back(tj);
    y.push_back(v);
  }
  drag::SteadyPhaseOptions opt;
  opt.smoothing_window = 0.2;
  const drag::SteadyPhase s = drag::detect_steady_phase(t, y, opt);
  EXPECT_FALSE(s.fallback);
  EXPECT_NEAR(s.t0, 0.9, 0.1);
  EXPECT_NEAR(s.t1, 6.2, 0.1);
  EXPECT_NEAR(s.level, 15.0, 0.2);
}

// A thickness history: NaN (no grain yet) before the front, then a plateau at 2 cm.
TEST(SteadyPhase, NanBeforeTheFrontCountsAsNoFlow) {
  std::vector<double> t, y;
  for (int j = 0; j <= 1000; ++j) {
    t.push_back(0.01 * j);
    y.push_back(t.back() < 2.0 ? std::nan("") : (t.back() < 8.0 ? 0.02 : 0.005));
  }
  const drag::SteadyPhase s = drag::detect_steady_phase(t, y);
  EXPECT_FALSE(s.fallback);
  EXPECT_NEAR(s.t0, 2.0, 0.011);
  EXPECT_NEAR(s.t1, 7.99, 0.011);
  EXPECT_NEAR(s.level, 0.02, 1e-15);
}

// A triangle (0 -> 1 over 5 s, back to 0 over 5 s) has no plateau: the rule falls back to the
// central 3/5 of the active flow [1, 9] s (signal >= 0.2), i.e. [2.6, 7.4] s (1 ms sampling).
TEST(SteadyPhase, NoPlateauFallsBackToCentralThreeFifths) {
  std::vector<double> t, y;
  for (int j = 0; j <= 10000; ++j) {
    t.push_back(1e-3 * j);
    y.push_back(t.back() < 5.0 ? t.back() / 5.0 : (10.0 - t.back()) / 5.0);
  }
  const drag::SteadyPhase s = drag::detect_steady_phase(t, y);
  EXPECT_TRUE(s.fallback);
  EXPECT_NEAR(s.t0, 2.6, 2e-3);
  EXPECT_NEAR(s.t1, 7.4, 2e-3);
  EXPECT_THROW(drag::detect_steady_phase({0.0, 1.0, 2.0}, {0.0, 0.0, 0.0}), dem::Error);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string first_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  return line;
}

// The writers' headers are the documented columns; values round-trip with 10 digits; the JSON
// writer escapes strings and writes NaN as null.
TEST(ResultsIo, CsvColumnsAndJson) {
  const std::string dir = testing::TempDir();
  drag::write_force_history_csv(dir + "/force_history.csv", {0.0, 0.001}, {14.5, 15.5},
                                {15.0, 15.0});
  EXPECT_EQ(first_line(dir + "/force_history.csv"), "t_s,F_raw_N,F_avg_N");
  EXPECT_EQ(slurp(dir + "/force_history.csv"), "t_s,F_raw_N,F_avg_N\n0,14.5,15\n0.001,15.5,15\n");
  EXPECT_THROW(drag::write_force_history_csv(dir + "/x.csv", {0.0}, {1.0, 2.0}, {1.0}),
               dem::Error);

  drag::write_thickness_csv(dir + "/thickness.csv", {{2.5, 0.1, 0.021, 0.001, 0.0002, 0.3, 0.9}});
  EXPECT_EQ(slurp(dir + "/thickness.csv"),
            "ds_over_lo,ds_m,h_top_m,h_top_std_m,h_top_se_m,plateau_t0_s,plateau_t1_s\n"
            "2.5,0.1,0.021,0.001,0.0002,0.3,0.9\n");

  const dem::Vec3 nan3 = dem::Vec3::Constant(std::nan(""));
  const dem::BinnedProfile p{0.0, 0.005, {dem::Vec3(3, 0, 0), nan3}, {4, 0}};
  const std::vector<dem::Vec3> sd{dem::Vec3(0.1, 0, 0), dem::Vec3::Zero()};
  drag::write_velocity_profiles_csv(dir + "/velocity_profiles.csv", {{"centre", 3.75, p, sd}});
  EXPECT_EQ(slurp(dir + "/velocity_profiles.csv"),
            "kind,ds_over_lo,y_m,ux_m_s,uy_m_s,uz_m_s,ux_std_m_s,grains\n"
            "centre,3.75,0.0025,3,0,0,0.1,4\n"
            "centre,3.75,0.0075,nan,nan,nan,0,0\n");
  drag::write_basal_profiles_csv(dir + "/basal_profiles.csv", kLo, {{"basal", 5.0, p, {}}});
  EXPECT_EQ(first_line(dir + "/basal_profiles.csv"),
            "ds_over_lo,z_m,z_over_lo,ux_m_s,ux_std_m_s,grains");
  drag::write_solid_fraction_csv(dir + "/solid_fraction.csv", {{3.75, {0.001, {0.5, 0.6}}, {}}});
  EXPECT_EQ(slurp(dir + "/solid_fraction.csv"),
            "ds_over_lo,y_m,phi,phi_std\n3.75,0,0.5,nan\n3.75,0.001,0.6,nan\n");

  drag::Summary s;
  s.set("Cd", 2.0202);
  s.set("shape", "frontal \"A\"");
  s.set("n", 3);
  s.set("D_c_over_lo", std::nan(""));
  s.set("Cd", 2.5);  // replaces, keeps the order
  EXPECT_EQ(drag::to_json(s),
            "{\n  \"Cd\": 2.5,\n  \"shape\": \"frontal \\\"A\\\"\",\n  \"n\": 3,\n"
            "  \"D_c_over_lo\": null\n}\n");
  EXPECT_THROW(drag::write_summary_json("/nonexistent-dir/summary.json", s), dem::Error);
}

// Each thickness window's own plateau: a trapezoid rising from t = 1 to 2 s, flat to 6 s, falling
// to 7 s. Active (>= 20 % of the peak): [1.2, 6.8] s, D = 5.6 s; central 3/5: [2.32, 5.68] s.
TEST(OwnPlateau, CentralThreeFifthsOfTheActiveFlow) {
  std::vector<double> t, y;
  for (int k = 0; k <= 8000; ++k) {
    const double tk = 1e-3 * k;
    t.push_back(tk);
    y.push_back(tk < 1 ? 0 : tk < 2 ? tk - 1 : tk < 6 ? 1 : tk < 7 ? 7 - tk : 0);
  }
  const auto ph = drag::central_three_fifths(t, y);
  EXPECT_NEAR(ph.t0, 1.2 + 0.2 * 5.6, 2e-3);
  EXPECT_NEAR(ph.t1, 6.8 - 0.2 * 5.6, 2e-3);
  EXPECT_NEAR(ph.level, 1.0, 1e-12);
  EXPECT_FALSE(ph.fallback);
  EXPECT_THROW(drag::central_three_fifths(t, std::vector<double>(t.size(), 0.0)), dem::Error);
}

// Block averaging against the analytic standard error of the mean of an AR(1) series
// y_k = phi y_{k-1} + e_k: var(mean) = sigma_y^2 / n (1 + phi) / (1 - phi), 4.36 x the naive
// error at phi = 0.9. Tolerance 20 % (the estimate's own scatter at 2^16 samples is ~8 %); white
// noise gives se = se_naive within 20 %.
TEST(BlockAverage, RecoversTheErrorOfACorrelatedSeries) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> e(0.0, 1.0);
  const double phi = 0.9;
  const std::size_t n = 1 << 16;
  std::vector<double> y(n), w(n);
  double prev = 0;
  for (std::size_t k = 0; k < n; ++k) prev = phi * prev + e(rng), y[k] = 5 + prev, w[k] = e(rng);
  const double sigma_y = 1 / std::sqrt(1 - phi * phi);
  const double exact = sigma_y / std::sqrt(double(n)) * std::sqrt((1 + phi) / (1 - phi));
  const auto b = drag::block_average(y);
  EXPECT_NEAR(b.mean, 5.0, 4 * exact);
  EXPECT_NEAR(b.se, exact, 0.2 * exact);
  EXPECT_LT(b.se_naive, 0.35 * b.se);  // the naive error is 4.36 x too small
  const auto bw = drag::block_average(w);
  EXPECT_NEAR(bw.se, 1 / std::sqrt(double(n)), 0.2 / std::sqrt(double(n)));
  EXPECT_THROW(drag::block_average(std::vector<double>(10, 1.0)), dem::Error);
}

// The paper's D_c rule on synthetic basal profiles: a 20 cm wide canal, 1 cm bins; central bins
// (|z - 10 cm| < l_o / 2 = 2 cm) at 0.8, flanks at 1.0, the bins within 2 cm of a wall at 0.1
// (left out): S = 0.8.
TEST(InfluenceZone, PaperRuleOnBasalProfiles) {
  dem::BinnedProfile p;
  p.origin = 0, p.width = 0.01;
  for (int k = 0; k < 20; ++k) {
    const double z = 0.005 + 0.01 * k;
    const double u = std::abs(z - 0.1) < 0.02 ? 0.8 : (z < 0.02 || z > 0.18) ? 0.1 : 1.0;
    p.mean.push_back(dem::Vec3(u, 0, 0));
    p.count.push_back(10);
  }
  EXPECT_NEAR(drag::basal_shape_index(p, 0.1, 0.04, 0.2, 0.02), 0.8, 1e-12);
  // S(d) = S_ref for d >= 4 l_o, falling by 10 % per l_o nearer: the 5 % threshold is crossed at
  // 3.5 l_o exactly, 3 % at 3.7 l_o, 10 % at 3 l_o
  const double lo = 0.04, sref = 1.3;
  std::vector<double> d, S;
  for (double r : {2.5, 3.0, 3.5, 3.75, 4.0, 4.5, 5.0}) {
    d.push_back(r * lo);
    S.push_back(sref * (r >= 4 ? 1.0 : 1 - 0.1 * (4 - r)));
  }
  EXPECT_NEAR(*drag::influence_zone_from_shape(d, S, sref, 0.05) / lo, 3.5, 1e-12);
  EXPECT_NEAR(*drag::influence_zone_from_shape(d, S, sref, 0.03) / lo, 3.7, 1e-12);
  EXPECT_NEAR(*drag::influence_zone_from_shape(d, S, sref, 0.10) / lo, 3.0, 1e-12);
  // no slowing: empty; slowed at the farthest window: empty; bad reference: error
  EXPECT_FALSE(drag::influence_zone_from_shape(d, std::vector<double>(7, sref), sref, 0.05));
  EXPECT_FALSE(drag::influence_zone_from_shape(d, std::vector<double>(7, 0.5 * sref), sref, 0.05));
  EXPECT_THROW(drag::influence_zone_from_shape(d, S, 0.0, 0.05), dem::Error);
}

}  // namespace
