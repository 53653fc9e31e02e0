#!/usr/bin/python3
"""Plots of apps/structural_response results: force history, tip deflection history and the
pressure coefficient alpha against Fr. Usage: plot_structural_response.py RESULTS_DIR
Reads response_history.csv and summary.json (and rigid_reference/ when present); writes
force_history.png, deflection_history.png, alpha_vs_froude.png into RESULTS_DIR."""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def save(fig, path):
    """Through a temporary file: a run killed mid-write leaves no half-written plot."""
    fig.savefig(path + ".tmp.png", dpi=150)
    os.replace(path + ".tmp.png", path)


def columns(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {k: [float(r[k]) if r[k] not in ("nan", "") else float("nan") for r in rows]
            for k in rows[0]} if rows else {}


def main(out):
    h = columns(os.path.join(out, "response_history.csv"))
    s = json.load(open(os.path.join(out, "summary.json")))
    rigid_dir = os.path.join(out, "rigid_reference")
    rigid = columns(os.path.join(rigid_dir, "response_history.csv")) \
        if os.path.exists(os.path.join(rigid_dir, "response_history.csv")) else None
    t0, t1 = s.get("steady_t0_s"), s.get("steady_t1_s")

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(h["t_s"], [-r for r in h["reaction_x_N"]], lw=0.4, color="C3", alpha=0.5,
            label="-clamp reaction R_x (plate ringing)")
    ax.plot(h["t_s"], h["F_x_N"], lw=0.5, color="0.3", label="contact force F_x (raw)")
    ax.plot(h["t_s"], h["F_avg_N"], lw=2, color="C0", label="F_x moving average")
    if rigid:
        ax.plot(rigid["t_s"], rigid["F_avg_N"], lw=1.2, ls="--", color="k", label="rigid box, moving average")
    if t0 is not None and t1 is not None:
        ax.axvspan(t0, t1, color="C2", alpha=0.1, label="steady phase")
    ax.set_xlabel("time after the gate opens (s)")
    ax.set_ylabel("force (N)")
    ax.set_title("Grains on the plate: peak %.3g N, impulse %.3g N s" %
                 (s.get("peak_force_N", float("nan")), s.get("impulse_x_N_s", float("nan"))))
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(out, "force_history.png"))

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(h["t_s"], [1e6 * u for u in h["tip_ux_m"]], lw=0.8, color="C1", label="tip u_x")
    st = s.get("static_tip_deflection_x_m")
    if st is not None:
        ax.axhline(1e6 * st, color="k", ls="--", lw=1, label="quasi-static (steady mean load)")
    if t0 is not None and t1 is not None:
        ax.axvspan(t0, t1, color="C2", alpha=0.1, label="steady phase")
    ax.set_xlabel("time after the gate opens (s)")
    ax.set_ylabel("tip deflection (um)")
    ax.set_title("Tip deflection: max %.3g m, peak factor %.3g" %
                 (s.get("max_deflection_m") or float("nan"), s.get("peak_factor") or float("nan")))
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(out, "deflection_history.png"))

    fig, ax = plt.subplots(figsize=(5, 4))
    fr = [0.8 + 0.05 * k for k in range(int((8 - 0.8) / 0.05))]
    ax.plot(fr, [0.5 * 10.8 * f ** -1.3 for f in fr], "k--", lw=1,
            label="Thibert et al. 2008: Cd/2 = 5.4 Fr^-1.3")
    if s.get("Fr") is not None and s.get("pressure_coefficient_alpha") is not None:
        ax.plot([s["Fr"]], [s["pressure_coefficient_alpha"]], "o", color="C0", label="elastic plate")
    if rigid:
        rs = json.load(open(os.path.join(rigid_dir, "summary.json")))
        if rs.get("Fr") is not None and rs.get("pressure_coefficient_alpha") is not None:
            ax.plot([rs["Fr"]], [rs["pressure_coefficient_alpha"]], "s", mfc="none", color="k",
                    label="rigid box")
    ax.set_xlabel("Fr")
    ax.set_ylabel("alpha = F / (rho v^2 h w)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save(fig, os.path.join(out, "alpha_vs_froude.png"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
