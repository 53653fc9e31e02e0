// Convergence in the sub-cycling ratio n (structure step H = n dt, DEM step dt fixed): the bead
// stream of the rigid-limit test against the plate with E set so that k_s = k_n at the face
// centre (E = 1.8e8 Pa, rho = 2700 kg/m^3: first bending mode ~ 130 Hz, so the structure's motion
// matters). Against the n = 1 run, the tip
// displacement history and the contact force history converge as n decreases: first order in H
// with the lagged wall (one-interval lag), faster with the predicted and the trial-step wall and
// the synchronous scheme (for n > 1 its kick comes (n - 1) dt / 2 late on average). The staggering
// mismatch of the work (FE side minus DEM side) shrinks with H too.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "coupling_scene.h"

namespace {

using namespace coupling;
using namespace coupling::testing;

constexpr double kDt = 2e-6;
constexpr int kSample = 16;  // tip sampled every 16 DEM steps (common to all n)

struct Result {
  std::vector<double> tip;
  std::vector<dem::Vec3> force;
  double mismatch = 0, work = 0;
};

Result run(int n, WallMotion motion, double rho_infinity, int order = 0) {
  Block b;
  b.rho_infinity = rho_infinity;
  b.E = 70e9 * 25000 / 9.5383e6;  // k_s = k_n at the face centre (the aluminium plate: 381 k_n)
  CouplingParams cp;
  cp.substeps = n;
  cp.motion = motion;
  cp.trial_load_order = order;
  CoupledRun r(b, kDt, cp);
  add_stream(*r.sim, lanes(5, b.height / 2 - 1.25e-3 + 0.3e-3, 0.0075), lanes(5, 1.25e-3, 0.0075), 2.0, 5e-5, 1e-5);
  Result out;
  const long steps = 512;  // 1.02 ms
  while (r.sim->step_count() < steps) {
    r.solver->advance();
    if (r.sim->step_count() % kSample == 0) out.tip.push_back(r.obstacle->tip_displacement()[0]);
  }
  out.force = r.force;
  out.mismatch = r.solver->balance().staggering_mismatch();
  out.work = r.solver->balance().structure_work;
  return out;
}

double rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double num = 0, den = 0;
  for (std::size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    num += (a[k] - b[k]) * (a[k] - b[k]);
    den += b[k] * b[k];
  }
  return std::sqrt(num / den);
}

TEST(Substeps, ConvergesInTheSubcyclingRatio) {
  // the trapezoidal rule for the three older schemes (the synchronous one needs it), the
  // default rho_inf = 0.8 for the trial step
  struct Scheme {
    WallMotion motion;
    double rho;
    int order;
    const char* name;
  };
  const Scheme schemes[] = {{WallMotion::synchronous, 1.0, 0, "synchronous"},
                            {WallMotion::lagged, 1.0, 0, "lagged"},
                            {WallMotion::predicted, 1.0, 0, "predicted"},
                            {WallMotion::trial_step, 0.8, 0, "trial-step (load held)"},
                            {WallMotion::trial_step, 0.8, 1, "trial-step (load extrapolated)"},
                            {WallMotion::trial_step, 0.8, 2, "trial-step (load quadratic)"}};
  for (const auto& [motion, rho, order, name] : schemes) {
    const Result ref = run(1, motion, rho, order);
    std::printf("%s wall: n = 1: W_FE = %.5e J, mismatch %.3e J (%.3f %%)\n", name, ref.work,
                ref.mismatch, 100 * ref.mismatch / ref.work);
    std::vector<double> err_tip, err_force;
    for (int n : {2, 4, 8, 16}) {
      const Result r = run(n, motion, rho, order);
      err_tip.push_back(rel_l2(r.tip, ref.tip));
      err_force.push_back(history_difference(r.force, ref.force));
      std::printf("%s wall: n = %2d (H = %.1e s): tip history %.3e, force history %.3e vs n = 1;"
                  " W_FE = %.5e J, mismatch %.3e J (%.3f %%)\n",
                  name, n, n * kDt, err_tip.back(), err_force.back(), r.work, r.mismatch,
                  100 * r.mismatch / r.work);
    }
    for (std::size_t k = 1; k < err_tip.size(); ++k) {
      EXPECT_GT(err_tip[k], err_tip[k - 1]) << name << " tip error grows with n";
      EXPECT_GT(err_force[k], err_force[k - 1]) << name << " force error grows with n";
    }
    EXPECT_LT(err_tip[0], 0.05) << name;
    EXPECT_LT(err_force[0], 0.05) << name;
  }
}

// The trial step's quadratic load extrapolation (order 2) cancels the work the linear one
// (order 1) creates at the kinks of the load history, a contact's onset and the hysteretic law's
// loading-unloading switch (coupling/coupled_solver.h): -A sum d2F_j dF_{j+1} against
// A sum d2F_j d2F_{j+2}. Measured: 9-37 x smaller for n = 1-8; asked: 5 x. With the sign of the
// extrapolation's third term flipped (3 F_j - 3 F_{j-1} - F_{j-2}) the quadratic wall is off
// by a full load step: the ratio falls to 0.004-0.07.
TEST(Substeps, QuadraticTrialLoadCancelsTheKinkWork) {
  for (int n : {1, 2, 4, 8}) {
    const Result linear = run(n, WallMotion::trial_step, 0.8, 1);
    const Result quadratic = run(n, WallMotion::trial_step, 0.8, 2);
    std::printf("n = %d: mismatch linear %.3e J, quadratic %.3e J (W_FE %.4e J): %.1f x\n", n,
                linear.mismatch, quadratic.mismatch, quadratic.work,
                std::abs(linear.mismatch / quadratic.mismatch));
    EXPECT_LT(5 * std::abs(quadratic.mismatch), std::abs(linear.mismatch)) << "n = " << n;
    EXPECT_LT(std::abs(quadratic.mismatch), 1e-3 * quadratic.work) << "n = " << n;
  }
}

}  // namespace
