// One-way replay (structural_response --replay FILE): the interface loads recorded by a coupled
// case (Coupling/Record loads, coupling/load_recording.h) applied to the plate of the parameter
// file (its material, thickness, refinement, damping, integrator), with no feedback to the
// grains. One time loop: per structure step (stride recorded intervals) the nodal loads, one
// generalized-alpha step, the stress envelope; a row of replay_history.csv every
// Measurements/Sample interval, a VTU every Output/VTK interval, then summary.json.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include <structure/elastic_obstacle.h>

#include "build_info.h"
#include "checkpoint_file.h"
#include "coupling/load_recording.h"
#include "response_run.h"
#include "results_io.h"
#include "text_format.h"

namespace structural_response {

using apps_text::hms;
using apps_text::num;

std::string run_replay(const ResponseParams& p, const std::string& recording_path,
                       unsigned stride, const std::string& out, const std::string& prm_text) {
  namespace fs = std::filesystem;
  const auto wall_start = std::chrono::steady_clock::now();
  const coupling::LoadRecording rec = coupling::LoadRecording::read(recording_path);
  if (rec.size() == 0)
    throw dem::Error("--replay '" + recording_path + "': the recording holds no interval");
  fs::create_directories(out);
  apps_ckpt::write_text(out + "/parameters.prm", prm_text);

  structure::Parameters sp = p.structure;
  sp.output_folder = out + "/structure";
  structure::ElasticObstacle plate(sp);
  plate.setup();
  std::vector<double> modes_hz;
  for (const auto& m : plate.natural_modes(6)) modes_hz.push_back(m.frequency_hz);
  const coupling::LoadReplay replay(rec, plate, stride);
  const double h = replay.step_length();
  const std::string tag = "[structural_response replay] ";
  std::cout << tag << rec.size() << " recorded intervals of " << num(rec.interval) << " s ("
            << recording_path << (rec.truncated ? ", cut short: complete records kept" : "")
            << "), stride " << stride << ": " << replay.steps() << " steps of " << num(h)
            << " s on a plate of " << plate.n_dofs() << " DoFs (" << p.material_name << ", t = "
            << sp.geometry.thickness << " m, refinement " << sp.refinement << "), f_1 = "
            << num(modes_hz[0]) << " Hz; " << replay.dropped_vertices()
            << " recorded vertices off its surface" << std::endl;

  // histories: a row every sample interval, VTU every VTK interval
  const std::size_t k_sample = std::max<std::size_t>(1, std::size_t(std::lround(p.sample_interval / h)));
  const std::size_t k_vtk =
      p.vtk_interval > 0 ? std::max<std::size_t>(1, std::size_t(std::lround(p.vtk_interval / h))) : 0;
  std::vector<std::vector<double>> col(10);
  double max_defl = 0, max_reaction = 0, max_bending = 0, max_torque = 0, max_nominal = 0;
  double peak_load = 0, peak_load_t = 0;
  dem::Vec3 impulse = dem::Vec3::Zero();
  const std::size_t n = replay.steps(), tail_from = n - std::max<std::size_t>(1, n / 20);
  double tail_load = 0, tail_bending = 0, tail_defl = 0;
  auto last_progress = wall_start;
  unsigned vtk = 0;
  if (k_vtk) plate.output_results(vtk++, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const dem::Vec3 J = replay.apply(k, plate);
    plate.do_timestep(h);
    const structure::ClampStress clamp = plate.update_stress_envelope();
    impulse += J;
    const double Fx = J.x() / h, t = replay.end_time(k);
    if (Fx > peak_load) peak_load = Fx, peak_load_t = t;
    const auto u = plate.tip_displacement();
    const auto R = plate.clamp_reaction();
    const auto M = plate.clamp_moment();
    const double bending = std::hypot(M[0], M[2]), nominal = plate.nominal_root_stress();
    max_defl = std::max(max_defl, std::abs(u[0]));
    max_reaction = std::max(max_reaction, R.norm());
    max_bending = std::max(max_bending, bending);
    max_torque = std::max(max_torque, std::abs(M[1]));
    max_nominal = std::max(max_nominal, std::abs(nominal));
    if (k >= tail_from) tail_load += Fx, tail_bending += bending, tail_defl += u[0];
    if ((k + 1) % k_sample == 0) {
      const double row[10] = {t, Fx, J.y() / h, J.z() / h, u[0], R[0], bending, M[1], nominal,
                              clamp.hot_spot};
      for (int c = 0; c < 10; ++c) col[c].push_back(row[c]);
    }
    if (k_vtk && (k + 1) % k_vtk == 0) plate.output_results(vtk++, plate.time());
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_progress).count() >= p.progress_seconds) {
      last_progress = now;
      const double wall = std::chrono::duration<double>(now - wall_start).count();
      std::cout << tag << "t = " << num(t) << " s  step " << k + 1 << " of " << n << "  tip u_x "
                << num(u[0]) << " m  " << std::lround((k + 1) / wall) << " steps/s  ETA "
                << hms(double(n - k - 1) * wall / double(k + 1)) << std::endl;
    }
  }
  const double n_tail = double(n - tail_from);
  drag::write_columns_csv(out + "/replay_history.csv",
                          {"t_s", "load_x_N", "load_y_N", "load_z_N", "tip_ux_m", "reaction_x_N",
                           "base_bending_moment_Nm", "base_torque_Nm", "nominal_root_stress_Pa",
                           "hot_spot_stress_Pa"},
                          col);

  const auto& env = plate.stress_envelope();
  drag::Summary sum;
  sum.set("mode", "one-way replay");
  sum.set("build_commit", apps_build::commit());
  sum.set("recording", fs::path(recording_path).filename().string());
  sum.set("recorded_intervals", double(rec.size()));
  sum.set("recording_truncated", rec.truncated ? 1 : 0);
  sum.set("stride", double(stride));
  sum.set("structure_dt_s", h);
  sum.set("steps", double(n));
  set_plate_summary(sum, p, sp, modes_hz);
  sum.set("dofs", double(plate.n_dofs()));
  sum.set("dropped_vertices", double(replay.dropped_vertices()));
  sum.set("dropped_impulse_x_N_s", replay.dropped_impulse().x());
  sum.set("impulse_x_N_s", impulse.x());
  sum.set("peak_load_x_N", peak_load);
  sum.set("peak_load_t_s", peak_load_t);
  sum.set("final_load_x_N", tail_load / n_tail);
  sum.set("final_root_bending_moment_Nm", tail_bending / n_tail);
  sum.set("final_tip_ux_m", tail_defl / n_tail);
  sum.set("max_deflection_x_m", max_defl);
  sum.set("max_clamp_reaction_N", max_reaction);
  sum.set("root_bending_moment_max_Nm", max_bending);
  sum.set("base_torque_max_Nm", max_torque);
  sum.set("dynamic_load_factor", peak_load > 0 ? max_reaction / peak_load : 0.0);
  sum.set("nominal_root_stress_max_Pa", max_nominal);
  sum.set("hot_spot_stress_Pa", env.hot_spot_peak());
  sum.set("hot_spot_stress_range_Pa", env.hot_spot_range());
  sum.set("peak_von_mises_recovered_Pa", env.peak_von_mises);
  sum.set("peak_von_mises_recovered_t_s", env.peak_time);
  sum.set("peak_von_mises_recovered_y_m", env.peak_location[1]);
  const double fy = p.yield_strength > 0 ? p.yield_strength : std::numeric_limits<double>::quiet_NaN();
  sum.set("yield_strength_Pa", fy);
  sum.set("utilisation_von_mises", env.peak_von_mises / fy);
  sum.set("utilisation_nominal_root", max_nominal / fy);
  sum.set("wall_time_s",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
  sum.set("threads", omp_get_max_threads());
  drag::write_summary_json(out + "/summary.json", sum);
  std::cout << tag << "max tip u_x " << num(max_defl) << " m, root bending moment "
            << num(max_bending) << " N m, hot-spot stress " << num(env.hot_spot_peak())
            << " Pa (range " << num(env.hot_spot_range()) << " Pa), recovered von Mises peak "
            << num(env.peak_von_mises) << " Pa; " << out << "/summary.json" << std::endl;
  return out + "/summary.json";
}

}  // namespace structural_response
