// A structural-response case's reduction: the steady phase of the contact force
// (drag::detect_steady_phase, else the central 3/5 of the flow), the approaching flow at the
// window (h_top, <U_x>, <Phi>, alpha by drag::pressure_coefficient, Fr by eq. (2)), the
// quasi-static reference (static solve under the steady-phase mean interface load) and the
// peak factor D = max |r(t)| / |r_static| (a peak over the steady mean load).
#include <cmath>

#include "response_case.h"

namespace structural_response {

using dem::Vec3;

CaseReduction ResponseCase::reduce() const {
  CaseReduction r;
  const Samples& S = st_.S;
  const auto& t = S.t;
  if (t.size() < 3)
    throw dem::Error("the flow phase has " + std::to_string(t.size()) +
                     " samples: raise Time/Flow time or lower Measurements/Sample interval");
  r.avg = dem::moving_average(t, S.fx, p_.moving_average);
  r.steady_source = "contact force";
  try {
    drag::SteadyPhaseOptions opt;
    opt.smoothing_window = p_.moving_average;
    opt.tolerance = p_.steady_tolerance;
    r.steady = drag::detect_steady_phase(t, S.fx, opt);
  } catch (const dem::Error& e) {
    r.steady.t0 = t.front() + 0.2 * (t.back() - t.front());
    r.steady.t1 = t.back() - 0.2 * (t.back() - t.front());
    r.steady.fallback = true;
    r.steady_source = std::string("central 3/5 of the flow (") + e.what() + ")";
  }
  r.Fs = dem::stats_over(t, S.fx, r.steady.t0, r.steady.t1);
  r.Fns = dem::stats_over(t, S.fn, r.steady.t0, r.steady.t1);
  reduce_flow(r);
  reduce_structure(r);
  return r;
}

// approaching flow at the window: h_top, <U_x>, <Phi>, alpha (drag::pressure_coefficient), Fr
void ResponseCase::reduce_flow(CaseReduction& r) const {
  constexpr double kNaN = CaseState::kNaN;
  const auto& c = p_.scene;
  const Samples& S = st_.S;
  const auto& t = S.t;
  const double t0 = r.steady.t0, t1 = r.steady.t1;
  dem::RunningStats hs;
  for (std::size_t j = 0; j < t.size(); ++j)
    if (t[j] >= t0 && t[j] <= t1 && std::isfinite(S.h_top[j])) hs.add(S.h_top[j]);
  dem::ProfileAverage va;
  dem::SliceProfileAverage pa;
  for (std::size_t j = 0; j < S.profile_t.size(); ++j)
    if (S.profile_t[j] >= t0 && S.profile_t[j] <= t1) va.add(S.velocity[j]), pa.add(S.phi[j]);
  r.h_top = hs.n ? hs.mean : kNaN;
  r.h_ref = r.ux = r.uf = r.phim = r.alpha = r.alpha_full = r.Fr = kNaN;
  r.flow_note = "ok";
  try {
    if (!va.samples()) throw dem::Error("no profile sample in the steady phase");
    if (!std::isfinite(r.h_top)) throw dem::Error("no grain in contact in the flow window");
    r.h_ref = drag::reference_height(r.h_top, c.h_o);
    const auto vp = va.mean();
    const auto spf = pa.mean();
    r.ux = dem::height_average(vp, r.h_ref).x();
    r.uf = dem::height_average(vp, r.h_top).x();
    r.phim = dem::height_average(spf, std::min(r.h_ref, double(spf.size() - 1) * spf.dy));
    r.alpha = drag::pressure_coefficient(r.Fns.mean, c.density * r.phim, r.ux, r.h_ref, c.l_o);
    r.alpha_full = drag::pressure_coefficient(r.Fs.mean, c.density * r.phim, r.ux, r.h_ref, c.l_o);
    r.Fr = drag::froude_number(r.ux, r.h_top);  // eq. (2), g = 9.81, U as in Cd
  } catch (const dem::Error& e) {
    r.flow_note = e.what();
  }
}

// quasi-static reference and peak factors (tip deflection, over the steady phase only,
// peak von Mises stress); the coupling's balances
void ResponseCase::reduce_structure(CaseReduction& r) const {
  r.pf = r.pf_stress = r.pf_steady = CaseState::kNaN;
  if (!plate_) return;
  const Samples& S = st_.S;
  const auto& t = S.t;
  const double t0 = r.steady.t0, t1 = r.steady.t1;
  r.loads = bins_.mean_loads(t0, t1);
  if (!r.loads.empty()) {
    r.qs = quasi_static_response(sp_, r.loads);
    double max_steady = 0;
    for (std::size_t j = 0; j < t.size(); ++j)
      if (t[j] >= t0 && t[j] <= t1)
        max_steady = std::max(max_steady, Vec3(S.ux[j], S.uy[j], S.uz[j]).norm());
    r.pf = peak_factor(st_.max_defl, r.qs.tip_displacement.norm());
    r.pf_steady = peak_factor(max_steady, r.qs.tip_displacement.norm());
    r.pf_stress = peak_factor(st_.peak_vm.von_mises, r.qs.peak_von_mises);
  }
  double sum = 0;
  int n = 0;
  for (std::size_t j = 0; j < t.size() && j < S.bending.size(); ++j)
    if (t[j] >= t0 && t[j] <= t1) sum += S.bending[j], ++n;
  r.bending_steady = n > 0 ? sum / n : CaseState::kNaN;
  if (coupler_) r.bal = coupler_->balance();
}

}  // namespace structural_response
