#include "canal_scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <random>
#include <sstream>

namespace canal {

namespace {

using dem::Vec3;

// the apps' parameter path of each CanalParams field (apps/common/study_parameters.cpp)
const char* parameter_path(const std::string& field) {
  static const std::map<std::string, const char*> path = {
      {"slope_deg", "Canal/Slope"}, {"tank_length", "Canal/Tank length"},
      {"flow_length", "Canal/Flow zone length"}, {"width", "Canal/Width"},
      {"wall_height", "Canal/Wall height"}, {"gate_opening", "Canal/Gate opening"},
      {"gate_opening_time", "Canal/Gate opening time"},
      {"gate_thickness", "Canal/Gate thickness"}, {"obstacle_shape", "Obstacle/Shape"},
      {"h_o", "Obstacle/Height"}, {"l_o", "Obstacle/Width"}, {"thickness", "Obstacle/Thickness"},
      {"face_from_end", "Obstacle/Distance from canal end"}, {"radius", "Grains/Mean radius"},
      {"radius_scatter", "Grains/Radius scatter"}, {"density", "Grains/Density"},
      {"fill_solid_fraction", "Grains/Fill solid fraction"}, {"fill_volume", "Grains/Fill volume"},
      {"lattice_spacing", "Grains/Lattice spacing"}, {"jitter", "Grains/Jitter"},
      {"dt_fraction", "Time/Time step fraction"}, {"max_wall_overlap", "Time/Maximum wall overlap"},
      {"sleep_speed", "Time/Sleep speed"}, {"sleep_steps", "Time/Sleep steps"},
      {"skin", "Time/Verlet skin"}, {"track_energy", "Output/Energy ledger"}};
  const auto it = path.find(field);
  return it == path.end() ? "" : it->second;
}

// "canal scene: parameter 'Canal/Gate opening' (gate_opening) = 0.9; allowed: ..."
template <class T>
void require(bool ok, const char* name, T value, const char* allowed) {
  if (ok) return;
  std::ostringstream s;
  const std::string entry = parameter_path(name);
  s << "canal scene: parameter ";
  if (entry.empty())
    s << "'" << name << "'";
  else
    s << "'" << entry << "' (" << name << ")";
  s << " = " << value << "; allowed: " << allowed;
  throw dem::Error(s.str());
}

void require_pair(const PairEntry& e, const char* name) {
  std::ostringstream s;
  const bool ok = std::isfinite(e.kn1) && e.kn1 > 0 && std::isfinite(e.ks1) && e.ks1 >= 0 &&
                  e.en > 0 && e.en <= 1 && e.phi_deg >= 0 && e.phi_deg < 90;
  if (ok) return;
  s << "canal scene: pair '" << name << "' = (k_n1 " << e.kn1 << " N/m, e_n " << e.en << ", k_s1 "
    << e.ks1 << " N/m, phi " << e.phi_deg
    << " deg); allowed: k_n1 > 0, 0 < e_n <= 1, k_s1 >= 0, 0 <= phi < 90";
  throw dem::Error(s.str());
}

double bead_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

}  // namespace

void validate(const CanalParams& p) {
  require(p.slope_deg > 0 && p.slope_deg < 90, "slope_deg", p.slope_deg, "(0, 90) deg");
  require(p.tank_length > 0, "tank_length", p.tank_length, "> 0 m");
  require(p.flow_length > 0, "flow_length", p.flow_length, "> 0 m");
  require(p.width > 0, "width", p.width, "> 0 m");
  require(p.wall_height > 0, "wall_height", p.wall_height, "> 0 m");
  require(p.obstacle_shape == "frontal" || p.obstacle_shape == "45deg", "obstacle_shape",
          p.obstacle_shape, "frontal | 45deg");
  require(p.h_o > 0 && p.h_o <= p.wall_height, "h_o", p.h_o, "(0, wall_height] m");
  require(p.l_o > 0 && p.l_o < p.width, "l_o", p.l_o, "(0, width) m");
  require(p.thickness > 0, "thickness", p.thickness, "> 0 m");
  require(p.gate_opening > 0 && p.gate_opening <= p.wall_height, "gate_opening", p.gate_opening,
          "(0, wall_height] m");
  require(p.gate_opening_time > 0 && p.gate_opening_time <= 10, "gate_opening_time",
          p.gate_opening_time, "(0, 10] s");
  require(p.gate_thickness > 0 && p.gate_thickness < 0.5 * p.flow_length, "gate_thickness",
          p.gate_thickness, "(0, flow_length / 2) m");
  require(p.face_from_end > 0 && p.face_from_end < p.flow_length, "face_from_end",
          p.face_from_end, "(0, flow_length) m");
  require(p.radius > 0 && p.radius < 0.1 * p.width, "radius", p.radius, "(0, width/10) m");
  require(p.radius_scatter >= 0 && p.radius_scatter < 0.5, "radius_scatter", p.radius_scatter,
          "[0, 0.5)");
  require(p.density > 0, "density", p.density, "> 0 kg/m^3");
  require(p.fill_solid_fraction > 0 && p.fill_solid_fraction < 0.75, "fill_solid_fraction",
          p.fill_solid_fraction, "(0, 0.75)");
  require(p.n_particles > 0 || p.fill_volume > 0, "fill_volume", p.fill_volume,
          "> 0 m^3 when n_particles <= 0");
  require(p.lattice_spacing > 1 && p.lattice_spacing < 3, "lattice_spacing", p.lattice_spacing,
          "(1, 3)");
  require(p.jitter >= 0 && p.jitter < 1, "jitter", p.jitter, "[0, 1)");
  const double bound = dem::SimulationParams{}.max_dt_fraction;  // the engine's default bound
  require(p.dt_fraction > 0 && p.dt_fraction <= bound, "dt_fraction", p.dt_fraction,
          ("(0, " + std::to_string(bound) + "] (the engine's max_dt_fraction)").c_str());
  require(p.max_wall_overlap > 0 && p.max_wall_overlap <= 1, "max_wall_overlap",
          p.max_wall_overlap, "(0, 1]");
  require(p.sleep_speed >= 0 && std::isfinite(p.sleep_speed), "sleep_speed", p.sleep_speed,
          ">= 0 (0: off)");
  require(p.sleep_steps >= 1, "sleep_steps", p.sleep_steps, ">= 1");
  require(!(p.track_energy && p.sleep_speed > 0), "track_energy", p.track_energy,
          "false while 'Time/Sleep speed' > 0 (the ledger sums every contact each step, sleeping "
          "grains skip theirs)");
  require(p.skin >= 0, "skin", p.skin, ">= 0 m");
  require(p.domain_start >= 0 && p.domain_start < p.tank_length + p.flow_length - p.face_from_end,
          "domain_start", p.domain_start, "[0, the obstacle's face) m (0: the whole canal)");
  require_pair(p.grain_grain, "grain-grain");
  require_pair(p.grain_wall, "grain-wall");
  require_pair(p.grain_obstacle, "grain-obstacle");
}

long requested_particles(const CanalParams& p) {
  if (p.n_particles > 0) return p.n_particles;
  // mean bead volume of the uniform radius distribution: <r^3> = R^3 (1 + dR^2)
  const double dR = p.radius_scatter;
  const double v = bead_volume(p.radius) * (1 + dR * dR);
  return std::max(1L, std::lround(p.fill_volume * p.fill_solid_fraction / v));
}

std::vector<dem::Material> make_materials(const CanalParams& p) {
  return {{"grain", p.density, p.E_grain, p.nu_grain},
          {"wall", p.density, p.E_wall, p.nu_wall},
          {"obstacle", p.density, p.E_obstacle, p.nu_obstacle}};
}

dem::PairTable make_pairs(const CanalParams& p) {
  dem::PairTable t(3);
  auto given = [](const PairEntry& e, const char* what) {
    return dem::make_pair_params(e.kn1, e.en, e.ks1, e.phi_deg, what);
  };
  if (p.derive_from_local) {
    const auto m = make_materials(p);
    t.set(0, 0, dem::derive_pair_params(m[0], m[0], p.radius, p.grain_grain.en,
                                        p.grain_grain.phi_deg, "grain-grain"));
    t.set(0, 1, dem::derive_pair_params(m[0], m[1], p.radius, p.grain_wall.en,
                                        p.grain_wall.phi_deg, "grain-wall"));
    t.set(0, 2, dem::derive_pair_params(m[0], m[2], p.radius, p.grain_obstacle.en,
                                        p.grain_obstacle.phi_deg, "grain-obstacle"));
  } else {
    t.set(0, 0, given(p.grain_grain, "grain-grain"));
    t.set(0, 1, given(p.grain_wall, "grain-wall"));
    t.set(0, 2, given(p.grain_obstacle, "grain-obstacle"));
  }
  // wall-wall pairs never occur; the table must be complete
  t.set(1, 1, t(0, 1));
  t.set(1, 2, t(0, 1));
  t.set(2, 2, t(0, 2));
  return t;
}

Vec3 canal_gravity(double slope_deg) {
  const double a = slope_deg * M_PI / 180.0;
  return 9.81 * Vec3(std::sin(a), -std::cos(a), 0.0);
}

dem::Box obstacle_box(const CanalParams& p, const CanalGeometry& g) {
  dem::Box b;
  if (p.obstacle_shape == "frontal") {
    b.half = Vec3(0.5 * p.thickness, 0.5 * p.h_o, 0.5 * p.l_o);
    b.centre = Vec3(g.face_x + 0.5 * p.thickness, 0.5 * p.h_o, g.z_centre);
  } else {
    // square prism of side s = l_o / sqrt(2), yawed 45 deg about y: its diagonal l_o lies along
    // z (projected width) and along x, the upstream edge at face_x
    const double s = p.l_o / std::sqrt(2.0);
    b.half = Vec3(0.5 * s, 0.5 * p.h_o, 0.5 * s);
    b.centre = Vec3(g.face_x + 0.5 * p.l_o, 0.5 * p.h_o, g.z_centre);
    b.rot = Eigen::AngleAxisd(M_PI / 4, Vec3::UnitY()).toRotationMatrix();
  }
  return b;
}

dem::Box gate_box(const CanalParams& p, const CanalGeometry& g) {
  dem::Box b;
  b.half = Vec3(0.5 * p.gate_thickness, 0.5 * p.wall_height, 0.5 * p.width);
  b.centre = Vec3(g.x_gate + 0.5 * p.gate_thickness, 0.5 * p.wall_height, 0.5 * p.width);
  return b;
}

void open_gate(dem::Simulation& sim, const CanalParams& p, const CanalGeometry& g) {
  dem::Wall& w = sim.walls().walls.at(std::size_t(g.wall_gate));
  w.velocity = Vec3(0, p.gate_opening / p.gate_opening_time, 0);
  w.move_until = sim.time() + p.gate_opening_time;
}

DepositVolume deposit_volume(const dem::ParticleStore& P, const CanalGeometry& g, double column) {
  if (!(column > 0)) throw dem::Error("deposit_volume: column side must be > 0");
  const int nx = std::max(1, int(std::ceil(g.x_gate / column)));
  const int nz = std::max(1, int(std::ceil(g.width / column)));
  std::vector<double> top(std::size_t(nx) * nz, 0.0);
  DepositVolume v;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec3& x = P.x[i];
    if (x.x() < 0 || x.x() >= g.x_gate) continue;
    v.solid += bead_volume(P.r[i]);
    const int ix = std::min(nx - 1, int(x.x() / column));
    const int iz = std::clamp(int(x.z() / column), 0, nz - 1);
    double& t = top[std::size_t(ix) * nz + iz];
    t = std::max(t, x.y() + P.r[i]);
  }
  // columns at the tank's ends and sides are cut by the walls: their area is what lies inside
  for (int ix = 0; ix < nx; ++ix)
    for (int iz = 0; iz < nz; ++iz) {
      const double ax = std::min(g.x_gate, (ix + 1) * column) - ix * column;
      const double az = std::min(g.width, (iz + 1) * column) - iz * column;
      v.bulk += top[std::size_t(ix) * nz + iz] * ax * az;
    }
  return v;
}

CanalScene build_canal(const CanalParams& p) {
  validate(p);
  CanalScene sc;
  CanalGeometry& g = sc.geom;
  g.x_gate = p.tank_length;
  g.x_end = p.tank_length + p.flow_length;
  g.width = p.width;
  g.z_centre = 0.5 * p.width;
  g.face_x = g.x_end - p.face_from_end;
  g.gravity = canal_gravity(p.slope_deg);

  const double Rmax = p.radius * (1 + p.radius_scatter);
  dem::SimulationParams sp;
  sp.dt = 1e-6;  // replaced below by dt_fraction * critical step
  sp.gravity = g.gravity;
  // grains leave the domain (and are removed) only past the canal's end, where they fall off the
  // base; the margins elsewhere catch a leak through a wall, which the engine then logs
  sp.domain_lo = Vec3(p.domain_start > 0 ? p.domain_start - 4 * Rmax : -0.05, -4 * Rmax, -0.05);
  sp.domain_hi = Vec3(g.x_end + 4 * Rmax, p.wall_height + 0.5, p.width + 0.05);
  sp.outflow = true;
  sp.normal_law = p.normal_law;
  sp.skin = p.skin;
  sp.max_wall_overlap_fraction = p.max_wall_overlap;
  sp.sleep_speed = p.sleep_speed;
  sp.sleep_steps = p.sleep_steps;
  sp.track_energy = p.track_energy;
  sc.sim = std::make_unique<dem::Simulation>(sp, make_pairs(p), make_materials(p));
  dem::Simulation& sim = *sc.sim;

  // --- walls (one-sided rectangles, normal u x v towards the grains)
  auto& ws = sim.walls();
  const double x0 = p.domain_start, L = g.x_end - x0, W = p.width, H = p.wall_height;
  {
    dem::Rectangle base;
    base.centre = Vec3(x0 + 0.5 * L, 0, 0.5 * W);
    base.u = Vec3::UnitZ(), base.v = Vec3::UnitX();  // normal +y
    base.half_u = 0.5 * W, base.half_v = 0.5 * L;
    g.wall_base = ws.add(base, 1, "base");
    dem::Rectangle left;
    left.centre = Vec3(x0 + 0.5 * L, 0.5 * H, 0);
    left.u = Vec3::UnitX(), left.v = Vec3::UnitY();  // normal +z
    left.half_u = 0.5 * L, left.half_v = 0.5 * H;
    g.wall_left = ws.add(left, 1, "left wall");
    dem::Rectangle right = left;
    right.centre.z() = W;
    right.u = Vec3::UnitY(), right.v = Vec3::UnitX();  // normal -z
    right.half_u = 0.5 * H, right.half_v = 0.5 * L;
    g.wall_right = ws.add(right, 1, "right wall");
    if (x0 == 0) {  // the tank: its back wall and the gate (a short canal has neither)
      dem::Rectangle back;
      back.centre = Vec3(0, 0.5 * H, 0.5 * W);
      back.u = Vec3::UnitY(), back.v = Vec3::UnitZ();  // normal +x
      back.half_u = 0.5 * H, back.half_v = 0.5 * W;
      ws.add(back, 1, "tank back wall");
      g.wall_gate = ws.add(gate_box(p, g), 1, "gate");
    }
  }
  if (p.obstacle) g.wall_obstacle = ws.add(obstacle_box(p, g), 2, "obstacle");

  // --- beads on a jittered cubic lattice in the tank, lowest potential energy first (none in a
  // short canal: its grains come through the upstream end)
  const long n = x0 > 0 ? 0 : requested_particles(p);
  const double a = 2 * Rmax * p.lattice_spacing;  // lattice step
  const double gap = a - 2 * Rmax;                // smallest clearance between two sites' beads
  const double amp = 0.5 * gap * p.jitter;        // |jitter| per axis, < gap / 2
  // per-axis jitter amp keeps the distance of face neighbours >= a - 2 amp > 2 Rmax; diagonal
  // neighbours are sqrt(2) a apart, farther still
  const double m0 = Rmax + 0.5 * gap;  // clearance from the walls
  const int nx = int(std::floor((g.x_gate - 2 * m0) / a)) + 1;
  const int ny = int(std::floor((H - 2 * m0) / a)) + 1;
  const int nz = int(std::floor((W - 2 * m0) / a)) + 1;
  const long sites = long(nx) * ny * nz;
  if (nx < 1 || nz < 1 || sites < n) {
    std::ostringstream s;
    s << "canal scene: the tank lattice holds " << std::max(0L, sites) << " beads (step " << a
      << " m, tank " << p.tank_length << " x " << H << " x " << W
      << " m) but " << n << " are requested; reduce 'n_particles' / 'fill_volume' or raise "
      << "'wall_height' / 'tank_length', or lower 'lattice_spacing'";
    throw dem::Error(s.str());
  }
  std::vector<Vec3> site(sites);
  std::vector<double> pot(sites);
  long k = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int l = 0; l < nz; ++l, ++k) {
        site[k] = Vec3(m0 + i * a, m0 + j * a, m0 + l * a);
        // place against the gate (x = x_gate - m0 for the last column)
        site[k].x() += (g.x_gate - 2 * m0) - (nx - 1) * a;
        pot[k] = -g.gravity.dot(site[k]);
      }
  std::vector<long> order(sites);
  std::iota(order.begin(), order.end(), 0L);
  std::stable_sort(order.begin(), order.end(), [&](long u, long v) { return pot[u] < pot[v]; });
  // the n lowest sites, then in storage order x-major (a deterministic, cache-friendly start)
  order.resize(n);
  std::sort(order.begin(), order.end());
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  sim.particles_mutable().reserve(n);
  for (long q : order) {
    const double r = p.radius * (1 + p.radius_scatter * unit(rng));
    const Vec3 j(amp * unit(rng), amp * unit(rng), amp * unit(rng));
    sim.add_particle(site[q] + j, Vec3::Zero(), r, 0);
    sc.mass_inserted += p.density * bead_volume(r);
  }

  // --- time step from the engine's critical step (stiffest branch, smallest mass, walls included);
  // a short canal has no grains yet: its step is the recorded run's (set by the caller)
  if (x0 > 0) {
    sc.dt_reason = "a short canal: the step of the run whose inflow it replays";
    return sc;
  }
  const dem::TimeStepLimit lim = sim.time_step_limit();
  sc.dt_critical = lim.dt_critical;
  sc.dt_reason = lim.reason;
  sim.set_dt(p.dt_fraction * lim.dt_critical);
  return sc;
}

// ---------------------------------------------------------------------------------------------

void MassBalance::init(const dem::ParticleStore& P) {
  mass_of_id.clear();
  present.clear();
  inserted_ = P.size();
  removed_ = 0;
  mass_inserted_ = mass_removed_ = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const auto id = P.id[i];
    if (id >= mass_of_id.size()) mass_of_id.resize(id + 1, 0.0), present.resize(id + 1, 0);
    mass_of_id[id] = P.m[i];
    present[id] = 1;
    mass_inserted_ += P.m[i];
  }
  mass_in_ = mass_inserted_;
}

void MassBalance::insert_last(const dem::Simulation& sim, std::size_t n) {
  const auto& P = sim.particles();
  for (std::size_t i = P.size() - std::min(n, P.size()); i < P.size(); ++i) {
    const auto id = P.id[i];
    if (id >= mass_of_id.size()) mass_of_id.resize(id + 1, 0.0), present.resize(id + 1, 0);
    mass_of_id[id] = P.m[i];
    present[id] = 1;
    mass_inserted_ += P.m[i];
    mass_in_ += P.m[i];
    ++inserted_;
  }
}

void MassBalance::check(const dem::ParticleStore& P, double t, std::size_t removed_count,
                        std::size_t inserted_count) {
  std::vector<char> now(present.size(), 0);
  double m_in = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const auto id = P.id[i];
    if (id >= present.size() || !present[id] || now[id]) {
      std::ostringstream s;
      s << "mass balance: particle id " << id << " in the canal at t = " << t
        << " s was never inserted or appears twice";
      throw dem::Error(s.str());
    }
    now[id] = 1;
    m_in += P.m[i];
  }
  for (std::size_t id = 0; id < present.size(); ++id)
    if (present[id] && !now[id]) {
      ++removed_;
      mass_removed_ += mass_of_id[id];
      present[id] = 0;
    }
  mass_in_ = m_in;
  const bool counts = P.size() + removed_ == inserted_ && removed_ == removed_count &&
                      inserted_ == inserted_count;
  const bool mass = std::abs(m_in + mass_removed_ - mass_inserted_) <= 1e-9 * mass_inserted_;
  if (!counts || !mass) {
    std::ostringstream s;
    s << "mass balance failed at t = " << t << " s: in canal " << P.size()
      << " beads (" << m_in << " kg) + removed " << removed_ << " (engine: "
      << removed_count << ", " << mass_removed_ << " kg) != inserted " << inserted_
      << " (engine: " << inserted_count << ", " << mass_inserted_ << " kg)";
    throw dem::Error(s.str());
  }
}

}  // namespace canal
