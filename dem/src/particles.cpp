#include "dem/particles.h"

#include <cmath>

namespace dem {

std::size_t ParticleStore::add(ParticleId pid, const Vec3& pos, const Vec3& vel, double radius,
                               double rho, int mat) {
  const double mass = rho * 4.0 / 3.0 * M_PI * radius * radius * radius;
  x.push_back(pos);
  v.push_back(vel);
  w.push_back(Vec3::Zero());
  f.push_back(Vec3::Zero());
  t.push_back(Vec3::Zero());
  r.push_back(radius);
  m.push_back(mass);
  inv_m.push_back(1.0 / mass);
  inv_I.push_back(1.0 / (0.4 * mass * radius * radius));
  material.push_back(mat);
  id.push_back(pid);
  contacts.push_back(0);
  motion.push_back(kFree);
  slow_steps.push_back(0);
  return x.size() - 1;
}

namespace {
template <class T>
void compact_vec(BigArray<T>& a, const std::vector<char>& keep) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (keep[i]) a[k++] = a[i];
  a.resize(k);
}
template <class T>
void permute_vec(BigArray<T>& a, const std::vector<std::size_t>& perm, BigArray<T>& tmp) {
  tmp.resize(perm.size());
  for (std::size_t k = 0; k < perm.size(); ++k) tmp[k] = a[perm[k]];
  a.swap(tmp);
}
}  // namespace

void ParticleStore::compact(const std::vector<char>& keep) {
  compact_vec(x, keep);
  compact_vec(v, keep);
  compact_vec(w, keep);
  compact_vec(f, keep);
  compact_vec(t, keep);
  compact_vec(r, keep);
  compact_vec(m, keep);
  compact_vec(inv_m, keep);
  compact_vec(inv_I, keep);
  compact_vec(material, keep);
  compact_vec(id, keep);
  compact_vec(contacts, keep);
  compact_vec(motion, keep);
  compact_vec(slow_steps, keep);
}

void ParticleStore::permute(const std::vector<std::size_t>& perm) {
  BigArray<Vec3> tv;
  BigArray<double> td;
  BigArray<int> ti;
  BigArray<ParticleId> tid;
  permute_vec(x, perm, tv);
  permute_vec(v, perm, tv);
  permute_vec(w, perm, tv);
  permute_vec(f, perm, tv);
  permute_vec(t, perm, tv);
  permute_vec(r, perm, td);
  permute_vec(m, perm, td);
  permute_vec(inv_m, perm, td);
  permute_vec(inv_I, perm, td);
  permute_vec(material, perm, ti);
  permute_vec(id, perm, tid);
  permute_vec(contacts, perm, ti);
  BigArray<std::uint8_t> tu;
  BigArray<std::int32_t> ts;
  permute_vec(motion, perm, tu);
  permute_vec(slow_steps, perm, ts);
}

bool ParticleStore::any_fixed() const {
  for (auto a : motion)
    if (a == kFixed) return true;
  return false;
}

void ParticleStore::reserve(std::size_t n) {
  x.reserve(n); v.reserve(n); w.reserve(n); f.reserve(n); t.reserve(n); r.reserve(n);
  m.reserve(n); inv_m.reserve(n); inv_I.reserve(n); material.reserve(n); id.reserve(n);
  contacts.reserve(n); motion.reserve(n); slow_steps.reserve(n);
}

void ParticleStore::clear() { reserve(0); *this = ParticleStore{}; }

}  // namespace dem
