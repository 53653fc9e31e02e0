// Measurements (dem/measure.h) on synthetic particle sets with known answers:
// simple cubic and FCC lattices (slice solid fraction pi/4 at the centre planes, mean pi/6 and
// pi/(3 sqrt 2)), uniform and linear shear velocity fields, the highest grain in contact with a
// saltating grain above the surface, and a sinusoid + Gaussian noise force signal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/measure.h"

namespace {

using dem::ParticleStore;
using dem::Vec3;

constexpr double kA = 2.5e-3;  // sphere radius (m)
constexpr double kRho = 2500.0;

// Simple cubic lattice of spheres of radius a, spacing 2a: centres at ((2i+1)a, (2j+1)a, (2k+1)a)
// for i < nx, j < ny (layers), k < nz; velocity from vel(centre), contacts = 6.
template <class Vel>
ParticleStore cubic_lattice(int nx, int ny, int nz, Vel vel) {
  ParticleStore p;
  dem::ParticleId id = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int k = 0; k < nz; ++k) {
        const Vec3 c((2 * i + 1) * kA, (2 * j + 1) * kA, (2 * k + 1) * kA);
        p.add(id++, c, vel(c), kA, kRho, 0);
        p.contacts.back() = 6;
      }
  return p;
}

ParticleStore cubic_lattice(int nx, int ny, int nz) {
  return cubic_lattice(nx, ny, nz, [](const Vec3&) { return Vec3::Zero(); });
}

// A window of 6 x 6 cells in the middle of a 10 x 10 lattice, on cell boundaries.
dem::Window inner_window() { return dem::Window{4 * kA, 16 * kA, 4 * kA, 16 * kA}; }

TEST(Window, CentredWindowAndSelectionByCentre) {
  const dem::Window w = dem::centred_window(1.0, 0.1, 0.04, 0.02);
  EXPECT_DOUBLE_EQ(w.x_min, 0.98);
  EXPECT_DOUBLE_EQ(w.x_max, 1.02);
  EXPECT_DOUBLE_EQ(w.z_min, 0.09);
  EXPECT_DOUBLE_EQ(w.z_max, 0.11);
  EXPECT_NEAR(w.area(), 8e-4, 1e-15);
  EXPECT_THROW(dem::centred_window(0, 0, -1.0, 1.0), dem::Error);

  const ParticleStore p = cubic_lattice(10, 3, 10);
  EXPECT_EQ(dem::select_in_window(p, inner_window()).size(), 6u * 3u * 6u);
}

// Slice solid fraction of a simple cubic lattice: each centre plane cuts one great disc per cell
// of area (2a)^2, phi = pi a^2 / 4a^2 = pi/4; the touching planes y = 2ka cut nothing; the mean
// over whole layers is the lattice's pi/6. Exact up to rounding: tolerance 1e-12.
TEST(SolidFraction, SimpleCubicSlicesAndMean) {
  const ParticleStore p = cubic_lattice(10, 5, 10);
  const double dy = kA / 4;
  const dem::SliceProfile prof = dem::solid_fraction_profile(p, inner_window(), dy, 49);
  ASSERT_EQ(prof.size(), 49u);
  for (int layer = 0; layer < 5; ++layer) {
    EXPECT_NEAR(prof.phi[4 + 8 * layer], M_PI / 4, 1e-12) << "centre plane of layer " << layer;
    EXPECT_NEAR(prof.phi[8 * layer], 0.0, 1e-12) << "contact plane below layer " << layer;
  }
  // a quarter radius off the centre plane: disc radius^2 = a^2 - (a/4)^2
  EXPECT_NEAR(prof.phi[5], M_PI / 4 * (1 - 1.0 / 16), 1e-12);
  EXPECT_NEAR(prof.phi[48], 0.0, 1e-12);  // top of the packing, y = 12a

  EXPECT_NEAR(dem::solid_fraction_in_slab(p, inner_window(), 0.0, 10 * kA), M_PI / 6, 1e-12);
  EXPECT_NEAR(dem::solid_fraction_in_slab(p, inner_window(), 2 * kA, 6 * kA), M_PI / 6, 1e-12);
  // half a layer, from a contact plane to the next centre plane: also pi/6 by symmetry
  EXPECT_NEAR(dem::solid_fraction_in_slab(p, inner_window(), 2 * kA, 3 * kA), M_PI / 6, 1e-12);

  // the trapezoidal height average of a finely sampled profile converges to pi/6 (error ~ dy^2)
  const dem::SliceProfile fine = dem::solid_fraction_profile(p, inner_window(), kA / 100, 1001);
  EXPECT_NEAR(dem::height_average(fine, 10 * kA), M_PI / 6, 2e-4);
  EXPECT_THROW(dem::height_average(fine, 20 * kA), dem::Error);
}

// FCC lattice (cube of side L = 2 sqrt 2 r, 4 spheres per cell): mean solid fraction pi/(3 sqrt 2)
// over whole cells of the bulk. Exact: tolerance 1e-12.
TEST(SolidFraction, FccMeanOverWholeCells) {
  const double r = kA, L = 2 * std::sqrt(2.0) * r;
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  ParticleStore p;
  dem::ParticleId id = 0;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      for (int k = 0; k < 6; ++k)
        for (const Vec3& b : basis) {
          const Vec3 c = L * (Vec3(i, j, k) + b + Vec3::Constant(0.25));
          p.add(id++, c, Vec3::Zero(), r, kRho, 0);
        }
  const dem::Window win{L, 5 * L, L, 5 * L};
  EXPECT_NEAR(dem::solid_fraction_in_slab(p, win, 1 * L, 4 * L), M_PI / (3 * std::sqrt(2.0)),
              1e-12);
}

// The slab integral and the height average of the slice profile agree on a random packing
// (they are the same integral; the trapezoidal rule with dy = r/200 is within 1e-4).
TEST(SolidFraction, SlabEqualsIntegratedSlicesOnRandomSet) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ParticleStore p;
  for (int i = 0; i < 400; ++i) {
    const Vec3 c(0.04 * u(gen), 0.03 * u(gen), 0.04 * u(gen));
    p.add(i, c, Vec3::Zero(), kA * (0.98 + 0.04 * u(gen)), kRho, 0);
  }
  const dem::Window win{0.01, 0.03, 0.01, 0.03};
  const double dy = kA / 200;
  const dem::SliceProfile prof = dem::solid_fraction_profile(p, win, dy, 5001);
  EXPECT_NEAR(dem::height_average(prof, 0.02), dem::solid_fraction_in_slab(p, win, 0.0, 0.02),
              1e-4);
}

TEST(VelocityProfile, UniformField) {
  const Vec3 u(1.5, -0.1, 0.2);
  const ParticleStore p = cubic_lattice(10, 5, 10, [&](const Vec3&) { return u; });
  const dem::BinnedProfile prof = dem::velocity_profile(p, inner_window(), 2 * kA, 6);
  ASSERT_EQ(prof.size(), 6u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(prof.count[k], 36u);
    EXPECT_NEAR((prof.mean[k] - u).norm(), 0.0, 1e-14);
  }
  EXPECT_EQ(prof.count[5], 0u);
  EXPECT_TRUE(std::isnan(prof.mean[5].x()));
  EXPECT_NEAR((dem::height_average(prof, 100.0) - u).norm(), 0.0, 1e-14);  // empty bin skipped
}

// Linear shear u_x = gamma y: bins of one layer each hold u_x = gamma (2k+1) a exactly; the height
// average from 0 to 6a is the mean of the three lowest, 3 gamma a. Tolerance 1e-12 (relative).
TEST(VelocityProfile, LinearShear) {
  const double gamma = 50.0;  // 1/s
  const ParticleStore p =
      cubic_lattice(10, 5, 10, [&](const Vec3& c) { return Vec3(gamma * c.y(), 0, 0); });
  const dem::BinnedProfile prof = dem::velocity_profile(p, inner_window(), 2 * kA, 5);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(prof.mean[k].x(), gamma * prof.centre(k), 1e-12);
    EXPECT_NEAR(prof.centre(k), (2.0 * k + 1) * kA, 1e-15);
  }
  EXPECT_NEAR(dem::height_average(prof, 6 * kA).x(), 3 * gamma * kA, 1e-12);
  // half of the fourth bin: weights 2a, 2a, 2a, a
  EXPECT_NEAR(dem::height_average(prof, 7 * kA).x(), gamma * kA * (2 + 6 + 10 + 7) / 7, 1e-12);
}

// Lateral-wall profile with d_out = 0.8 diameter: only the column touching each wall (centre at a
// from it) counts; those grains move at 1 m/s, the others at 2 m/s.
TEST(VelocityProfile, WallProfileKeepsOnlyGrainsNearTheWall) {
  const double width = 20 * kA;
  auto vel = [&](const Vec3& c) {
    const bool near = c.z() < 2 * kA || c.z() > width - 2 * kA;
    return Vec3(near ? 1.0 : 2.0, 0, 0);
  };
  const ParticleStore p = cubic_lattice(10, 5, 10, vel);
  const double d_out = 0.8 * 2 * kA;
  for (double z_wall : {0.0, width}) {
    const dem::BinnedProfile prof =
        dem::wall_velocity_profile(p, 4 * kA, 16 * kA, z_wall, d_out, 2 * kA, 5);
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(prof.count[k], 6u) << "z_wall " << z_wall;
      EXPECT_NEAR(prof.mean[k].x(), 1.0, 1e-14);
    }
  }
}

// Basal lateral profile: u_x(z) parabolic across the width in the lowest layer, the layers above
// at 10 m/s must not leak in (y_max = 2a keeps the centres at y = a only).
TEST(VelocityProfile, BasalLateralProfile) {
  const double width = 20 * kA;
  auto ux = [&](double z) { return 4.0 * z * (width - z) / (width * width); };
  const ParticleStore p = cubic_lattice(10, 5, 10, [&](const Vec3& c) {
    return Vec3(c.y() < 2 * kA ? ux(c.z()) : 10.0, 0, 0);
  });
  const dem::BinnedProfile prof =
      dem::basal_lateral_profile(p, 4 * kA, 16 * kA, 2 * kA, 0.0, 2 * kA, 10);
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(prof.count[k], 6u);
    EXPECT_NEAR(prof.mean[k].x(), ux(prof.centre(k)), 1e-14);
  }
}

// The highest grain in contact: top of the packing (centre 9a + r = 10a), not the saltating grain.
TEST(HighestGrain, IgnoresSaltatingGrain) {
  ParticleStore p = cubic_lattice(10, 5, 10);
  p.add(9999, Vec3(10 * kA, 30 * kA, 10 * kA), Vec3(2, 1, 0), kA, kRho, 0);  // contacts = 0
  const auto h = dem::highest_grain_in_contact(p, inner_window());
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(*h, 10 * kA, 1e-15);

  p.contacts.back() = 1;  // now touching someone: it counts
  EXPECT_NEAR(*dem::highest_grain_in_contact(p, inner_window()), 31 * kA, 1e-15);

  const dem::Window empty{1.0, 1.1, 1.0, 1.1};
  EXPECT_FALSE(dem::highest_grain_in_contact(p, empty).has_value());
}

TEST(TimeAverage, RunningStatsAndSliceAverage) {
  dem::RunningStats s;
  for (double v : {1.0, 2.0, 3.0, 4.0}) s.add(v);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.stddev(), std::sqrt(1.25), 1e-15);

  dem::SliceProfileAverage avg;
  for (double v : {1.0, 2.0, 3.0}) avg.add(dem::SliceProfile{0.1, {v, 2 * v}});
  EXPECT_EQ(avg.samples(), 3u);
  EXPECT_NEAR(avg.mean().phi[0], 2.0, 1e-15);
  EXPECT_NEAR(avg.mean().phi[1], 4.0, 1e-15);
  EXPECT_NEAR(avg.stddev()[0], std::sqrt(2.0 / 3.0), 1e-15);
  EXPECT_NEAR(avg.stddev()[1], 2 * std::sqrt(2.0 / 3.0), 1e-15);
  EXPECT_THROW(avg.add(dem::SliceProfile{0.2, {1.0, 1.0}}), dem::Error);
}

// Count-weighted average: bin 0 holds 1 grain at 1 m/s, then 3 grains at 3 m/s -> mean 2.5,
// weighted variance (1 * 1.5^2 + 3 * 0.5^2) / 4 = 0.75. Bin 1 is empty in the first sample.
TEST(TimeAverage, ProfileAverageWeightsByGrainCount) {
  const double nan = std::nan("");
  dem::ProfileAverage avg;
  avg.add(dem::BinnedProfile{0.0, 0.01, {Vec3(1, 0, 0), Vec3::Constant(nan)}, {1, 0}});
  avg.add(dem::BinnedProfile{0.0, 0.01, {Vec3(3, 0, 0), Vec3(5, 1, 0)}, {3, 2}});
  const dem::BinnedProfile m = avg.mean();
  const std::vector<Vec3> sd = avg.stddev();
  EXPECT_NEAR(m.mean[0].x(), 2.5, 1e-15);
  EXPECT_EQ(m.count[0], 4u);
  EXPECT_NEAR(sd[0].x(), std::sqrt(0.75), 1e-15);
  EXPECT_NEAR(sd[0].y(), 0.0, 1e-15);
  EXPECT_NEAR((m.mean[1] - Vec3(5, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(sd[1].norm(), 0.0, 1e-15);
  EXPECT_THROW(avg.add(dem::BinnedProfile{0.0, 0.02, {Vec3::Zero(), Vec3::Zero()}, {1, 1}}),
               dem::Error);
}

// A centred moving average reproduces constants everywhere and linear signals away from the ends;
// at the ends the truncated window is the mean of what is there.
TEST(ForceHistory, MovingAverageExactCases) {
  std::vector<double> t, c, lin;
  for (int j = 0; j <= 100; ++j) {
    t.push_back(0.01 * j);
    c.push_back(15.0);
    lin.push_back(2.0 + 3.0 * t.back());
  }
  const auto mc = dem::moving_average(t, c, 0.1);
  const auto ml = dem::moving_average(t, lin, 0.1);
  for (std::size_t j = 0; j < t.size(); ++j) EXPECT_NEAR(mc[j], 15.0, 1e-12);
  for (std::size_t j = 5; j + 5 < t.size(); ++j) EXPECT_NEAR(ml[j], lin[j], 1e-12);
  EXPECT_NEAR(ml[0], 2.0 + 3.0 * 0.025, 1e-12);  // samples 0..5 (0 to 0.05 s)

  dem::ForceHistory h;
  for (std::size_t j = 0; j < t.size(); ++j) h.add(t[j], Vec3(lin[j], 1.0, 0.0));
  const auto mv = dem::moving_average(h, 0.1);
  EXPECT_NEAR(mv[50].x(), lin[50], 1e-12);
  EXPECT_NEAR(mv[50].y(), 1.0, 1e-12);
  EXPECT_EQ(h.component(Vec3(1, 0, 0)), lin);
  EXPECT_THROW(h.add(0.5, Vec3::Zero()), dem::Error);  // time going back
}

// F(t) = 15 + 3 sin(2 pi t / T) + N(0, 2.25) sampled at 1 kHz over two periods (T = 5 s):
//  - the 0.2 s centred average is the sinusoid attenuated by sinc(pi w / T) = 0.99737, plus noise
//    of std 2.25 / sqrt(201) = 0.159: rms deviation < 0.2 N;
//  - mean 15 +- 0.1 N (noise standard error 0.02 N), std sqrt(3^2/2 + 2.25^2) = 3.092 +- 0.05 N;
//  - relative scatter of the raw signal around the average 2.25 / 15 = 0.15 +- 0.005.
TEST(ForceHistory, SinusoidPlusNoise) {
  std::mt19937 gen(42);
  std::normal_distribution<double> noise(0.0, 2.25);
  const double T = 5.0, w = 0.2;
  std::vector<double> t, y, smooth;
  for (int j = 0; j < 10000; ++j) {
    t.push_back(1e-3 * j);
    const double s = std::sin(2 * M_PI * t.back() / T);
    y.push_back(15.0 + 3.0 * s + noise(gen));
    smooth.push_back(15.0 + 3.0 * std::sin(M_PI * w / T) / (M_PI * w / T) * s);
  }
  const auto avg = dem::moving_average(t, y, w);
  double sq = 0;
  std::size_t n = 0;
  for (std::size_t j = 0; j < t.size(); ++j)
    if (t[j] >= w && t[j] <= t.back() - w) {
      sq += (avg[j] - smooth[j]) * (avg[j] - smooth[j]);
      ++n;
    }
  EXPECT_LT(std::sqrt(sq / n), 0.2);

  const dem::SeriesStats st = dem::stats_over(t, y, 0.0, 10.0);
  EXPECT_EQ(st.n, 10000u);
  EXPECT_NEAR(st.mean, 15.0, 0.1);
  EXPECT_NEAR(st.stddev, std::sqrt(4.5 + 2.25 * 2.25), 0.05);
  EXPECT_NEAR(dem::relative_scatter(t, y, avg, w, 10.0 - w), 0.15, 0.005);
  EXPECT_TRUE(std::isnan(dem::stats_over(t, y, 20.0, 30.0).mean));
}

}  // namespace
