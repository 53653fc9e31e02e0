#!/usr/bin/env python3
"""The replayed inflow against the full run it was recorded from (drag_study, docs/drag-study.md,
"Inflow record and replay").

usage: plot_replay_check.py FULL_RUN REPLAY_RUN SEEDS_CSV OUT_FOLDER

FULL_RUN is a drag_study output folder whose run recorded its inflow (Measurements/Inflow record
distance > 0), REPLAY_RUN the output of the same scene replaying that inflow.bin
(Time/Inflow file). SEEDS_CSV is the seed table of the full runs (docs/results/paper/seeds.csv:
run,key,value,within_run_se), the spread the difference is judged against.

Writes to OUT_FOLDER:
  replay_check.json  for each measure: the full run's and the replay's value, their difference
                     (absolute and relative), the seeds' standard deviation s (n seeds), the 95 %
                     prediction half width of one more seed, t(0.975, n-1) s sqrt(1 + 1/n), and
                     whether |difference| is inside it; for the load also the 95 % half width of a
                     difference of two runs from their block-averaged standard errors,
                     1.96 sqrt(se_full^2 + se_replay^2); the wall time of a sweep point both ways
                     (the full canal's flow phase from its deposit, and the replay)
  load_history.png   the obstacle load against the time since the gate opened, both runs, with
                     the paper's 15 N and its 3.5 % spread
  profiles.png       h_top against the distance from the obstacle, the centre line's bulk
                     velocity, and the velocity profiles over the depth at the wall and on the
                     centre line at 2.5 and 5 l_o, both runs
"""
import csv
import json
import math
import os
import sys

# Student's t(0.975, dof), dof = 1..10
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228]

KEYS = ["steady_force_N", "Cd", "Fr", "Fr_g_cos_theta", "h_top_m", "h_top_2p5_lo_m",
        "h_top_5_lo_m", "U_mean_m_s", "phi_mean", "tangential_over_normal_load",
        "D_c_centreline_over_lo", "D_c_over_lo_drop3_len8d"]


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def num(x):
    try:
        v = float(x)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def flow_wall_time(folder):
    """Wall time of the flow phase: from the deposit's checkpoint (written when the gate opens) to
    the summary; None for a replay (it has no deposit) or when either file is missing."""
    dep = os.path.join(folder, "checkpoint", "deposit.ckpt")
    summ = os.path.join(folder, "summary.json")
    if not (os.path.exists(dep) and os.path.exists(summ)):
        return None
    return os.path.getmtime(summ) - os.path.getmtime(dep)


def main(full_dir, rep_dir, seeds_csv, out):
    os.makedirs(out, exist_ok=True)
    full = json.load(open(os.path.join(full_dir, "summary.json")))
    rep = json.load(open(os.path.join(rep_dir, "summary.json")))
    seeds = {}
    for r in read_csv(seeds_csv):
        v = num(r["value"])
        if v is not None:
            seeds.setdefault(r["key"], []).append(v)
    # the full run recorded here is one more seed of the same scene
    result = {"full_run": os.path.basename(os.path.normpath(full_dir)),
              "replay_run": os.path.basename(os.path.normpath(rep_dir)),
              "full_build_commit": full.get("build_commit"),
              "replay_build_commit": rep.get("build_commit"),
              "inflow_section_x_m": rep.get("inflow_section_x_m"),
              "inflow_mode": rep.get("inflow_mode", "crossings"),
              "inflow_slab_length_m": full.get("inflow_slab_length_m"),
              "inflow_frames_applied": rep.get("inflow_frames_applied"),
              "inflow_frames_skipped": rep.get("inflow_frames_skipped"),
              "inflow_lost_grains": rep.get("inflow_lost_grains"),
              "inflow_replayed_grains": rep.get("inflow_replayed_grains"),
              "inflow_delayed_grains": rep.get("inflow_delayed_grains"),
              "inflow_mean_delay_s": rep.get("inflow_mean_delay_s"),
              "inflow_pending_grains": rep.get("inflow_pending_grains"),
              "inflow_shifted_grains": rep.get("inflow_shifted_grains"),
              "inflow_mean_shift_m": rep.get("inflow_mean_shift_m"),
              "spread_rule": "inside: |replay - full| <= t(0.975, n-1) s sqrt(1 + 1/n), s the standard "
                             "deviation over the n seeds of the full run (the committed seeds and this one)",
              "measures": {}}
    inside_all = True
    for k in KEYS:
        a, b = num(full.get(k)), num(rep.get(k))
        if a is None or b is None:
            continue
        vals = seeds.get(k, []) + [a]
        n = len(vals)
        m = {"full": a, "replay": b, "diff": b - a, "rel_diff": (b - a) / a if a else None}
        if n >= 2:
            mean = sum(vals) / n
            s = math.sqrt(sum((v - mean) ** 2 for v in vals) / (n - 1))
            half = T975[min(n - 2, len(T975) - 1)] * s * math.sqrt(1 + 1 / n)
            m.update({"seeds": n, "seed_std": s, "seed_pi95": half, "inside_seed_spread": abs(b - a) <= half})
            inside_all &= abs(b - a) <= half
        result["measures"][k] = m
    se_a, se_b = num(full.get("steady_force_se_N")), num(rep.get("steady_force_se_N"))
    if se_a is not None and se_b is not None:
        m = result["measures"]["steady_force_N"]
        m["within_run_se_full"], m["within_run_se_replay"] = se_a, se_b
        m["diff_ci95_within_runs"] = 1.96 * math.hypot(se_a, se_b)
        m["inside_within_run_ci95"] = abs(m["diff"]) <= m["diff_ci95_within_runs"]
    result["inside_seed_spread_all"] = inside_all
    wf = flow_wall_time(full_dir)
    result["sweep_point_wall_time_full_canal_s"] = wf
    result["sweep_point_wall_time_replay_s"] = rep.get("wall_time_s")
    result["wall_time_full_run_with_deposition_s"] = full.get("wall_time_s")
    result["threads"] = rep.get("threads")
    if wf and rep.get("wall_time_s"):
        result["replay_speedup"] = wf / rep["wall_time_s"]
    with open(os.path.join(out, "replay_check.json"), "w") as f:
        json.dump(result, f, indent=2)
        f.write("\n")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("plot_replay_check: matplotlib missing, replay_check.json only")
        return
    runs = [(full_dir, "full canal (recorded)", "C0"), (rep_dir, "replayed inflow", "C3")]

    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    for d, label, c in runs:
        h = read_csv(os.path.join(d, "force_history.csv"))
        t = [float(r["t_s"]) for r in h]
        ax.plot(t, [float(r["F_raw_N"]) for r in h], color=c, lw=0.3, alpha=0.35)
        ax.plot(t, [float(r["F_avg_N"]) for r in h], color=c, lw=1.5, label=label + " (moving average)")
        s = json.load(open(os.path.join(d, "summary.json")))
        if num(s.get("steady_t0_s")) is not None:
            ax.hlines(s["steady_force_N"], s["steady_t0_s"], s["steady_t1_s"], colors=c, linestyles="--")
    ax.axhline(15, color="k", lw=1, label="paper: 15 N (experiments' spread 3.5 %)")
    ax.axhspan(15 * 0.965, 15 * 1.035, color="k", alpha=0.1)
    ax.set_xlabel("time since the gate opened (s)")
    ax.set_ylabel("obstacle load F_x (N)")
    ax.set_title("Replayed inflow against the full run (dashed: steady plateau and its mean)", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "load_history.png"), dpi=130)

    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    for d, label, c in runs:
        th = read_csv(os.path.join(d, "thickness.csv"))
        axs[0, 0].errorbar([float(r["ds_over_lo"]) for r in th], [1e3 * float(r["h_top_m"]) for r in th],
                           yerr=[1.96e3 * float(r["h_top_se_m"]) for r in th], color=c, marker="o",
                           capsize=3, label=label)
        cl = read_csv(os.path.join(d, "centreline.csv"))
        axs[0, 1].plot([float(r["ds_over_lo"]) for r in cl], [float(r["ux_bulk_m_s"]) for r in cl],
                       color=c, marker=".", label=label)
        vp = read_csv(os.path.join(d, "velocity_profiles.csv"))
        for ax, kind in ((axs[1, 0], "wall"), (axs[1, 1], "centre")):
            for ds, ls in (("2.5", "-"), ("5", "--")):
                rows = [r for r in vp if r["kind"] == kind and r["ds_over_lo"] == ds]
                ax.plot([float(r["ux_m_s"]) for r in rows], [1e3 * float(r["y_m"]) for r in rows],
                        color=c, ls=ls, label="%s, %s l_o" % (label, ds))
    axs[0, 0].set_xlabel("distance from the obstacle D_s / l_o")
    axs[0, 0].set_ylabel("h_top (mm), 95 % interval of the plateau mean")
    axs[0, 1].set_xlabel("distance from the obstacle D_s / l_o")
    axs[0, 1].set_ylabel("centre line bulk velocity u_x (m/s)")
    for ax, kind in ((axs[1, 0], "at the side wall"), (axs[1, 1], "on the centre line")):
        ax.set_xlabel("u_x (m/s)")
        ax.set_ylabel("height above the base (mm)")
        ax.set_title("velocity profiles " + kind, fontsize=9)
    for ax in axs.flat:
        ax.legend(fontsize=7)
    fig.suptitle("Replayed inflow against the full run it was recorded from", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "profiles.png"), dpi=130)
    print("plot_replay_check: %s (replay_check.json, load_history.png, profiles.png)" % out)


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
