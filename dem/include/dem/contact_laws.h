#pragma once
// Contact laws as small value types with a static interface (chosen once at setup, composed by
// template parameters: no virtual call or string in the pair loop).
//
// Normal laws (return F_n >= 0, the repulsive normal force magnitude, N):
//  * WaltonBraun (Favier et al. 2009, eqs 3-5): loading F_n = k1 delta while delta >= delta_max;
//    otherwise (unloading and reloading) F_n = max(0, k2 (delta - delta_0)), with
//    delta_0 = delta_max (1 - k1/k2) and k2 = k1 / e_n^2. The branch follows from the overlap
//    relative to its maximum so far (never from the sign of the normal velocity). A binary
//    collision then has restitution exactly e_n, and lasts pi/(2 w1) + pi/(2 w2), w_i = sqrt(k_i/m*).
//  * LinearSpringDashpot (Hooke): F_n = k1 delta - gamma v_n, gamma = 2 zeta sqrt(m* k1),
//    zeta = -ln e / sqrt(pi^2 + ln^2 e), so that a binary collision restitutes exactly e. As in
//    LAMMPS' gran/hooke (without limit_damping) the dashpot may pull at the end of a contact;
//    the Coulomb cap uses max(F_n, 0).
// Tangential law:
//  * RegularizedCoulomb (eqs 6-7): incremental spring F_s += -k_s dDelta_s with k_s = k_s^1 on the
//    loading branch and k_s^2 = k_s^1 k2/k1 on the unloading branch, |F_s| <= mu F_n. The stored
//    spring is first rotated into the current tangent plane (magnitude kept).
//  * Frictionless: no tangential force (the engine then skips rotation entirely).
//
// The batched pair loop (dem/src/pair_batched.h, evaluate_batch) evaluates these same laws written
// without branches over SIMD lanes; a change here must be made there too, and
// tests/dem/test_batched.cpp checks that the two agree to rounding.
//
// Sign conventions: n is the unit normal pointing from the partner (particle j or wall) to
// particle i; v_n = v_rel . n (negative while approaching); v_t = tangential relative velocity of
// i with respect to the partner at the contact point. The force on i is F_n n + F_t.
#include <algorithm>
#include <cmath>

#include "dem/materials.h"
#include "dem/types.h"

namespace dem {

/// Geometry of one contact, computed once per pair and passed to the sub-laws.
struct ContactGeometry {
  Vec3 n;         ///< unit normal, partner -> i
  double delta;   ///< overlap (m), > 0
  double vn;      ///< normal relative velocity (m/s), < 0 approaching
  Vec3 vt;        ///< tangential relative velocity at the contact point (m/s)
  double m_eff;   ///< reduced mass m_i m_j / (m_i + m_j) (m_i for a wall) (kg)
};

/// History of one contact, kept across steps and neighbour-list rebuilds (reset when it opens).
/// 32 bytes, the normal law's branch in the sign of the largest overlap: the pair loop streams
/// one history per touching entry (the pair list's compact store, PairList), and in a large
/// scene it waits on that stream (docs/performance.md).
struct ContactState {
  Vec3 ft = Vec3::Zero();  ///< tangential spring force on i (N)
  /// the largest overlap so far (m), negative while the normal law was on its unloading branch
  /// at the last evaluation; 0 means no contact
  double signed_delta_max = 0;
  double delta_max() const { return std::abs(signed_delta_max); }
  bool unloading() const { return signed_delta_max < 0; }
  void set_normal(double delta_max, bool unloading) {
    signed_delta_max = unloading ? -delta_max : delta_max;
  }
  bool active() const { return signed_delta_max != 0; }
  void reset() { *this = ContactState{}; }
};
static_assert(sizeof(ContactState) == 32, "a contact history is 4 doubles");

/// Per-thread accumulators of the energy ledger, filled only when energy tracking is on.
struct ContactEnergy {
  double stored = 0;          ///< elastic energy in active contacts (J)
  double normal_loss = 0;     ///< dissipated by the normal law this step (J)
  double friction_loss = 0;   ///< dissipated by Coulomb sliding this step (J)
  double switch_loss = 0;     ///< stored tangential energy lost/gained at k_s^1 <-> k_s^2 switches (J)
  /// sum of F_n^2 / (2 k_n^1) over contacts, always computed (two flops a contact): an upper
  /// bound of the normal elastic energy the contacts can give back, for the energy-jump guard
  double elastic_bound = 0;
  void operator+=(const ContactEnergy& o) {
    stored += o.stored;
    normal_loss += o.normal_loss;
    friction_loss += o.friction_loss;
    switch_loss += o.switch_loss;
    elastic_bound += o.elastic_bound;
  }
};

struct WaltonBraun {
  static constexpr bool hysteretic = true;
  static constexpr bool needs_mass = false;  ///< the law does not use m*
  /// Updates delta_max and the branch flag; returns F_n. With Energy, books the plastic loss
  /// 1/2 k1 (1 - e^2) (delta_max_new^2 - delta_max_old^2) and the stored energy F_n^2 / (2 k2).
  template <bool Energy>
  static double normal(const PairParams& p, const ContactGeometry& g, ContactState& s, double dt,
                       ContactEnergy& e) {
    double fn;
    const double dmax = s.delta_max();
    if (g.delta >= dmax) {
      if constexpr (Energy)
        e.normal_loss += 0.5 * (p.kn1 - p.kn1 * p.kn1 / p.kn2) * (g.delta * g.delta - dmax * dmax);
      s.set_normal(g.delta, false);
      fn = p.kn1 * g.delta;
    } else {
      s.set_normal(dmax, true);
      fn = p.kn2 * (g.delta - dmax * p.plastic_ratio);
      if (fn < 0) fn = 0;
    }
    if constexpr (Energy) e.stored += 0.5 * fn * fn / p.kn2;
    return fn;
  }
};

struct LinearSpringDashpot {
  static constexpr bool hysteretic = false;
  static constexpr bool needs_mass = true;
  template <bool Energy>
  static double normal(const PairParams& p, const ContactGeometry& g, ContactState& s, double dt,
                       ContactEnergy& e) {
    const double gamma = 2.0 * p.damping_ratio * std::sqrt(g.m_eff * p.kn1);
    const double fel = p.kn1 * g.delta;
    const double fn = fel - gamma * g.vn;
    s.set_normal(std::max(g.delta, s.delta_max()), false);
    if constexpr (Energy) {
      e.stored += 0.5 * fel * g.delta;
      e.normal_loss += gamma * g.vn * g.vn * dt;  // power of the dashpot, >= 0
    }
    return fn;
  }
};

struct RegularizedCoulomb {
  static constexpr bool friction = true;
  template <bool Energy>
  static Vec3 tangential(const PairParams& p, const ContactGeometry& g, ContactState& s,
                         double fn, bool was_unloading, double dt, ContactEnergy& e) {
    const double ks = s.unloading() ? p.ks2 : p.ks1;
    // rotate the spring into the current tangent plane, keeping its magnitude
    Vec3 ft = s.ft;
    const double mag2 = ft.squaredNorm();
    if (mag2 > 0) {
      ft -= ft.dot(g.n) * g.n;
      const double m2 = ft.squaredNorm();
      if (m2 > 0) ft *= std::sqrt(mag2 / m2);
    }
    if constexpr (Energy) {
      if (was_unloading != s.unloading() && mag2 > 0 && p.ks1 > 0) {
        const double ks_old = was_unloading ? p.ks2 : p.ks1;
        e.switch_loss += 0.5 * mag2 * (1.0 / ks_old - 1.0 / ks);
      }
    }
    ft -= ks * dt * g.vt;
    const double cap = p.mu * (fn > 0 ? fn : 0.0);
    const double f2 = ft.squaredNorm();
    if (f2 > cap * cap) {
      const double f = std::sqrt(f2);
      if constexpr (Energy) e.friction_loss += cap * (f - cap) / ks;  // cap times slip distance
      ft *= (f > 0 ? cap / f : 0.0);
    }
    if constexpr (Energy)
      if (ks > 0) e.stored += 0.5 * ft.squaredNorm() / ks;
    s.ft = ft;
    return ft;
  }
};

struct Frictionless {
  static constexpr bool friction = false;
  template <bool Energy>
  static Vec3 tangential(const PairParams&, const ContactGeometry&, ContactState&, double, bool,
                         double, ContactEnergy&) {
    return Vec3::Zero();
  }
};

/// A contact model: a normal law and a tangential law, composed at compile time.
template <class Normal, class Tangential>
struct ContactModel {
  using normal_law = Normal;
  using tangential_law = Tangential;
  static constexpr bool friction = Tangential::friction;
  static constexpr bool needs_mass = Normal::needs_mass;

  /// Force on particle i (N) for one contact; updates the contact's history.
  template <bool Energy>
  static Vec3 force(const PairParams& p, const ContactGeometry& g, ContactState& s, double dt,
                    ContactEnergy& e, double& fn_out) {
    const bool was_unloading = s.unloading();
    const double fn = Normal::template normal<Energy>(p, g, s, dt, e);
    fn_out = fn;
    e.elastic_bound += fn * fn / (2 * p.kn1);
    Vec3 f = fn * g.n;
    if constexpr (Tangential::friction)
      f += Tangential::template tangential<Energy>(p, g, s, fn, was_unloading, dt, e);
    return f;
  }
};

enum class NormalLawKind { WaltonBraun, LinearSpringDashpot };

}  // namespace dem
