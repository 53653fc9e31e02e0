#include "dem/materials.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dem {

namespace {
void require(bool ok, const std::string& what, const std::string& name, double value,
             const std::string& allowed) {
  if (ok) return;
  std::ostringstream s;
  s << what << ": parameter '" << name << "' = " << value << " is invalid; allowed: " << allowed;
  throw Error(s.str());
}
}  // namespace

PairParams make_pair_params(double kn1, double en, double ks1, double phi_deg,
                            const std::string& what) {
  require(std::isfinite(kn1) && kn1 > 0, what, "kn1 (normal stiffness, N/m)", kn1, "> 0");
  require(std::isfinite(en) && en > 0 && en <= 1, what, "e_n (restitution)", en, "(0, 1]");
  require(std::isfinite(ks1) && ks1 >= 0, what, "ks1 (tangential stiffness, N/m)", ks1, ">= 0");
  require(std::isfinite(phi_deg) && phi_deg >= 0 && phi_deg < 90, what,
          "phi (friction angle, deg)", phi_deg, "[0, 90)");
  PairParams p;
  p.kn1 = kn1;
  p.en = en;
  p.ks1 = ks1;
  p.mu = std::tan(phi_deg * M_PI / 180.0);
  p.kn2 = kn1 / (en * en);
  p.ks2 = ks1 * p.kn2 / kn1;
  p.plastic_ratio = 1.0 - kn1 / p.kn2;
  const double l = std::log(en);
  p.damping_ratio = -l / std::sqrt(M_PI * M_PI + l * l);
  return p;
}

PairParams derive_pair_params(const Material& a, const Material& b, double R, double en,
                              double phi_deg, const std::string& what) {
  require(std::isfinite(a.E) && a.E > 0, what, a.name + ".E", a.E, "> 0");
  require(std::isfinite(b.E) && b.E > 0, what, b.name + ".E", b.E, "> 0");
  require(std::isfinite(a.nu) && a.nu > 0 && a.nu < 0.5, what, a.name + ".nu", a.nu, "(0, 0.5)");
  require(std::isfinite(b.nu) && b.nu > 0 && b.nu < 0.5, what, b.name + ".nu", b.nu, "(0, 0.5)");
  require(std::isfinite(R) && R > 0, what, "R (mean radius, m)", R, "> 0");
  const double ka = a.E * R, kb = b.E * R;
  const double kn1 = 2.0 * ka * kb / (ka + kb);
  const double sa = a.nu * ka, sb = b.nu * kb;
  const double ks1 = 2.0 * sa * sb / (sa + sb);
  return make_pair_params(kn1, en, ks1, phi_deg, what);
}

PairTable::PairTable(int n) : n_(n), table_(std::size_t(n) * n), set_(std::size_t(n) * n, 0) {}

void PairTable::set(int a, int b, const PairParams& p) {
  if (a < 0 || b < 0 || a >= n_ || b >= n_) {
    std::ostringstream s;
    s << "PairTable::set: material indices (" << a << ", " << b << ") out of range [0, " << n_
      << ")";
    throw Error(s.str());
  }
  table_[a * n_ + b] = p;
  table_[b * n_ + a] = p;
  set_[a * n_ + b] = set_[b * n_ + a] = 1;
}

double PairTable::max_normal_stiffness(int a, bool hysteretic) const {
  double k = 0;
  for (int b = 0; b < n_; ++b)
    if (set_[a * n_ + b])
      k = std::max(k, hysteretic ? table_[a * n_ + b].kn2 : table_[a * n_ + b].kn1);
  return k;
}

double PairTable::max_tangential_stiffness(int a, bool hysteretic) const {
  double k = 0;
  for (int b = 0; b < n_; ++b)
    if (set_[a * n_ + b])
      k = std::max(k, hysteretic ? table_[a * n_ + b].ks2 : table_[a * n_ + b].ks1);
  return k;
}

}  // namespace dem
