// The reader bugs the fuzzers found (docs/reliability.md, fuzzing), one test each: a corrupt
// file is refused with dem::Error, never read out of bounds, allocated by a stored count, or
// loaded into a bool that holds another value than 0 or 1.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <streambuf>
#include <string>
#include <vector>

#include "dem/binary_io.h"
#include "fuzz_scene.h"

namespace {

std::string bytes_of(std::uint64_t n) { return std::string(reinterpret_cast<const char*>(&n), 8); }

/// A stream that cannot seek (as a pipe): the reader cannot compare counts with its size.
class PipeBuf : public std::streambuf {
 public:
  explicit PipeBuf(std::string s) : s_(std::move(s)) { setg(s_.data(), s_.data(), s_.data() + s_.size()); }

 private:
  std::string s_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// A valid checkpoint of the fuzz scene, 200 steps after its grains were added.
std::string seed_checkpoint(const std::string& path) {
  dem::Simulation sim = fuzz::checkpoint_scene();
  fuzz::add_seed_grains(sim);
  sim.set_dt(0.1 * sim.time_step_limit().dt_critical);
  sim.setup();
  sim.run(200);
  sim.save_checkpoint(path);
  return read_file(path);
}

// Offsets in a checkpoint of this build: the 8-byte magic, 15 eight-byte scalars, the 80-byte
// energy ledger and the 120-byte impulse audit before need_rebuild (one byte), then the particle
// arrays, each a count and data.
static_assert(sizeof(dem::EnergyLedger) == 80 && sizeof(dem::MomentumLedger) == 120,
              "the offsets below assume these sizes");
constexpr std::size_t kNeedRebuild = 8 + 8 * 8 + 80 + 120 + 7 * 8;
constexpr std::size_t kParticles = kNeedRebuild + 1;

}  // namespace

// A count of 2^35 Vec3s (800 GB) in a 16-byte stream: refused as truncated, from a file (the
// size is known) and from a pipe (read in steps), instead of allocating what the count says.
TEST(FuzzFindings, HugeCountIsTruncatedNotAllocated) {
  const std::string bytes = bytes_of(std::uint64_t(1) << 35) + std::string(16, '\0');
  {
    std::istringstream in(bytes);
    dem::io::Reader r(in, "seekable");
    std::vector<dem::Vec3> v;
    EXPECT_THROW(r.vec(v), dem::Error);
  }
  {
    PipeBuf buf(bytes);
    std::istream in(&buf);
    dem::io::Reader r(in, "pipe");
    std::vector<dem::Vec3> v;
    EXPECT_THROW(r.vec(v), dem::Error);
    EXPECT_LE(v.capacity() * sizeof(dem::Vec3), 2 * dem::io::kChunkBytes);
  }
  {
    PipeBuf buf(bytes_of(std::uint64_t(1) << 29) + "abc");
    std::istream in(&buf);
    dem::io::Reader r(in, "pipe");
    std::string s;
    EXPECT_THROW(r.str(s), dem::Error);
  }
  {
    std::istringstream in(bytes);
    dem::io::Reader r(in, "list");
    std::vector<std::vector<double>> l;
    EXPECT_THROW(r.list(l, [&](std::vector<double>& x) { r.vec(x); }), dem::Error);
  }
}

// Valid vectors, strings and lists read back as written, from a file and from a pipe.
TEST(FuzzFindings, ReaderRoundTrip) {
  std::ostringstream out;
  dem::io::Writer w(out);
  std::vector<double> big(300000, 1.5);  // more than one step of kChunkBytes
  big[123456] = -2;
  std::vector<std::vector<int>> l{{1, 2}, {}, {3}};
  w.vec(big);
  w.str("name");
  w.list(l, [&](const std::vector<int>& x) { w.vec(x); });
  for (int pipe = 0; pipe < 2; ++pipe) {
    PipeBuf buf(out.str());
    std::istringstream sin(out.str());
    std::istream pin(&buf);
    std::istream& in = pipe ? pin : static_cast<std::istream&>(sin);
    dem::io::Reader r(in, "round trip");
    std::vector<double> b;
    std::string s;
    std::vector<std::vector<int>> m;
    r.vec(b);
    r.str(s);
    r.list(m, [&](std::vector<int>& x) { r.vec(x); });
    EXPECT_EQ(b, big);
    EXPECT_EQ(s, "name");
    EXPECT_EQ(m, l);
  }
}

// A particle array shorter than the positions (radii: one fewer) is corrupt; before, the loader
// read the radii past their end.
TEST(FuzzFindings, ParticleArraysOfOtherSizesAreCorrupt) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_sizes.ckpt";
  std::string b = seed_checkpoint(path);
  std::size_t off = kParticles;
  for (int k = 0; k < 5; ++k) {  // x, v, w, f, t: Vec3
    std::uint64_t n = 0;
    std::memcpy(&n, b.data() + off, 8);
    off += 8 + 24 * n;
  }
  std::uint64_t n = 0;  // r
  std::memcpy(&n, b.data() + off, 8);
  ASSERT_EQ(n, 16u);
  const std::uint64_t fewer = n - 1;
  std::memcpy(&b[off], &fewer, 8);
  b.erase(off + 8, 8);
  write_file(path, b);
  dem::Simulation sim = fuzz::checkpoint_scene();
  try {
    sim.load_checkpoint(path);
    ADD_FAILURE() << "loaded";
  } catch (const dem::Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  EXPECT_EQ(sim.particles().size(), 0u);  // left as it was
  std::remove(path.c_str());
}

// A bool stored as 2 (need_rebuild) is corrupt; before, it was loaded into a bool.
TEST(FuzzFindings, BoolOtherThanZeroOrOneIsCorrupt) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_bool.ckpt";
  std::string b = seed_checkpoint(path);
  ASSERT_LE(std::uint8_t(b[kNeedRebuild]), 1);
  b[kNeedRebuild] = 2;
  write_file(path, b);
  dem::Simulation sim = fuzz::checkpoint_scene();
  EXPECT_THROW(sim.load_checkpoint(path), dem::Error);
  std::remove(path.c_str());
}

// A checkpoint saved before setup() (no lists built yet) loads and runs; before, loading it read
// the empty pair list's row index (a null dereference).
TEST(FuzzFindings, CheckpointBeforeSetupLoadsAndRuns) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_before_setup.ckpt";
  dem::Simulation a = fuzz::checkpoint_scene();
  fuzz::add_seed_grains(a);
  a.set_dt(0.1 * a.time_step_limit().dt_critical);
  a.save_checkpoint(path);
  dem::Simulation b = fuzz::checkpoint_scene();
  ASSERT_NO_THROW(b.load_checkpoint(path));
  ASSERT_EQ(b.particles().size(), 16u);
  ASSERT_NO_THROW(b.run(100));
  a.setup();
  a.run(100);
  for (std::size_t i = 0; i < a.particles().size(); ++i)
    EXPECT_NEAR((a.particles().x[i] - b.particles().x[i]).norm(), 0, 1e-12) << i;
  std::remove(path.c_str());
}

// The seed of the fuzz corpus loads (the corpus starts from a file the reader accepts).
TEST(FuzzFindings, SeedCheckpointLoads) {
  const std::string path = ::testing::TempDir() + "fuzz_findings_seed.ckpt";
  seed_checkpoint(path);
  dem::Simulation sim = fuzz::checkpoint_scene();
  EXPECT_NO_THROW(sim.load_checkpoint(path));
  EXPECT_EQ(sim.particles().size(), 16u);
  std::remove(path.c_str());
}
