// bench/chute: a periodic inclined chute (x and y periodic, frictional base plane), monodisperse
// glass beads, linear spring-dashpot kn = 25 000 N/m, e_n = 0.5, kt = 5 250 N/m, mu = tan 30 deg,
// dt = 5e-6 s. Prints particle-steps per second of the timed steps, and the flow's mean velocity
// and packing fraction, as one JSON line.
//   bench_chute [n_particles=30000] [steps=2000] [warmup_steps=500] [angle_deg=26] [law=hooke|walton]
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>

#include "dem/simulation.h"

using namespace dem;

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 30000;
  const long steps = argc > 2 ? std::atol(argv[2]) : 2000;
  const long warm = argc > 3 ? std::atol(argv[3]) : 500;
  const double angle = (argc > 4 ? std::atof(argv[4]) : 26.0) * M_PI / 180;
  const std::string law = argc > 5 ? argv[5] : "hooke";
  const double R = 2.466e-3, d = 2 * R, rho = 2500, g = 9.81;
  const double depth_d = 20;  // flow depth in diameters
  // lattice spacing 1.1 d: n = nx * ny * nz with nz ~ depth_d / 1.1 * (packing ratio)
  const int nz = int(std::lround(depth_d * 0.6 / (M_PI / 6) / 1.1 / 1.1));  // ~ 20 d settled
  const int nxy = int(std::ceil(std::sqrt(double(n) / nz)));
  const double h = (argc > 6 ? std::atof(argv[6]) : 1.1) * d, L = nxy * h;  // lattice spacing
  SimulationParams prm;
  prm.dt = 5e-6;
  prm.gravity = Vec3(g * std::sin(angle), 0, -g * std::cos(angle));
  prm.domain_lo = Vec3(0, 0, -0.01);
  prm.domain_hi = Vec3(L, L, nz * h * 3 + 0.05);
  prm.periodic = {true, true, false};
  prm.normal_law = law == "walton" ? NormalLawKind::WaltonBraun : NormalLawKind::LinearSpringDashpot;
  prm.skin = 0.2 * d;
  // optional features, to measure what each costs (environment variables, all off by default):
  // BENCH_ENERGY=1 energy ledger, BENCH_RECORD=1 per-contact records of the base,
  // BENCH_FAR_WALLS=n n extra walls far above the flow, BENCH_FRICTIONLESS=1 mu = 0 (no rotation)
  auto flag = [](const char* name) { const char* v = std::getenv(name); return v ? std::atoi(v) : 0; };
  prm.track_energy = flag("BENCH_ENERGY") != 0;
  const bool frictionless = flag("BENCH_FRICTIONLESS") != 0;
  PairTable t(1);
  t.set(0, 0, make_pair_params(25000, 0.5, frictionless ? 0 : 5250, frictionless ? 0 : 30));
  Simulation sim(prm, t, {{"glass", rho, 1e7, 0.21}});
  const int base = sim.walls().add(Plane{Vec3::Zero(), Vec3::UnitZ()}, 0, "base");
  sim.walls().walls[base].record_contacts = flag("BENCH_RECORD") != 0;
  for (int k = 0; k < flag("BENCH_FAR_WALLS"); ++k) {
    Rectangle r;
    r.centre = Vec3(L / 2, L / 2, prm.domain_hi[2] - 0.01 - 0.001 * k);
    r.u = Vec3::UnitX();
    r.v = -Vec3::UnitY();
    r.half_u = r.half_v = L / 2;
    sim.walls().add(r, 0, "far" + std::to_string(k));
  }
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  long placed = 0;
  for (int k = 0; k < nz * 2 && placed < n; ++k)
    for (int j = 0; j < nxy && placed < n; ++j)
      for (int i = 0; i < nxy && placed < n; ++i, ++placed)
        sim.add_particle(Vec3((i + 0.5) * h, (j + 0.5) * h, R + 0.001 + k * h) + 0.05 * R * Vec3(u(rng), u(rng), 0),
                         Vec3(0.1 * u(rng), 0.1 * u(rng), 0), R, 0);
  if (const char* path = std::getenv("BENCH_WRITE_LAMMPS_DATA")) {
    // the same initial state for the peers: LAMMPS/LIGGGHTS atom_style sphere data file
    FILE* fd = std::fopen(path, "w");
    const auto& p0 = sim.particles();
    std::fprintf(fd, "chute benchmark initial state\n\n%zu atoms\n1 atom types\n\n", p0.size());
    std::fprintf(fd, "0 %.10g xlo xhi\n0 %.10g ylo yhi\n%.10g %.10g zlo zhi\n\nAtoms # sphere\n\n", L, L,
                 prm.domain_lo[2], prm.domain_hi[2]);
    for (std::size_t i = 0; i < p0.size(); ++i)
      std::fprintf(fd, "%zu 1 %.10g %.10g %.12g %.12g %.12g\n", i + 1, 2 * p0.r[i], rho, p0.x[i][0],
                   p0.x[i][1], p0.x[i][2]);
    std::fprintf(fd, "\nVelocities\n\n");
    for (std::size_t i = 0; i < p0.size(); ++i)
      std::fprintf(fd, "%zu %.12g %.12g %.12g 0 0 0\n", i + 1, p0.v[i][0], p0.v[i][1], p0.v[i][2]);
    std::fclose(fd);
  }
  sim.setup();
  sim.run(warm);
  const long builds0 = sim.list_builds();
  const auto t0 = std::chrono::steady_clock::now();
  sim.run(steps);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  double vx = 0, zmax = 0, vol = 0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < p.size(); ++i) {
    vx += p.v[i][0];
    zmax = std::max(zmax, p.x[i][2] + p.r[i]);
    vol += 4.0 / 3.0 * M_PI * std::pow(p.r[i], 3);
  }
  std::printf("{\"code\": \"ours\", \"law\": \"%s\", \"threads\": %d, \"particles\": %zu, \"steps\": %ld, "
              "\"wall_s\": %.4f, \"particle_steps_per_s\": %.4e, \"list_builds\": %ld, "
              "\"mean_vx_m_s\": %.5f, \"bulk_packing\": %.4f, \"box_L_m\": %.5f}\n",
              law.c_str(), omp_get_max_threads(), p.size(), steps, wall,
              double(p.size()) * steps / wall, sim.list_builds() - builds0, vx / p.size(),
              vol / (L * L * zmax), L);
}
