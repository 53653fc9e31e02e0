// apps/structural_response: parameter validation (errors name the entry), the dynamic
// amplification on a synthetic load history (step load on the undamped plate: D = 2 within the
// higher modes' share; load ramped over two periods: D = 1), the binned steady load, and a tiny
// coupled canal run (files, time-aligned VTK series, impulse balance to round-off) and the same run
// interrupted and resumed from its checkpoints (bitwise identical).
#include <gtest/gtest.h>

#include <deal.II/base/multithread_info.h>
#include <structure/elastic_obstacle.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <variant>
#include <vector>

#include <omp.h>

#include "background_job.h"
#include "coupling/surface_wall.h"
#include "response_analysis.h"
#include "response_parameters.h"
#include "response_run.h"

namespace {

namespace sr = structural_response;
using dem::Vec3;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

// The background job that folds the coupled plate's stress envelope in: one job at a time, in
// the order started, on a thread of its own with one OpenMP thread; wait() returns after the job
// and rethrows its exception once; the destructor joins a running job.
TEST(BackgroundJob, OneJobAtATimeInOrderOnItsOwnThread) {
  std::vector<int> order;
  std::thread::id where;
  int omp_threads = 0;
  {
    apps_bg::BackgroundJob job;
    job.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      order.push_back(1);
      where = std::this_thread::get_id();
      omp_threads = omp_get_max_threads();
    });
    job.start([&] { order.push_back(2); });  // waits for the first
    job.wait();
    EXPECT_EQ(order, (std::vector<int>{1, 2}));
    EXPECT_NE(where, std::this_thread::get_id());
    EXPECT_EQ(omp_threads, 1);
    job.start([] { throw std::runtime_error("envelope failed"); });
    try {
      job.wait();
      ADD_FAILURE() << "the job's exception was not rethrown";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "envelope failed");
    }
    EXPECT_NO_THROW(job.wait());  // once
    job.start([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      order.push_back(3);
    });
  }  // the destructor waits for the running job
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3}));
}

TEST(StructuralResponseParameters, DefaultsArePlateAndDragStudyCanal) {
  sr::Parameters prm;
  prm.apply_preset("quick");
  const auto p = prm.get();
  EXPECT_EQ(p.material_name, "aluminium");
  EXPECT_DOUBLE_EQ(p.structure.material.youngs_modulus, 70e9);
  EXPECT_DOUBLE_EQ(p.structure.geometry.thickness, 0.005);
  EXPECT_DOUBLE_EQ(p.structure.geometry.width, 0.04);
  EXPECT_DOUBLE_EQ(p.structure.geometry.height, 0.04);
  EXPECT_NEAR(p.structure.geometry.x_front, 0.95, 1e-12);  // quick canal: 0.4 + 0.6 - 0.05
  EXPECT_NEAR(p.structure.geometry.z_centre, 0.1, 1e-12);
  EXPECT_EQ(p.structure.fe_degree, 2u);
  EXPECT_EQ(p.structure.refinement, 0u);
  EXPECT_EQ(p.scene.n_particles, 10000);  // drag_study's quick preset
  EXPECT_EQ(p.substeps, 0);
  EXPECT_EQ(p.rigid, sr::RigidReference::none);
  EXPECT_DOUBLE_EQ(p.yield_strength, 240e6);  // EN AW-6061 T6
}

TEST(StructuralResponseParameters, YieldStrengthFollowsTheMaterialUnlessSet) {
  auto fy = [](std::vector<std::string> sets) {
    sr::Parameters prm;
    prm.apply_preset("quick");
    for (const auto& s : sets) prm.set(s);
    return prm.get().yield_strength;
  };
  EXPECT_DOUBLE_EQ(fy({"Structure/Material=steel"}), 235e6);
  EXPECT_DOUBLE_EQ(fy({"Structure/Material=polycarbonate"}), 60e6);
  EXPECT_DOUBLE_EQ(fy({"Structure/Material=custom"}), 0.0);  // no utilisation
  EXPECT_DOUBLE_EQ(fy({"Structure/Material=steel", "Structure/Yield strength=355e6"}), 355e6);
}

TEST(StructuralResponseParameters, BadValuesNameTheEntry) {
  auto bad_set = [](const std::string& a) {
    sr::Parameters prm;
    return error_of([&] { prm.set(a); });
  };
  EXPECT_NE(bad_set("Structure/FE degree=5").find("'Structure/FE degree' = '5'"), std::string::npos);
  EXPECT_NE(bad_set("Structure/Refinement=9").find("Structure/Refinement"), std::string::npos);
  EXPECT_NE(bad_set("Structure/Poisson ratio=0.6").find("Structure/Poisson ratio"), std::string::npos);
  EXPECT_NE(bad_set("Coupling/Wall motion=implicit").find("'Coupling/Wall motion' = 'implicit'"),
            std::string::npos);
  EXPECT_NE(bad_set("Structure/Material=wood").find("Structure/Material"), std::string::npos);
  EXPECT_NE(bad_set("Structure/Youngs modulus=1").find("unknown parameter"), std::string::npos);
  EXPECT_NE(bad_set("Obstacle/Height=-1").find("Obstacle/Height"), std::string::npos);
  EXPECT_NE(bad_set("Structure").find("Section/Entry=value"), std::string::npos);

  auto bad_get = [](std::vector<std::string> sets) {
    sr::Parameters prm;
    prm.apply_preset("quick");
    for (const auto& s : sets) prm.set(s);
    return error_of([&] { prm.get(); });
  };
  EXPECT_NE(bad_get({"Obstacle/Shape=45deg"}).find("Obstacle/Shape"), std::string::npos);
  EXPECT_NE(bad_get({"Response/Rigid reference=file"}).find("Rigid reference summary"),
            std::string::npos);
  EXPECT_NE(bad_get({"Response/Rigid reference=file",
                     "Response/Rigid reference summary=/nonexistent/summary.json"})
                .find("does not exist"),
            std::string::npos);
  EXPECT_NE(bad_get({"Response/Flow window distance=50"}).find("Response/Flow window distance"),
            std::string::npos);
  EXPECT_NE(bad_get({"Response/Load bin=1e-5"}).find("Response/Load bin"), std::string::npos);
  EXPECT_EQ(bad_get({"Structure/Material=custom", "Structure/Young's modulus=2e9"}), "");
  {  // drag_study's deposit entry is read (its contents are checked when a case loads it)
    const std::string deposit = ::testing::TempDir() + "sr_deposit_entry.ckpt";
    std::ofstream(deposit) << "a deposit";
    EXPECT_EQ(bad_get({"Time/Deposit file=" + deposit}), "");
    sr::Parameters prm;
    prm.set("Time/Deposit file=" + deposit);
    EXPECT_EQ(prm.get().deposit_file, deposit);
    std::remove(deposit.c_str());
  }
  EXPECT_NE(bad_get({"Measurements/Inflow record distance=0.3"}).find("Inflow record distance"),
            std::string::npos);
  EXPECT_NE(error_of([] { sr::Parameters().apply_preset("fast"); }).find("quick | paper"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Synthetic load history on the default plate (4 x 4 cm, 5 mm, aluminium, Q2)

structure::Parameters plate() {
  structure::Parameters p;
  p.material = structure::Material::aluminium();
  p.geometry.thickness = 0.005;
  p.geometry.height = 0.04;
  p.geometry.width = 0.04;
  return p;
}

// One contact record at the centroid of the upstream-face triangle nearest the top.
struct SyntheticContact {
  coupling::InterfaceSurface surface;
  dem::TriangleMesh wall;
  dem::WallContactRecord rec{};
  Vec3 X;
};

SyntheticContact top_contact(const structure::ElasticObstacle& ob) {
  SyntheticContact s;
  s.surface = coupling::make_interface_surface(ob);
  s.wall = coupling::make_wall_mesh(s.surface, s.surface.reference);
  double best = -1;
  for (std::size_t t = 0; t < s.surface.triangles.size(); ++t) {
    if (s.surface.boundary_id[t] != 0) continue;  // upstream face x = x_front
    Vec3 c = Vec3::Zero();
    for (int k : s.surface.triangles[t]) c += s.surface.reference[std::size_t(k)] / 3.0;
    if (c.y() > best && std::abs(c.z()) < 0.004) best = c.y(), s.rec.primitive = int(t), s.X = c;
  }
  s.rec.bary = Vec3::Constant(1.0 / 3.0);
  return s;
}

// Tip deflection history under F(t) = F0 min(1, t / t_ramp) x (the grains push downstream).
double max_tip_under_ramp(const structure::Parameters& prm, const Vec3& X, double F0, double t_ramp,
                          double H, double t_end, double* t_first_max = nullptr) {
  structure::ElasticObstacle ob(prm);
  ob.setup();
  double umax = 0, prev = 0;
  bool rising = true;
  for (double t = H; t <= t_end + 1e-12; t += H) {
    // load held constant over the step: its mean over [t - H, t]
    const double tm = t - 0.5 * H;
    const double f = t_ramp > 0 ? F0 * std::min(1.0, tm / t_ramp) : F0;
    dealii::Tensor<1, 3> force;
    force[0] = f;
    ob.set_point_loads({{dealii::Point<3>(X[0], X[1], X[2]), force}});
    ob.do_timestep(H);
    const double u = ob.tip_displacement()[0];
    if (rising && u < prev && t_first_max) *t_first_max = t - H, rising = false;
    prev = u;
    umax = std::max(umax, std::abs(u));
  }
  return umax;
}

TEST(StructuralResponseAnalysis, PeakFactorOfStepAndRampLoads) {
  const auto prm = plate();
  structure::ElasticObstacle ob(prm);
  ob.setup();
  const SyntheticContact c = top_contact(ob);
  const double F0 = 2.0, H = 4e-6;

  // the load history goes through the app's path: contact records -> InterfaceImpulse -> bins
  sr::LoadBins bins(1e-3);
  for (int k = 0; k < 20; ++k) {  // 20 intervals of 0.1 ms at F0, all in bin 0 and 1
    coupling::InterfaceImpulse J;
    auto rec = c.rec;
    rec.force = Vec3(F0, 0, 0);
    J.add_step({rec}, c.surface, c.wall, 1e-4);
    bins.add(J, 1e-4, 1e-4 * (k + 1));
  }
  const auto loads = bins.mean_loads(0, 1);
  ASSERT_EQ(loads.size(), 1u);
  EXPECT_NEAR((loads[0].point - c.X).norm(), 0, 1e-15);
  EXPECT_NEAR(loads[0].force.x(), F0, 1e-12);
  EXPECT_NEAR(bins.duration(0, 1), 2e-3, 1e-15);

  // known static stiffness: K u = f solved directly on the plate (tip deflection per newton)
  structure::ElasticObstacle st(prm);
  st.setup();
  dealii::Tensor<1, 3> unit;
  unit[0] = 1;
  st.set_point_loads({{dealii::Point<3>(c.X[0], c.X[1], c.X[2]), unit}});
  st.solve_static();
  const double tip_per_newton = st.tip_displacement()[0];
  ASSERT_GT(tip_per_newton, 0);
  // cantilever estimate (Euler-Bernoulli, load at y_X): u_tip = F y^2 (3 L - y) / (6 E I)
  const double I = 0.04 * std::pow(0.005, 3) / 12, L = 0.04, y = c.X.y();
  const double eb = y * y * (3 * L - y) / (6 * 70e9 * I);
  EXPECT_NEAR(tip_per_newton / eb, 1.0, 0.15);  // shear, Poisson stiffening of a plate strip

  const sr::StaticResponse qs = sr::quasi_static_response(prm, loads);
  EXPECT_NEAR(qs.tip_displacement.x(), F0 * tip_per_newton, 1e-9 * F0 * tip_per_newton);
  EXPECT_NEAR(qs.clamp_reaction.x(), -F0, 1e-9 * F0);
  EXPECT_GT(qs.peak_von_mises, 0);
  EXPECT_LT(qs.peak_location.y(), 0.01);  // bending stress peaks at the clamp

  // suddenly applied load: D = 2 for the first mode; higher modes lower the tip's peak a little
  double t_max = 0;
  const double step_peak = max_tip_under_ramp(prm, c.X, F0, 0, H, 1.2e-3, &t_max);
  const double D_step = sr::peak_factor(step_peak, qs.tip_displacement.norm());
  EXPECT_GT(D_step, 1.85);
  EXPECT_LT(D_step, 2.02);
  // load ramped over t_r = 5 periods of the first mode (T = 2 t_first_max): the oscillator's
  // D = 1 + |sin(pi t_r/T)| / (pi t_r/T) <= 1 + 1/(5 pi) = 1.064 whatever the phase
  const double T = 2 * t_max;
  EXPECT_GT(T, 2e-4);  // first bending mode of the plate, about 2.6 kHz
  EXPECT_LT(T, 6e-4);
  const double ramp_peak = max_tip_under_ramp(prm, c.X, F0, 5 * T, H, 6.5 * T);
  const double D_ramp = sr::peak_factor(ramp_peak, qs.tip_displacement.norm());
  EXPECT_GT(D_ramp, 0.999);
  EXPECT_LT(D_ramp, 1.0 + 1.0 / (5 * M_PI) + 0.01);
  EXPECT_TRUE(std::isnan(sr::peak_factor(1.0, 0.0)));
}

TEST(StructuralResponseAnalysis, LoadBinsPickTheSteadyWindow) {
  const auto prm = plate();
  structure::ElasticObstacle ob(prm);
  ob.setup();
  const SyntheticContact c = top_contact(ob);
  sr::LoadBins bins(0.01);
  auto add = [&](double F, double t) {
    coupling::InterfaceImpulse J;
    auto rec = c.rec;
    rec.force = Vec3(F, 0, 0);
    J.add_step({rec}, c.surface, c.wall, 1e-3);
    bins.add(J, 1e-3, t);
  };
  for (int k = 1; k <= 10; ++k) add(1.0, 1e-3 * k);   // bin 0: 1 N
  for (int k = 11; k <= 20; ++k) add(3.0, 1e-3 * k);  // bin 1: 3 N
  EXPECT_NEAR(bins.mean_loads(0, 0.01)[0].force.x(), 1.0, 1e-12);
  EXPECT_NEAR(bins.mean_loads(0.01, 0.02)[0].force.x(), 3.0, 1e-12);
  EXPECT_NEAR(bins.mean_loads(0, 0.02)[0].force.x(), 2.0, 1e-12);
  EXPECT_TRUE(bins.mean_loads(0.5, 1).empty());
}

// ---------------------------------------------------------------------------------------------
// A tiny coupled canal run: 300 beads, 0.1 m tank, 0.25 m flow zone, 1 cm plate (Q2, 16 cells)

std::vector<double> pvd_times(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string s = ss.str();
  std::vector<double> t;
  const std::regex re("timestep=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), re); it != std::sregex_iterator(); ++it)
    t.push_back(std::stod((*it)[1]));
  return t;
}

// The tiny case: the quick preset scaled down (flow time 0.35 s; the coupling starts about 0.22 s
// after the gate).
void set_tiny_case(sr::Parameters& prm) {
  prm.apply_preset("quick");
  for (const char* s :
       {"Canal/Tank length=0.1", "Canal/Flow zone length=0.25", "Canal/Wall height=0.1",
        "Grains/Number of particles=300", "Time/Deposition minimum time=0.02",
        "Time/Deposition maximum time=0.05", "Time/Flow time=0.35",
        "Measurements/Window positions=1", "Measurements/Fine window first=0.5",
        "Measurements/Fine window last=1", "Measurements/Influence windows=0.5, 1",
        "Measurements/Influence reference windows=1.5", "Response/Flow window distance=1.5",
        "Obstacle/Thickness=0.01", "Coupling/Substeps=2", "Coupling/Start distance=0.05",
        "Output/VTK interval=0.1", "Output/Progress interval=100", "Output/Plots=false"})
    prm.set(s);
}

TEST(StructuralResponseRun, TinyCoupledCanal) {
  sr::Parameters prm;
  set_tiny_case(prm);
  const auto p = prm.get();
  const std::string out =
      (std::filesystem::temp_directory_path() / "test_structural_response_tiny").string();
  std::filesystem::remove_all(out);
  std::ostringstream text;
  prm.print(text);
  const std::string summary = sr::run_study(p, out, text.str());
  for (const char* f : {"summary.json", "force_history.csv", "response_history.csv",
                        "steady_load.csv", "parameters.prm", "particles.pvd",
                        "structure/obstacle.pvd"})
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  auto num = [&](const char* key) { return sr::read_summary_number(summary, key); };
  // the flow reached the plate and loaded it
  EXPECT_GT(num("peak_force_N"), 0.1);
  EXPECT_GT(num("impulse_x_N_s"), 1e-3);
  EXPECT_GT(num("max_deflection_m"), 0);
  EXPECT_GT(num("peak_von_mises_Pa"), 0);
  // f_y of the default aluminium; the summary's 12 significant digits
  EXPECT_NEAR(num("utilisation_von_mises"), num("peak_von_mises_recovered_Pa") / 240e6,
              1e-10 * num("utilisation_von_mises"));
  EXPECT_NEAR(num("utilisation_nominal_root"), num("nominal_root_stress_max_Pa") / 240e6,
              1e-10 * num("utilisation_nominal_root"));
  EXPECT_GT(num("coupled_intervals"), 100);
  // impulse given = impulse received, and the structure's momentum balance, to round-off
  EXPECT_LT(num("impulse_contacts_vs_steps_rel"), 1e-9);
  EXPECT_LT(num("impulse_balance_residual_rel"), 1e-9);
  // the structure's energy: W = E_kin + E_strain + D + the integrator's dissipation (rho_inf =
  // 0.8), which removes energy and cannot remove more than was given (E, D >= 0)
  EXPECT_GT(num("structure_energy_residual_J"), -1e-9 * std::abs(num("structure_work_J")));
  EXPECT_LT(num("structure_energy_residual_J"), num("structure_work_J"));
  EXPECT_LT(std::abs(num("mass_balance_error_kg")), 1e-12);
  // most of the impulse went through the clamp by the end (plate nearly at rest)
  EXPECT_NEAR(-num("clamp_impulse_x_N_s") / num("impulse_x_N_s"), 1.0, 0.05);
  // particle and structure series at the same simulated times
  const auto tp = pvd_times(out + "/particles.pvd"), ts = pvd_times(out + "/structure/obstacle.pvd");
  ASSERT_GE(tp.size(), 3u);
  ASSERT_EQ(tp.size(), ts.size());
  for (std::size_t k = 0; k < tp.size(); ++k) EXPECT_NEAR(tp[k], ts[k], 1e-9);
  // contact tractions on the plate's surface: every snapshot after the coupling started, at the
  // particle series' times
  const auto tt = pvd_times(out + "/surface_tractions.pvd");
  ASSERT_GE(tt.size(), 1u);
  ASSERT_LE(tt.size(), tp.size());
  for (std::size_t k = 0; k < tt.size(); ++k)
    EXPECT_NEAR(tt[k], tp[tp.size() - tt.size() + k], 1e-9);
}

// The rigid case with the plate's own surface as a static mesh wall (Response/Rigid obstacle =
// mesh) against the dem::Box of the same geometry, in the tiny canal: the same deposit, the same
// flow until the front reaches the obstacle, then the chaotic flow makes two realizations; the
// impulse the grains give the obstacle over the run (their momentum flux: robust) agrees within
// 5 % (measured below), and a displaced twin (Rigid offset) runs.
TEST(StructuralResponseRun, RigidMeshObstacleAgainstTheBox) {
  double impulse[3] = {0, 0, 0};
  const char* obstacle[3] = {"box", "mesh", "mesh"};
  const char* offset[3] = {"0", "0", "1e-9"};
  for (int k = 0; k < 3; ++k) {
    sr::Parameters prm;
    set_tiny_case(prm);
    prm.set(std::string("Response/Rigid obstacle=") + obstacle[k]);
    prm.set(std::string("Response/Rigid offset=") + offset[k]);
    const auto p = prm.get();
    std::ostringstream text;
    prm.print(text);
    const std::string out = (std::filesystem::temp_directory_path() /
                             ("test_structural_response_rigid_" + std::to_string(k))).string();
    std::filesystem::remove_all(out);
    const sr::CaseResult r = sr::run_case(p, out, false, text.str());
    impulse[k] = r.impulse;
    bool named = false;
    for (const auto& [key, v] : r.summary.entries())
      if (key == "rigid_obstacle") named = std::get<std::string>(v) == obstacle[k];
    EXPECT_TRUE(named) << obstacle[k];
    EXPECT_GT(r.peak_force, 0.1) << obstacle[k];
  }
  std::printf("tiny canal, impulse of the grains on the rigid obstacle: box %.6e, mesh %.6e, "
              "mesh displaced 1 nm %.6e N s\n", impulse[0], impulse[1], impulse[2]);
  EXPECT_GT(impulse[0], 1e-3);
  EXPECT_NEAR(impulse[1] / impulse[0], 1.0, 0.05);
  EXPECT_NEAR(impulse[2] / impulse[1], 1.0, 0.05);
}

// Column `name` of a CSV with a header row.
std::vector<double> csv_column(const std::string& path, const std::string& name) {
  std::ifstream in(path);
  std::string line, cell;
  std::getline(in, line);
  int col = -1, k = 0;
  for (std::stringstream hs(line); std::getline(hs, cell, ','); ++k)
    if (cell == name) col = k;
  EXPECT_GE(col, 0) << name << " in " << path;
  std::vector<double> v;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    for (int j = 0; j <= col && std::getline(ls, cell, ','); ++j)
      if (j == col) v.push_back(std::stod(cell));
  }
  return v;
}

// The rigid-limit comparison is paired: the elastic case's normal force is averaged over the
// rigid case's steady window (not over a window picked from its own history), recomputed here
// from the elastic case's response_history.csv; Rigid reference = only runs the rigid case alone
// and gives the reference's own figures.
TEST(StructuralResponseRun, RigidReferenceIsComparedOverTheRigidWindow) {
  auto run = [](const char* reference, const std::string& name) {
    sr::Parameters prm;
    set_tiny_case(prm);
    prm.set("Response/Rigid obstacle=mesh");
    prm.set(std::string("Response/Rigid reference=") + reference);
    prm.set("Output/VTK interval=0");
    const auto p = prm.get();
    std::ostringstream text;
    prm.print(text);
    const std::string out = (std::filesystem::temp_directory_path() / name).string();
    std::filesystem::remove_all(out);
    EXPECT_FALSE(sr::run_study(p, out, text.str()).empty());
    return out;
  };
  const std::string paired = run("run", "test_structural_response_paired");
  const std::string rigid = paired + "/rigid_reference/summary.json", elastic = paired + "/summary.json";
  auto num = [](const std::string& f, const char* key) { return sr::read_summary_number(f, key); };
  const double t0 = num(elastic, "rigid_limit_window_t0_s"), t1 = num(elastic, "rigid_limit_window_t1_s");
  EXPECT_EQ(t0, num(rigid, "steady_t0_s"));
  EXPECT_EQ(t1, num(rigid, "steady_t1_s"));
  const auto t = csv_column(paired + "/response_history.csv", "t_s");
  const auto fn = csv_column(paired + "/response_history.csv", "Fn_x_N");
  ASSERT_EQ(t.size(), fn.size());
  double sum = 0;
  int n = 0;
  for (std::size_t j = 0; j < t.size(); ++j)
    if (t[j] >= t0 && t[j] <= t1) sum += fn[j], ++n;
  ASSERT_GT(n, 3);
  const double mean = sum / n, ref = num(rigid, "steady_normal_force_N");
  std::printf("elastic normal force over the rigid window [%.4f, %.4f] s: %.6f N (own window "
              "%.6f N), rigid %.6f N\n",
              t0, t1, mean, num(elastic, "steady_normal_force_N"), ref);
  // the CSV's 10 significant digits
  EXPECT_NEAR(num(elastic, "rigid_limit_elastic_normal_force_N"), mean, 1e-8 * std::abs(mean));
  EXPECT_NEAR(num(elastic, "rigid_limit_force_rel_diff"), (mean - ref) / ref, 1e-8);

  // one deposition for the study: the elastic case starts from the rigid case's deposit
  std::ifstream ej(elastic);
  const std::string ejson((std::istreambuf_iterator<char>(ej)), std::istreambuf_iterator<char>());
  EXPECT_NE(ejson.find("\"deposit\": \"rigid_reference/checkpoint/deposit.ckpt\""), std::string::npos);
  EXPECT_EQ(num(elastic, "gate_time_s"), num(rigid, "gate_time_s"));

  const std::string alone = run("only", "test_structural_response_rigid_only");
  EXPECT_FALSE(std::filesystem::exists(alone + "/structure"));
  EXPECT_FALSE(std::filesystem::exists(alone + "/rigid_reference"));
  std::ifstream js(alone + "/summary.json");
  const std::string json((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(json.find("\"rigid_obstacle\": \"mesh\""), std::string::npos);
  // the same scene and deposit as the paired run's reference
  EXPECT_NEAR(num(alone + "/summary.json", "impulse_x_N_s"), num(rigid, "impulse_x_N_s"),
              1e-9 * num(rigid, "impulse_x_N_s"));
}

// Time/Deposit file: a deposit settled by drag_study's scene (its 2 cm obstacle box in place)
// starts every kind of case at the gate: the elastic plate (the box's place taken by nothing),
// the rigid mesh and the rigid box; each case's gate opens at the deposit's time with the
// deposit's beads. A deposit of another canal is refused, naming the wall that differs.
TEST(StructuralResponseRun, ADragStudyDepositStartsEveryCase) {
  sr::Parameters base;
  set_tiny_case(base);
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string deposit = (tmp / "test_structural_response_drag_deposit.ckpt").string();
  double t_deposit = 0;
  std::size_t beads = 0;
  {
    canal::CanalParams c = base.get().scene;
    c.obstacle = true;
    c.thickness = 0.02;  // drag_study's plate
    auto sc = canal::build_canal(c);
    sc.sim->setup();
    sc.sim->run(2000);
    t_deposit = sc.sim->time();
    beads = sc.sim->particles().size();
    sc.sim->save_checkpoint(deposit);
  }
  for (const char* kind : {"elastic", "mesh", "box"}) {
    sr::Parameters prm;
    set_tiny_case(prm);
    prm.set("Output/VTK interval=0");
    prm.set("Time/Deposit file=" + deposit);
    prm.set("Time/Flow time=0.05");
    if (std::string(kind) != "elastic") prm.set(std::string("Response/Rigid obstacle=") + kind);
    const auto p = prm.get();
    std::ostringstream text;
    prm.print(text);
    const std::string out = (tmp / ("test_structural_response_deposit_" + std::string(kind))).string();
    std::filesystem::remove_all(out);
    const sr::CaseResult r = sr::run_case(p, out, std::string(kind) == "elastic", text.str());
    auto value = [&](const std::string& key) {
      for (const auto& [k, v] : r.summary.entries())
        if (k == key) return std::get<double>(v);
      ADD_FAILURE() << "no summary entry " << key;
      return 0.0;
    };
    EXPECT_EQ(value("gate_time_s"), t_deposit) << kind;
    EXPECT_EQ(value("n_particles"), double(beads)) << kind;
    EXPECT_LT(std::abs(value("mass_balance_error_kg")), 1e-12) << kind;
  }
  sr::Parameters other;
  set_tiny_case(other);
  other.set("Canal/Tank length=0.12");
  other.set("Time/Deposit file=" + deposit);
  std::ostringstream text;
  other.print(text);
  const std::string out = (tmp / "test_structural_response_deposit_other").string();
  std::filesystem::remove_all(out);
  try {
    sr::run_case(other.get(), out, true, text.str());
    ADD_FAILURE() << "a deposit of another canal was loaded";
  } catch (const dem::Error& e) {
    EXPECT_NE(std::string(e.what()).find("wall"), std::string::npos) << e.what();
  }
  std::remove(deposit.c_str());
}

// The rigid mesh case interrupted in the deposition (no mesh wall yet: it comes with the gate)
// and again in the flow (the case checkpoint says the mesh is there, so the scene is rebuilt
// with it before the engine loads), resumed each time: the uninterrupted run's impulse and
// peak bitwise (1 thread).
TEST(StructuralResponseRun, RigidMeshCaseResumesAcrossTheGate) {
  sr::Parameters prm;
  set_tiny_case(prm);
  prm.set("Response/Rigid obstacle=mesh");
  prm.set("Output/VTK interval=0");
  auto p = prm.get();
  std::ostringstream os;
  prm.print(os);
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string a = (tmp / "test_structural_response_mesh_straight").string();
  const std::string b = (tmp / "test_structural_response_mesh_resumed").string();
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);
  const sr::CaseResult straight = sr::run_case(p, a, false, os.str());
  double gate = 0, dt = 0;
  for (const auto& [k, v] : straight.summary.entries()) {
    if (k == "gate_time_s") gate = std::get<double>(v);
    if (k == "dt_s") dt = std::get<double>(v);
  }
  ASSERT_GT(gate, 0);
  p.stop_at_step = std::lround(0.5 * gate / dt);
  EXPECT_TRUE(sr::run_case(p, b, false, os.str()).stopped);
  p.stop_at_step = std::lround((gate + 0.2) / dt);
  EXPECT_TRUE(sr::run_case(p, b, false, os.str(), true).stopped);
  p.stop_at_step = 0;
  const sr::CaseResult resumed = sr::run_case(p, b, false, os.str(), true);
  EXPECT_GT(straight.impulse, 1e-3);
  EXPECT_EQ(std::memcmp(&straight.impulse, &resumed.impulse, sizeof(double)), 0)
      << straight.impulse << " vs " << resumed.impulse;
  EXPECT_EQ(std::memcmp(&straight.peak_force, &resumed.peak_force, sizeof(double)), 0);
  EXPECT_TRUE(std::filesystem::exists(b + "/checkpoint/deposit.ckpt"));
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double summary_number(const sr::CaseResult& r, const std::string& key) {
  for (const auto& [k, v] : r.summary.entries())
    if (k == key) return std::get<double>(v);
  ADD_FAILURE() << "no summary entry " << key;
  return 0;
}

// Checkpoint and --resume (1 thread): the tiny case interrupted in the deposition (no coupler
// yet) and again in the coupled phase (ResponseParams::stop_at_step), each time resumed, gives the
// uninterrupted run's summary bit for bit (every entry but the wall time) and the same
// response_history.csv; a finished case resumed goes straight to the same reduction. Errors: no
// checkpoint (the file is named), other parameters.
TEST(StructuralResponseRun, InterruptedTinyCaseResumesBitwise) {
  // deal.II's TBB-threaded sparse-matrix reductions (the plate's kinetic and strain energies, so
  // structure_work_J and the energy residuals) differ in the last bits from run to run with more
  // than one thread, with or without resume: one deal.II thread for this comparison
  struct OneDealIIThread {
    OneDealIIThread() { dealii::MultithreadInfo::set_thread_limit(1); }
    ~OneDealIIThread() { dealii::MultithreadInfo::set_thread_limit(); }
  } one_thread;
  sr::Parameters prm;
  set_tiny_case(prm);
  prm.set("Coupling/Record loads=true");
  auto p = prm.get();
  std::ostringstream os;
  prm.print(os);
  const std::string text = os.str();
  const auto tmp = std::filesystem::temp_directory_path();
  const std::string a = (tmp / "test_structural_response_straight").string();
  const std::string b = (tmp / "test_structural_response_resumed").string();
  std::filesystem::remove_all(a);
  std::filesystem::remove_all(b);

  const sr::CaseResult straight = sr::run_case(p, a, true, text);
  ASSERT_FALSE(straight.stopped);
  const double dt = summary_number(straight, "dt_s");
  const double gate = summary_number(straight, "gate_time_s");
  const double coupled = summary_number(straight, "coupling_start_t_s");
  const long steps = std::lround(summary_number(straight, "steps"));
  const long stop_deposition = std::lround(0.5 * gate / dt);
  const long stop_coupled = std::lround((gate + 0.5 * (coupled + p.flow_time)) / dt);
  ASSERT_GT(coupled, 0);
  ASSERT_LT(stop_coupled, steps);

  // --resume without a checkpoint names the missing file
  const std::string missing = error_of([&] { sr::run_study(p, b, text, true); });
  EXPECT_NE(missing.find(b + "/checkpoint/case.ckpt"), std::string::npos) << missing;

  p.stop_at_step = stop_deposition;
  EXPECT_TRUE(sr::run_case(p, b, true, text).stopped);
  // one set: case.ckpt and the engine and plate files of its step (earlier steps removed)
  const auto step_files = [&](const std::string& what) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(b + "/checkpoint")) {
      const std::string n = e.path().filename().string();
      if (n.rfind(what + "-", 0) == 0) names.push_back(n);
    }
    return names;
  };
  EXPECT_TRUE(std::filesystem::exists(b + "/checkpoint/case.ckpt"));
  for (const std::string what : {"engine", "structure"}) {
    const auto names = step_files(what);
    ASSERT_EQ(names.size(), 1u) << what;
    EXPECT_NE(names[0].find(".ckpt"), std::string::npos) << names[0];
  }
  EXPECT_FALSE(std::filesystem::exists(b + "/response_history.csv"));
  // a physics entry changed: refused, naming it (comments and Output/ entries may change)
  const std::string other = error_of([&] {
    sr::run_case(p, b, true, text + "subsection Time\n  set Time step fraction = 0.0123\nend\n", true);
  });
  EXPECT_NE(other.find("parameters differ"), std::string::npos) << other;
  EXPECT_NE(other.find("Time/Time step fraction"), std::string::npos) << other;

  p.stop_at_step = stop_coupled;
  EXPECT_TRUE(sr::run_case(p, b, true, text, true).stopped);
  // a kill while the next checkpoint was being written: its engine and plate files written, its
  // case.ckpt not yet (a temporary file left half written). The resume must take the last
  // complete set and still repeat the uninterrupted run.
  for (const std::string what : {"engine", "structure"}) {
    const auto names = step_files(what);
    ASSERT_EQ(names.size(), 1u) << what;
    const std::string step = names[0].substr(what.size() + 1, names[0].size() - what.size() - 6);
    std::filesystem::copy_file(b + "/checkpoint/" + names[0],
                               b + "/checkpoint/" + what + "-" +
                                   std::to_string(std::stol(step) + 977) + ".ckpt");
  }
  std::ofstream(b + "/checkpoint/case.ckpt.tmp") << "SRCASE01 half written";
  p.stop_at_step = 0;
  const sr::CaseResult resumed = sr::run_case(p, b, true, text, true);
  ASSERT_FALSE(resumed.stopped);
  const sr::CaseResult finished = sr::run_case(p, b, true, text, true);  // straight to reduction

  for (const sr::CaseResult* r : {&resumed, &finished}) {
    const auto& ea = straight.summary.entries();
    const auto& eb = r->summary.entries();
    ASSERT_EQ(ea.size(), eb.size());
    for (std::size_t k = 0; k < ea.size(); ++k) {
      ASSERT_EQ(ea[k].first, eb[k].first);
      if (ea[k].first == "wall_time_s") continue;
      if (const double* x = std::get_if<double>(&ea[k].second)) {
        const double y = std::get<double>(eb[k].second);
        EXPECT_EQ(std::memcmp(x, &y, sizeof y), 0) << ea[k].first << ": " << *x << " vs " << y;
      } else {
        EXPECT_EQ(ea[k].second, eb[k].second) << ea[k].first;
      }
    }
    EXPECT_EQ(straight.steady_force, r->steady_force);
    EXPECT_EQ(straight.max_deflection, r->max_deflection);
    EXPECT_EQ(straight.peak_von_mises, r->peak_von_mises);
    EXPECT_EQ(straight.impulse, r->impulse);
  }
  EXPECT_GT(summary_number(straight, "structure_work_J"), 0);
  EXPECT_GT(summary_number(straight, "max_deflection_m"), 0);
  for (const char* f : {"response_history.csv", "force_history.csv", "steady_load.csv",
                        "particles.pvd", "surface_tractions.pvd", "interface_loads.bin"}) {
    const std::string fa = file_text(a + "/" + f);
    EXPECT_FALSE(fa.empty()) << f;
    EXPECT_EQ(fa, file_text(b + "/" + f)) << f;
  }
  // deal.II's .pvd has a date line: compare its times (the plate's series continued in step)
  const auto ts = pvd_times(a + "/structure/obstacle.pvd");
  EXPECT_GE(ts.size(), 3u);
  EXPECT_EQ(ts, pvd_times(b + "/structure/obstacle.pvd"));

  // the one-way replay of the recorded loads on the same plate repeats the two-way run's plate
  // response (the same nodal loads every interval, coupling/load_recording.h)
  const std::string c = (tmp / "test_structural_response_replay").string();
  std::filesystem::remove_all(c);
  const std::string replay = sr::run_replay(p, b + "/interface_loads.bin", 1, c, text);
  for (const char* key : {"max_deflection_x_m", "root_bending_moment_max_Nm", "base_torque_max_Nm",
                          "max_clamp_reaction_N", "nominal_root_stress_max_Pa",
                          "hot_spot_stress_Pa", "hot_spot_stress_range_Pa",
                          "peak_von_mises_recovered_Pa", "impulse_x_N_s"}) {
    const double two_way = summary_number(straight, key);
    const double one_way = sr::read_summary_number(replay, key);
    EXPECT_GT(std::abs(two_way), 0) << key;
    EXPECT_NEAR(one_way, two_way, 1e-9 * std::abs(two_way)) << key;
  }
  EXPECT_EQ(sr::read_summary_number(replay, "dropped_vertices"), 0);

  // the replay interrupted half way (stop_at_step) and resumed gives the uninterrupted replay's
  // summary bit for bit (every entry but the wall time) and the same replay_history.csv; a
  // finished replay resumed writes the same summary again; another stride is refused
  const std::string d = (tmp / "test_structural_response_replay_resumed").string();
  std::filesystem::remove_all(d);
  const long half = long(sr::read_summary_number(replay, "steps")) / 2;
  {
    sr::ResponseParams q = p;
    q.stop_at_step = half;
    EXPECT_EQ(sr::run_replay(q, b + "/interface_loads.bin", 1, d, text), "");
    EXPECT_TRUE(std::filesystem::exists(d + "/checkpoint/replay.ckpt"));
    EXPECT_FALSE(std::filesystem::exists(d + "/summary.json"));
  }
  EXPECT_THROW(sr::run_replay(p, b + "/interface_loads.bin", 2, d, text, true), dem::Error);
  for (int pass = 0; pass < 2; ++pass) {
    const std::string resumed = sr::run_replay(p, b + "/interface_loads.bin", 1, d, text, true);
    ASSERT_FALSE(resumed.empty());
    auto without_wall_time = [](std::string s) {
      return std::regex_replace(s, std::regex("\"wall_time_s\": [^,\n]*"), "");
    };
    EXPECT_EQ(without_wall_time(file_text(resumed)), without_wall_time(file_text(replay))) << pass;
    EXPECT_EQ(file_text(d + "/replay_history.csv"), file_text(c + "/replay_history.csv")) << pass;
  }
}

}  // namespace
