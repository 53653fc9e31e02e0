#!/usr/bin/python3
"""Plots of a drag-study results folder, laid out as Favier et al. 2009 (J. Stat. Mech. P06012).

Usage: plot_drag_study.py RESULTS_DIR

Reads the files written by apps/drag_study/lib/results_io.h (columns documented there) and writes,
into RESULTS_DIR, one PNG per figure; a missing input file skips its figure with a note:

  force_history.csv                  -> fig3a_load_history.png   (raw load + moving average)
  thickness.csv                      -> fig6_thickness.png       (h_top along the slope)
  velocity_profiles.csv (kind=wall)  -> fig6_wall_velocity_profiles.png
  basal_profiles.csv                 -> fig7_basal_profiles.png  (u_x vs Z/l_o per D_s/l_o)
  velocity_profiles.csv (kind=centre)
    + solid_fraction.csv             -> fig8_centre_profiles.png (U_x(y) and Phi(y) at D_c)

Optional keys of summary.json used for annotations: l_o_m, h_o_m, canal_width_m, D_c_over_lo,
h_ref_m, steady_t0_s, steady_t1_s, moving_average_window_s, F_steady_N, force_scatter, Cd, Fr,
phi_mean, ux_mean_m_s.

Runs with Debian's python3-matplotlib (Agg backend, no display needed).
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_csv(path):
    """Columns of a CSV as a dict name -> list; numbers as float (nan kept), text kept as str."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {}
    for name in (rows[0].keys() if rows else []):
        values = [r[name] for r in rows]
        try:
            cols[name] = [float(v) for v in values]
        except ValueError:
            cols[name] = values
    return cols


def groups(cols, key):
    """Split the rows of cols by the value of column key, in order of first appearance."""
    out = {}
    for i, k in enumerate(cols[key]):
        g = out.setdefault(k, {name: [] for name in cols})
        for name in cols:
            g[name].append(cols[name][i])
    return out


def finite(xs, ys):
    pairs = [(x, y) for x, y in zip(xs, ys) if not (math.isnan(x) or math.isnan(y))]
    return [p[0] for p in pairs], [p[1] for p in pairs]


def load_summary(d):
    path = os.path.join(d, "summary.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return json.load(f)


def get(summary, key):
    v = summary.get(key)
    return v if isinstance(v, (int, float)) else None


def save(fig, d, name):
    path = os.path.join(d, name)
    fig.tight_layout()
    # through a temporary file: a run killed mid-write leaves no half-written plot
    fig.savefig(path + ".tmp.png", dpi=120)
    os.replace(path + ".tmp.png", path)
    plt.close(fig)
    print("wrote", path)


def plot_load_history(d, s):
    c = read_csv(os.path.join(d, "force_history.csv"))
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(c["t_s"], c["F_raw_N"], color="0.7", lw=0.5, label="raw")
    w = get(s, "moving_average_window_s")
    label = "moving average" + (f" ({w * 1e3:.0f} ms)" if w else "")
    ax.plot(c["t_s"], c["F_avg_N"], color="k", lw=1.8, label=label)
    t0, t1 = get(s, "steady_t0_s"), get(s, "steady_t1_s")
    if t0 is not None and t1 is not None:
        ax.axvspan(t0, t1, color="tab:blue", alpha=0.12, label="steady phase")
    # the paper's experiments: a steady load of about 15 N, spread 3.5 % over 8 histories
    if s.get("preset") == "paper" and get(s, "h_o_m") == 0.04 and s.get("obstacle_shape") == "frontal":
        ax.axhspan(15 * 0.965, 15 * 1.035, color="tab:green", alpha=0.3,
                   label="paper's experiments: 15 N +- 3.5 %")
    f, sc = get(s, "F_steady_N"), get(s, "force_scatter")
    if f is not None:
        ax.axhline(f, color="tab:blue", ls="--", lw=1)
        ax.set_title(f"steady load {f:.2f} N" + (f", raw scatter {100 * sc:.0f} %" if sc else ""))
    ax.set_xlabel("t (s)")
    ax.set_ylabel("normal load on the obstacle (N)")
    ax.legend(loc="upper right")
    save(fig, d, "fig3a_load_history.png")


def plot_thickness(d, s):
    c = read_csv(os.path.join(d, "thickness.csv"))
    fig, ax = plt.subplots(figsize=(5.5, 4))
    h = [100 * v for v in c["h_top_m"]]
    e = [100 * v for v in c["h_top_std_m"]]
    ax.errorbar(c["ds_over_lo"], h, yerr=e, marker="o", color="k", capsize=3, label="h_top")
    ho = get(s, "h_o_m")
    if ho is not None:
        ax.axhline(100 * ho, color="tab:red", ls=":", label="obstacle height h_o")
    if s.get("preset") == "paper":
        # the paper's flow depth, from its F = 15 N, Fr = 5.5, Cd 1.5-2.5 (docs/drag-study.md)
        ax.axhspan(2.5, 3.5, color="tab:green", alpha=0.2, label="paper: 2.5-3.5 cm")
    ax.set_xlabel("D_s / l_o")
    ax.set_ylabel("flow thickness h_top (cm)")
    ax.set_ylim(bottom=0)
    ax.invert_xaxis()  # flow from left (far upstream) to right (obstacle)
    ax.legend()
    save(fig, d, "fig6_thickness.png")


def profile_axes(n):
    fig, axes = plt.subplots(1, n, figsize=(2.6 * n + 0.6, 4), sharey=True, squeeze=False)
    return fig, axes[0]


def plot_wall_profiles(d, s):
    c = read_csv(os.path.join(d, "velocity_profiles.csv"))
    by_kind = groups(c, "kind")
    if "wall" not in by_kind:
        print("no wall profiles in velocity_profiles.csv: fig6_wall_velocity_profiles skipped")
        return
    wall = groups(by_kind["wall"], "ds_over_lo")
    centre = groups(by_kind["centre"], "ds_over_lo") if "centre" in by_kind else {}
    fig, axes = profile_axes(len(wall))
    for ax, (ds, g) in zip(axes, sorted(wall.items())):
        y, u = finite([100 * v for v in g["y_m"]], g["ux_m_s"])
        _, e = finite([100 * v for v in g["y_m"]], g["ux_std_m_s"]) if len(y) else ([], [])
        ax.errorbar(u, y, xerr=e if len(e) == len(u) else None, marker="o", ms=3, color="k",
                    capsize=2, label="lateral wall")
        if ds in centre:
            yc, uc = finite([100 * v for v in centre[ds]["y_m"]], centre[ds]["ux_m_s"])
            ax.plot(uc, yc, marker="s", ms=3, color="tab:blue", ls="--", label="centre line")
        ax.set_title(f"D_s/l_o = {ds:g}")
        ax.set_xlabel("u_x (m/s)")
    axes[0].set_ylabel("y (cm)")
    axes[0].legend(loc="upper left", fontsize=8)
    save(fig, d, "fig6_wall_velocity_profiles.png")


def plot_basal_profiles(d, s):
    c = read_csv(os.path.join(d, "basal_profiles.csv"))
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for ds, g in sorted(groups(c, "ds_over_lo").items()):
        z, u = finite(g["z_over_lo"], g["ux_m_s"])
        ax.plot(z, u, marker="o", ms=3, label=f"D_s/l_o = {ds:g}")
    lo, w = get(s, "l_o_m"), get(s, "canal_width_m")
    if lo and w:
        ax.axvspan((w / 2 - lo / 2) / lo, (w / 2 + lo / 2) / lo, color="0.85", label="obstacle")
    dc = get(s, "D_c_over_lo")
    ax.plot([], [], " ", label="paper: D_c = 3.75 l_o")
    ax.set_title("basal lateral velocity profiles" + (f" (D_c/l_o = {dc:.2f})" if dc else ""))
    ax.set_xlabel("Z / l_o")
    ax.set_ylabel("u_x, lowest layer (m/s)")
    ax.set_ylim(bottom=0)
    ax.legend(fontsize=8)
    save(fig, d, "fig7_basal_profiles.png")


def nearest_group(gs, target):
    if not gs:
        return None, None
    key = min(gs, key=lambda k: abs(k - target)) if target is not None else sorted(gs)[0]
    return key, gs[key]


def plot_centre_profiles(d, s):
    dc = get(s, "D_c_over_lo")
    href = get(s, "h_ref_m")
    fig, (ax_u, ax_phi) = plt.subplots(1, 2, figsize=(8, 4.2), sharey=True)
    vp = os.path.join(d, "velocity_profiles.csv")
    if os.path.exists(vp):
        by_kind = groups(read_csv(vp), "kind")
        ds, g = nearest_group(groups(by_kind["centre"], "ds_over_lo") if "centre" in by_kind
                              else {}, dc)
        if g is not None:
            y, u = finite([100 * v for v in g["y_m"]], g["ux_m_s"])
            _, e = finite([100 * v for v in g["y_m"]], g["ux_std_m_s"])
            ax_u.errorbar(u, y, xerr=e if len(e) == len(u) else None, marker="o", ms=3,
                          color="k", capsize=2)
            ax_u.set_title(f"central velocity, D_s/l_o = {ds:g}")
    ux = get(s, "ux_mean_m_s")
    if ux is not None:
        ax_u.axvline(ux, color="tab:blue", ls="--", lw=1, label=f"<U_x> = {ux:.2f} m/s")
    ax_u.set_xlabel("U_x (m/s)")
    ax_u.set_ylabel("y (cm)")
    sp = os.path.join(d, "solid_fraction.csv")
    if os.path.exists(sp):
        ds, g = nearest_group(groups(read_csv(sp), "ds_over_lo"), dc)
        y, phi = finite([100 * v for v in g["y_m"]], g["phi"])
        ax_phi.plot(phi, y, color="k", lw=1)
        ax_phi.set_title(f"solid fraction, D_s/l_o = {ds:g}")
    phim = get(s, "phi_mean")
    if phim is not None:
        ax_phi.axvline(phim, color="tab:blue", ls="--", lw=1, label=f"<Phi> = {phim:.3f}")
    ax_phi.set_xlabel("Phi")
    ax_phi.set_xlim(0, 1)
    for ax in (ax_u, ax_phi):
        if href is not None:
            ax.axhline(100 * href, color="tab:red", ls=":", lw=1, label="h_ref")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8, loc="upper left")
    cd, fr = get(s, "Cd"), get(s, "Fr")
    if cd is not None and fr is not None:
        fig.suptitle(f"Cd = {cd:.2f} (eq. 8), Fr = {fr:.2f} (eq. 2)")
    save(fig, d, "fig8_centre_profiles.png")


def main(argv):
    if len(argv) != 2 or not os.path.isdir(argv[1]):
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    d = argv[1]
    s = load_summary(d)
    jobs = [
        ("force_history.csv", plot_load_history),
        ("thickness.csv", plot_thickness),
        ("velocity_profiles.csv", plot_wall_profiles),
        ("basal_profiles.csv", plot_basal_profiles),
        ("solid_fraction.csv", plot_centre_profiles),
    ]
    for name, job in jobs:
        if os.path.exists(os.path.join(d, name)):
            job(d, s)
        else:
            print(f"{name} not found in {d}: its figure is skipped")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
