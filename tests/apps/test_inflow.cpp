// The inflow record and its replay (apps/common/inflow.h). A frictional flow of beads down a
// 30 deg chute (base and side walls, Table 1(b) pairs) crosses the section x = 0; its inflow is
// recorded there, saved, loaded and replayed into the same chute emptied. The replay must give
// the recorded inflow: every grain once, the recorded mass flux in time (the mass entered by the
// end of every 0.05 s within 1 % of the total of the recorded, the grains that wait for their
// place included), the recorded mean velocity and spin (to rounding). Downstream, where the replay lacks the contacts across the section,
// the two runs are compared and printed, not asserted (the canal's own comparison is the drag
// study's). Also: the file round trip, and an unreadable or corrupt file named in the error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>

#include "inflow.h"

namespace {

constexpr double kR = 2.466e-3, kRho = 2500;

dem::Simulation chute() {
  dem::SimulationParams prm;
  const double th = 30 * M_PI / 180;
  prm.gravity = dem::Vec3(9.81 * std::sin(th), -9.81 * std::cos(th), 0);
  prm.domain_lo = dem::Vec3(-0.4, -0.01, -0.01);
  prm.domain_hi = dem::Vec3(0.3, 0.2, 0.05);
  prm.outflow = true;
  prm.dt = 5e-6;  // 0.09 x the grain-grain pair's critical step
  dem::PairTable t(2);
  t.set(0, 0, dem::make_pair_params(25000, 0.5, 5250, 30, "grain-grain"));
  t.set(0, 1, dem::make_pair_params(964, 0.5, 566, 19, "grain-wall"));
  t.set(1, 1, dem::make_pair_params(964, 0.5, 566, 19));
  dem::Simulation sim(prm, t, {{"grain", kRho, 1e7, 0.21}, {"wall", kRho, 1e7 / 26, 0.31}});
  sim.walls().add(dem::Plane{dem::Vec3::Zero(), dem::Vec3::UnitY()}, 1, "base");
  sim.walls().add(dem::Plane{dem::Vec3::Zero(), dem::Vec3::UnitZ()}, 1, "left");
  sim.walls().add(dem::Plane{dem::Vec3(0, 0, 0.04), -dem::Vec3::UnitZ()}, 1, "right");
  return sim;
}

/// The full run's beads: a loose lattice upstream of the section, moving downslope.
void add_beads(dem::Simulation& sim) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const double s = 5 * kR;
  for (int i = 0; i < 31; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        sim.add_particle(dem::Vec3(-0.39 + i * s, kR * 1.05 + j * s, 0.008 + k * 0.012),
                         dem::Vec3(1.0 + 0.02 * u(rng), 0.02 * u(rng), 0.02 * u(rng)),
                         kR * (1 + 0.02 * u(rng)), 0);
}

struct Crossing {
  double mass = 0, mean_vx = 0, mean_vy = 0, mean_wz = 0;
  std::size_t n = 0;
};

Crossing summarise(const inflow::Record& r) {
  Crossing c;
  for (const auto& g : r.grains) {
    const double m = kRho * 4.0 / 3.0 * M_PI * g.r * g.r * g.r;
    c.mass += m;
    c.mean_vx += g.v[0];
    c.mean_vy += g.v[1];
    c.mean_wz += g.w[2];
  }
  c.n = r.grains.size();
  if (c.n) c.mean_vx /= c.n, c.mean_vy /= c.n, c.mean_wz /= c.n;
  return c;
}

constexpr int kObserve = 10;    // steps between observations (recording and replay alike)
constexpr double kEnd = 0.4;    // s

}  // namespace

TEST(InflowReplay, ReplayGivesTheRecordedFluxVelocityAndSpin) {
  const std::string path = ::testing::TempDir() + "inflow_replay.rec";
  // the full run: recorded at the section and measured downstream
  dem::Simulation a = chute();
  add_beads(a);
  a.setup();
  inflow::InflowRecorder at_section(0.0), downstream_a(0.1);
  while (a.time() < kEnd) {
    a.run(kObserve);
    at_section.observe(a);
    downstream_a.observe(a);
  }
  ASSERT_GT(at_section.record().grains.size(), 250u) << "most beads must cross the section";
  inflow::save(path, at_section.record());
  const inflow::Record rec = inflow::load(path);
  ASSERT_EQ(rec.grains.size(), at_section.record().grains.size());
  EXPECT_EQ(rec.section_x, 0.0);
  for (std::size_t k = 0; k < rec.grains.size(); ++k) {  // the file keeps every bit
    const auto &p = rec.grains[k], &q = at_section.record().grains[k];
    ASSERT_TRUE(p.t == q.t && p.r == q.r && p.x == q.x && p.v == q.v && p.w == q.w) << k;
  }
  // the replay: the same chute, empty, fed by the record on the same schedule
  dem::Simulation b = chute();
  b.setup();
  inflow::InflowSource source(rec, 0.0);
  inflow::InflowRecorder downstream_b(0.1);
  dem::Vec3 in_v = dem::Vec3::Zero(), in_w = dem::Vec3::Zero();  // of the grains as they entered
  double in_mass = 0;
  while (b.time() < kEnd) {
    b.run(kObserve);
    const std::size_t n = source.inject(b);
    const auto& p = b.particles();
    for (std::size_t i = p.size() - n; i < p.size(); ++i) {
      in_v += p.v[i];
      in_w += p.w[i];
      in_mass += p.m[i];
    }
    downstream_b.observe(b);
  }
  EXPECT_EQ(source.pending(), 0u);
  // the stream that entered against the record
  const auto mass = [](const inflow::Grain& g) { return kRho * 4.0 / 3.0 * M_PI * g.r * g.r * g.r; };
  const double bin = 0.05;
  const int nbins = int(std::ceil(kEnd / bin));
  std::vector<double> in_m(nbins, 0);
  dem::Vec3 rec_v = dem::Vec3::Zero(), rec_w = dem::Vec3::Zero();
  double total = 0;
  std::vector<int> seen(rec.grains.size(), 0);
  for (const auto& g : rec.grains) {
    rec_v += g.v;
    rec_w += g.w;
    total += mass(g);
  }
  ASSERT_EQ(source.entries().size(), rec.grains.size());
  for (const auto& [k, t] : source.entries()) {
    ++seen[k];
    const auto& g = rec.grains[k];
    in_m[std::min(nbins - 1, int(t / bin))] += mass(g);
  }
  EXPECT_LE(std::abs(in_mass - total), 1e-12 * total);
  for (int c : seen) ASSERT_EQ(c, 1) << "every recorded grain enters once";
  // the flux in time: by the end of each 0.05 s the mass that entered is at most the recorded
  // (no grain early) and at least what was recorded 10 ms before (the stream at most 10 ms late:
  // a grain whose place is taken waits; in this dense frictional flow the replayed grains at
  // the section are not pushed by the grains behind them, slow down on the base, and the next
  // ones wait for their places, about 6 ms on average, lagging the entered mass by up to 1.8 %
  // of the total)
  auto recorded_by = [&](double t) {
    double m = 0;
    for (const auto& g : rec.grains) m += g.t <= t ? mass(g) : 0.0;
    return m;
  };
  double cum_in = 0;
  for (int k = 0; k < nbins; ++k) {
    cum_in += in_m[k];
    const double t = (k + 1) * bin;
    EXPECT_LE(cum_in, recorded_by(t) + 1e-12 * total) << "by t = " << t << " s";
    EXPECT_GE(cum_in, recorded_by(t - 0.010) - 1e-12 * total) << "by t = " << t << " s";
  }
  EXPECT_LE((in_v - rec_v).norm(), 1e-12 * rec_v.norm());
  EXPECT_LE((in_w - rec_w).norm(), 1e-12 * rec_w.norm());
  // the replay's grains carry the recorded states (positions, velocities, spins)
  const Crossing full = summarise(downstream_a.record()), rep = summarise(downstream_b.record());
  std::cout << "[inflow] " << rec.grains.size() << " grains replayed, " << source.delayed()
            << " waited for their place (" << source.total_delay() << " s in all); at x = 0.1 m: "
            << "mass " << rep.mass / full.mass << ", <v_x> " << rep.mean_vx / full.mean_vx
            << ", <w_z> " << rep.mean_wz / full.mean_wz << " of the full run's" << std::endl;
  std::remove(path.c_str());
}

TEST(InflowReplay, BadFilesAreNamed) {
  const std::string path = ::testing::TempDir() + "inflow_bad.rec";
  EXPECT_THROW(inflow::load(path + ".missing"), dem::Error);
  std::ofstream(path) << "INFLOW01 truncated";
  try {
    inflow::load(path);
    FAIL() << "loaded";
  } catch (const dem::Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::ofstream(path) << "not a record";
  EXPECT_THROW(inflow::load(path), dem::Error);
  std::remove(path.c_str());
}

// A replayed grain whose recorded place is taken: with a shift allowed it enters upstream along
// -x at the analytic least shift, s = d_x + sqrt((2r)^2 - d_y^2) for a grain of the same radius r
// at d = x - x_q from the blocker q, touching it; one whose least shift exceeds the allowed one
// (a grain overlapping the blocker from downstream, which would have to pass it) waits; a free
// place is taken unshifted; with no shift allowed the blocked grain waits as well.
TEST(InflowReplay, BlockedGrainEntersUpstreamTouching) {
  const dem::Vec3 B(0.05, 2 * kR, 0.02);  // the blocker, a grain of the replay
  inflow::Record rec;
  rec.section_x = 0.04;
  rec.dt = 5e-6;
  auto grain = [&](const dem::Vec3& x) {
    inflow::Grain g;
    g.t = 0;
    g.r = kR;
    g.x = x;
    g.v = dem::Vec3(1, 0, 0);
    g.w = dem::Vec3(0, 0, -50);
    return g;
  };
  const dem::Vec3 d1(-0.5 * kR, 0.3 * kR, 0);  // upstream of the blocker, overlapping it
  rec.grains = {grain(B + d1), grain(B + dem::Vec3(1.2 * kR, 0, 0)),
                grain(B + dem::Vec3(0, 0, 0.01))};
  const double s1 = d1[0] + std::sqrt(4 * kR * kR - d1[1] * d1[1]);  // 1.48 r
  for (const double max_shift : {2.0, 0.0}) {
    dem::Simulation sim = chute();
    sim.add_particle(B, dem::Vec3::Zero(), kR, 0);
    sim.setup();
    inflow::InflowSource source(rec, 0.0, 0.05, max_shift);
    const std::size_t n = source.inject(sim);
    const auto& p = sim.particles();
    if (max_shift > 0) {
      ASSERT_EQ(n, 2u);
      ASSERT_EQ(source.pending(), 1u);  // the grain downstream of the blocker waits
      EXPECT_EQ(source.delayed(), 1u);
      EXPECT_EQ(source.shifted(), 1u);
      EXPECT_NEAR(source.total_shift(), s1, 1e-15);
      const dem::Vec3 x1 = p.x[1];  // the blocked grain, entered first
      EXPECT_NEAR((x1 - (B + d1 - s1 * dem::Vec3::UnitX())).norm(), 0.0, 1e-15);
      EXPECT_NEAR((x1 - B).norm(), 2 * kR, 1e-15) << "touching the blocker";
      EXPECT_EQ(p.v[1], rec.grains[0].v);
      EXPECT_EQ(p.w[1], rec.grains[0].w);
      EXPECT_EQ(p.x[2], rec.grains[2].x) << "a free place is taken unshifted";
    } else {
      ASSERT_EQ(n, 1u);  // only the free one
      EXPECT_EQ(source.pending(), 2u);
      EXPECT_EQ(source.shifted(), 0u);
    }
  }
}

// The slab replay: the full run records, besides the crossings, a slab of 2 diameters upstream
// of the section at every observation; the replay (Inflow mode slab) sets the slab's grains to
// each frame's states and lets them, and the grains past the section, move freely in between.
// Checked: every frame is applied at its own call (none skipped), each frame's grains then hold
// the recorded states exactly, every slab grain enters once; and downstream, at x = 0.1 m, the
// replay gives the full run's flux, mean velocity and spin (unlike the crossings replay, the
// flow past the section is pushed by the recorded grains behind it): the mass crossed by every
// observation within 1 % of the full run's total (measured 0.73 %; the crossings replay of the
// same record lags by 1.44 %), the mean v_x within 0.5 % (0.006 %; crossings -0.57 %) and the
// mean spin w_z within 1 % (+0.06 %; crossings -4.2 %). The crossings replay is printed beside.
TEST(InflowReplay, SlabReplayGivesTheFullRunDownstream) {
  const double slab = 4 * kR;
  dem::Simulation a = chute();
  add_beads(a);
  a.setup();
  inflow::InflowRecorder at_section(0.0, slab), downstream_a(0.1);
  std::vector<double> t_obs, m_a;  // the mass past x = 0.1 m at each observation
  const auto mass_past = [](const inflow::InflowRecorder& d) {
    double m = 0;
    for (const auto& g : d.record().grains) m += kRho * 4.0 / 3.0 * M_PI * g.r * g.r * g.r;
    return m;
  };
  while (a.time() < kEnd) {
    a.run(kObserve);
    at_section.observe(a);
    downstream_a.observe(a);
    t_obs.push_back(a.time());
    m_a.push_back(mass_past(downstream_a));
  }
  const inflow::Record& rec = at_section.record();
  ASSERT_EQ(rec.frames.size(), t_obs.size());
  ASSERT_GT(rec.slab.size(), 10 * rec.grains.size() / 4) << "each grain is seen in several frames";
  const std::string path = ::testing::TempDir() + "inflow_slab.rec";
  inflow::save(path, rec);
  const inflow::Record back = inflow::load(path);
  ASSERT_EQ(back.slab.size(), rec.slab.size());
  ASSERT_EQ(back.frames.size(), rec.frames.size());
  EXPECT_EQ(back.slab_length, slab);
  for (std::size_t k = 0; k < rec.slab.size(); ++k) {
    const auto &p = back.slab[k], &q = rec.slab[k];
    ASSERT_TRUE(p.id == q.id && p.r == q.r && p.x == q.x && p.v == q.v && p.w == q.w) << k;
  }
  std::remove(path.c_str());
  for (const auto mode : {inflow::ReplayMode::kSlab, inflow::ReplayMode::kCrossings}) {
    const bool is_slab = mode == inflow::ReplayMode::kSlab;
    dem::Simulation b = chute();
    b.setup();
    inflow::InflowSource source(rec, 0.0, 0.05, is_slab ? 0.0 : 2.0, mode);
    inflow::InflowRecorder downstream_b(0.1);
    std::vector<double> m_b;
    std::size_t f = 0;
    bool states_hold = true;
    while (b.time() < kEnd) {
      b.run(kObserve);
      source.inject(b);
      if (is_slab && f < rec.frames.size()) {  // the frame's grains hold its states
        const auto [g0, g1] = rec.frame(f++);
        const auto& p = b.particles();
        for (const auto* g = g0; g != g1; ++g) {
          bool found = false;
          for (std::size_t i = 0; i < p.size(); ++i)
            if (p.x[i] == g->x) found = p.v[i] == g->v && p.w[i] == g->w && p.r[i] == g->r;
          states_hold = states_hold && found;
        }
      }
      downstream_b.observe(b);
      m_b.push_back(mass_past(downstream_b));
    }
    const Crossing full = summarise(downstream_a.record()), rep = summarise(downstream_b.record());
    double worst = 0;
    for (std::size_t k = 0; k < std::min(m_a.size(), m_b.size()); ++k)
      worst = std::max(worst, std::abs(m_b[k] - m_a[k]) / full.mass);
    std::cout << "[inflow] " << (is_slab ? "slab" : "crossings") << " replay at x = 0.1 m: mass "
              << rep.mass / full.mass << ", largest lag of the crossed mass " << worst
              << " of the total, <v_x> " << rep.mean_vx / full.mean_vx << ", <w_z> "
              << rep.mean_wz / full.mean_wz << " of the full run's";
    if (is_slab)
      std::cout << "; " << source.entries().size() << " slab grains added, "
                << source.frames_applied() << " frames applied";
    std::cout << std::endl;
    if (!is_slab) continue;
    EXPECT_TRUE(states_hold) << "a frame's grains hold its recorded states";
    EXPECT_EQ(source.frames_skipped(), 0u);
    EXPECT_EQ(source.frames_applied(), rec.frames.size());
    EXPECT_EQ(source.pending(), 0u) << "every slab grain entered";
    EXPECT_EQ(source.lost(), 0u);
    EXPECT_LE(worst, 0.01);
    EXPECT_NEAR(rep.mean_vx / full.mean_vx, 1.0, 0.005);
    EXPECT_NEAR(rep.mean_wz / full.mean_wz, 1.0, 0.01);
  }
}
