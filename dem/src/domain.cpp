// Particles as they travel between processes (dem/domain.h).
#include "dem/domain.h"

namespace dem {

Domain::Particle pack_particle(const ParticleStore& p, std::size_t i) {
  Domain::Particle q{};
  q.id = p.id[i];
  for (int k = 0; k < 3; ++k) {
    q.x[k] = p.x[i][k];
    q.v[k] = p.v[i][k];
    q.w[k] = p.w[i][k];
  }
  q.r = p.r[i];
  q.m = p.m[i];
  q.inv_m = p.inv_m[i];
  q.inv_I = p.inv_I[i];
  q.material = p.material[i];
  q.motion = p.motion[i];
  return q;
}

std::size_t unpack_particle(const Domain::Particle& q, ParticleStore& p) {
  p.x.push_back(Vec3(q.x[0], q.x[1], q.x[2]));
  p.v.push_back(Vec3(q.v[0], q.v[1], q.v[2]));
  p.w.push_back(Vec3(q.w[0], q.w[1], q.w[2]));
  p.f.push_back(Vec3::Zero());
  p.t.push_back(Vec3::Zero());
  p.r.push_back(q.r);
  p.m.push_back(q.m);
  p.inv_m.push_back(q.inv_m);
  p.inv_I.push_back(q.inv_I);
  p.material.push_back(q.material);
  p.id.push_back(q.id);
  p.contacts.push_back(0);
  p.motion.push_back(std::uint8_t(q.motion));
  p.slow_steps.push_back(0);
  return p.x.size() - 1;
}

}  // namespace dem
