// bench/chute: a periodic inclined chute (x and y periodic, frictional base plane), monodisperse
// glass beads R = 2.466 mm, rho = 2500, linear spring-dashpot kn = 25 000 N/m, e_n = 0.5,
// kt = 5 250 N/m, mu = tan 30 deg, dt = 5e-6 s, flow about 20 diameters deep.
//
// Either starts from a jittered lattice (--particles) or reads a state written earlier
// (--read-state, a LAMMPS atom_style sphere data file, so that LAMMPS and LIGGGHTS read the same
// file), optionally tiled --tile k times along x and y (a periodic steady state tiled is a steady
// state of the larger box). Prints one JSON line: particle-steps per second of the timed steps,
// list builds, and the flow's mean velocity and bulk packing fraction (averaged over samples taken
// every --sample-every steps of the timed run, with their standard deviation). Built with MPI
// (AVAL_WITH_MPI), --mpi-slabs runs it over the ranks of mpirun, in slabs along the slope
// (dem/mpi/slab_domain.h): the figures are then those of all ranks, printed by rank 0.
#include <omp.h>

#include <boost/program_options.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include "dem/simulation.h"
#ifdef AVAL_WITH_MPI
#include "dem/mpi/slab_domain.h"
#endif

using namespace dem;
namespace po = boost::program_options;

namespace {
constexpr double kR = 2.466e-3, kD = 2 * kR, kRho = 2500, kG = 9.81;

struct State {
  double L = 0, zlo = -0.01, zhi = 0;
  std::vector<Vec3> x, v, w;
  std::vector<int> type;  ///< 1 flowing bead, 2 fixed bead of the rough base
};

State lattice(long n, double spacing_d, double depth_d, unsigned seed, bool rough) {
  // depth_d diameters of grains at packing ~0.58 over an area h^2 per column of the lattice
  const double h = spacing_d * kD;
  const int nz = int(std::lround(depth_d * 0.58 * h * h / (M_PI / 6 * kD * kD)));
  const int nxy = int(std::ceil(std::sqrt(double(n) / nz)));
  State s;
  s.L = nxy * h;
  s.zhi = nz * h * 2 + 0.05;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  double z0 = kR + 0.001;
  if (rough) {
    // a rough base: one layer of fixed beads on a jittered square lattice of spacing ~1.2 d
    // (the holes, about 0.65 d across, let no bead through), resting just above the base plane
    const int nb = int(std::lround(s.L / (1.2 * kD)));
    const double hb = s.L / nb;
    for (int j = 0; j < nb; ++j)
      for (int i = 0; i < nb; ++i) {
        s.x.push_back(Vec3((i + 0.5) * hb, (j + 0.5) * hb, kR + 1e-5) + 0.1 * kD * Vec3(u(rng), u(rng), 0));
        s.v.push_back(Vec3::Zero());
        s.w.push_back(Vec3::Zero());
        s.type.push_back(2);
      }
    z0 += kD;
  }
  long placed = 0;
  for (int k = 0; placed < n; ++k)
    for (int j = 0; j < nxy && placed < n; ++j)
      for (int i = 0; i < nxy && placed < n; ++i, ++placed) {
        s.x.push_back(Vec3((i + 0.5) * h, (j + 0.5) * h, z0 + k * h) + 0.05 * kR * Vec3(u(rng), u(rng), 0));
        s.v.push_back(Vec3(0.1 * u(rng), 0.1 * u(rng), 0));
        s.w.push_back(Vec3::Zero());
        s.type.push_back(1);
      }
  return s;
}

[[noreturn]] void die(const std::string& m) {
  std::cerr << "bench_chute: " << m << "\n";
  std::exit(2);
}

/// Reads the data file written by write_state (LAMMPS atom_style sphere: Atoms "id type diameter
/// density x y z", Velocities "id vx vy vz wx wy wz").
State read_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) die("--read-state: cannot open '" + path + "'");
  State s;
  std::string line;
  long n = -1;
  double a, b;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    if (line.find("atoms") != std::string::npos) ls >> n;
    if (line.find("xlo xhi") != std::string::npos) { ls >> a >> b; s.L = b - a; }
    if (line.find("zlo zhi") != std::string::npos) ls >> s.zlo >> s.zhi;
    if (line.rfind("Atoms", 0) == 0 || line.rfind("Velocities", 0) == 0) {
      const bool atoms = line[0] == 'A';
      if (n <= 0) die("--read-state: '" + path + "' has no atom count before its sections");
      if (atoms) { s.x.assign(n, Vec3::Zero()); s.type.assign(n, 1); }
      else { s.v.assign(n, Vec3::Zero()); s.w.assign(n, Vec3::Zero()); }
      std::getline(in, line);  // blank
      for (long k = 0; k < n; ++k) {
        long id, type;
        double dia, rho;
        if (!std::getline(in, line)) die("--read-state: '" + path + "' ends inside a section");
        std::istringstream r(line);
        r >> id;
        if (id < 1 || id > n) die("--read-state: bad atom id in '" + path + "'");
        if (atoms) r >> type >> dia >> rho >> s.x[id - 1][0] >> s.x[id - 1][1] >> s.x[id - 1][2];
        if (atoms) s.type[id - 1] = int(type);
        else r >> s.v[id - 1][0] >> s.v[id - 1][1] >> s.v[id - 1][2] >> s.w[id - 1][0] >> s.w[id - 1][1] >> s.w[id - 1][2];
        if (!r) die("--read-state: cannot parse '" + line + "' in '" + path + "'");
      }
    }
  }
  if (s.x.empty() || s.v.size() != s.x.size() || !(s.L > 0))
    die("--read-state: '" + path + "' lacks Atoms, Velocities or the box");
  return s;
}

State tile(const State& s, int k) {
  State t;
  t.L = s.L * k;
  t.zlo = s.zlo;
  t.zhi = s.zhi;
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b)
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        t.x.push_back(s.x[i] + Vec3(a * s.L, b * s.L, 0));
        t.v.push_back(s.v[i]);
        t.w.push_back(s.w[i]);
        t.type.push_back(s.type[i]);
      }
  return t;
}

/// Writes the state as a LAMMPS data file; beads of the rough base (fixed) get atom type 2.
void write_state(const std::string& path, const ParticleStore& p, double L, double zlo, double zhi) {
  std::FILE* fd = std::fopen(path.c_str(), "w");
  if (!fd) die("cannot write '" + path + "'");
  std::fprintf(fd, "chute benchmark state\n\n%zu atoms\n2 atom types\n\n", p.size());
  std::fprintf(fd, "0 %.17g xlo xhi\n0 %.17g ylo yhi\n%.17g %.17g zlo zhi\n\nAtoms # sphere\n\n", L, L, zlo, zhi);
  auto wrap = [L](double a) { return a - L * std::floor(a / L); };  // periodic x and y into [0, L)
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(fd, "%zu %d %.17g %.17g %.17g %.17g %.17g\n", i + 1, p.motion[i] == kFixed ? 2 : 1, 2 * p.r[i], kRho,
                 wrap(p.x[i][0]), wrap(p.x[i][1]), p.x[i][2]);
  std::fprintf(fd, "\nVelocities\n\n");
  for (std::size_t i = 0; i < p.size(); ++i)
    std::fprintf(fd, "%zu %.17g %.17g %.17g %.17g %.17g %.17g\n", i + 1, p.v[i][0], p.v[i][1], p.v[i][2],
                 p.w[i][0], p.w[i][1], p.w[i][2]);
  std::fclose(fd);
}

/// A "Key: value kB" field of a /proc file of this process now (0 where unavailable).
long proc_kb(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::atol(line.c_str() + key.size());
  return 0;
}
/// Resident memory (kB).
long rss_kb() { return proc_kb("/proc/self/status", "VmRSS:"); }
/// Resident memory on transparent huge pages (kB).
long huge_kb() { return proc_kb("/proc/self/smaps_rollup", "AnonHugePages:"); }

/// Sums v[0..n) over the ranks of a run over several (--mpi-slabs); nothing alone.
[[maybe_unused]] bool g_mpi = false;  // (only read where built with MPI)
void sum_ranks(double* v, int n) {
#ifdef AVAL_WITH_MPI
  if (g_mpi) MPI_Allreduce(MPI_IN_PLACE, v, n, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
#endif
}
double max_ranks(double v) {
#ifdef AVAL_WITH_MPI
  if (g_mpi) MPI_Allreduce(MPI_IN_PLACE, &v, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
#endif
  return v;
}
bool g_root = true;  // prints (rank 0)

/// Mean x velocity of the flowing beads (the fixed base excluded), and the packing fraction of the slab zlo < z < zhi of the box
/// (volume of the grains whose centre lies in it over the slab's volume).
struct Sample { double vx, packing; };
/// (Over ranks: of the particles every rank owns, summed.)
Sample sample(const Simulation& sim, double L, double zlo, double zhi) {
  const ParticleStore& p = sim.particles();
  double sum[3] = {0, 0, 0};  // vx, moving, volume
  for (std::size_t i = 0; i < sim.owned_count(); ++i) {
    if (p.motion[i] != kFixed) {
      sum[0] += p.v[i][0];
      sum[1] += 1;
    }
    if (p.x[i][2] > zlo && p.x[i][2] < zhi) sum[2] += 4.0 / 3.0 * M_PI * std::pow(p.r[i], 3);
  }
  sum_ranks(sum, 3);
  return {sum[0] / std::max(sum[1], 1.0), sum[2] / (L * L * (zhi - zlo))};
}
}  // namespace

int main(int argc, char** argv) {
  po::options_description od("bench_chute options");
  od.add_options()("help", "this text")
      ("mpi-slabs", "run over the ranks of mpirun, in slabs along x (built with MPI)")
      ("balance-threshold", po::value<double>()->default_value(0.02),
       "--mpi-slabs: move the slab bounds when max / mean compute time - 1 exceeds this (0: never)")
      ("balance-every", po::value<int>()->default_value(10), "--mpi-slabs: look every this many list builds")
      ("particles", po::value<long>()->default_value(30000), "lattice start: number of beads")
      ("spacing", po::value<double>()->default_value(1.1), "lattice start: spacing in diameters")
      ("depth", po::value<double>()->default_value(20), "lattice start: settled depth in diameters")
      ("seed", po::value<unsigned>()->default_value(42), "lattice start: jitter seed")
      ("rough-base", "lattice start: a layer of fixed beads on the base plane (a steady flow needs it)")
      ("read-state", po::value<std::string>(), "start from this data file instead of a lattice")
      ("tile", po::value<int>()->default_value(1), "tile the start state k x k times in x and y")
      ("perturb", po::value<double>()->default_value(0), "random x-y displacement of every bead up to this (m), seeded by --seed")
      ("write-initial", po::value<std::string>(), "write the start state (for the peers) and go on")
      ("write-state", po::value<std::string>(), "write the state at the end")
      ("warmup", po::value<long>()->default_value(500), "steps before the timed ones")
      ("steps", po::value<long>()->default_value(2000), "timed steps")
      ("angle", po::value<double>()->default_value(26), "incline (deg)")
      ("law", po::value<std::string>()->default_value("hooke"), "hooke | walton")
      ("dt", po::value<double>()->default_value(5e-6), "time step (s)")
      ("skin", po::value<double>()->default_value(0.1),
       "Verlet skin in diameters (0.1: this flow's fastest of 0.06-0.2 under the engine's list "
       "test; the peers' scripts default to 0.2)")
      ("sample-every", po::value<long>()->default_value(0), "sample vx and packing every k timed steps (0: at the end)")
      ("slab", po::value<std::string>()->default_value("5,12"), "packing slab zlo,zhi in diameters")
      ("series", "print every sample as a JSON line {\"sample\": ...} before the summary")
      ("progress", po::value<long>()->default_value(0), "print a progress line every k steps (stderr)")
      ("energy", "energy ledger on")
      ("record", "per-contact records of the base on")
      ("far-walls", po::value<int>()->default_value(0), "extra walls far above the flow")
      ("frictionless", "mu = 0 (no tangential law, no rotation)")
      ("sort-every", po::value<int>()->default_value(20), "spatial re-sort every this many list builds (0: never)")
      ("at-rest", "start with every bead at rest (v = w = 0)")
      ("sleep-speed", po::value<double>()->default_value(0), "sleeping grains: speed (m/s; 0: off)")
      ("sleep-steps", po::value<int>()->default_value(1000), "sleeping grains: steps below the speed")
      ("compare-step-loop", po::value<long>()->default_value(0),
       "instead of the timed run: chunks of this many steps alternately by step() calls and by one "
       "run() call (fused kicks), each chunk timed; prints the median time per step of each");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, od), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    die(std::string(e.what()) + " (see --help)");
  }
  if (vm.count("help")) { std::cout << od << "\n"; return 0; }
  if (vm.count("mpi-slabs")) {
#ifdef AVAL_WITH_MPI
    MPI_Init(&argc, &argv);
    g_mpi = true;
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    g_root = rank == 0;
    std::atexit([] { MPI_Finalize(); });
    if (vm.count("write-state") || vm.count("write-initial") || vm["compare-step-loop"].as<long>() > 0 ||
        vm["sleep-speed"].as<double>() > 0 || vm.count("energy"))
      die("--mpi-slabs: not with --write-state, --write-initial, --compare-step-loop, --sleep-speed or --energy");
#else
    die("--mpi-slabs: this build has no MPI (configure with AVAL_WITH_MPI=ON)");
#endif
  }
  const std::string law = vm["law"].as<std::string>();
  if (law != "hooke" && law != "walton") die("--law = '" + law + "'; allowed: hooke, walton");
  const int k_tile = vm["tile"].as<int>();
  if (k_tile < 1) die("--tile = " + std::to_string(k_tile) + "; allowed: >= 1");
  double zs_lo = 5, zs_hi = 12;
  if (std::sscanf(vm["slab"].as<std::string>().c_str(), "%lf,%lf", &zs_lo, &zs_hi) != 2 || !(zs_hi > zs_lo))
    die("--slab = '" + vm["slab"].as<std::string>() + "'; allowed: zlo,zhi in diameters with zhi > zlo");

  State s0 = vm.count("read-state") ? read_state(vm["read-state"].as<std::string>())
                                    : lattice(vm["particles"].as<long>(), vm["spacing"].as<double>(),
                                              vm["depth"].as<double>(), vm["seed"].as<unsigned>(),
                                              vm.count("rough-base") > 0);
  State s = k_tile > 1 ? tile(s0, k_tile) : std::move(s0);
  if (vm.count("at-rest"))
    for (std::size_t i = 0; i < s.x.size(); ++i) s.v[i] = s.w[i] = Vec3::Zero();
  if (const double eps = vm["perturb"].as<double>(); eps > 0) {
    // an ensemble of runs from one state: displacements far below any contact scale
    std::mt19937 rng(vm["seed"].as<unsigned>());
    std::uniform_real_distribution<double> u(-eps, eps);
    for (auto& x : s.x) {
      x[0] += u(rng);
      x[1] += u(rng);
      for (int k = 0; k < 2; ++k) x[k] -= s.L * std::floor(x[k] / s.L);
    }
  }
  const double angle = vm["angle"].as<double>() * M_PI / 180;
  SimulationParams prm;
  prm.dt = vm["dt"].as<double>();
  prm.gravity = Vec3(kG * std::sin(angle), 0, -kG * std::cos(angle));
  prm.domain_lo = Vec3(0, 0, s.zlo);
  prm.domain_hi = Vec3(s.L, s.L, s.zhi);
  prm.periodic = {true, true, false};
  prm.normal_law = law == "walton" ? NormalLawKind::WaltonBraun : NormalLawKind::LinearSpringDashpot;
  prm.skin = vm["skin"].as<double>() * kD;
  prm.track_energy = vm.count("energy") > 0;
  prm.sleep_speed = vm["sleep-speed"].as<double>();
  prm.sleep_steps = vm["sleep-steps"].as<int>();
  prm.sort_every = vm["sort-every"].as<int>();
  const bool frictionless = vm.count("frictionless") > 0;
  PairTable t(1);
  t.set(0, 0, make_pair_params(25000, 0.5, frictionless ? 0 : 5250, frictionless ? 0 : 30));
  Simulation sim(prm, t, {{"glass", kRho, 1e7, 0.21}});
  const int base = sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 0, "base");
  sim.walls().walls[base].record_contacts = vm.count("record") > 0;
  for (int k = 0; k < vm["far-walls"].as<int>(); ++k) {
    Rectangle r;
    r.centre = Vec3(s.L / 2, s.L / 2, prm.domain_hi[2] - 0.01 - 0.001 * k);
    r.u = Vec3::UnitX();
    r.v = -Vec3::UnitY();
    r.half_u = r.half_v = s.L / 2;
    sim.walls().add(r, 0, "far" + std::to_string(k));
  }
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    if (s.type[i] == 2) sim.add_fixed_particle(s.x[i], kR, 0);
    else sim.add_particle(s.x[i], s.v[i], kR, 0);
  }
  for (std::size_t i = 0; i < s.x.size(); ++i) sim.particles_mutable().w[i] = s.w[i];
  s.x = s.v = s.w = {};
  s.type = {};  // the engine holds the state now (and the peak memory is the engine's)
#ifdef AVAL_WITH_MPI
  std::shared_ptr<mpi::SlabDomain> slabs;
  if (g_mpi) {
    mpi::SlabDomain::Balance b;
    b.threshold = vm["balance-threshold"].as<double>();
    b.every = vm["balance-every"].as<int>();
    slabs = mpi::make_slabs(MPI_COMM_WORLD, prm, 0, b);
    sim.set_domain(slabs);
  }
#endif
  if (vm.count("write-initial"))
    write_state(vm["write-initial"].as<std::string>(), sim.particles(), s.L, s.zlo, s.zhi);

  const long warm = vm["warmup"].as<long>(), steps = vm["steps"].as<long>();
  const long progress = vm["progress"].as<long>(), every = vm["sample-every"].as<long>();
  const double zlo = zs_lo * kD, zhi = zs_hi * kD;
  const bool series = vm.count("series") > 0;
  sim.setup();
  const auto tstart = std::chrono::steady_clock::now();
  auto report = [&](long done, long total) {
    if (progress <= 0 || done % progress != 0) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - tstart).count();
    const Sample q = sample(sim, s.L, zlo, zhi);
    if (!g_root) return;
    std::fprintf(stderr, "t = %.4f s  step %ld/%ld  %.0f steps/s  ETA %.0f s  mean vx %.4f m/s  packing %.4f  asleep %zu\n",
                 sim.time(), done, total, done / el, (total - done) * el / std::max(done, 1L), q.vx, q.packing,
                 sim.sleeping_count());
  };
  // run() between the steps at which something is observed (its fused kicks need an unbroken run)
  auto next_event = [&](long done, long total, long every_k, long offset) {
    long next = total;
    if (every_k > 0) next = std::min(next, (done / every_k + 1) * every_k);
    if (progress > 0) next = std::min(next, ((offset + done) / progress + 1) * progress - offset);
    return next;
  };
  for (long k = 0; k < warm;) {
    const long next = next_event(k, warm, 0, 0);
    sim.run(next - k);
    k = next;
    report(k, warm + steps);
  }
  if (const long chunk = vm["compare-step-loop"].as<long>(); chunk > 0) {
    // within one process, so that the machine's slow and fast phases hit both alike
    std::vector<double> by_step, by_run;
    for (long k = 0; k + 2 * chunk <= steps; k += 2 * chunk) {
      for (int vv = 0; vv < 2; ++vv) {
        // order A B, B A, ...: a chunk as long as the rebuild interval would otherwise put every
        // rebuild in the same variant's chunks
        const int variant = (k / (2 * chunk)) % 2 ? 1 - vv : vv;
        const auto a = std::chrono::steady_clock::now();
        if (variant == 0)
          for (long j = 0; j < chunk; ++j) sim.step();
        else
          sim.run(chunk);
        (variant == 0 ? by_step : by_run)
            .push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count() / chunk);
      }
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : 0.5 * (v[(v.size() - 1) / 2] + v[v.size() / 2]);
    };
    int faster = 0;
    for (std::size_t k = 0; k < by_run.size(); ++k) faster += by_run[k] < by_step[k];
    std::printf("{\"particles\": %zu, \"threads\": %d, \"chunks\": %zu, \"step_loop_s_per_step\": %.4e, "
                "\"run_s_per_step\": %.4e, \"speedup_run\": %.4f, \"chunks_run_faster\": %d}\n",
                sim.particles().size(), omp_get_max_threads(), by_run.size(), median(by_step), median(by_run),
                median(by_step) / median(by_run), faster);
    return 0;
  }
  const long builds0 = sim.list_builds();
  double sv = 0, sv2 = 0, sp = 0, sp2 = 0;
  long ns = 0;
  double timed = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps;) {
    const long next = next_event(k, steps, every, warm);
    sim.run(next - k);
    k = next;
    if ((every > 0 && k % every == 0) || (every <= 0 && k == steps) || (progress > 0 && (warm + k) % progress == 0)) {
      timed += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if ((every > 0 && k % every == 0) || (every <= 0 && k == steps)) {
        const Sample q = sample(sim, s.L, zlo, zhi);
        sv += q.vx; sv2 += q.vx * q.vx; sp += q.packing; sp2 += q.packing * q.packing;
        ++ns;
        if (series && g_root)
          std::printf("{\"sample\": %ld, \"t\": %.6f, \"vx\": %.8g, \"packing\": %.8g}\n", ns, sim.time(), q.vx,
                      q.packing);
      }
      report(warm + k, warm + steps);
      t0 = std::chrono::steady_clock::now();
    }
  }
  timed += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (vm.count("write-state")) write_state(vm["write-state"].as<std::string>(), sim.particles(), s.L, s.zlo, s.zhi);
  sim.update_contact_counts();
  // (over ranks: the owned particles' contacts and list rows, summed; the slowest rank's time)
  double counts[3] = {0, double(sim.owned_count()), double(sim.pair_list().j.size())};
  for (std::size_t i = 0; i < sim.owned_count(); ++i) counts[0] += sim.particles().contacts[i];
  sum_ranks(counts, 3);
  const double contacts = counts[0], beads = counts[1];
  timed = max_ranks(timed);
  const double per_bead = 1.0 / beads;
  int ranks = 1;
  std::string slab_figures;  // the balance's: bounds along x (m), moves, the last imbalance
#ifdef AVAL_WITH_MPI
  if (g_mpi) {
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
    std::ostringstream o;
    o << ", \"slab_bounds_m\": [";
    for (std::size_t r = 1; r + 1 < slabs->bounds().size(); ++r) o << (r > 1 ? ", " : "") << slabs->bounds()[r];
    o << "], \"rebalances\": " << slabs->rebalances() << ", \"imbalance_last\": " << slabs->last_imbalance()
      << ", \"halo_copies\": " << max_ranks(double(slabs->halo_count()))
      << ", \"mpi_s_max\": " << max_ranks(slabs->mpi_seconds())
      << ", \"compute_s_max\": " << max_ranks(slabs->compute_seconds())
      << ", \"compute_s_min\": " << -max_ranks(-slabs->compute_seconds())
      << ", \"bytes_sent_max\": " << max_ranks(slabs->bytes_sent())
      << ", \"owned_max\": " << max_ranks(double(sim.owned_count()));
    slab_figures = o.str();
  }
#endif
  if (!g_root) return 0;
  const double mv = sv / ns, mp = sp / ns;
  const double sdv = std::sqrt(std::max(0.0, sv2 / ns - mv * mv)), sdp = std::sqrt(std::max(0.0, sp2 / ns - mp * mp));
  std::printf("{\"code\": \"ours\", \"law\": \"%s\", \"ranks\": %d, \"threads\": %d, \"particles\": %.0f, \"steps\": %ld, "
              "\"wall_s\": %.4f, \"particle_steps_per_s\": %.4e, \"list_builds\": %ld, \"samples\": %ld, "
              "\"mean_vx_m_s\": %.6f, \"sd_vx_m_s\": %.6f, \"packing\": %.5f, \"sd_packing\": %.5f, "
              "\"slab_d\": [%g, %g], \"box_L_m\": %.6f, \"rss_end_kB\": %ld, \"huge_pages_end_kB\": %ld, \"asleep_end\": %zu, \"list_entries_per_bead\": %.3f, \"contacts_per_bead\": %.3f%s}\n",
              law.c_str(), ranks, omp_get_max_threads(), beads, steps, timed,
              beads * steps / timed, sim.list_builds() - builds0, ns, mv, sdv, mp,
              sdp, zs_lo, zs_hi, s.L, rss_kb(), huge_kb(), sim.sleeping_count(), counts[2] * per_bead,
              0.5 * contacts * per_bead, slab_figures.c_str());
}
