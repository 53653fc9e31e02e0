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

// h_top at one window over its own plateau: the central 3/5 of its own active flow (its
// thickness smoothed by the load's moving-average window at >= 20 % of its peak), the paper's
// proportion; mean, std and block-averaged standard error of the samples in it
drag::ThicknessRow own_plateau(const drag::MeasurementWindow& w, const std::vector<double>& t,
                               const std::vector<double>& h, double smoothing) {
  drag::ThicknessRow row{w.ds_over_lo, w.ds, kNaN, kNaN, kNaN, kNaN, kNaN};
  try {
    drag::SteadyPhaseOptions opt;
    opt.smoothing_window = smoothing;
    const drag::SteadyPhase ph = drag::central_three_fifths(t, h, opt);
    row.t0 = ph.t0, row.t1 = ph.t1;
  } catch (const dem::Error&) {
    return row;  // no grain ever in this window
  }
  std::vector<double> in;
  dem::RunningStats rs;
  for (std::size_t j = 0; j < h.size(); ++j)
    if (t[j] >= row.t0 && t[j] <= row.t1 && std::isfinite(h[j])) in.push_back(h[j]), rs.add(h[j]);
  if (rs.n) row.h_top = rs.mean, row.h_top_std = rs.stddev();
  try {
    row.h_top_se = drag::block_average(in).se;
  } catch (const dem::Error&) {
  }
  return row;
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
  for (std::size_t k = 0; k < paper_w_.size(); ++k)
    r.trows.push_back(own_plateau(paper_w_[k], t, st_.h_paper[k], prm_.moving_average));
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
    const drag::ThicknessRow row = own_plateau(fine_w_[k], t, st_.h_fine[k], prm_.moving_average);
    r.hcl.push_back(row.h_top);
    r.hcl_std.push_back(row.h_top_std);
    r.ucl.push_back(r.n_prof ? bulk_ux(r.fine_v[k].mean()) : kNaN);
    r.dist.push_back(fine_w_[k].ds);
  }
  // the centre-line velocity rule (secondary): where u(d) falls below its upstream trend
  std::vector<double> dd, uu;
  for (std::size_t k = 0; k < nf; ++k)
    if (std::isfinite(r.ucl[k])) dd.push_back(r.dist[k]), uu.push_back(r.ucl[k]);
  try {
    drag::InfluenceZoneOptions io;
    io.drop = prm_.influence_drop;
    r.dc_centreline = drag::detect_influence_zone(dd, uu, io);
  } catch (const dem::Error&) {
  }
  // the paper's rule: the central part of the basal lateral profiles slows (fig. 7), per window
  // length and drop; the first length and influence_drop give D_c
  const std::size_t ni = prm_.influence_ds.size();
  const double d = 2 * c.radius;
  const std::array<double, 3> drops{0.03, prm_.influence_drop, 0.10};
  r.dc_note = "detected";
  for (std::size_t L = 0; L < dc_w_.size(); ++L) {
    std::vector<dem::ProfileAverage> avg(dc_w_[L].size());
    for (const auto& s : st_.profiles)
      if (r.in_steady(s.t) && L < s.dc_basal.size())
        for (std::size_t k = 0; k < avg.size() && k < s.dc_basal[L].size(); ++k)
          avg[k].add(s.dc_basal[L][k]);
    std::vector<double> shape(avg.size(), kNaN), dist;
    for (std::size_t k = 0; k < avg.size(); ++k)
      if (avg[k].samples())
        shape[k] = drag::basal_shape_index(avg[k].mean(), scene_.geom.z_centre, c.l_o, c.width,
                                           prm_.influence_wall_margin * d);
    dem::RunningStats ref;
    for (std::size_t k = ni; k < shape.size(); ++k)
      if (std::isfinite(shape[k])) ref.add(shape[k]);
    for (std::size_t k = 0; k < ni; ++k) dist.push_back(dc_w_[L][k].ds);
    std::vector<double> si(shape.begin(), shape.begin() + long(ni));
    std::array<double, 3> dcs{kNaN, kNaN, kNaN};
    for (std::size_t q = 0; q < drops.size(); ++q) {
      try {
        const auto v = drag::influence_zone_from_shape(dist, si, ref.n ? ref.mean : kNaN, drops[q]);
        if (v) dcs[q] = *v;
      } catch (const dem::Error& e) {
        if (L == 0 && q == 1) r.dc_note = std::string("not detected (") + e.what() + ")";
      }
    }
    r.dc_by_length.push_back(dcs);
    r.shape.push_back(si);
    r.shape_ref.push_back(ref.n ? ref.mean : kNaN);
  }
  if (!r.dc_by_length.empty() && std::isfinite(r.dc_by_length[0][1])) r.dc = r.dc_by_length[0][1];
  if (!r.dc) {
    if (r.dc_note == "detected") r.dc_note = "not detected (no slowing within the windows)";
    r.dc_note += ": the paper's 3.75 l_o is used";
  }
  r.Dc = r.dc ? *r.dc : 3.75 * c.l_o;
  r.kdc = 0;
  for (std::size_t k = 1; k < nf; ++k)
    if (std::abs(r.dist[k] - r.Dc) < std::abs(r.dist[r.kdc] - r.Dc)) r.kdc = k;

  r.h_top = r.hcl[r.kdc];
  r.h_ref = r.ux = r.uf = r.phim = r.Cd = r.Fr = r.Fr_gcos = kNaN;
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
    // eq. (2) with the <U_x> of eq. (8) (the same window and average) and h_top there
    r.Fr = drag::froude_number(r.ux, r.h_top);
    r.Fr_gcos = drag::froude_number(r.ux, r.h_top, drag::normal_gravity(9.81, c.slope_deg));
  } catch (const dem::Error& e) {
    r.cd_note = e.what();
  }
}

}  // namespace drag_study
