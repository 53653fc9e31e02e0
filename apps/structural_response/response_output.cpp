// A structural-response case's results: force_history.csv and response_history.csv (every
// sample), steady_load.csv (the quasi-static reference's loads), the case's summary (written by
// the caller with the rigid comparison) and the console report.
#include <omp.h>

#include <cmath>
#include <filesystem>
#include <iostream>

#include "build_info.h"
#include "response_case.h"
#include "results_io.h"
#include "text_format.h"

namespace structural_response {

using apps_text::hms;
using apps_text::num;
using dem::Vec3;

void set_plate_summary(drag::Summary& sum, const ResponseParams& p, const structure::Parameters& sp,
                       const std::vector<double>& modes_hz) {
  constexpr double kNaN = CaseState::kNaN;
  sum.set("material", p.material_name);
  sum.set("damping_ratio", p.damping_ratio);
  sum.set("time_integrator", sp.rho_infinity == 1.0 ? "generalized-alpha (rho_inf = 1: trapezoidal)"
                                                    : "generalized-alpha");
  sum.set("rho_inf", sp.rho_infinity);
  sum.set("rayleigh_stiffness_s", sp.rayleigh_stiffness);
  sum.set("rayleigh_mass_per_s", sp.rayleigh_mass);
  sum.set("E_Pa", sp.material.youngs_modulus);
  sum.set("nu", sp.material.poisson_ratio);
  sum.set("rho_structure_kg_m3", sp.material.density);
  sum.set("thickness_m", sp.geometry.thickness);
  sum.set("fe_degree", sp.fe_degree);
  sum.set("refinement", sp.refinement);
  // the plate's own natural frequencies (structure/modal_analysis.h) and the damping ratio the
  // Rayleigh damping gives its first mode: b omega_1 / 2 + a / (2 omega_1)
  for (std::size_t i = 0; i < modes_hz.size(); ++i)
    sum.set("natural_frequency_" + std::to_string(i + 1) + "_hz", modes_hz[i]);
  sum.set("damping_ratio_mode_1",
          modes_hz.empty() ? kNaN : sp.rayleigh_stiffness * M_PI * modes_hz[0] +
                                        sp.rayleigh_mass / (4 * M_PI * modes_hz[0]));
}

CaseResult ResponseCase::result(const CaseReduction& r) const {
  CaseResult res;
  res.steady_force = r.Fs.mean, res.steady_normal_force = r.Fns.mean;
  res.peak_von_mises = st_.peak_vm.von_mises;
  res.peak_location = Vec3(st_.peak_vm.location[0], st_.peak_vm.location[1],
                           st_.peak_vm.location[2]);
  res.max_deflection = st_.max_defl;
  res.peak_factor = r.pf;
  res.peak_force = st_.peak_force;
  res.impulse = st_.impulse.x();
  res.steady_t0 = r.steady.t0, res.steady_t1 = r.steady.t1;
  res.t = st_.S.t, res.fx = st_.S.fx, res.fn = st_.S.fn;
  write_histories(r);
  fill_summary(r, res);
  report(r, res);
  return res;
}

void ResponseCase::write_histories(const CaseReduction& r) const {
  const Samples& S = st_.S;
  const auto& t = S.t;
  const std::string o = out_ + "/";
  drag::write_force_history_csv(o + "force_history.csv", t, S.fx, r.avg);
  drag::write_columns_csv(
      o + "response_history.csv",
      {"t_s", "F_x_N", "F_y_N", "F_z_N", "Fn_x_N", "F_avg_N", "contacts", "reaction_x_N",
       "reaction_y_N", "reaction_z_N", "tip_ux_m", "tip_uy_m", "tip_uz_m", "von_mises_peak_Pa",
       "h_top_window_m", "base_bending_moment_Nm", "base_torque_Nm", "nominal_root_stress_Pa",
       "hot_spot_stress_Pa"},
      {t, S.fx, S.fy, S.fz, S.fn, r.avg, S.contacts, S.rx, S.ry, S.rz, S.ux, S.uy, S.uz, S.vm,
       S.h_top, S.bending, S.torque, S.nominal_root, S.hot_spot});
  if (plate_) {
    std::vector<std::vector<double>> col(6);
    for (const auto& l : r.loads)
      for (int k = 0; k < 3; ++k) col[k].push_back(l.point[k]), col[3 + k].push_back(l.force[k]);
    drag::write_columns_csv(o + "steady_load.csv",
                            {"x_m", "y_m", "z_m", "F_x_N", "F_y_N", "F_z_N"}, col);
  }
}

void ResponseCase::fill_summary(const CaseReduction& r, CaseResult& res) const {
  constexpr double kNaN = CaseState::kNaN;
  const dem::Simulation& sim = *scene_.sim;
  const auto& c = p_.scene;
  const auto& bal = r.bal;
  const auto& qs = r.qs;
  const bool el = elastic_;
  drag::Summary& sum = res.summary;
  sum.set("preset", p_.preset);
  sum.set("build_commit", apps_build::commit());
  sum.set("case", el ? "elastic" : "rigid");
  // (relative to the case folder: a summary names no absolute path of the machine)
  sum.set("deposit", p_.deposit_file.empty()
                         ? std::string("settled in this case (checkpoint/deposit.ckpt)")
                         : std::filesystem::relative(std::filesystem::absolute(p_.deposit_file),
                                                     std::filesystem::absolute(out_)).string());
  sum.set("rigid_obstacle", el ? "none" : p_.rigid_mesh ? "mesh" : "box");
  sum.set("rigid_offset_m", !el && p_.rigid_mesh ? p_.rigid_offset : 0.0);
  sum.set("peak_von_mises_Pa", el ? st_.peak_vm.von_mises : kNaN);
  sum.set("peak_von_mises_x_m", el ? res.peak_location.x() : kNaN);
  sum.set("peak_von_mises_y_m", el ? res.peak_location.y() : kNaN);
  sum.set("peak_von_mises_z_m", el ? res.peak_location.z() : kNaN);
  sum.set("peak_von_mises_t_s", st_.peak_vm_t);
  // the recovered (continuous) stress, every coupled interval (structure/stress_recovery.h)
  const structure::StressEnvelope* env = el ? &plate_->stress_envelope() : nullptr;
  sum.set("peak_von_mises_recovered_Pa", env ? env->peak_von_mises : kNaN);
  sum.set("peak_von_mises_recovered_t_s", env && env->updates ? st_.coupling_time + env->peak_time : kNaN);
  sum.set("peak_von_mises_recovered_y_m", env ? env->peak_location[1] : kNaN);
  sum.set("hot_spot_stress_Pa", env ? env->hot_spot_peak() : kNaN);
  sum.set("hot_spot_stress_range_Pa", env ? env->hot_spot_range() : kNaN);
  sum.set("nominal_root_stress_max_Pa", el ? st_.max_nominal_root : kNaN);
  const double fy = p_.yield_strength > 0 ? p_.yield_strength : kNaN;
  sum.set("yield_strength_Pa", el ? fy : kNaN);
  sum.set("utilisation_von_mises", env ? env->peak_von_mises / fy : kNaN);
  sum.set("utilisation_nominal_root", el ? st_.max_nominal_root / fy : kNaN);
  sum.set("stress_envelope_updates", env ? double(env->updates) : 0.0);
  sum.set("max_deflection_m", el ? st_.max_defl : kNaN);
  sum.set("max_deflection_x_m", el ? st_.max_defl_x : kNaN);
  sum.set("max_deflection_t_s", st_.max_defl_t);
  sum.set("peak_factor", r.pf);
  sum.set("peak_factor_steady", r.pf_steady);
  sum.set("peak_factor_stress", r.pf_stress);
  sum.set("static_tip_deflection_m", el ? qs.tip_displacement.norm() : kNaN);
  sum.set("static_tip_deflection_x_m", el ? qs.tip_displacement.x() : kNaN);
  sum.set("static_peak_von_mises_Pa", el ? qs.peak_von_mises : kNaN);
  sum.set("static_load_x_N", el ? qs.load.x() : kNaN);
  sum.set("static_load_duration_s", el ? bins_.duration(r.steady.t0, r.steady.t1) : kNaN);
  sum.set("max_clamp_reaction_N", el ? st_.max_reaction : kNaN);
  // the clamp's moments (every interval) and what they make of the load
  sum.set("root_bending_moment_max_Nm", el ? st_.max_bending : kNaN);
  sum.set("base_torque_max_Nm", el ? st_.max_torque : kNaN);
  sum.set("root_bending_moment_steady_Nm", el ? r.bending_steady : kNaN);
  sum.set("effective_load_height_m",
          el && r.Fs.mean != 0 ? r.bending_steady / std::abs(r.Fs.mean) : kNaN);
  // dynamic load factor: the largest clamp reaction over the largest contact force
  sum.set("dynamic_load_factor",
          el && st_.peak_force > 0 ? st_.max_reaction / st_.peak_force : kNaN);
  sum.set("steady_force_N", r.Fs.mean);
  sum.set("steady_force_std_N", r.Fs.stddev);
  sum.set("steady_normal_force_N", r.Fns.mean);
  sum.set("steady_t0_s", r.steady.t0);
  sum.set("steady_t1_s", r.steady.t1);
  sum.set("steady_fallback", r.steady.fallback ? 1 : 0);
  sum.set("steady_source", r.steady_source);
  sum.set("peak_force_N", st_.peak_force);
  sum.set("peak_force_t_s", st_.peak_force_t);
  sum.set("peak_over_steady_force", r.Fs.mean > 0 ? st_.peak_force / r.Fs.mean : kNaN);
  sum.set("impulse_x_N_s", st_.impulse.x());
  sum.set("impulse_y_N_s", st_.impulse.y());
  sum.set("impulse_z_N_s", st_.impulse.z());
  if (el) {
    const double J = bal.contact_impulse.norm();
    sum.set("impulse_balance_residual_rel", J > 0 ? bal.impulse_residual().norm() / J : kNaN);
    sum.set("impulse_contacts_vs_steps_rel",
            J > 0 ? (bal.contact_impulse - st_.impulse).norm() / J : kNaN);
    sum.set("clamp_impulse_x_N_s", bal.clamp_impulse.x());
    sum.set("structure_work_J", bal.structure_work);
    sum.set("structure_energy_residual_J", bal.structure_residual());
    sum.set("staggering_mismatch_J", bal.staggering_mismatch());
    sum.set("staggering_mismatch_rel",
            bal.structure_work != 0 ? bal.staggering_mismatch() / std::abs(bal.structure_work) : kNaN);
    sum.set("interface_gap_max_m", st_.max_gap);
    sum.set("coupling_start_t_s", st_.coupling_time);
    sum.set("coupled_intervals", coupler_ ? double(coupler_->intervals()) : 0.0);
  }
  sum.set("pressure_coefficient_alpha", r.alpha);
  sum.set("pressure_coefficient_alpha_full_force", r.alpha_full);
  sum.set("Fr", r.Fr);
  sum.set("flow_note", r.flow_note);
  sum.set("flow_window_ds_over_lo", p_.window_ds_over_lo);
  sum.set("h_top_m", r.h_top);
  sum.set("h_ref_m", r.h_ref);
  sum.set("U_mean_m_s", r.ux);
  sum.set("U_flow_m_s", r.uf);
  sum.set("phi_mean", r.phim);
  sum.set("substeps", n_);
  sum.set("structure_dt_s", H_);
  sum.set("contact_duration_s", T_c_);
  sum.set("wall_motion", coupling::wall_motion_name(p_.motion));
  // Coupling/Trial load: the trial step's load extrapolation (the trial-step scheme's order)
  sum.set("trial_load", p_.trial_load_order == 2   ? "quadratic"
                        : p_.trial_load_order == 1 ? "extrapolated"
                                                   : "held");
  sum.set("recorded_loads", el && p_.record_loads ? "interface_loads.bin" : "none");
  set_plate_summary(sum, p_, sp_, modes_hz_);
  sum.set("l_o_m", c.l_o);
  sum.set("h_o_m", c.h_o);
  sum.set("dofs", plate_ ? double(plate_->n_dofs()) : 0.0);
  sum.set("cells", plate_ ? double(plate_->n_cells()) : 0.0);
  sum.set("n_particles", double(mass_.inserted()));
  sum.set("n_removed", double(sim.removed_count()));
  sum.set("mass_balance_error_kg", st_.mass_in_canal + mass_.mass_removed() - mass_.mass_inserted());
  sum.set("gate_time_s", st_.gate_time);
  sum.set("simulated_time_s", sim.time());
  sum.set("steps", double(sim.step_count()));
  sum.set("dt_s", dt_);
  sum.set("wall_time_s", wall_total());
  sum.set("threads", omp_get_max_threads());
}

void ResponseCase::report(const CaseReduction& r, CaseResult& res) const {
  const auto& bal = r.bal;
  std::cout << tag_ << "steady [" << num(r.steady.t0) << ", " << num(r.steady.t1)
            << "] s after the gate (" << r.steady_source << "): F_x = " << num(r.Fs.mean)
            << " N (normal part " << num(r.Fns.mean) << " N), peak " << num(st_.peak_force)
            << " N at " << num(st_.peak_force_t) << " s, impulse " << num(st_.impulse.x())
            << " N s; alpha = " << num(r.alpha) << ", Fr = " << num(r.Fr)
            << (r.flow_note == "ok" ? "" : " (" + r.flow_note + ")") << "\n";
  if (elastic_)
    std::cout << tag_ << "peak von Mises " << num(st_.peak_vm.von_mises) << " Pa at ("
              << num(res.peak_location.x()) << ", " << num(res.peak_location.y()) << ", "
              << num(res.peak_location.z()) << ") m, max tip deflection " << num(st_.max_defl)
              << " m; static " << num(r.qs.tip_displacement.norm()) << " m, "
              << num(r.qs.peak_von_mises) << " Pa: peak factor " << num(r.pf)
              << " (stress " << num(r.pf_stress) << ")\n";
  if (elastic_) {
    // the structure must receive what the grains exert: interface impulse (the engine's contact
    // records) against sum of Wall::force dt of the same steps
    const double J = bal.contact_impulse.norm();
    const double mis = J > 0 ? (bal.contact_impulse - st_.impulse).norm() / J : 0.0;
    if (mis > 1e-6) {
      const std::string w = "the interface impulse (contact records) differs from sum Wall::force "
                            "dt by " + num(100 * mis, 3) + " %: the engine recorded stale "
                            "contacts (dem/ issue: per-thread records not cleared when the wall "
                            "kernel runs on fewer threads); the structure's loads are wrong. "
                            "Run with OMP_NUM_THREADS=1 until dem/ is fixed";
      res.summary.set("warning", w);
      std::cout << tag_ << "WARNING: " << w << std::endl;
    }
  }
  std::cout << tag_ << scene_.sim->step_count() << " steps, wall time " << hms(wall_total())
            << std::endl;
}

}  // namespace structural_response
