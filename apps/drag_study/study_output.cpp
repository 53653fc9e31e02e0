// The drag study's results (apps/common/results_io.h lists the files and their columns): the load
// and thickness histories, the steady-phase profiles, the obstacle's face tractions, summary.json,
// the console report and the plots (scripts/plot_drag_study.py).
#include <omp.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>

#include "checkpoint_file.h"
#include "build_info.h"
#include "plot_script.h"
#include "study.h"
#include "text_format.h"

#ifndef DRAG_STUDY_PLOT_SCRIPT
#define DRAG_STUDY_PLOT_SCRIPT ""
#endif

namespace drag_study {

using apps_ckpt::atomic_write;
using apps_text::hms;
using apps_text::num;
using dem::Vec3;

void DragStudy::write_results(const Reduction& r) const {
  if (recorder_) {  // the inflow through the section, with the flow's time origin and step
    inflow::Record rec = recorder_->record();
    rec.t_origin = st_.gate_time;
    rec.dt = scene_.sim->params().dt;
    inflow::save(out_ + "/inflow.bin", rec);
  }
  write_tables(r);
  write_obstacle_faces(r);
  write_summary(r);
  report(r);
  if (prm_.plots) plots();
}

void DragStudy::write_tables(const Reduction& r) const {
  const auto& c = prm_.scene;
  const auto& t = st_.t;
  const auto& F = st_.f_normal;
  const std::string o = out_ + "/";
  atomic_write(o + "force_history.csv",
               [&](const std::string& p) { drag::write_force_history_csv(p, t, F, r.avg); });
  atomic_write(o + "obstacle_force.csv", [&](const std::string& p) {
    std::vector<double> fx, fy, fz, nc;
    for (std::size_t j = 0; j < t.size(); ++j)
      fx.push_back(st_.f_total[j].x()), fy.push_back(st_.f_total[j].y()),
          fz.push_back(st_.f_total[j].z()), nc.push_back(st_.n_contacts[j]);
    drag::write_columns_csv(p, {"t_s", "Fn_x_N", "F_x_N", "F_y_N", "F_z_N", "contacts"},
                            {t, F, fx, fy, fz, nc});
  });
  atomic_write(o + "thickness.csv", [&](const std::string& p) { drag::write_thickness_csv(p, r.trows); });
  atomic_write(o + "thickness_history.csv", [&](const std::string& p) {
    std::vector<double> ds;
    for (const auto& w : paper_w_) ds.push_back(w.ds_over_lo);
    drag::write_thickness_history_csv(p, t, ds, st_.h_paper);
  });
  atomic_write(o + "centreline.csv", [&](const std::string& p) {
    std::vector<double> ds;
    for (const auto& w : fine_w_) ds.push_back(w.ds_over_lo);
    drag::write_columns_csv(p, {"ds_over_lo", "ds_m", "ux_bulk_m_s", "h_top_m", "h_top_std_m"},
                            {ds, r.dist, r.ucl, r.hcl, r.hcl_std});
  });
  atomic_write(o + "influence_zone.csv", [&](const std::string& p) {
    // the paper's D_c rule: each influence window's centre-to-flank ratio S of its basal lateral
    // profile, per window length, with the reference ratio S_ref of the undisturbed flow
    std::vector<double> len, ds, S, ref;
    for (std::size_t L = 0; L < r.shape.size(); ++L)
      for (std::size_t k = 0; k < r.shape[L].size(); ++k)
        len.push_back(prm_.influence_lengths[L]), ds.push_back(prm_.influence_ds[k]),
            S.push_back(r.shape[L][k]), ref.push_back(r.shape_ref[L]);
    drag::write_columns_csv(p, {"window_length_d", "ds_over_lo", "shape_index", "shape_ref"},
                            {len, ds, S, ref});
  });
  if (!r.n_prof) return;
  std::vector<drag::VelocityProfileRecord> vrec, brec;
  std::vector<drag::SolidFractionRecord> srec;
  for (std::size_t k = 0; k < paper_w_.size(); ++k) {
    const double ds = paper_w_[k].ds_over_lo;
    vrec.push_back({"wall", ds, r.wall[k].mean(), r.wall[k].stddev()});
    vrec.push_back({"centre", ds, r.centre[k].mean(), r.centre[k].stddev()});
    brec.push_back({"basal", ds, r.basal[k].mean(), r.basal[k].stddev()});
    srec.push_back({ds, r.phi[k].mean(), r.phi[k].stddev()});
  }
  // the profile at D_c too, unless a paper window sits there
  const double rdc = fine_w_[r.kdc].ds_over_lo;
  bool dup = false;
  for (const auto& w : paper_w_) dup = dup || std::abs(w.ds_over_lo - rdc) < 1e-9;
  if (!dup) {
    vrec.push_back({"centre", rdc, r.fine_v[r.kdc].mean(), r.fine_v[r.kdc].stddev()});
    srec.push_back({rdc, r.fine_phi[r.kdc].mean(), r.fine_phi[r.kdc].stddev()});
  }
  atomic_write(o + "velocity_profiles.csv",
               [&](const std::string& p) { drag::write_velocity_profiles_csv(p, vrec); });
  atomic_write(o + "basal_profiles.csv",
               [&](const std::string& p) { drag::write_basal_profiles_csv(p, c.l_o, brec); });
  atomic_write(o + "solid_fraction.csv",
               [&](const std::string& p) { drag::write_solid_fraction_csv(p, srec); });
}

// steady-phase mean tractions on the obstacle's faces (VTK and CSV)
void DragStudy::write_obstacle_faces(const Reduction& r) const {
  const auto& g = scene_.geom;
  if (g.wall_obstacle < 0) return;
  const auto& t = st_.t;
  std::array<apps_vtk::FaceTraction, 6> tmean{}, tlast{};
  std::size_t ns = 0;
  for (std::size_t j = 0; j < t.size(); ++j) {
    if (!r.in_steady(t[j])) continue;
    ++ns;
    for (int f = 0; f < 6; ++f) {
      const double* q = &st_.tractions[(j * 6 + f) * 4];
      tmean[f].pressure += q[0];
      tmean[f].shear += Vec3(q[1], q[2], q[3]);
    }
  }
  for (auto& f : tmean) f.pressure /= double(std::max<std::size_t>(ns, 1)), f.shear /= double(std::max<std::size_t>(ns, 1));
  tlast = apps_vtk::face_tractions(box_, obstacle_contacts());
  apps_vtk::write_obstacle_vtp(out_ + "/obstacle_steady_mean.vtp", box_, tlast, tmean);
  atomic_write(out_ + "/obstacle_faces.csv", [&](const std::string& p) {
    const auto faces = apps_vtk::box_faces(box_);
    std::vector<std::vector<double>> col(9);
    for (int f = 0; f < 6; ++f) {
      const double v[9] = {double(f), faces[f].normal.x(), faces[f].normal.y(), faces[f].normal.z(),
                           faces[f].area, tmean[f].pressure, tmean[f].shear.x(),
                           tmean[f].shear.y(), tmean[f].shear.z()};
      for (int q = 0; q < 9; ++q) col[q].push_back(v[q]);
    }
    drag::write_columns_csv(p, {"face", "nx", "ny", "nz", "area_m2", "pressure_Pa",
                                "shear_x_Pa", "shear_y_Pa", "shear_z_Pa"}, col);
  });
}

void DragStudy::write_summary(const Reduction& r) const {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto& sim = *scene_.sim;
  const auto& c = prm_.scene;
  drag::Summary sum;
  sum.set("preset", prm_.preset);
  sum.set("build_commit", apps_build::commit());
  const double steps = double(sim.step_count());
  sum.set("steady_force_N", r.Fs.mean);
  sum.set("steady_force_std_N", r.As.stddev);
  sum.set("steady_force_raw_std_N", r.Fs.stddev);
  sum.set("F_steady_N", r.Fs.mean);
  sum.set("force_scatter", r.scatter);
  sum.set("steady_t0_s", r.steady.t0);
  sum.set("steady_t1_s", r.steady.t1);
  sum.set("steady_fallback", r.steady.fallback ? 1 : 0);
  sum.set("steady_source", r.steady_source);
  sum.set("moving_average_window_s", prm_.moving_average);
  sum.set("h_top_m", r.h_top);
  sum.set("h_ref_m", r.h_ref);
  sum.set("U_mean_m_s", r.ux);
  sum.set("ux_mean_m_s", r.ux);
  sum.set("U_flow_m_s", r.uf);
  sum.set("phi_mean", r.phim);
  sum.set("D_c_m", r.Dc);
  sum.set("D_c_over_lo", r.Dc / c.l_o);
  sum.set("D_c_detected", r.dc ? 1 : 0);
  sum.set("D_c_note", r.dc_note);
  sum.set("D_c_window_over_lo", fine_w_[r.kdc].ds_over_lo);
  sum.set("D_c_rule", "basal lateral profiles (paper fig. 7): centre-to-flank ratio below (1 - " +
                          num(prm_.influence_drop) + ") x the reference windows' ratio");
  for (std::size_t L = 0; L < r.dc_by_length.size(); ++L) {
    const std::string len = num(prm_.influence_lengths[L]) + "d";
    sum.set("D_c_over_lo_drop3_len" + len, r.dc_by_length[L][0] / c.l_o);
    sum.set("D_c_over_lo_drop" + num(100 * prm_.influence_drop) + "_len" + len,
            r.dc_by_length[L][1] / c.l_o);
    sum.set("D_c_over_lo_drop10_len" + len, r.dc_by_length[L][2] / c.l_o);
    sum.set("basal_shape_ref_len" + len, r.shape_ref[L]);
  }
  sum.set("D_c_centreline_over_lo", r.dc_centreline ? *r.dc_centreline / c.l_o : kNaN);
  sum.set("tangential_over_normal_load", [&] {
    double fx = 0, fy = 0;  // F_y / F_x of the resultant over the steady phase
    for (std::size_t j = 0; j < st_.t.size(); ++j)
      if (r.in_steady(st_.t[j])) fx += st_.f_total[j].x(), fy += st_.f_total[j].y();
    return fx != 0 ? fy / fx : kNaN;
  }());
  sum.set("Cd", r.Cd);
  sum.set("Cd_note", r.cd_note);
  sum.set("Fr", r.Fr);
  sum.set("Fr_g_cos_theta", r.Fr_gcos);
  sum.set("Fr_definition", "eq. (2): U_mean_m_s / sqrt(g h_top_m), g = 9.81 m/s^2 (the paper's "
                           "gravity constant); Fr_g_cos_theta with g cos(slope)");
  sum.set("Cd_thibert_at_Fr",
          std::isfinite(r.Fr) && r.Fr > 0 ? drag::thibert_drag_coefficient(r.Fr) : kNaN);
  sum.set("pressure_coefficient_alpha",
          std::isfinite(r.Cd)
              ? drag::pressure_coefficient(r.Fs.mean, c.density * r.phim, r.ux, r.h_ref, c.l_o)
              : kNaN);
  for (const auto& row : r.trows) {
    sum.set("h_top_ds" + num(row.ds_over_lo) + "_m", row.h_top);
    sum.set("h_top_ds" + num(row.ds_over_lo) + "_se_m", row.h_top_se);
    if (row.ds_over_lo == 2.5) sum.set("h_top_2p5_lo_m", row.h_top);
    if (row.ds_over_lo == 5) sum.set("h_top_5_lo_m", row.h_top);
  }
  {  // the load's standard error over the steady phase, allowing for autocorrelation
    std::vector<double> f;
    for (std::size_t j = 0; j < st_.t.size(); ++j)
      if (r.in_steady(st_.t[j])) f.push_back(st_.f_normal[j]);
    double se = kNaN;
    try {
      se = drag::block_average(f).se;
    } catch (const dem::Error&) {
    }
    sum.set("steady_force_se_N", se);
    sum.set("steady_duration_s", r.steady.t1 - r.steady.t0);
  }
  sum.set("n_particles", double(balance_.inserted()));
  sum.set("n_in_canal_end", double(balance_.inserted() - balance_.removed()));
  sum.set("n_removed", double(removed_seen()));
  sum.set("mass_inserted_kg", balance_.mass_inserted());
  sum.set("mass_in_canal_kg", balance_.mass_in_canal());
  sum.set("mass_removed_kg", balance_.mass_removed());
  sum.set("mass_balance_error_kg",
          balance_.mass_in_canal() + balance_.mass_removed() - balance_.mass_inserted());
  {  // the engine's impulse audit (dem/momentum.h) and, when booked, its energy ledger
    const dem::Vec3 p_now = end_p_;  // (over all processes: audit_momentum)
    const dem::MomentumLedger& ml = end_momentum_;
    sum.set("impulse_residual_N_s", ml.residual(p_now).norm());
    sum.set("impulse_residual_rel", ml.residual(p_now).norm() / ml.scale(p_now));
    sum.set("impulse_audit_exact", sim.momentum_audit_exact() ? 1.0 : 0.0);
    sum.set("impulse_from_walls_N_s", ml.wall_impulse.norm());
    if (sim.params().track_energy) {
      const dem::EnergyLedger& e = sim.energy();
      const double scale = std::abs(e.inserted) + std::abs(e.removed) + e.dissipated() +
                           std::abs(e.wall_work) + std::abs(e.mechanical());
      sum.set("energy_ledger_residual_J", e.total());
      sum.set("energy_ledger_residual_rel", std::abs(e.total()) / scale);
      sum.set("energy_dissipated_J", e.dissipated());
      sum.set("energy_removed_J", e.removed);
    }
  }
  sum.set("simulated_time_s", sim.time());
  sum.set("gate_time_s", st_.gate_time);
  sum.set("gate_opening_m", c.gate_opening);
  sum.set("gate_opening_time_s", c.gate_opening_time);
  sum.set("deposit_volume_m3", st_.deposit_bulk);
  sum.set("deposit_solid_volume_m3", st_.deposit_solid);
  sum.set("deposit_file", prm_.deposit_file);
  sum.set("flow_time_s", st_.t.back());
  sum.set("wall_time_s", r.wall_total);
  sum.set("steps", steps);
  sum.set("dt_s", sim.params().dt);
  sum.set("dt_critical_s", scene_.dt_critical);
  sum.set("threads", omp_get_max_threads());
  sum.set("processes", double(domain_ ? domain_->size() : 1));
  // the lists' cost (docs/performance.md: fewer builds against longer lists, "Verlet skin")
  const double steps_per_build = sim.list_builds() > 0 ? steps / double(sim.list_builds()) : kNaN;
  sum.set("list_builds", double(sim.list_builds()));
  sum.set("steps_per_list_build", steps_per_build);
  sum.set("skin_m", sim.skin());
  sum.set("l_o_m", c.l_o);
  sum.set("h_o_m", c.h_o);
  sum.set("obstacle_shape", c.obstacle_shape);
  sum.set("canal_width_m", c.width);
  sum.set("slope_deg", c.slope_deg);
  sum.set("rho_glass_kg_m3", c.density);
  sum.set("profile_samples_steady", double(r.n_prof));
  if (recorder_) {
    sum.set("inflow_record_section_x_m", recorder_->record().section_x);
    sum.set("inflow_recorded_grains", double(recorder_->record().grains.size()));
    sum.set("inflow_slab_length_m", recorder_->record().slab_length);
    sum.set("inflow_slab_frames", double(recorder_->record().frames.size()));
  }
  if (source_) {
    sum.set("inflow_file", std::filesystem::path(prm_.inflow_file).filename().string());
    sum.set("inflow_section_x_m", source_->record().section_x);
    sum.set("inflow_mode", prm_.inflow_mode);
    sum.set("inflow_replayed_grains", double(source_->entries().size()));
    sum.set("inflow_frames_applied", double(source_->frames_applied()));
    sum.set("inflow_frames_skipped", double(source_->frames_skipped()));
    sum.set("inflow_lost_grains", double(source_->lost()));
    sum.set("inflow_pending_grains", double(source_->pending()));
    sum.set("inflow_delayed_grains", double(source_->delayed()));
    sum.set("inflow_mean_delay_s",
            source_->delayed() > 0 ? source_->total_delay() / double(source_->delayed()) : 0.0);
    sum.set("inflow_shifted_grains", double(source_->shifted()));
    sum.set("inflow_mean_shift_m",
            source_->shifted() > 0 ? source_->total_shift() / double(source_->shifted()) : 0.0);
  }
  atomic_write(out_ + "/summary.json", [&](const std::string& p) { drag::write_summary_json(p, sum); });
  summary_ = sum;
}

void DragStudy::report(const Reduction& r) const {
  const auto& sim = *scene_.sim;
  const auto& c = prm_.scene;
  const double steps = double(sim.step_count());
  const double steps_per_build = sim.list_builds() > 0 ? steps / double(sim.list_builds())
                                                       : std::numeric_limits<double>::quiet_NaN();
  std::cout << "[drag_study] steady phase [" << num(r.steady.t0) << ", " << num(r.steady.t1)
            << "] s after the gate (" << r.steady_source
            << (r.steady.fallback ? ", fallback 3/5" : "") << ")\n"
            << "[drag_study] F = " << num(r.Fs.mean) << " N (moving-average std " << num(r.As.stddev)
            << " N, raw scatter " << num(100 * r.scatter, 3) << " %), h_top(D_c) = " << num(r.h_top)
            << " m, <U_x> = " << num(r.ux) << " m/s, <Phi> = " << num(r.phim) << ", D_c = "
            << num(r.Dc / c.l_o) << " l_o (" << r.dc_note << "), Cd = " << num(r.Cd) << ", Fr = "
            << num(r.Fr) << (r.cd_note == "ok" ? "" : " (" + r.cd_note + ")") << "\n"
            << "[drag_study] " << std::lround(steps) << " steps, wall time " << hms(r.wall_total)
            << "; mass balance: " << balance_.inserted() - balance_.removed() << " in canal + "
            << removed_seen() << " removed = " << balance_.inserted() << " inserted"
            << "\n[drag_study] neighbour lists: " << sim.list_builds() << " builds, one every "
            << num(steps_per_build, 3)
            << " steps (skin " << num(sim.skin()) << " m)" << std::endl;
}

void DragStudy::plots() const {
  apps_plot::run_script("[drag_study]", DRAG_STUDY_PLOT_SCRIPT, out_);
}

}  // namespace drag_study
