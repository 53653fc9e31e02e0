// One-way replay of recorded interface loads (coupling/load_recording.h):
// - on the recording's own plate, the replayed nodal loads are the two-way run's, so the plate's
//   response repeats the coupled run's to round-off (tip displacement and clamp reaction every
//   interval, relative 1e-9): the replay is the two-way run with the feedback removed, nothing
//   else;
// - a stride of 2 and a refined plate (refinement 1) receive the recorded impulse exactly (1e-12)
//   and nothing is dropped; a thinner plate (3 mm) drops the vertices of the recording's
//   downstream face (off its surface) but none of the loaded ones;
// - the recorder's resume truncates the file back to its checkpointed size.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "coupling/load_recording.h"
#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

constexpr double kDt = 2e-6;

struct TwoWay {
  std::vector<double> tip, reaction;
  double interval = 0;
};

TwoWay record(const std::string& path, long steps) {
  Block b;
  b.rho_infinity = 0.8;
  CouplingParams cp;
  cp.substeps = 2;
  CoupledRun r(b, kDt, cp);
  add_stream(*r.sim, lanes(5, b.height / 2, 0.0075), lanes(5, 0.0, 0.0075), 2.0, 5e-5, 1e-5);
  LoadRecorder rec;
  TwoWay out;
  out.interval = cp.substeps * kDt;
  rec.open(path, r.solver->surface(), out.interval);
  while (r.sim->step_count() < steps) {
    const double t = r.obstacle->time();
    r.solver->advance();
    rec.append(t, r.solver->last_impulse());
    out.tip.push_back(r.obstacle->tip_displacement()[0]);
    out.reaction.push_back(r.obstacle->clamp_reaction()[0]);
  }
  rec.bytes();
  return out;
}

TEST(LoadReplay, RepeatsTheTwoWayRunOnItsOwnPlate) {
  const std::string path = "replay_test_loads.bin";
  const TwoWay two = record(path, 400);
  const LoadRecording rec = LoadRecording::read(path);
  ASSERT_EQ(rec.size(), two.tip.size());
  EXPECT_FALSE(rec.truncated);
  EXPECT_DOUBLE_EQ(rec.interval, two.interval);
  ASSERT_GT(rec.total_impulse().x(), 0.0);

  Block b;
  b.rho_infinity = 0.8;
  const structure::Parameters prm = block_params(b);
  structure::ElasticObstacle plate(prm);
  plate.setup();
  const LoadReplay replay(rec, plate, 1);
  EXPECT_EQ(replay.dropped_vertices(), 0u);
  double worst_u = 0, worst_r = 0, scale_u = 0, scale_r = 0;
  for (std::size_t k = 0; k < replay.steps(); ++k) {
    replay.apply(k, plate);
    plate.do_timestep(replay.step_length());
    worst_u = std::max(worst_u, std::abs(plate.tip_displacement()[0] - two.tip[k]));
    worst_r = std::max(worst_r, std::abs(plate.clamp_reaction()[0] - two.reaction[k]));
    scale_u = std::max(scale_u, std::abs(two.tip[k]));
    scale_r = std::max(scale_r, std::abs(two.reaction[k]));
  }
  std::printf("replay on the recording's plate: %zu steps, largest tip difference %.2e of %.2e m, "
              "clamp reaction %.2e of %.2e N\n",
              replay.steps(), worst_u, scale_u, worst_r, scale_r);
  ASSERT_GT(scale_u, 0.0);
  EXPECT_LT(worst_u, 1e-9 * scale_u);
  EXPECT_LT(worst_r, 1e-9 * scale_r);
  std::filesystem::remove(path);
}

TEST(LoadReplay, StrideRefinementAndThinnerPlate) {
  const std::string path = "replay_test_loads2.bin";
  record(path, 200);
  const LoadRecording rec = LoadRecording::read(path);
  const dem::Vec3 total = rec.total_impulse();
  for (const auto& [refinement, thickness, stride] :
       {std::tuple{1u, 0.005, 2u}, std::tuple{0u, 0.003, 3u}}) {
    Block b;
    b.refinement = refinement;
    b.thickness = thickness;
    const structure::Parameters prm = block_params(b);
    structure::ElasticObstacle plate(prm);
    plate.setup();
    const LoadReplay replay(rec, plate, stride);
    dem::Vec3 applied = dem::Vec3::Zero();
    for (std::size_t k = 0; k < replay.steps(); ++k) {
      const dem::Vec3 J = replay.apply(k, plate);
      const auto F = plate.load_resultant(dealii::Point<3>()).force;
      // the nodal loads' resultant times the step is the step's impulse
      for (int d = 0; d < 3; ++d)
        ASSERT_NEAR(F[d] * replay.step_length(), J[d], 1e-12 * std::max(1e-12, total.norm()));
      applied += J;
    }
    std::printf("refinement %u, thickness %.3f m, stride %u: %zu steps, dropped vertices %zu, "
                "impulse applied %.6e of %.6e N s\n",
                refinement, thickness, stride, replay.steps(), replay.dropped_vertices(),
                applied.x(), total.x());
    EXPECT_NEAR((applied - total).norm(), 0.0, 1e-12 * total.norm());
    EXPECT_EQ(replay.dropped_impulse().norm(), 0.0);
    if (thickness < 0.005)
      EXPECT_GT(replay.dropped_vertices(), 0u);
    else
      EXPECT_EQ(replay.dropped_vertices(), 0u);
  }
  std::filesystem::remove(path);
}

TEST(LoadRecorder, ResumeTruncatesToTheCheckpoint) {
  const std::string path = "replay_test_loads3.bin";
  Block b;
  CouplingParams cp;
  CoupledRun r(b, kDt, cp);
  add_stream(*r.sim, lanes(3, b.height / 2, 0.01), lanes(3, 0.0, 0.01), 2.0, 5e-5, 1e-5);
  std::uint64_t at = 0;
  {
    LoadRecorder rec;
    rec.open(path, r.solver->surface(), kDt);
    for (int k = 0; k < 150; ++k) {
      r.solver->advance();
      rec.append(k * kDt, r.solver->last_impulse());
      if (k == 99) at = rec.bytes();  // a checkpoint after 100 records
    }
    rec.bytes();
  }
  EXPECT_EQ(LoadRecording::read(path).size(), 150u);
  {
    LoadRecorder rec;
    rec.resume(path, at);
    rec.bytes();
  }
  EXPECT_EQ(LoadRecording::read(path).size(), 100u);
  LoadRecorder bad;
  EXPECT_THROW(bad.resume(path, at + 1000000), dem::Error);
  std::filesystem::remove(path);
}

}  // namespace
