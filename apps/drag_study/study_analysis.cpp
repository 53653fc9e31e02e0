// The drag study's reduction at the end of the flow: the steady phase of the obstacle load
// (drag::detect_steady_phase, else the central 3/5 of the flow), its mean, moving-average std and
// raw scatter; h_top per window; the profiles averaged over the steady phase; D_c from the
// centre-line velocity of the fine windows (drag::detect_influence_zone, else the paper's
// 3.75 l_o); Cd by eq. (8) and Fr by eq. (2) at D_c.
#include <cmath>
#include <limits>

#include "study.h"

namespace drag_study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// count-weighted mean downstream velocity of an averaged profile (mean over all grain visits)
double bulk_ux(const dem::BinnedProfile& p) {
  double s = 0, n = 0;
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.count[k] > 0) s += p.mean[k].x() * double(p.count[k]), n += double(p.count[k]);
  return n > 0 ? s / n : kNaN;
}

}  // namespace

Reduction DragStudy::reduce() const {
  Reduction r;
  r.wall_total =
      st_.wall_seconds + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const auto& t = st_.t;
  const auto& F = st_.f_normal;
  if (t.size() < 3)
    throw dem::Error("the flow phase has " + std::to_string(t.size()) +
                     " load samples: raise Time/Flow time or lower Measurements/Sample interval");
  // --- load history and steady phase
  r.avg = dem::moving_average(t, F, prm_.moving_average);
  r.steady_source = "obstacle load";
  try {
    drag::SteadyPhaseOptions opt;
    opt.smoothing_window = prm_.moving_average;
    opt.tolerance = prm_.steady_tolerance;
    r.steady = drag::detect_steady_phase(t, F, opt);
  } catch (const dem::Error& e) {
    r.steady.t0 = t.front() + 0.2 * (t.back() - t.front());
    r.steady.t1 = t.back() - 0.2 * (t.back() - t.front());
    r.steady.fallback = true;
    r.steady_source = std::string("central 3/5 of the flow (") + e.what() + ")";
  }
  const double t0 = r.steady.t0, t1 = r.steady.t1;
  r.Fs = dem::stats_over(t, F, t0, t1);
  r.As = dem::stats_over(t, r.avg, t0, t1);
  r.scatter = dem::relative_scatter(t, F, r.avg, t0, t1);
  reduce_profiles(r);
  reduce_at_influence_zone(r);
  return r;
}

// h_top per paper window and the steady-phase time averages of the profiles
void DragStudy::reduce_profiles(Reduction& r) const {
  const auto& t = st_.t;
  for (std::size_t k = 0; k < paper_w_.size(); ++k) {
    dem::RunningStats rs;
    for (std::size_t j = 0; j < st_.h_paper[k].size(); ++j)
      if (r.in_steady(t[j]) && std::isfinite(st_.h_paper[k][j])) rs.add(st_.h_paper[k][j]);
    r.trows.push_back({paper_w_[k].ds_over_lo, paper_w_[k].ds, rs.n ? rs.mean : kNaN,
                       rs.n ? rs.stddev() : kNaN});
  }
  const std::size_t np = paper_w_.size(), nf = fine_w_.size();
  r.wall.resize(np), r.centre.resize(np), r.basal.resize(np), r.fine_v.resize(nf);
  r.phi.resize(np), r.fine_phi.resize(nf);
  for (const auto& s : st_.profiles) {
    if (!r.in_steady(s.t)) continue;
    ++r.n_prof;
    for (std::size_t k = 0; k < np; ++k) {
      r.wall[k].add(s.wall[2 * k]);
      r.wall[k].add(s.wall[2 * k + 1]);
      r.centre[k].add(s.centre[k]);
      r.basal[k].add(s.basal[k]);
      r.phi[k].add(s.phi[k]);
    }
    for (std::size_t k = 0; k < nf; ++k)
      r.fine_v[k].add(s.fine_v[k]), r.fine_phi[k].add(s.fine_phi[k]);
  }
}

// D_c from the centre-line velocity at the fine windows, then eq. (8) and eq. (2) there
void DragStudy::reduce_at_influence_zone(Reduction& r) const {
  const auto& c = prm_.scene;
  const auto& t = st_.t;
  const std::size_t nf = fine_w_.size();
  for (std::size_t k = 0; k < nf; ++k) {
    dem::RunningStats rs;
    for (std::size_t j = 0; j < st_.h_fine[k].size(); ++j)
      if (r.in_steady(t[j]) && std::isfinite(st_.h_fine[k][j])) rs.add(st_.h_fine[k][j]);
    r.hcl.push_back(rs.n ? rs.mean : kNaN);
    r.hcl_std.push_back(rs.n ? rs.stddev() : kNaN);
    r.ucl.push_back(r.n_prof ? bulk_ux(r.fine_v[k].mean()) : kNaN);
    r.dist.push_back(fine_w_[k].ds);
  }
  std::vector<double> dd, uu;
  for (std::size_t k = 0; k < nf; ++k)
    if (std::isfinite(r.ucl[k])) dd.push_back(r.dist[k]), uu.push_back(r.ucl[k]);
  r.dc_note = "detected";
  try {
    drag::InfluenceZoneOptions io;
    io.drop = prm_.influence_drop;
    r.dc = drag::detect_influence_zone(dd, uu, io);
    if (!r.dc) r.dc_note = "not detected (no slowing or no plateau): the paper's 3.75 l_o is used";
  } catch (const dem::Error& e) {
    r.dc_note = std::string("not detected (") + e.what() + "): the paper's 3.75 l_o is used";
  }
  r.Dc = r.dc ? *r.dc : 3.75 * c.l_o;
  r.kdc = 0;
  for (std::size_t k = 1; k < nf; ++k)
    if (std::abs(r.dist[k] - r.Dc) < std::abs(r.dist[r.kdc] - r.Dc)) r.kdc = k;

  r.h_top = r.hcl[r.kdc];
  r.h_ref = r.ux = r.uf = r.phim = r.Cd = r.Fr = kNaN;
  r.cd_note = "ok";
  try {
    if (!r.n_prof) throw dem::Error("no profile sample in the steady phase");
    if (!std::isfinite(r.h_top)) throw dem::Error("no grain in contact in the window at D_c");
    r.h_ref = drag::reference_height(r.h_top, c.h_o);
    const auto vp = r.fine_v[r.kdc].mean();
    const auto sp = r.fine_phi[r.kdc].mean();
    r.ux = dem::height_average(vp, r.h_ref).x();
    r.uf = dem::height_average(vp, r.h_top).x();
    r.phim = dem::height_average(sp, std::min(r.h_ref, double(sp.size() - 1) * sp.dy));
    r.Cd = drag::drag_coefficient(r.Fs.mean, c.density, r.phim, r.ux, c.l_o, r.h_ref);
    r.Fr = drag::froude_number(r.uf, r.h_top, 9.81, c.slope_deg);
  } catch (const dem::Error& e) {
    r.cd_note = e.what();
  }
}

}  // namespace drag_study
