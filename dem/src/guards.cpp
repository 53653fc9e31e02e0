// The guards of a step, each stopping the run with a message that names the particle, the value
// and what is allowed: the time step against the critical step of the stiffest contact
// (dt_c = 2 / omega, omega = sqrt(k / m_eff) for the normal and the tangential mode, the normal
// one reduced by sqrt(1 + zeta^2) - zeta for a damped linear spring); after the first half kick
// the domain, non-finite values, the lists' validity from the displacements since the build and
// the thin walls' step length; after the second the kinetic energy's jump.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "dem/simulation.h"
#include "kick.h"
#include "messages.h"

namespace dem {

using detail::vec_str;

TimeStepLimit Simulation::time_step_limit() const {
  TimeStepLimit lim;
  const bool hyst = prm_.normal_law == NormalLawKind::WaltonBraun;
  const int nm = int(materials_.size());
  std::vector<double> mmin(nm, std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < p_.size(); ++i)
    mmin[p_.material[i]] = std::min(mmin[p_.material[i]], p_.m[i]);
  std::vector<char> wall_mat(nm, 0);
  for (const auto& w : walls_.walls)
    if (w.material >= 0 && w.material < nm) wall_mat[w.material] = 1;
  double best = std::numeric_limits<double>::infinity();
  for (int a = 0; a < nm; ++a) {
    if (!std::isfinite(mmin[a])) continue;
    for (int b = 0; b < nm; ++b) {
      if (!pairs_.is_set(a, b)) continue;
      const PairParams& pp = pairs_(a, b);
      const double kn = hyst ? pp.kn2 : pp.kn1;
      const double ks = hyst ? pp.ks2 : pp.ks1;
      auto consider = [&](double inv_mass, const char* partner) {
        // normal mode, and the tangential mode (translation + rotation of spheres: 1/m + r^2/I =
        // 3.5/m per sphere)
        const double wn = std::sqrt(kn * inv_mass);
        const double wt = std::sqrt(ks * 3.5 * inv_mass);
        double dtn = 2.0 / wn;
        if (!hyst) {
          const double z = pp.damping_ratio;
          dtn *= std::sqrt(1 + z * z) - z;
        }
        const double dtt = wt > 0 ? 2.0 / wt : std::numeric_limits<double>::infinity();
        const double d = std::min(dtn, dtt);
        if (d < best) {
          best = d;
          std::ostringstream s;
          s << "pair " << materials_[a].name << "-" << materials_[b].name << " (" << partner
            << "), " << (dtn <= dtt ? "normal" : "tangential") << " stiffness "
            << (dtn <= dtt ? kn : ks) << " N/m" << (hyst ? " (stiffest branch k2)" : "")
            << ", smallest mass " << mmin[a] << " kg";
          lim.reason = s.str();
          lim.omega = dtn <= dtt ? wn : wt;
        }
      };
      if (std::isfinite(mmin[b])) consider(1.0 / mmin[a] + 1.0 / mmin[b], "particle-particle");
      if (wall_mat[b]) consider(1.0 / mmin[a], "particle-wall");
    }
  }
  lim.dt_critical = best;
  return lim;
}

void Simulation::check_time_step() const {
  const TimeStepLimit lim = time_step_limit();
  if (!std::isfinite(lim.dt_critical)) return;
  const double allowed = prm_.max_dt_fraction * lim.dt_critical;
  if (prm_.dt > allowed) {
    std::ostringstream s;
    s << "time step dt = " << prm_.dt << " s is above the allowed " << allowed
      << " s = max_dt_fraction " << prm_.max_dt_fraction << " x critical step "
      << lim.dt_critical << " s (set by " << lim.reason << "); choose dt <= " << allowed << " s";
    throw Error(s.str());
  }
}

void Simulation::set_dt(double dt) {
  const double old = prm_.dt;
  prm_.dt = dt;
  try {
    if (!(dt > 0) || !std::isfinite(dt)) throw Error("set_dt: dt must be finite and > 0");
    check_time_step();
  } catch (...) {
    prm_.dt = old;
    throw;
  }
}

void Simulation::after_first_kick(const detail::KickSums& k) {
  const long out = k.out, bad = k.bad_x;
  if (bad >= 0) fail("non-finite position or velocity (the run went unstable)", std::size_t(bad));
  if (out >= 0 && !prm_.outflow)
    fail("a particle left the domain " + vec_str(prm_.domain_lo) + " - " +
             vec_str(prm_.domain_hi) + " (enable outflow to remove such particles)",
         std::size_t(out));
  // The lists stay complete while no pair and no particle-wall gap can have closed by more than
  // the skin since the build. Bounds, from the displacements u_i = x_i - x_i(build):
  // - a pair closes by at most |u_i - u_j| <= min(2 max_i |u_i|, |u_max - u_min|), u_min and
  //   u_max the componentwise bounds of the u_i (a Galilean bound: a flow that mostly translates,
  //   as an avalanche down a chute does, keeps its list far longer than under 2 max |u_i|);
  // - a particle closes on a plane (unit normal n towards the particles) by at most
  //   max_i (-u_i . n) <= sum_k max(-u_min,k n_k, -u_max,k n_k), and on any wall by at most
  //   max |u_i|; plus the walls' own displacement since the build.
  // An outflowing particle is removed at the next list build, not by a build of its own: in a
  // draining canal beads leave every few steps, and a build per departure made the list builds
  // half of the run time. While any particle is beyond the domain the builds come at least as
  // often as under 2 max |u_i| <= skin (at most skin / (2 v dt) steps after a departure): a
  // Galilean bound alone could keep departed beads, moving on with their neighbours of the
  // last build (only other leaving beads can be there: the domain ends past every wall), for
  // as long as the flow translates.
  // Over several processes the bounds are those of all of them (dem/domain.h): every process
  // then rebuilds at the same step.
  double disp2 = k.disp2, dmin[3] = {k.dmin[0], k.dmin[1], k.dmin[2]},
         dmax[3] = {k.dmax[0], k.dmax[1], k.dmax[2]};
  bool any_out = out >= 0;
  if (distributed()) {
    double v[9] = {disp2, -dmin[0], -dmin[1], -dmin[2], dmax[0], dmax[1], dmax[2],
                   any_out ? 1.0 : 0.0, need_rebuild_ ? 1.0 : 0.0};
    domain_->max_all(v, 9);
    disp2 = v[0];
    for (int a = 0; a < 3; ++a) dmin[a] = -v[1 + a], dmax[a] = v[4 + a];
    any_out = v[7] > 0;
    need_rebuild_ = v[8] > 0;
  }
  const double d = std::sqrt(disp2);
  double span2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double s = std::max(dmax[a] - dmin[a], 0.0);
    span2 += s * s;
  }
  const double pair_bound = any_out ? 2 * d : std::min(2 * d, std::sqrt(span2));
  // with no particle the bounds are +-inf (and inf * 0 in the plane's bound would be NaN)
  const bool any = dmin[0] <= dmax[0];
  double wall_bound = 0;
  for (const Wall& w : walls_.walls) {
    if (!w.active) continue;
    double b = d;
    if (w.kind == WallKind::Plane && any) {
      const Vec3& nrm = walls_.planes[std::size_t(w.index)].normal;
      double a_n = 0;
      for (int a = 0; a < 3; ++a) a_n += std::max(-dmin[a] * nrm[a], -dmax[a] * nrm[a]);
      b = std::min(b, std::max(a_n, 0.0));
    }
    wall_bound = std::max(wall_bound, b);
  }
  if (pair_bound > skin_ || wall_bound + wall_disp_since_build_ > skin_) need_rebuild_ = true;
  // A thin wall's crossing is found from the triangles in a grain's wall list, which hold every
  // one within its radius: a grain that moved more than its radius in one step could have
  // crossed one outside it. No grain did while none moved that far since the last build.
  if (d > min_radius_) check_step_lengths();
}

void Simulation::check_step_lengths() const {
  int thin = -1;
  for (int w = 0; w < int(walls_.size()) && thin < 0; ++w)
    if (walls_.walls[w].active && is_thin(walls_, w)) thin = w;
  if (thin < 0) return;
  for (std::size_t i = 0; i < p_.size(); ++i) {
    if (p_.motion[i] != kFree) continue;
    const double step = p_.v[i].norm() * prm_.dt;
    if (!(step > p_.r[i])) continue;
    std::ostringstream s;
    s << "moved " << step << " m in one step (speed " << p_.v[i].norm()
      << " m/s), more than its radius " << p_.r[i] << " m, with thin wall '"
      << walls_.walls[thin].name << "' (a triangle mesh or two-sided rectangle) in the scene: "
      << "such a step could cross a thin wall unseen; the largest "
      << "safe speed at dt = " << prm_.dt << " s is r / dt = " << p_.r[i] / prm_.dt
      << " m/s (lower dt)";
    fail(s.str(), i);
  }
}

void Simulation::after_second_kick(double kt, double kr, double pg, long bad) {
  const std::size_t n = p_.size();
  if (bad >= 0) fail("non-finite velocity (the run went unstable)", std::size_t(bad));
  // energy jump guard: a blow-up grows exponentially, physics does not multiply KE per step
  const double floor_e = energy_floor_;
  // reference: the largest KE of the recent past (decays by 0.1 % a step), plus what the contacts
  // could give back (sum F_n^2 / 2 k_n^1 at the previous evaluation), so that a collision or the
  // release of initial overlaps never looks like a jump
  reference_kinetic_ = std::max(last_kinetic_ + last_elastic_bound_, reference_kinetic_ * 0.999);
  last_elastic_bound_ = elastic_bound_;
  if (kt > prm_.energy_jump_factor * reference_kinetic_ + floor_e) {
    std::size_t imax = 0;
    for (std::size_t i = 1; i < n; ++i)
      if (p_.v[i].squaredNorm() > p_.v[imax].squaredNorm()) imax = i;
    std::ostringstream s;
    s << "kinetic energy jumped from " << reference_kinetic_
      << " J (recent maximum of kinetic plus contact elastic energy) to " << kt
      << " J in one step (factor above energy_jump_factor " << prm_.energy_jump_factor
      << "); the fastest particle is reported";
    fail(s.str(), imax);
  }
  last_kinetic_ = kt;
  if (prm_.track_energy) {
    ledger_.kinetic_translation = kt;
    ledger_.kinetic_rotation = kr;
    ledger_.gravity = pg;
  }
}

}  // namespace dem
