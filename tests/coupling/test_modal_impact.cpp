// A single bead hitting the app's clamped aluminium plate: the modal response after the impact
// against the analytic estimate (undamped modal superposition, Duhamel's integral).
//
// With M-normalized modes phi_i (frequency omega_i) a force F(t) along x at the surface point X
// drives each modal coordinate q_i = phi_i^T M u by  q_i'' + omega_i^2 q_i = p_i F(t),
// p_i = phi_i,x(X). Once the contact has ended (t > t_c) the mode rings freely with amplitude
//   A_i = sqrt(q_i^2 + (q_i' / omega_i)^2) = |p_i| / omega_i |int_0^t_c F(t) e^{i omega_i t} dt|.
// The pulse of a linear Walton-Braun contact against a rigid wall (loading stiffness k1, unloading
// k2 = k1 / e^2, bead mass m, impact speed v0) is two quarter sines of one peak F0 = v0 sqrt(m k1):
//   F = F0 sin(w1 t)              for 0 <= t <= pi / (2 w1),  w1 = sqrt(k1 / m),
//   F = F0 cos(w2 (t - t1))       for 0 <= t - t1 <= pi / (2 w2),  w2 = sqrt(k2 / m);
// the classical half-sine estimate replaces it by F0' sin(pi t / t_c) of the same impulse and
// duration:  A_i = |p_i| F0' 2 Omega |cos(omega_i t_c / 2)| / (omega_i |Omega^2 - omega_i^2|),
// Omega = pi / t_c. The plate's own compliance (point stiffness ~ 100 k1 here) and motion during
// the contact shift the pulse by about k1 / k_s.
//
// Checks: (1) the coupled FE plate's modal amplitudes against the analytic Walton-Braun pulse
// (modes 1 and 2: bending and torsion, the bead hits off the centre line); (2) against Duhamel's
// integral of the force the DEM actually applied (isolates the time scheme and the transfer);
// (3) the time scheme's error falls with the structure step H = n dt (n = 1, 4, 16) at second
// order, while the physics' (the pulse) does not depend on it.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

constexpr double kBead = 1.5e-3;  // m: contact 0.24 T_1 long (the app's 2.47 mm bead lasts
                                  // 0.50 T_1, omega_1 t_c = pi: a zero of the half-sine's residual
                                  // spectrum, where mode 1's amplitude is ill-conditioned)
constexpr double kV0 = 1.0;       // m/s
constexpr double kK1 = 25000, kE = 0.5;  // the grain-obstacle pair (tests' paper_pairs)

// |int F(t) e^{i w t} dt| of the rigid-wall Walton-Braun pulse (closed form per quarter sine)
double wb_pulse_transform(double m, double w) {
  const double w1 = std::sqrt(kK1 / m), w2 = std::sqrt(kK1 / (kE * kE) / m);
  const double F0 = kV0 * std::sqrt(m * kK1), t1 = M_PI / (2 * w1), t2 = M_PI / (2 * w2);
  const std::complex<double> I(0, 1);
  // int_0^t1 sin(w1 t) e^{iwt} dt and int_0^t2 cos(w2 s) e^{iw(t1+s)} ds
  auto int_sin = [&](double a, double T) {
    return (std::exp(I * w * T) * (I * w * std::sin(a * T) - a * std::cos(a * T)) + a) /
           (a * a - w * w);
  };
  auto int_cos = [&](double a, double T) {
    return (std::exp(I * w * T) * (a * std::sin(a * T) + I * w * std::cos(a * T)) - I * w) /
           (a * a - w * w);
  };
  return F0 * std::abs(int_sin(w1, t1) + std::exp(I * w * t1) * int_cos(w2, t2));
}

struct ModalImpact {
  std::vector<double> omega, p, A_fe, A_duhamel, A_wb, A_half_sine;
  double t_contact = 0, impulse = 0;
};

ModalImpact run_impact(double dt, int substeps, const std::vector<structure::NaturalMode>* modes_in,
                       std::vector<structure::NaturalMode>* modes_out) {
  const Block b;  // the app's plate: 5 mm x 40 mm x 40 mm aluminium, refinement 0
  CouplingParams cp;
  cp.substeps = substeps;
  CoupledRun run(b, dt, cp);
  const auto modes = modes_in ? *modes_in : run.obstacle->natural_modes(3);
  if (modes_out) *modes_out = modes;
  // the impact point: the surface vertex of the upstream face nearest (0, 0.7 h, 0.3 w / 2), so
  // that the transfer's weights and the FE interpolation of phi agree there exactly
  const InterfaceSurface s = make_interface_surface(*run.obstacle);
  const dem::Vec3 target(0, 0.7 * b.height, 0.15 * b.width);
  std::size_t best = 0;
  for (std::size_t k = 0; k < s.reference.size(); ++k)
    if ((s.reference[k] - target).norm() < (s.reference[best] - target).norm()) best = k;
  const dem::Vec3 X = s.reference[best];
  EXPECT_NEAR(X.x(), 0.0, 1e-12);
  const structure::PointStencil st = run.obstacle->locate_on_surface(dealii::Point<3>(X[0], X[1], X[2]));

  const double m = dem::testing::sphere_mass(kBead);
  run.sim->add_particle({-kBead - 1e-6, X.y(), X.z()}, {kV0, 0, 0}, kBead, 0);
  const double t_end = 1e-6 / kV0 + 6e-4;  // the contact lasts about 1e-4 s
  run.solver->run_until(t_end);

  ModalImpact r;
  long first = -1, last = -1;
  for (std::size_t k = 0; k < run.force.size(); ++k)
    if (run.force[k].squaredNorm() > 0) last = long(k), first = first < 0 ? long(k) : first;
  r.t_contact = (last - first + 1) * dt;
  for (const auto& md : modes) {
    const double w = md.omega;
    double p = 0;
    for (std::size_t k = 0; k < st.dofs.size(); ++k)
      if (st.components[k] == 0) p += st.weights[k] * md.shape[st.dofs[k]];
    const double q = run.obstacle->mass_product(md.shape, run.obstacle->displacement());
    const double qd = run.obstacle->mass_product(md.shape, run.obstacle->velocity());
    // Duhamel's integral of the applied force: F_k acts over step k (midpoint time)
    std::complex<double> z = 0;
    double J = 0;
    for (std::size_t k = 0; k < run.force.size(); ++k) {
      const double f = run.force[k].x();
      z += f * dt * std::exp(std::complex<double>(0, w * (double(k) + 0.5) * dt));
      J += f * dt;
    }
    r.impulse = J;
    const double Om = M_PI / r.t_contact, F0h = J * Om / 2;  // half sine of the same impulse
    r.omega.push_back(w);
    r.p.push_back(p);
    r.A_fe.push_back(std::hypot(q, qd / w));
    r.A_duhamel.push_back(std::abs(p) * std::abs(z) / w);
    r.A_wb.push_back(std::abs(p) * wb_pulse_transform(m, w) / w);
    r.A_half_sine.push_back(std::abs(p) * F0h * 2 * Om * std::abs(std::cos(w * r.t_contact / 2)) /
                            (w * std::abs(Om * Om - w * w)));
  }
  return r;
}

TEST(ModalImpact, SingleGrainRingsThePlateAsTheAnalyticPulse) {
  const double dt = 2e-7;
  std::vector<structure::NaturalMode> modes;
  const ModalImpact r = run_impact(dt, 1, nullptr, &modes);
  const double m = dem::testing::sphere_mass(kBead);
  const double t_rigid = M_PI / 2 * std::sqrt(m / kK1) * (1 + kE);
  std::printf("contact %.4e s (rigid wall %.4e s), impulse %.6e N s (rigid wall %.6e)\n",
              r.t_contact, t_rigid, r.impulse, m * kV0 * (1 + kE));
  for (std::size_t i = 0; i < r.omega.size(); ++i)
    std::printf("mode %zu: f = %.1f Hz, omega t_c = %.3f, p = %.4e; amplitude FE %.5e, Duhamel of the "
                "applied force %.5e (%+.3f %%), Walton-Braun pulse %.5e (%+.3f %%), half sine %.5e "
                "(%+.2f %%)\n",
                i + 1, r.omega[i] / (2 * M_PI), r.omega[i] * r.t_contact, r.p[i], r.A_fe[i],
                r.A_duhamel[i], 100 * (r.A_fe[i] / r.A_duhamel[i] - 1), r.A_wb[i],
                100 * (r.A_fe[i] / r.A_wb[i] - 1), r.A_half_sine[i],
                100 * (r.A_fe[i] / r.A_half_sine[i] - 1));
  // the bead returns with the rigid wall's impulse to within the plate's compliance
  EXPECT_NEAR(r.impulse, m * kV0 * (1 + kE), 0.02 * m * kV0 * (1 + kE));
  for (std::size_t i = 0; i < 2; ++i) {
    // measured: the scheme (H = 2e-7 s, omega H < 0.01) 0.002 %; the rigid-wall pulse differs
    // from the plate's by its compliance and motion, 0.19 % (mode 1) and 0.17 % (mode 2)
    EXPECT_NEAR(r.A_fe[i] / r.A_duhamel[i], 1.0, 1e-3) << "mode " << i + 1;
    EXPECT_NEAR(r.A_fe[i] / r.A_wb[i], 1.0, 0.01) << "mode " << i + 1;
  }
}

TEST(ModalImpact, SchemeErrorFallsWithTheStructureStepAtSecondOrder) {
  const double dt = 2e-7;
  std::vector<structure::NaturalMode> modes;
  std::vector<double> scheme, pulse;
  const std::vector<int> n = {4, 16, 64};
  for (std::size_t j = 0; j < n.size(); ++j) {
    const ModalImpact r = run_impact(dt, n[j], j ? &modes : nullptr, &modes);
    scheme.push_back(std::abs(r.A_fe[1] / r.A_duhamel[1] - 1));  // mode 2: the larger omega H
    pulse.push_back(r.A_duhamel[1] / r.A_wb[1] - 1);
    std::printf("H = %2d dt = %.1e s (omega_2 H = %.3f): mode 2 amplitude FE / Duhamel - 1 = "
                "%+.4e, applied pulse / Walton-Braun pulse - 1 = %+.4e\n",
                n[j], n[j] * dt, r.omega[1] * n[j] * dt, r.A_fe[1] / r.A_duhamel[1] - 1, pulse.back());
  }
  // second order: a step 4 x longer, an error about 16 x larger (measured 14.2 and 15.4 x: 1.2e-4,
  // 1.8e-3, 2.7e-2 at H = 4, 16, 64 dt; at least 8 x asked)
  EXPECT_GT(scheme[2], 8 * scheme[1]);
  EXPECT_GT(scheme[1], 8 * scheme[0]);
  // the pulse itself (the physics) hardly depends on H (measured: 9e-5 of the amplitude)
  for (double d : pulse) EXPECT_LT(std::abs(d - pulse[0]), 5e-4);
}

}  // namespace
